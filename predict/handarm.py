"""The hand-arm transmission applied: grip, wrist and elbow from the predicted excitation.

The measured wrist and elbow signals are the hand-arm system's response to the racket's
motion, and that motion is the response of the racket, held, to the contact force. A
``HandArm`` holds one low-order rational model (``predict.transmission.Transmission``) per
signal, identified from the strokes of a session (``predict.validation.handarm``), and maps
what the predictor knows of a stroke to each signal. Its inputs (``INPUTS``):

- ``force_n``: the predicted contact force S_0(t) (the half-sine pulse);
- ``moment_n_m``: its moment about the racket's centre of gravity, S_0 (x_j - x_G) (it
  pitches the racket in the hand);
- ``roll_n_m``: its moment about the long axis, S_0 y_j (it rolls the racket in the fingers);
- ``grip_pred_m_s2``: the modal predictor's grip acceleration (the modes as held).

Why these inputs: the hand-arm system is linear on the impact's time scale, and a racket held
in a hand is a linear system driven by one force at the impact point; on a rigid racket that
force acts as a force and two moments about the centre of gravity, and the modes add the
rest. The rigid-body terms of the paper's equation 1 (a rigid arm mass at the grip) have the
hand's compliance in none of them; a model identified from strokes says how the hand moves.

This module only applies the models (the predictor's ``handarm`` method); identifying them is
the validation layer's job. Signals are rows (one stroke a row) in m/s^2 on the clock of the
predictor's batch, positive in the direction of the force on the racket.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from predict.defaults import SIGNALS
from predict.transmission import Transmission

INPUTS = ("force_n", "moment_n_m", "roll_n_m", "grip_pred_m_s2")


def batch_inputs(batch, cg_from_butt_mm: float) -> dict:
    """The model's inputs (``INPUTS``) for a ``predict.StrokeBatch`` of the modal predictor
    (its force, impact points and grip acceleration, on its clock).

    Parameters
    ----------
    batch : predict.StrokeBatch
        Its ``force_n`` (n, t) in N, ``x_mm`` and ``y_mm`` (n,) in mm and ``grip_m_s2``
        (n, t) in m/s^2.
    cg_from_butt_mm : float
        The racket's centre of gravity, mm from the butt: the moment's lever is x_j - x_G.

    Returns
    -------
    dict
        ``INPUTS`` name -> array (n, t): the force (N), its moment about the centre of
        gravity and about the long axis (N m), and the grip acceleration (m/s^2).
    """
    force = np.asarray(batch.force_n, float)
    x_mm = np.asarray(batch.x_mm, float)
    y_mm = np.asarray(batch.y_mm, float)
    lever_m = (x_mm - float(cg_from_butt_mm))[:, None] * 1e-3
    return {"force_n": force, "moment_n_m": force * lever_m,
            "roll_n_m": force * (y_mm[:, None] * 1e-3),
            "grip_pred_m_s2": np.asarray(batch.grip_m_s2, float)}


@dataclass(frozen=True, eq=False)  # holds arrays
class HandArm:
    """The transmissions of one session: signal name (``SIGNALS``) -> ``Transmission``."""

    models: dict

    def __post_init__(self) -> None:
        unknown = set(self.models) - set(SIGNALS)
        if unknown:
            raise ValueError(f"hand-arm models are for the signals {SIGNALS}, got "
                             f"{sorted(unknown)}")

    @property
    def signals(self) -> tuple:
        """The signals it models, in ``SIGNALS`` order."""
        return tuple(s for s in SIGNALS if s in self.models)

    def respond(self, inputs: dict, fs_hz: float) -> dict:
        """Each modelled signal (name -> (n, t) array) for ``inputs`` on a clock of ``fs_hz``.

        Parameters
        ----------
        inputs : dict
            ``INPUTS`` name -> array (n, t) (:func:`batch_inputs`).
        fs_hz : float
            The inputs' sample rate, Hz.

        Returns
        -------
        dict
            Signal name (of :attr:`signals`) -> predicted acceleration (n, t), m/s^2.
        """
        return {name: self.models[name].respond(inputs, fs_hz) for name in self.signals}

    def to_dict(self) -> dict:
        return {name: self.models[name].to_dict() for name in self.signals}

    @classmethod
    def from_dict(cls, data: dict, *, where: str = "FIT.json") -> HandArm:
        """Hand-arm models read back from their file form (:meth:`to_dict`, FIT.json's
        ``hand_arm``).

        Parameters
        ----------
        data : dict
            Signal name (``grip``, ``wrist``, ``elbow``) -> a transmission's dict
            (``predict.transmission.Transmission.from_dict``).
        where : str, optional
            The file's name in messages.

        Returns
        -------
        HandArm
            One ``Transmission`` a signal of ``data``.

        Raises
        ------
        ValueError
            ``data`` is not a dict or names a signal that is not one of ``SIGNALS``
            (``predict.transmission.TransmissionError``, a ``ValueError``, for a malformed model).
        """
        if not isinstance(data, dict):
            raise ValueError(f"{where}: hand_arm must be an object of signal -> model, got "
                             f"{type(data).__name__}")
        unknown = set(data) - set(SIGNALS)
        if unknown:
            raise ValueError(f"{where}: hand_arm has models for {sorted(unknown)}; the "
                             f"signals are {SIGNALS}")
        return cls({name: Transmission.from_dict(d, where=f"{where}: hand_arm.{name}")
                    for name, d in data.items()})
