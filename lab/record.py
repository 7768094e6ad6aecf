"""What one simulated session hands to the writer, and the truth both kinds of session share.

A :class:`SynthSession` holds a session's channels (float32 samples at the recording's rate),
its events, its points and racket properties (all written into the recording) and its ground
truth (written only to ``X.truth.json``). The truth helpers here are those that the hammer test
(:mod:`lab.session`) and the strokes (:mod:`lab.strokes`) both use: the rigid-body properties,
Table 1's parallel-axis note, the modes and the modal constants. Modal constants follow
docs/physics.rst: ``A_ijk = phi_ik phi_jk`` in 1/kg, receptance convention, for mass-normalised
modes, response i = the sensor (measuring +z), reference j = the point (force +z).

Both session modules import this one and it imports neither, so that no two modules of the lab
import each other.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lab import fe_model as fm
from lab.catalogue import GRIP_AXIS_M, CatalogueRacket


@dataclass(frozen=True)
class Channel:
    name: str
    quantity: str
    unit: str
    full_scale: float
    point: str
    samples: np.ndarray
    direction: str = "+z"
    sensor: str | None = None
    sensitivity: str | None = None


@dataclass(frozen=True)
class SynthSession:
    """Everything one recording needs, plus its truth (kept apart)."""

    kind: str
    racket_id: str
    fs_hz: float
    channels: tuple[Channel, ...]
    events: tuple[tuple[str, float, dict], ...]  # (topic_name, t_s, payload)
    points: dict[str, dict] | None
    racket_properties: dict[str, float]
    truth: dict
    notes: tuple[str, ...] = field(default_factory=tuple)  # messages for the command line
    player: str | None = None  # the player's name (strokes), for the session's metadata


def rigid_truth(model: fm.AssembledModel) -> dict:
    """The truth's ``rigid_body`` record: the FE model's rigid-body properties beside Table 1's.

    Parameters
    ----------
    model : lab.fe_model.AssembledModel
        The racket's FE model.

    Returns
    -------
    dict
        ``mass_kg``, ``cg_from_butt_mm``, ``I_GY_kg_m2``, ``I_GX_kg_m2`` and ``I_GR_kg_m2``
        (about the grip axis, 70 mm) of the assembled mass matrix; ``table1``, the racket's
        tabulated values in the same units; ``I_GR_parallel_axis_kg_m2`` and
        ``I_GR_table_consistent`` (:class:`lab.catalogue.CatalogueRacket`).
    """
    rb = model.rigid_body()
    rk = model.racket
    return {
        "mass_kg": rb["mass_kg"], "cg_from_butt_mm": rb["cg_from_butt_m"] * 1e3,
        "I_GY_kg_m2": rb["I_GY_kg_m2"], "I_GX_kg_m2": rb["I_GX_kg_m2"],
        "I_GR_kg_m2": rb["I_GR_kg_m2"],
        "table1": {"mass_kg": rk.mass_kg, "cg_from_butt_mm": rk.cg_from_butt_m * 1e3,
                   "I_GY_kg_m2": rk.I_GY_kg_m2, "I_GR_kg_m2": rk.I_GR_kg_m2,
                   "I_GX_kg_m2": rk.I_GX_kg_m2},
        "I_GR_parallel_axis_kg_m2": rk.I_GR_parallel_axis_kg_m2,
        "I_GR_table_consistent": rk.I_GR_consistent,
    }


def check_noise_scale(noise_scale: float) -> float:
    """``noise_scale`` as a float; ValueError unless it is a finite number > 0.

    Parameters
    ----------
    noise_scale : float
        The factor on the sensors' noise RMS, as given (a number, or anything ``float()``
        converts).

    Returns
    -------
    float
        The factor.

    Raises
    ------
    ValueError
        When it is not a number, not finite or not > 0.
    """
    try:
        value = float(noise_scale)
    except (TypeError, ValueError):
        raise ValueError(f"noise_scale must be a finite number > 0, got {noise_scale!r}") from None
    if not (np.isfinite(value) and value > 0.0):
        raise ValueError(f"noise_scale must be a finite number > 0, got {noise_scale!r}")
    return value


def noise_truth(noise_scale: float, noise_rms: dict[str, float]) -> dict:
    """The truth's record of a scaled sensor noise.

    Empty at the default scale 1, so that a default session's truth is the same as before the
    option existed.

    Parameters
    ----------
    noise_scale : float
        The factor on the sensors' noise RMS.
    noise_rms : dict of str to float
        Channel name -> the scaled noise RMS, in the channel's unit.

    Returns
    -------
    dict
        ``noise_scale``, ``noise_rms`` and ``noise_note`` (what they mean); empty when
        ``noise_scale`` is 1.
    """
    if noise_scale == 1.0:
        return {}
    return {"noise_scale": noise_scale, "noise_rms": noise_rms,
            "noise_note": ("the sensors' noise RMS (channel unit, recorded band) is the "
                           "default times noise_scale; the mains hum is not scaled; a truth "
                           "without noise_scale has the default, 1")}


def racket_truth(racket: CatalogueRacket) -> dict:
    """The truth's record of a racket of a file: its path and the modes its frame was tuned to.

    Empty for a catalogue racket, so that a catalogue session's truth is as before.

    Parameters
    ----------
    racket : lab.catalogue.CatalogueRacket
        The session's racket.

    Returns
    -------
    dict
        ``racket_file`` (the file's path), ``racket_modes_target`` (the file's ``f_hz`` in
        Hz, ``zeta`` and ``kind``) and ``racket_modes_target_note``; empty for a catalogue
        racket.
    """
    if not racket.source:
        return {}
    return {"racket_file": racket.source,
            "racket_modes_target": {"f_hz": list(racket.f_hz), "zeta": list(racket.zeta),
                                    "kind": list(racket.mode_kinds or ())},
            "racket_modes_target_note": ("the file's [modes]: the FE frame is tuned to them "
                                         "(lab.fe_model.build_racket_model) and the modal "
                                         "model takes their f_hz and zeta exactly")}


def i_gr_note(racket: str | CatalogueRacket) -> str | None:
    """The parallel-axis warning for a racket whose tabulated I_GR is inconsistent.

    Parameters
    ----------
    racket : str or lab.catalogue.CatalogueRacket
        A catalogue id or a racket of a file.

    Returns
    -------
    str or None
        The note (values in g m^2, g and mm), for the truth and the command line; None when
        the tabulated I_GR agrees with I_GY + M d^2 within 2 %.
    """
    rk = fm.racket_of(racket)
    if rk.I_GR_consistent:
        return None
    racket_id = rk.racket_id
    d = rk.cg_from_butt_m - GRIP_AXIS_M
    return (f"{racket_id}: Table 1's I_GR = {rk.I_GR_kg_m2 * 1e3:.1f} g m^2 breaks the "
            f"parallel-axis rule: I_GY + M d^2 = {rk.I_GY_kg_m2 * 1e3:.1f} + "
            f"{rk.mass_kg * 1e3:.0f} g x ({d * 1e3:.0f} mm)^2 = "
            f"{rk.I_GR_parallel_axis_kg_m2 * 1e3:.1f} g m^2; the model keeps I_GY and gives "
            f"I_GR = {rk.I_GR_parallel_axis_kg_m2 * 1e3:.1f} g m^2")


def modes_truth(basis: fm.ModalBasis, f_max_hz: float, hand_held: np.ndarray | None = None
                ) -> tuple[list[dict], np.ndarray]:
    """Truth ``modes`` (flexible modes below f_max_hz) and the column indices they came from.

    Parameters
    ----------
    basis : lab.fe_model.ModalBasis
        The session's modal model.
    f_max_hz : float
        The highest frequency kept, in Hz (inclusive).
    hand_held : ndarray or None, optional
        The hand-held damping ratio of each mode kept, in their order; None (the default):
        none is recorded.

    Returns
    -------
    modes : list of dict
        One dict a mode, in the basis's order: ``f_hz`` (Hz), ``zeta``, ``kind``,
        ``label``, ``fe_f_hz`` (the FE frequency, Hz), ``table2_row`` (1 to 4 for a
        tabulated mode, None otherwise), and ``zeta_hand_held`` with ``hand_held``.
    cols : ndarray of int
        The columns of ``basis.phi`` of those modes.
    """
    rows = {k: r for r, k in basis.tabulated.items()}
    cols = [k for k in range(basis.n_rigid, len(basis.f_hz)) if basis.f_hz[k] <= f_max_hz]
    out = []
    for i, k in enumerate(cols):
        d = {"f_hz": float(basis.f_hz[k]), "zeta": float(basis.zeta[k]),
             "kind": basis.kind(k), "label": basis.labels[k],
             "fe_f_hz": float(basis.fe_f_hz[k]),
             "table2_row": int(rows[k][3:]) if k in rows else None}
        if hand_held is not None:
            d["zeta_hand_held"] = float(hand_held[i])
        out.append(d)
    return out, np.asarray(cols)


def modal_constants(basis: fm.ModalBasis, cols: np.ndarray,
                    sensors: dict[str, tuple[float, float]],
                    points: dict[str, tuple[float, float]]) -> dict:
    """``{sensor: {point: [A_k ...]}}`` in 1/kg, modes in truth order.

    Parameters
    ----------
    basis : lab.fe_model.ModalBasis
        The session's modal model.
    cols : ndarray of int
        The columns of the modes (the ``cols`` of :func:`modes_truth`).
    sensors, points : dict of str to (float, float)
        Sensor names and point ids -> their ``(x, y)`` in metres.

    Returns
    -------
    dict
        Sensor -> point -> the modal constants ``A_k = phi_k(sensor) phi_k(point)`` in 1/kg,
        one a mode of ``cols``, from the whole shapes (frame and string bed,
        :meth:`lab.fe_model.ModalBasis.shapes_at`).
    """
    out = {}
    for s, (xs, ys) in sensors.items():
        phi_s = basis.shapes_at(xs, ys)[cols]
        out[s] = {pid: (phi_s * basis.shapes_at(x, y)[cols]).tolist()
                  for pid, (x, y) in points.items()}
    return out
