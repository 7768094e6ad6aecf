"""What ``predict`` and ``sweep`` refuse or warn before they answer: numbers that do not overclaim.

- A modal model of another racket is refused (as ``fit-damping`` refuses it): its modes are
  not this racket's, and a prediction through them means nothing. ``--other-racket-model``
  says that it is meant (comparing frames, a racket described by TOML from a sister frame's
  test), and the prediction then carries a warning.
- Speeds outside the ball model's range are warned: the stiffness law K_GB(V) is fitted to
  Kawazoe's contact times at 20 and 30 m/s and e_BG is quoted above about 20 m/s
  (docs/physics.rst), so outside 10 to 50 m/s the contact time and force are extrapolated.
- A waveform window shorter than the contact is refused: the peak-to-peak and the force
  shown would be those of the first part of the pulse only (``--fs-hz 1e12`` gives a 2 ns
  window and a peak-to-peak of 0).
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

#: relative impact speeds (m/s) inside which the ball model is not extrapolated
MODEL_SPEED_RANGE_M_S = (10.0, 50.0)


def model_racket_option() -> argparse.ArgumentParser:
    """``--other-racket-model``: accept a MODEL.json whose racket is not the one predicted."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--other-racket-model", action="store_true",
                   help="use a MODEL.json identified on another racket (refused otherwise: "
                        "its modes are not this racket's)")
    return p


def check_model_racket(model, racket, model_path, *, allowed: bool = False,
                       purpose: str = "the prediction is for", detail: str = "",
                       hint: str = "give the model of that racket, or --other-racket-model to "
                                   "use this one anyway") -> None:
    """Refuse (``ValueError``) a modal model of another racket than ``racket`` unless
    ``allowed`` (then warn): its modes would mean nothing for this one. The message says what
    the racket is for (``purpose``), then ``detail`` and what to do (``hint``).

    A model that names no racket, or the same one (case aside), passes.

    Parameters
    ----------
    model : ident.ModalModel
        The modal model, its ``racket`` the id it was identified on.
    racket : predict.Racket
        The racket predicted or validated.
    model_path : str or os.PathLike
        The model's file, which begins the message.
    allowed : bool, optional
        ``--other-racket-model``: warn instead of refusing (default False).
    purpose : str, optional
        The words before the racket's id: what the racket is for.
    detail : str, optional
        Appended after the racket's id (default none).
    hint : str, optional
        What to do, which ends the message.

    Raises
    ------
    ValueError
        The model is of another racket and not ``allowed``.
    """
    of_model = str(model.racket or "")
    if not of_model or of_model.upper() == racket.racket_id.upper():
        return
    if not allowed:
        raise ValueError(f"{model_path}: the modal model is of racket {of_model!r}, {purpose} "
                         f"racket {racket.racket_id!r}{detail}; {hint}")
    warnings.warn(f"{model_path}: a modal model of racket {of_model!r} used for racket "
                  f"{racket.racket_id!r} (--other-racket-model)", UserWarning, stacklevel=2)


def check_speeds(speeds_m_s, option: str = "--speed") -> None:
    """Warn for each speed outside :data:`MODEL_SPEED_RANGE_M_S` (the library refuses
    speeds that are not positive or above 80 m/s).

    One warning names all of them.

    Parameters
    ----------
    speeds_m_s : float or array_like
        Relative impact speeds, m/s (metres per second).
    option : str, optional
        The option that gave them, for the message (default ``--speed``).

    Raises
    ------
    ValueError
        A speed the library refuses (``predict.impact.check_speed``).
    """
    from predict.impact import check_speed

    check_speed(speeds_m_s)  # what the library refuses, it refuses first, by its own words
    lo, hi = MODEL_SPEED_RANGE_M_S
    outside = [float(v) for v in np.atleast_1d(speeds_m_s) if not lo <= float(v) <= hi]
    if outside:
        warnings.warn(f"{option} {', '.join(f'{v:g}' for v in outside)} m/s is outside "
                      f"{lo:g} to {hi:g} m/s, where the ball model holds (its stiffness law "
                      "is fitted at 20 and 30 m/s): the contact time, force and COR are "
                      "extrapolated", UserWarning, stacklevel=2)


def check_window(t_s, contact_time_s, *, fs_hz: float) -> None:
    """Refuse (``ValueError``) a time axis that ends before the longest contact has.

    The window is the axis's span plus one sample.

    Parameters
    ----------
    t_s : array_like (n_samples,)
        The waveforms' time axis, s.
    contact_time_s : float or array_like
        The contact times of the strokes (:func:`contact_time_s`), s.
    fs_hz : float
        The sample rate, Hz.

    Raises
    ------
    ValueError
        The window is shorter than the longest contact; the message gives the ``--n-samples``
        that holds three contacts.
    """
    t_s = np.asarray(t_s, float)
    longest_s = float(np.max(contact_time_s))
    window_s = float(t_s[-1] - t_s[0]) + 1.0 / fs_hz if t_s.size else 0.0
    if window_s < longest_s:
        need = int(np.ceil(longest_s * 3 * fs_hz))
        raise ValueError(
            f"the waveform window ({t_s.size} samples at --fs-hz {fs_hz:g}: {window_s:.3g} s) "
            f"is shorter than the contact ({longest_s * 1e3:.3g} ms): the waveforms would show "
            f"only the start of the impact; lower --fs-hz or give --n-samples {need} or more "
            "(the contact and the ring-down after it)")


def contact_time_s(racket, arm_mass_kg: float, speed_m_s, x_mm, y_mm=0.0) -> np.ndarray:
    """The contact time the predictor will find (docs/physics.rst: pi sqrt(m / K_GB(V)) with the
    default ball), before any waveform is computed: at a crawling speed the waveforms
    themselves overflow, so the window is checked first.

    Parameters
    ----------
    racket : predict.Racket
        The racket.
    arm_mass_kg : float
        The arm's mass at the grip axis, kg.
    speed_m_s : float or array_like
        Relative impact speed, m/s.
    x_mm, y_mm : float or array_like
        The impact point, mm from the butt along the axis and across it (``y_mm`` default
        0); broadcast with ``speed_m_s``.

    Returns
    -------
    numpy.ndarray
        The contact times, s.
    """
    from predict.arm import racket_arm
    from predict.impact import Ball, effective_mass_kg
    from predict.impact import contact_time_s as half_period_s

    ball = Ball()
    m_r = racket_arm(racket, arm_mass_kg).reduced_mass_kg(np.asarray(x_mm, float) * 1e-3,
                                                          np.asarray(y_mm, float) * 1e-3)
    return half_period_s(effective_mass_kg(ball.mass_kg, m_r), ball.stiffness_n_m(speed_m_s))


__all__ = ["MODEL_SPEED_RANGE_M_S", "contact_time_s", "check_model_racket", "check_speeds", "check_window",
           "model_racket_option"]
