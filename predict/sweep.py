"""Sweeps over the face and the sweet spots.

A sweep predicts a stroke at every point of a line or grid (vectorized, in blocks) and keeps
the figures of SWEEP.csv, one row a point: ``x_mm``, ``y_mm``, ``speed_m_s``,
``reduced_mass_kg``, ``contact_time_s``, ``cor``, ``rebound_power``, ``grip_pp_m_s2``,
``wrist_pp_m_s2``, ``wrist_wh_rms_m_s2``, and with a ``handarm`` predictor whose hand-arm
model has an elbow, ``elbow_pp_m_s2``. ``sweep_points``/``centreline_sweep``/``grid_sweep``
take a racket, a model and the modal knobs; ``..._of(predictor, ...)`` take a
``predict.Predictor`` (any method, its knobs and hand-arm models) and add, last,
``energy_capped``: True where the vibration energy reached the energy available and was capped
(``predict.impact``: COR 0 there, the modal constants implausibly large for that point).

Sweet spots (docs/physics.rst section 2):

- feel: the point of smallest wrist peak-to-peak, and the area (grid) or span (line) where it
  is within 20 % of that minimum;
- the node of the first mode on the centreline of the face (where its shape changes sign);
- the centre of percussion for the grip point, where the rigid-body term vanishes,
  ``x_c + I_c / (M (x_c - x_i))`` (analytic);
- the point of largest COR.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ident.model import ModalModel
from predict.arm import racket_arm
from predict.catalog import Racket
from predict.comfort import uniform_fs_hz, wh_rms
from predict.impact import check_speed
from predict.methods import Method
from predict.stroke import DEFAULT_ARM_MASS_KG, face_modes, predict_strokes

SWEEP_COLUMNS = ("x_mm", "y_mm", "speed_m_s", "reduced_mass_kg", "contact_time_s", "cor",
                 "rebound_power", "grip_pp_m_s2", "wrist_pp_m_s2", "wrist_wh_rms_m_s2")
FEEL_TOLERANCE = 0.20
_BLOCK = 512  # strokes predicted at once: bounds the memory of a sweep (~100 MB)


def sweep_points(racket: Racket, model: ModalModel, speed_m_s, x_mm, y_mm, *,
                 response: str = "G", **options) -> pd.DataFrame:
    """Predict at the given points (arrays broadcast together) and keep the SWEEP.csv figures.

    ``options`` go to :func:`predict.predict_strokes` (arm_mass_kg, method, multipliers,
    t_s or fs_hz / n_samples, ball, self_consistent).

    Parameters
    ----------
    racket : Racket
        The racket's properties.
    model : ident.ModalModel
        Its modal model.
    speed_m_s, x_mm, y_mm : float or array_like
        Impact speeds, m/s, and points, mm from the butt along the long axis and across it;
        broadcast together and flattened to n points.
    response : str, optional
        The model's response point at the grip (default ``"G"``).
    **options
        As above; the time axis must be uniform (the W_h RMS needs its rate).

    Returns
    -------
    pandas.DataFrame
        One row a point, in the flattened order, the columns ``SWEEP_COLUMNS``
        (:func:`centreline_sweep`); empty with those columns when there are no points.
    """
    v, x, y = (a.ravel() for a in np.broadcast_arrays(np.asarray(speed_m_s, float),
                                                      np.asarray(x_mm, float),
                                                      np.asarray(y_mm, float)))
    check_speed(v)
    parts = []
    for s0 in range(0, len(v), _BLOCK):
        sl = slice(s0, s0 + _BLOCK)
        batch = predict_strokes(racket, model, v[sl], x[sl], y[sl], response=response, **options)
        fs_hz = uniform_fs_hz(batch.t_s)
        parts.append(pd.DataFrame({
            "x_mm": batch.x_mm, "y_mm": batch.y_mm, "speed_m_s": batch.speed_m_s,
            "reduced_mass_kg": batch.reduced_mass_kg, "contact_time_s": batch.contact_time_s,
            "cor": batch.cor, "rebound_power": batch.rebound_power,
            "grip_pp_m_s2": batch.grip_pp_m_s2, "wrist_pp_m_s2": batch.wrist_pp_m_s2,
            "wrist_wh_rms_m_s2": wh_rms(batch.wrist_m_s2, fs_hz, axis=1),
        }))
    if not parts:
        return pd.DataFrame({c: pd.Series(dtype=float) for c in SWEEP_COLUMNS})
    return pd.concat(parts, ignore_index=True)[list(SWEEP_COLUMNS)]


def predictor_points(predictor, speed_m_s, x_mm, y_mm, *, t_s=None,
                     fs_hz: float | None = None, block: int = _BLOCK) -> pd.DataFrame:
    """``sweep_points`` for a ``predict.Predictor``, on the time axis ``t_s`` at ``fs_hz``
    (None: the predictor's ``default_clock``): the SWEEP.csv figures of its signals,
    ``elbow_pp_m_s2`` too where it has an elbow. ``block``: points predicted at once (the
    hand-arm models' regressors take about 2.5 MB a point on the default clock).

    Parameters
    ----------
    predictor : predict.Predictor
        Any method, with its knobs (and hand-arm models or player).
    speed_m_s, x_mm, y_mm : float or array_like
        Impact speeds, m/s, and points, mm from the butt along the long axis and across it;
        broadcast together and flattened to n points.
    t_s : array_like (n_samples,), optional
        The time axis, s (0 at the start of contact), uniform; None: the predictor's
        ``default_clock`` (and its rate, whatever ``fs_hz`` says).
    fs_hz : float, optional
        The rate of ``t_s``, Hz; None: from ``t_s`` (which must then be uniform).
    block : int, optional
        Points predicted at once.

    Returns
    -------
    pandas.DataFrame
        One row a point, in the flattened order: ``SWEEP_COLUMNS``, ``elbow_pp_m_s2`` where
        the predictor has an elbow, and ``energy_capped`` (bool); empty with those columns when
        there are no points.
    """
    v, x, y = (a.ravel() for a in np.broadcast_arrays(np.asarray(speed_m_s, float),
                                                      np.asarray(x_mm, float),
                                                      np.asarray(y_mm, float)))
    check_speed(v)
    if t_s is None:
        t_s, fs_hz = predictor.default_clock()
    t_s = np.asarray(t_s, float)
    fs_hz = uniform_fs_hz(t_s) if fs_hz is None else float(fs_hz)
    columns = list(SWEEP_COLUMNS) + (["elbow_pp_m_s2"] if "elbow" in predictor.signal_names
                                     else []) + ["energy_capped"]
    parts = []
    for s0 in range(0, len(v), int(block)):
        sl = slice(s0, s0 + int(block))
        batch = predictor.batch(v[sl], x[sl], y[sl], t_s)
        signals = predictor.signals_of(batch, fs_hz)
        part = {
            "x_mm": batch.x_mm, "y_mm": batch.y_mm, "speed_m_s": batch.speed_m_s,
            "reduced_mass_kg": batch.reduced_mass_kg, "contact_time_s": batch.contact_time_s,
            "cor": batch.cor, "rebound_power": batch.rebound_power,
            "grip_pp_m_s2": np.ptp(signals["grip"], axis=1),
            "wrist_pp_m_s2": np.ptp(signals["wrist"], axis=1),
            "wrist_wh_rms_m_s2": wh_rms(signals["wrist"], fs_hz, axis=1),
        }
        if "elbow" in signals:
            part["elbow_pp_m_s2"] = np.ptp(signals["elbow"], axis=1)
        part["energy_capped"] = np.asarray(batch.energy_capped, bool)
        parts.append(pd.DataFrame(part))
    if not parts:
        return pd.DataFrame({c: pd.Series(dtype=float) for c in columns})
    return pd.concat(parts, ignore_index=True)[columns]


def centreline_sweep_of(predictor, speed_m_s, *, step_mm: float = 5.0, **clock) -> pd.DataFrame:
    """:func:`centreline_sweep` with a ``predict.Predictor``, of any method.

    Parameters
    ----------
    predictor : predict.Predictor
        Its racket, model, method and knobs (with ``handarm`` its hand-arm models, with
        ``player`` its player).
    speed_m_s : float or array
        Impact speed(s), m/s; several give one block of rows per speed.
    step_mm : float
        The spacing of the points along the centreline, mm.
    **clock
        ``t_s`` and ``fs_hz`` of the predicted windows (default the predictor's own clock).

    Returns
    -------
    pandas.DataFrame
        As :func:`centreline_sweep`: one row an impact point and speed, SWEEP.csv's columns.
    """
    x = _centreline(predictor.racket, predictor.held_model, step_mm, predictor.response)
    speeds = np.atleast_1d(check_speed(speed_m_s))
    vv, xx = np.meshgrid(speeds, x, indexing="ij")
    return predictor_points(predictor, vv, xx, 0.0, **clock)


def grid_sweep_of(predictor, speed_m_s, *, nx: int = 100, ny: int = 50, **clock) -> pd.DataFrame:
    """:func:`grid_sweep` with a ``predict.Predictor``, of any method.

    Parameters
    ----------
    predictor : predict.Predictor
        As :func:`centreline_sweep_of`.
    speed_m_s : float or array
        Impact speed(s), m/s.
    nx, ny : int
        Grid points along and across the face's bounding box.
    **clock
        ``t_s`` and ``fs_hz`` of the predicted windows (default the predictor's own clock).

    Returns
    -------
    pandas.DataFrame
        As :func:`centreline_sweep`: one row an impact point and speed, SWEEP.csv's columns.
    """
    gx, gy = _grid(predictor.racket, predictor.held_model, nx, ny, predictor.response)
    speeds = np.atleast_1d(check_speed(speed_m_s))
    return predictor_points(predictor, np.repeat(speeds, gx.size), np.tile(gx, speeds.size),
                            np.tile(gy, speeds.size), **clock)


def _allowed(racket: Racket, model: ModalModel, x_mm, y_mm, response: str) -> np.ndarray:
    return racket.on_face(x_mm, y_mm) & face_modes(model, response).inside(x_mm, y_mm)


def centreline_sweep(racket: Racket, model: ModalModel, speed_m_s, *, step_mm: float = 5.0,
                     response: str = "G", **options) -> pd.DataFrame:
    """Sweep along the centreline (y = 0), every ``step_mm``, where the face and the
    measured area overlap, with the modal methods.

    Parameters
    ----------
    racket : Racket
        The racket's properties.
    model : ident.ModalModel
        Its modal model (the measured area is where its points are).
    speed_m_s : float or array
        Impact speed(s), m/s; several give one block of rows per speed.
    step_mm : float
        The spacing of the points, mm.
    response : str
        The model's response point at the grip (``"G"``).
    **options
        The knobs and settings of :func:`predict.predict_strokes` (``method``,
        ``arm_mass_kg``, ``hand_multiplier``, ``wrist_multiplier``, ...).

    Returns
    -------
    pandas.DataFrame
        One row an impact point and speed, the columns of SWEEP.csv (docs/guide/files.md):
        ``x_mm``, ``y_mm``, ``speed_m_s``, ``reduced_mass_kg``, ``contact_time_s``, ``cor``,
        ``rebound_power``, ``grip_pp_m_s2``, ``wrist_pp_m_s2``, ``wrist_wh_rms_m_s2`` (and
        ``elbow_pp_m_s2`` where the method predicts an elbow), ``energy_capped``.
    """
    x = _centreline(racket, model, step_mm, response)
    speeds = np.atleast_1d(check_speed(speed_m_s))
    vv, xx = np.meshgrid(speeds, x, indexing="ij")
    return sweep_points(racket, model, vv, xx, 0.0, response=response, **options)


def grid_sweep(racket: Racket, model: ModalModel, speed_m_s, *, nx: int = 100, ny: int = 50,
               response: str = "G", **options) -> pd.DataFrame:
    """Sweep an nx x ny grid over the face's bounding box, keeping the points on the face and
    in the measured area, with the modal methods. With odd ``ny`` the centreline is one of
    the rows.

    Parameters
    ----------
    racket, model, speed_m_s
        As :func:`centreline_sweep`.
    nx, ny : int
        Grid points along and across the bounding box.
    response, **options
        As :func:`centreline_sweep`.

    Returns
    -------
    pandas.DataFrame
        As :func:`centreline_sweep`: one row an impact point and speed, SWEEP.csv's columns.
    """
    gx, gy = _grid(racket, model, nx, ny, response)
    speeds = np.atleast_1d(check_speed(speed_m_s))
    vv = np.repeat(speeds, gx.size)
    return sweep_points(racket, model, vv, np.tile(gx, speeds.size), np.tile(gy, speeds.size),
                        response=response, **options)


def _centreline(racket: Racket, model: ModalModel, step_mm: float, response: str) -> np.ndarray:
    """Points of the centreline every ``step_mm`` where the face and the measured area overlap."""
    a, _ = racket.face_semi_axes_m
    x = np.arange(racket.face_centre_mm - a * 1e3, racket.face_centre_mm + a * 1e3 + 1e-9, step_mm)
    x = x[_allowed(racket, model, x, np.zeros_like(x), response)]
    if x.size == 0:
        raise ValueError(f"the modal model measured no point of the centreline of the face of "
                         f"{racket.racket_id}")
    return x


def _grid(racket: Racket, model: ModalModel, nx: int, ny: int, response: str) -> tuple:
    """The points of an nx x ny grid on the face and in the measured area."""
    if nx < 2 or ny < 1:
        raise ValueError(f"nx >= 2 and ny >= 1 are needed, got nx={nx!r}, ny={ny!r}")
    a, b = (v * 1e3 for v in racket.face_semi_axes_m)
    c = racket.face_centre_mm
    xs = np.linspace(c - a, c + a, int(nx))
    ys = np.linspace(-b, b, int(ny)) if ny > 1 else np.zeros(1)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    keep = _allowed(racket, model, gx, gy, response)
    gx, gy = gx[keep], gy[keep]
    if gx.size == 0:
        raise ValueError(f"no grid point lies both on the face of {racket.racket_id} and in the "
                         "area the modal model measured")
    return gx, gy


@dataclass(frozen=True)
class SweetSpots:
    """The sweet spots of one racket at one speed (positions in mm from the butt / axis)."""

    speed_m_s: float
    feel_x_mm: float
    feel_y_mm: float
    feel_wrist_pp_m_s2: float
    feel_region_size: float          # cm^2 on a grid, mm along a line
    feel_region_unit: str
    node_x_mm: float                 # NaN when the first mode has no node on the face
    cop_x_mm: float
    max_cor_x_mm: float
    max_cor_y_mm: float
    max_cor: float

    def as_dict(self) -> dict:
        return {k: (float(v) if isinstance(v, (float, np.floating)) else v)
                for k, v in self.__dict__.items()}


def first_mode_node_mm(racket: Racket, model: ModalModel, *, response: str = "G",
                       step_mm: float = 1.0) -> float:
    """Where the first mode's shape changes sign on the face centreline (the crossing
    nearest the face centre, linearly interpolated); NaN if it does not.

    Parameters
    ----------
    racket : Racket
        The racket whose face centreline is searched.
    model : ident.ModalModel
        Its modal model; the first mode is the one of the lowest frequency.
    response : str, optional
        The model's response point at the grip (default ``"G"``).
    step_mm : float, optional
        The spacing of the centreline points searched, mm (where face and measured area
        overlap).

    Returns
    -------
    float
        The node, mm from the butt; NaN without modes, with fewer than 2 points searched, or
        without a sign change.
    """
    modes = face_modes(model, response)
    if modes.n_modes == 0:
        return float("nan")
    a, _ = racket.face_semi_axes_m
    x = np.arange(racket.face_centre_mm - a * 1e3, racket.face_centre_mm + a * 1e3 + 1e-9, step_mm)
    x = x[_allowed(racket, model, x, np.zeros_like(x), response)]
    if x.size < 2:
        return float("nan")
    phi = modes.at(x, np.zeros_like(x))[1][:, int(np.argmin(modes.f_hz))]
    sign_change = np.flatnonzero(np.sign(phi[:-1]) * np.sign(phi[1:]) < 0)
    exact = np.flatnonzero(phi == 0)
    candidates = [float(x[i]) for i in exact]
    for i in sign_change:
        candidates.append(float(x[i] - phi[i] * (x[i + 1] - x[i]) / (phi[i + 1] - phi[i])))
    if not candidates:
        return float("nan")
    return min(candidates, key=lambda v: abs(v - racket.face_centre_mm))


def sweet_spots(racket: Racket, model: ModalModel, sweep: pd.DataFrame, *,
                arm_mass_kg: float = DEFAULT_ARM_MASS_KG, response: str = "G",
                tolerance: float = FEEL_TOLERANCE) -> SweetSpots:
    """Sweet spots from a sweep at one speed (module notes).

    Parameters
    ----------
    racket : Racket
        The racket the sweep was made with.
    model : ident.ModalModel
        The model the sweep was made with.
    sweep : pandas.DataFrame
        A :func:`grid_sweep` (or :func:`centreline_sweep`) at one speed.
    arm_mass_kg : float
        The arm's equivalent mass at the grip, kg, for the centre of percussion.
    response : str
        The model's response point at the grip.
    tolerance : float
        The feel region: the points within this fraction of the least wrist peak-to-peak.

    Returns
    -------
    SweetSpots
        The feel (``feel_x_mm``, ``feel_y_mm``, ``feel_wrist_pp_m_s2`` and the region's size),
        the first mode's node (``node_x_mm``), the centre of percussion for the grip
        (``cop_x_mm``) and the largest COR (``max_cor_x_mm``, ``max_cor_y_mm``, ``max_cor``).

    Raises
    ------
    ValueError
        The sweep is not at exactly one speed.
    """
    speeds = np.unique(sweep["speed_m_s"].to_numpy(float))
    if speeds.size != 1:
        raise ValueError(f"sweet_spots needs a sweep at one speed, got speeds {speeds.tolist()}")
    if sweep.empty:
        raise ValueError("sweet_spots needs a non-empty sweep")
    pp = sweep["wrist_pp_m_s2"].to_numpy(float)
    best = int(np.argmin(pp))
    within = pp <= (1.0 + tolerance) * pp[best]
    xs = np.unique(sweep["x_mm"].to_numpy(float))
    ys = np.unique(sweep["y_mm"].to_numpy(float))
    dx = float(np.median(np.diff(xs))) if xs.size > 1 else 0.0
    if ys.size > 1:
        dy = float(np.median(np.diff(ys)))
        size, unit = int(np.count_nonzero(within)) * dx * dy / 100.0, "cm^2"
    else:
        size, unit = int(np.count_nonzero(within)) * dx, "mm"
    modes = face_modes(model, response)
    cop = racket_arm(racket, arm_mass_kg).centre_of_percussion_m(modes.x_i_m) * 1e3
    cor = sweep["cor"].to_numpy(float)
    top = int(np.argmax(cor))
    return SweetSpots(
        speed_m_s=float(speeds[0]), feel_x_mm=float(sweep["x_mm"].iloc[best]),
        feel_y_mm=float(sweep["y_mm"].iloc[best]), feel_wrist_pp_m_s2=float(pp[best]),
        feel_region_size=float(size), feel_region_unit=unit,
        node_x_mm=first_mode_node_mm(racket, model, response=response), cop_x_mm=float(cop),
        max_cor_x_mm=float(sweep["x_mm"].iloc[top]), max_cor_y_mm=float(sweep["y_mm"].iloc[top]),
        max_cor=float(cor[top]))


def spots_arm_mass_kg(predictor, speed_m_s: float) -> float:
    """The arm's mass at the grip that a predictor's sweet spots take (the centre of
    percussion's): its knob ``arm_mass_kg``, and with the ``player`` method the player's
    apparent mass at the contact's frequency of an impact at the face centre
    (``predict.held.contact_arm_mass_kg``), the arm its impacts see.

    Parameters
    ----------
    predictor : predict.Predictor
        The predictor of the sweep.
    speed_m_s : float
        The sweep's impact speed, m/s (used by the ``player`` method only).

    Returns
    -------
    float
        The arm's mass, kg.
    """
    if getattr(predictor, Method.PLAYER, None) is not None and predictor.method == Method.PLAYER:
        from predict.held import contact_arm_mass_kg

        racket = predictor.racket
        return contact_arm_mass_kg(racket, predictor.player, float(speed_m_s),
                                   racket.face_centre_mm, 0.0)
    return float(predictor.knobs.arm_mass_kg)


def sweet_spots_of(predictor, sweep: pd.DataFrame, *,
                   tolerance: float = FEEL_TOLERANCE) -> SweetSpots:
    """:func:`sweet_spots` of a sweep that ``predictor`` made (:func:`grid_sweep_of`), with
    its model as held and the arm mass of :func:`spots_arm_mass_kg`.

    Parameters
    ----------
    predictor : predict.Predictor
        The predictor that made ``sweep``.
    sweep : pandas.DataFrame
        Its sweep at one speed.
    tolerance : float
        The feel region's fraction above the least wrist peak-to-peak.

    Returns
    -------
    SweetSpots
        As :func:`sweet_spots`.
    """
    speeds = np.unique(sweep["speed_m_s"].to_numpy(float))
    speed = float(speeds[0]) if speeds.size else float("nan")
    return sweet_spots(predictor.racket, predictor.held_model, sweep,
                       arm_mass_kg=spots_arm_mass_kg(predictor, speed),
                       response=predictor.response, tolerance=tolerance)
