"""One stroke, or many at once: impact -> force pulse -> grip and wrist shock.

``predict_stroke`` is the name scripts rely on (docs/guide/python.md); ``predict_strokes`` is
the same for arrays of strokes on one common time axis, which is what sweeps and the fit of
the damping multipliers call (many times).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ident.model import ModalModel
from predict import defaults
from predict.arm import racket_arm
from predict.catalog import Racket
from predict.impact import Ball, check_speed, half_sine_spectrum, impact
from predict.shock import METHODS, FaceModes, shock_waveforms

DEFAULT_FS_HZ = defaults.FS_HZ
DEFAULT_N_SAMPLES = defaults.N_SAMPLES
DEFAULT_HAND_MULTIPLIER = defaults.HAND_MULTIPLIER
DEFAULT_WRIST_MULTIPLIER = defaults.WRIST_MULTIPLIER
DEFAULT_ARM_MASS_KG = defaults.ARM_MASS_KG
# a predicted shock lasts tens of milliseconds; 2^20 samples is 20 s at 51.2 kHz, and keeps
# a batch's waveforms (several arrays of n_strokes x n_samples) within memory
MAX_N_SAMPLES = 1 << 20


class ImpactPointError(ValueError):
    """An impact point that is not on the racket's face."""


def time_axis(fs_hz: float = DEFAULT_FS_HZ, n_samples: int = DEFAULT_N_SAMPLES) -> np.ndarray:
    """t_s = n / fs_hz for n = 0 ... n_samples - 1 (t = 0 at contact start).

    Parameters
    ----------
    fs_hz : float, optional
        Sample rate, Hz (default :data:`DEFAULT_FS_HZ`, 51.2 kHz).
    n_samples : int, optional
        Number of samples, 2 to :data:`MAX_N_SAMPLES` (default :data:`DEFAULT_N_SAMPLES`,
        2048).

    Returns
    -------
    numpy.ndarray, shape (n_samples,)
        The times, s.

    Raises
    ------
    ValueError
        ``fs_hz`` is not a positive finite number, or ``n_samples`` not an integer in range.
    """
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"fs_hz must be > 0, got {fs_hz!r}")
    if int(n_samples) != n_samples or not 2 <= n_samples <= MAX_N_SAMPLES:
        raise ValueError(f"n_samples must be an integer from 2 to {MAX_N_SAMPLES}, "
                         f"got {n_samples!r}")
    return np.arange(int(n_samples)) / float(fs_hz)


def _readonly(*arrays):
    for a in arrays:
        a.setflags(write=False)


@dataclass(frozen=True, eq=False)  # holds arrays
class Stroke:
    """A predicted stroke. Arrays share ``t_s`` (s, t = 0 at contact start); SI units."""

    t_s: np.ndarray
    force_n: np.ndarray
    grip_m_s2: np.ndarray
    wrist_m_s2: np.ndarray
    speed_m_s: float
    x_mm: float
    y_mm: float
    contact_time_s: float
    reduced_mass_kg: float
    impulse_n_s: float
    peak_force_n: float
    vibration_energy_j: float
    cor: float
    rebound_power: float
    method: str
    hand_multiplier: float
    wrist_multiplier: float

    def __post_init__(self) -> None:
        n = len(self.t_s)
        for name in ("force_n", "grip_m_s2", "wrist_m_s2"):
            if np.shape(getattr(self, name)) != (n,):
                raise ValueError(f"{name} has shape {np.shape(getattr(self, name))}, t_s has ({n},)")

    @property
    def grip_pp_m_s2(self) -> float:
        return float(np.ptp(self.grip_m_s2))

    @property
    def wrist_pp_m_s2(self) -> float:
        return float(np.ptp(self.wrist_m_s2))


@dataclass(frozen=True, eq=False)  # holds arrays
class StrokeBatch:
    """Many predicted strokes on one time axis: waveforms (n_strokes, n_samples), the rest (n,)."""

    t_s: np.ndarray
    force_n: np.ndarray
    grip_m_s2: np.ndarray
    wrist_m_s2: np.ndarray
    speed_m_s: np.ndarray
    x_mm: np.ndarray
    y_mm: np.ndarray
    contact_time_s: np.ndarray
    reduced_mass_kg: np.ndarray
    impulse_n_s: np.ndarray
    peak_force_n: np.ndarray
    vibration_energy_j: np.ndarray
    cor: np.ndarray
    rebound_power: np.ndarray
    method: str
    hand_multiplier: float
    wrist_multiplier: float
    #: where the vibration energy reached the energy available and was capped (COR 0 there;
    #: ``predict.impact``); None from callers that do not say
    energy_capped: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.speed_m_s)

    @property
    def grip_pp_m_s2(self) -> np.ndarray:
        return np.ptp(self.grip_m_s2, axis=1)

    @property
    def wrist_pp_m_s2(self) -> np.ndarray:
        return np.ptp(self.wrist_m_s2, axis=1)

    def stroke(self, i: int) -> Stroke:
        """The ``i``-th stroke of the batch as a :class:`Stroke`.

        Parameters
        ----------
        i : int
            The stroke's index, 0 to ``len(batch) - 1`` (negative indices count from the end).

        Returns
        -------
        Stroke
            Its waveforms (views of the batch's rows, on the batch's ``t_s``) and its scalars
            as floats; the batch's method and multipliers.
        """
        return Stroke(t_s=self.t_s, force_n=self.force_n[i], grip_m_s2=self.grip_m_s2[i],
                      wrist_m_s2=self.wrist_m_s2[i], speed_m_s=float(self.speed_m_s[i]),
                      x_mm=float(self.x_mm[i]), y_mm=float(self.y_mm[i]),
                      contact_time_s=float(self.contact_time_s[i]),
                      reduced_mass_kg=float(self.reduced_mass_kg[i]),
                      impulse_n_s=float(self.impulse_n_s[i]), peak_force_n=float(self.peak_force_n[i]),
                      vibration_energy_j=float(self.vibration_energy_j[i]), cor=float(self.cor[i]),
                      rebound_power=float(self.rebound_power[i]), method=self.method,
                      hand_multiplier=self.hand_multiplier, wrist_multiplier=self.wrist_multiplier)


_FACE_CACHE: dict[tuple[int, str], tuple[ModalModel, FaceModes]] = {}


def face_modes(model: ModalModel, response: str = "G") -> FaceModes:
    """FaceModes of a model, cached: the fit calls the predictor many times with one model.

    The cache holds the model itself, so its id cannot be reused while the entry lives.

    Parameters
    ----------
    model : ident.ModalModel
        The modal model (:meth:`FaceModes.from_model`).
    response : str, optional
        The grip accelerometer's point in the model (default ``"G"``).

    Returns
    -------
    FaceModes
        The model's row of ``response``, ready to interpolate; the same object for the same
        model while it is among the last 8 cached.
    """
    key = (id(model), response)
    hit = _FACE_CACHE.get(key)
    if hit is not None and hit[0] is model:
        return hit[1]
    modes = FaceModes.from_model(model, response)
    if len(_FACE_CACHE) >= 8:
        _FACE_CACHE.pop(next(iter(_FACE_CACHE)))
    _FACE_CACHE[key] = (model, modes)
    return modes


def check_on_face(racket: Racket, x_mm: np.ndarray, y_mm: np.ndarray) -> None:
    """Refuse impact points off the racket's face ellipse (:meth:`Racket.on_face`).

    Parameters
    ----------
    racket : Racket
        The racket whose face is checked.
    x_mm, y_mm : numpy.ndarray
        Impact points, mm from the butt along the long axis and across it (of one shape, or
        broadcasting).

    Raises
    ------
    ImpactPointError
        A point lies outside the face; the message names the first one and the ellipse.
    """
    on = racket.on_face(x_mm, y_mm)
    if not np.all(on):
        i = int(np.flatnonzero(~np.asarray(on).ravel())[0])
        a, b = racket.face_semi_axes_m
        raise ImpactPointError(
            f"impact point (x_mm={np.ravel(x_mm)[i]:g}, y_mm={np.ravel(y_mm)[i]:g}) is outside "
            f"the face of {racket.racket_id} (ellipse centred at x = {racket.face_centre_mm:.0f} mm,"
            f" semi-axes {a * 1e3:.0f} mm along and {b * 1e3:.0f} mm across)"
        )


def _check_multiplier(name: str, value: float, zeta: np.ndarray) -> float:
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be > 0, got {value!r}")
    if zeta.size and np.max(zeta) >= 1.0:
        raise ValueError(f"{name} = {value!r} makes a damping ratio {np.max(zeta):.3g} >= 1")
    return value


def _check_sampling(t_s: np.ndarray, f_hz: np.ndarray) -> None:
    """Warn when the time axis is too coarse for the model's highest mode: the waveform is
    still computed exactly at each sample, but that mode then appears at an alias frequency
    and its peaks are missed between samples."""
    if t_s.size < 2 or f_hz.size == 0:
        return
    dt_s = float(np.min(np.diff(t_s)))
    top_hz = float(np.max(f_hz))
    if dt_s > 0 and 1.0 / dt_s < 2.0 * top_hz:
        warnings.warn(f"sampling at {1.0 / dt_s:g} Hz is below twice the model's highest mode "
                      f"({top_hz:.1f} Hz): that mode aliases in the waveform; sample at "
                      f"{2.56 * top_hz:.0f} Hz or more", UserWarning, stacklevel=3)


def predict_strokes(racket: Racket, model: ModalModel, speed_m_s, x_mm, y_mm=0.0, *,
                    arm_mass_kg: float = DEFAULT_ARM_MASS_KG, method: str = defaults.MODAL_METHOD,
                    hand_multiplier: float = DEFAULT_HAND_MULTIPLIER,
                    wrist_multiplier: float = DEFAULT_WRIST_MULTIPLIER, ball: Ball = Ball(),
                    t_s=None, fs_hz: float = DEFAULT_FS_HZ, n_samples: int = DEFAULT_N_SAMPLES,
                    self_consistent: bool = False, response: str = "G",
                    faces: FaceModes | None = None) -> StrokeBatch:
    """Predict many strokes at once (vectorized), on one common time axis.

    Parameters
    ----------
    racket : Racket
        The racket's properties.
    model : ModalModel
        Needs the G row with its driving point G-G.
    speed_m_s, x_mm, y_mm : array_like
        Relative impact speed V = V_B0 - V_R0 (0 < V <= 80 m/s) and impact location on the
        face (mm); broadcast together to n strokes.
    arm_mass_kg : float
        Equivalent arm mass at the grip axis, kg (0 for a free racket).
    method : str
        ``"kawazoe"`` (equation 2) or ``"convolution"`` (exact modal response; the
        default, ``predict.defaults.MODAL_METHOD``: it validates better, README "Which method").
    hand_multiplier, wrist_multiplier : float
        ``zeta' = hand_multiplier * zeta`` at the grip, ``zeta'' = wrist_multiplier * zeta'``
        at the wrist.
    ball : Ball, optional
        The ball and string bed (default :class:`predict.impact.Ball`'s defaults).
    t_s : array_like (n_samples,), optional
        The time axis (s, t = 0 at contact start), e.g. a measured stroke's sample clock;
        default ``n_samples`` samples at ``fs_hz``.
    fs_hz : float, optional
        Sample rate of the default time axis, Hz (unused with ``t_s``).
    n_samples : int, optional
        Length of the default time axis (unused with ``t_s``).
    self_consistent : bool
        Make impulse and COR self-consistent, ``J = (1 + e_r) m V``, solved exactly
        (:func:`predict.impact.impact`); off, as in the paper.
    response : str, optional
        The grip accelerometer's point in the model (default ``"G"``).
    faces : FaceModes, optional
        The model's face interpolation, when the caller keeps its own (``predict.Predictor``);
        default: this module's small cache of the last models used.

    Returns
    -------
    StrokeBatch
        The n strokes, flattened in broadcast order: waveforms (n, n_samples) of force (N),
        grip and wrist acceleration (m/s^2), and per stroke the impact's scalars; every array
        read-only.

    Raises
    ------
    ValueError
        An unknown method, a speed out of range, a multiplier that is not positive or that
        makes a damping ratio of 1 or more, or a time axis that is empty or not finite.
    ImpactPointError
        A point is off the face.
    MeasuredAreaError
        A point is outside the area the modal model measured.

    Warns
    -----
    UserWarning
        The model is of another racket, or the clock samples the highest mode below twice its
        frequency.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    v, x, y = np.broadcast_arrays(np.atleast_1d(np.asarray(speed_m_s, float)),
                                  np.asarray(x_mm, float), np.asarray(y_mm, float))
    v, x, y = v.ravel().copy(), x.ravel().copy(), y.ravel().copy()
    check_speed(v)
    check_on_face(racket, x, y)
    modes = face_modes(model, response) if faces is None else faces
    if model.racket and racket.racket_id.upper() != str(model.racket).upper():
        warnings.warn(f"the modal model is of racket {model.racket!r}, the racket is "
                      f"{racket.racket_id!r}", UserWarning, stacklevel=2)
    zeta_grip = hand_multiplier * modes.zeta
    _check_multiplier("hand_multiplier", hand_multiplier, zeta_grip)
    zeta_wrist = wrist_multiplier * zeta_grip
    _check_multiplier("wrist_multiplier", wrist_multiplier, zeta_wrist)
    t = time_axis(fs_hz, n_samples) if t_s is None else np.array(t_s, float).ravel()
    if t.size < 1 or not np.all(np.isfinite(t)):
        raise ValueError(f"t_s must be a non-empty array of finite times, got {t_s!r}")
    _check_sampling(t, modes.f_hz)
    a_gj, phi_j = modes.at(x, y)
    system = racket_arm(racket, arm_mass_kg)
    x_m, y_m = x * 1e-3, y * 1e-3
    m_r = system.reduced_mass_kg(x_m, y_m)
    result = impact(m_r, v, ball=ball, phi_j=phi_j, f_hz=modes.f_hz,
                    self_consistent=self_consistent)
    rigid = system.rigid_accel_per_n(x_m, y_m, modes.x_i_m, modes.y_i_m)
    spectrum = half_sine_spectrum(modes.f_hz[None, :], result.peak_force_n[:, None],
                                  result.contact_time_s[:, None])
    force, grip, wrist = shock_waveforms(t, result.peak_force_n, result.contact_time_s, rigid,
                                         a_gj, modes.f_hz, zeta_grip, zeta_wrist,
                                         spectrum_n_s=spectrum, method=method)
    scalars = (v, x, y, result.contact_time_s, result.reduced_mass_kg, result.impulse_n_s,
               result.peak_force_n, result.vibration_energy_j, result.cor, result.rebound_power)
    _readonly(t, force, grip, wrist, *scalars)
    capped = np.asarray(result.energy_capped, bool)
    _readonly(capped)
    return StrokeBatch(t, force, grip, wrist, *scalars, method=method,
                       hand_multiplier=float(hand_multiplier), wrist_multiplier=float(wrist_multiplier),
                       energy_capped=capped)


def predict_stroke(racket: Racket, model: ModalModel, speed_m_s: float, x_mm: float,
                   y_mm: float = 0.0, *, arm_mass_kg: float = DEFAULT_ARM_MASS_KG,
                   method: str = defaults.MODAL_METHOD, hand_multiplier: float = DEFAULT_HAND_MULTIPLIER,
                   wrist_multiplier: float = DEFAULT_WRIST_MULTIPLIER, **options) -> Stroke:
    """Predict one stroke: the force pulse and the grip and wrist shock.

    Parameters
    ----------
    racket : Racket
        The racket's properties (:meth:`Racket.from_catalog`, :meth:`Racket.from_toml`).
    model : ident.ModalModel
        Its free-free modal model from the hammer test.
    speed_m_s : float
        The ball's speed relative to the racket before the impact, m/s (0 < V <= 80).
    x_mm, y_mm : float
        The impact point: mm from the butt along the long axis, and across the face.
    arm_mass_kg : float
        The arm's equivalent mass at the grip axis, kg (0: a free racket).
    method : str
        ``"convolution"`` (each mode driven by the pulse exactly) or ``"kawazoe"`` (the
        paper's equation 2).
    hand_multiplier, wrist_multiplier : float
        The hand-held damping over the free-free one, and the wrist's over the hand-held.
    **options
        As :func:`predict_strokes` (the ball, the strings, the clock).

    Returns
    -------
    Stroke
        ``t_s`` (s from the contact's start), ``force_n`` (N), ``grip_m_s2`` and
        ``wrist_m_s2`` (m/s^2, positive in the direction of the force on the racket), and
        the impact's scalars: ``contact_time_s``, ``reduced_mass_kg``, ``cor``.

    Raises
    ------
    ValueError
        ``speed_m_s``, ``x_mm`` or ``y_mm`` is not a single number (and as
        :func:`predict_strokes`).
    """
    for name, value in (("speed_m_s", speed_m_s), ("x_mm", x_mm), ("y_mm", y_mm)):
        if np.ndim(value) != 0:
            raise ValueError(f"{name} must be a single number, got shape {np.shape(value)}; "
                             "use predict_strokes for arrays")
    batch = predict_strokes(racket, model, speed_m_s, x_mm, y_mm, arm_mass_kg=arm_mass_kg,
                            method=method, hand_multiplier=hand_multiplier,
                            wrist_multiplier=wrist_multiplier, **options)
    return batch.stroke(0)
