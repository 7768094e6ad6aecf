"""Strokes of a ``strokes`` recording: windows around each impact, refined impact times, checks.

One row a stroke in a table (like an epochs drop log): the annotation, the refined impact
time, the location and speed, whether it is used, and if not, why (``drop_reason``).

Notes
-----
Sign convention: the windows are returned *in the direction of the force on the racket*, the
predictor's convention (docs/physics.rst section 2: "positive in the direction of the force on the
racket"). The ball comes from the +z side (docs/recording_format.rst), so the force on the racket
points along -z; a channel whose ``direction`` is ``+z`` is therefore multiplied by -1, a
``-z`` channel is kept as is.

Times: ``t_impact_s`` is seconds from the session's ``start_time_ns``, like every time of
``recordings``; the window axis ``t_s`` is relative to the impact (0 = start of contact).
Measured windows are linearly interpolated onto ``t_impact_s + t_s`` (sub-sample alignment;
the DAQ's band limit is far above the modes of interest).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
from scipy.interpolate import make_interp_spline

from ident.frf import PASSBAND_FRACTION
from ident.robust import robust_sd

#: drop reasons, in the order they are checked
DROP_REASONS = (
    "impossible_annotation",  # a relative speed that is not positive, an impact off the racket
    "outside_recording",   # annotation or window (with the search margin) not in the recording
    "missing_channel",     # grip or wrist channel absent, or no samples in the window
    "gap",                 # part of the window missing (a gap between blocks)
    "clipped",             # a sample at or beyond the channel's full scale
    "double_impact",       # another impact (annotated, or seen in the grip signal) in the window
    "no_impact",           # no impact found near the annotation
    # given later, by compare and fit:
    "outside_model",       # impact off the face or outside the area the modal model measured
    "outlier_residual",    # NRMSE far out of line with the session's other strokes
)

_TABLE_COLUMNS = (
    "stroke", "t_annotated_s", "t_onset_s", "t_impact_s", "shift_s", "speed_m_s", "x_mm",
    "y_mm", "label",
    "grip_pp_m_s2", "wrist_pp_m_s2", "grip_noise_m_s2", "used", "drop_reason", "drop_detail",
)


class StrokeError(ValueError):
    """A strokes recording or a request about its strokes that cannot be answered."""


def _sign_for_direction(direction: str) -> float:
    """Factor turning a channel's values into the direction of the force on the racket."""
    text = (direction or "+z").strip()
    token = text.split()[0].lower() if text else "+z"
    if token in ("+z", "z"):
        return -1.0
    if token == "-z":
        return 1.0
    raise StrokeError(
        f"sensor direction must be '+z' or '-z' for stroke windows (the force on the racket "
        f"is normal to the face), got {direction!r}"
    )


def aic_onset(x: np.ndarray) -> int:
    """Index of the onset of a signal in noise by the Akaike information criterion picker.

    AIC(k) = k log var(x[:k]) + (N - k - 1) log var(x[k:]) (Maeda 1985, as in ObsPy's
    ``aic_simple``, written here with cumulative sums so it is O(N) on one window); the
    onset is its minimum. ObsPy is not a dependency, hence the dozen lines.

    Parameters
    ----------
    x : numpy.ndarray (N,)
        The signal: noise, then the onset; at least 8 samples.

    Returns
    -------
    int
        The index k (2 to N - 3) of the least AIC: the first sample of the signal.

    Raises
    ------
    StrokeError
        Fewer than 8 samples.
    """
    x = np.asarray(x, float)
    n = x.size
    if n < 8:
        raise StrokeError(f"aic_onset needs at least 8 samples, got {n}")
    c1 = np.cumsum(x)
    c2 = np.cumsum(x * x)
    k = np.arange(2, n - 2)
    var1 = c2[k - 1] / k - (c1[k - 1] / k) ** 2
    tail_n = n - k
    var2 = (c2[-1] - c2[k - 1]) / tail_n - ((c1[-1] - c1[k - 1]) / tail_n) ** 2
    tiny = 1e-30 * max(float(np.max(x * x)), 1e-30)
    aic = k * np.log(np.maximum(var1, tiny)) + (tail_n - 1) * np.log(np.maximum(var2, tiny))
    return int(k[np.argmin(aic)])


#: corner of the causal low-pass the onset picker looks through, as a fraction of the rate
ONSET_LOWPASS_FS = 0.3


def onset_view(g: np.ndarray, quiet: np.ndarray, fs_hz: float) -> np.ndarray:
    """The grip window as the onset picker sees it: its level before the impact (the median
    over ``quiet``, a mask of samples before the search region) taken off, through a causal
    4th-order Butterworth low-pass at ``ONSET_LOWPASS_FS`` times ``fs_hz``.

    Why: a delta-sigma DAQ's anti-alias filter is linear-phase (the virtual lab's is), so a
    sharp rise rings ahead of itself near the filter's corner (0.45 fs); on a quiet channel
    that ringing stands above the noise and the AIC picker took it for the onset (a racket
    with a grip noise of 2e-5 of its peak was picked 0.12 ms early in the median, 0.65 ms
    for one stroke in 20). A causal filter cannot move energy earlier; its delay, the same
    for every stroke, is ``onset_view_delay_samples()`` and the picker takes it off.

    Parameters
    ----------
    g : numpy.ndarray (n,)
        The grip window, m/s^2.
    quiet : numpy.ndarray of bool (n,)
        The samples before the search region; none: no level taken off.
    fs_hz : float
        The window's sample rate, Hz.

    Returns
    -------
    numpy.ndarray (n,)
        The filtered window, m/s^2, delayed by about ``onset_view_delay_samples()`` samples.
    """
    from scipy.signal import butter, sosfilt

    level = float(np.median(g[quiet])) if np.any(quiet) else 0.0
    sos = butter(4, ONSET_LOWPASS_FS * fs_hz, fs=fs_hz, output="sos")
    return sosfilt(sos, g - level)


@functools.cache  # scipy.signal takes half a second to import: not at this module's import
def onset_view_delay_samples() -> float:
    """``onset_view``'s delay at low frequency, in samples (0.95 for the 4th-order
    Butterworth at 0.3 fs, the bilinear transform's prewarped corner; the same at every
    sampling rate, the corner being a fixed fraction of it): a rise that is slow beside the
    filter comes out of it this much later, and it is taken off the onset picked on the view."""
    from scipy.signal import butter, group_delay

    b, a = butter(4, ONSET_LOWPASS_FS, fs=1.0)
    return float(group_delay((b, a), w=[1e-4], fs=2 * np.pi)[1][0])


@dataclass(frozen=True)
class StrokeSet:
    """The strokes of one session: a table and aligned grip and wrist windows.

    Attributes
    ----------
    table : DataFrame
        One row a stroke (index = stroke number in annotation order), columns
        ``t_annotated_s``, ``t_onset_s`` (the grip signal's onset), ``t_impact_s`` (the
        time the windows are cut at: the onset, or later a finer alignment),
        ``shift_s`` (impact - annotated), ``speed_m_s``
        (relative ball speed), ``x_mm``, ``y_mm``, ``label``, ``grip_pp_m_s2``,
        ``wrist_pp_m_s2``, ``grip_noise_m_s2`` (robust noise level before the impact),
        ``used``, ``drop_reason`` (one of DROP_REASONS, or "" when used), ``drop_detail``.
    t_s : ndarray
        Window axis relative to the impact, seconds (``-pre_s`` to ``post_s``).
    grip_m_s2, wrist_m_s2 : ndarray, shape (n_strokes, n_t)
        Windows in the direction of the force on the racket; rows of strokes without data
        are NaN.
    raw_t_s, raw_grip_m_s2, raw_wrist_m_s2 : ndarray
        The windows as read (relative to the annotation, with the search margin), kept so that
        the impact times can be refined again (``with_impact_times``) without the file.
    elbow_m_s2, raw_elbow_m_s2 : ndarray or None
        The elbow accelerometer's windows, when the recording has one (None otherwise); a
        stroke whose elbow window is incomplete or clipped keeps NaN there but stays used
        (the grip and the wrist decide).
    """

    path: str
    racket: str
    fs_hz: float
    table: pd.DataFrame
    t_s: np.ndarray
    grip_m_s2: np.ndarray
    wrist_m_s2: np.ndarray
    raw_t_s: np.ndarray
    raw_grip_m_s2: np.ndarray
    raw_wrist_m_s2: np.ndarray
    settings: dict = field(default_factory=dict)
    elbow_m_s2: np.ndarray | None = None
    raw_elbow_m_s2: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.table)
        n_t = self.t_s.size
        for name in ("grip_m_s2", "wrist_m_s2"):
            shape = getattr(self, name).shape
            if shape != (n, n_t):
                raise StrokeError(f"StrokeSet.{name} must have shape {(n, n_t)}, got {shape}")
        if (self.elbow_m_s2 is None) != (self.raw_elbow_m_s2 is None):
            raise StrokeError("StrokeSet.elbow_m_s2 and raw_elbow_m_s2 come together")
        if self.elbow_m_s2 is not None and self.elbow_m_s2.shape != (n, n_t):
            raise StrokeError(f"StrokeSet.elbow_m_s2 must have shape {(n, n_t)}, "
                              f"got {self.elbow_m_s2.shape}")
        for name in ("raw_grip_m_s2", "raw_wrist_m_s2") + (
                ("raw_elbow_m_s2",) if self.raw_elbow_m_s2 is not None else ()):
            shape = getattr(self, name).shape
            if shape != (n, self.raw_t_s.size):
                raise StrokeError(
                    f"StrokeSet.{name} must have shape {(n, self.raw_t_s.size)}, got {shape}"
                )
        missing = set(_TABLE_COLUMNS) - set(self.table.columns) - {"stroke"}
        if missing:
            raise StrokeError(f"StrokeSet.table lacks the columns {sorted(missing)}")

    # ------------------------------------------------------------ derived values
    @property
    def n_strokes(self) -> int:
        return len(self.table)

    @property
    def used(self) -> np.ndarray:
        return self.table["used"].to_numpy(bool)

    @property
    def n_used(self) -> int:
        return int(self.used.sum())

    @property
    def signals(self) -> dict:
        """The measured windows by name: ``grip``, ``wrist`` and, when recorded, ``elbow``."""
        out = {"grip": self.grip_m_s2, "wrist": self.wrist_m_s2}
        if self.elbow_m_s2 is not None:
            out["elbow"] = self.elbow_m_s2
        return out

    def rejected_by_reason(self) -> dict:
        reasons = self.table.loc[~self.used, "drop_reason"]
        return {str(k): int(v) for k, v in reasons.value_counts().sort_index().items()}

    def select(self, mask) -> "StrokeSet":
        """A new StrokeSet with the strokes where ``mask`` is true (e.g. ``s.used``).

        Parameters
        ----------
        mask : array_like of bool (n_strokes,)
            One value a stroke, in the table's order.

        Returns
        -------
        StrokeSet
            The selected strokes' rows, windows and raw windows (the table's index kept).

        Raises
        ------
        StrokeError
            ``mask`` is not of shape (n_strokes,).
        """
        mask = np.asarray(mask, bool)
        if mask.shape != (self.n_strokes,):
            raise StrokeError(f"select mask must have shape ({self.n_strokes},), got {mask.shape}")
        return replace(
            self,
            table=self.table.loc[mask].copy(),
            grip_m_s2=self.grip_m_s2[mask],
            wrist_m_s2=self.wrist_m_s2[mask],
            raw_grip_m_s2=self.raw_grip_m_s2[mask],
            raw_wrist_m_s2=self.raw_wrist_m_s2[mask],
            elbow_m_s2=None if self.elbow_m_s2 is None else self.elbow_m_s2[mask],
            raw_elbow_m_s2=None if self.raw_elbow_m_s2 is None else self.raw_elbow_m_s2[mask],
        )

    def with_rejections(self, reasons: dict, detail: str = "") -> "StrokeSet":
        """A new StrokeSet with the strokes of ``reasons`` (stroke -> drop_reason) rejected.

        Parameters
        ----------
        reasons : dict
            Stroke number (the table's index) -> drop reason (one of ``DROP_REASONS``); a stroke
            already rejected gets the new reason.
        detail : str, optional
            The ``drop_detail`` of every stroke rejected here.

        Returns
        -------
        StrokeSet
            The same windows, the table with those strokes unused.
        """
        table = self.table.copy()
        for stroke, reason in reasons.items():
            table.loc[stroke, "used"] = False
            table.loc[stroke, "drop_reason"] = str(reason)
            table.loc[stroke, "drop_detail"] = detail
        return replace(self, table=table)

    def with_impact_times(self, t_impact_s) -> "StrokeSet":
        """A new StrokeSet with the windows re-cut at new impact times (seconds, per stroke).

        The new times must stay within the search margin that was read around each
        annotation; a stroke whose new time leaves it keeps NaN samples at the edges.

        Parameters
        ----------
        t_impact_s : array_like (n_strokes,)
            The impact times, s from the session's ``start_time_ns``.

        Returns
        -------
        StrokeSet
            With ``t_impact_s`` and ``shift_s`` updated and the grip, wrist (and elbow) windows
            interpolated anew from the raw ones (cubic spline).

        Raises
        ------
        StrokeError
            ``t_impact_s`` is not of shape (n_strokes,).
        """
        t_impact_s = np.asarray(t_impact_s, float)
        if t_impact_s.shape != (self.n_strokes,):
            raise StrokeError(
                f"t_impact_s must have shape ({self.n_strokes},), got {t_impact_s.shape}"
            )
        table = self.table.copy()
        table["t_impact_s"] = t_impact_s
        table["shift_s"] = t_impact_s - table["t_annotated_s"].to_numpy(float)
        offsets = table["shift_s"].to_numpy(float)
        grip = _recut(self.raw_t_s, self.raw_grip_m_s2, offsets, self.t_s)
        wrist = _recut(self.raw_t_s, self.raw_wrist_m_s2, offsets, self.t_s)
        elbow = None if self.raw_elbow_m_s2 is None else _recut(
            self.raw_t_s, self.raw_elbow_m_s2, offsets, self.t_s)
        return replace(self, table=table, grip_m_s2=grip, wrist_m_s2=wrist, elbow_m_s2=elbow)


def _recut(raw_t_s, raw, offsets_s, t_s) -> np.ndarray:
    """Windows at ``offsets_s + t_s`` interpolated from the raw windows (cubic spline, NaN
    outside what was read): linear interpolation would already lose a few tenths of a percent
    of a 500 Hz mode at 20 kHz."""
    out = np.full((raw.shape[0], t_s.size), np.nan)
    lo, hi = raw_t_s[0], raw_t_s[-1]
    for i in range(raw.shape[0]):
        if not np.all(np.isfinite(raw[i])):
            continue
        t = offsets_s[i] + t_s
        inside = (t >= lo) & (t <= hi)
        out[i, inside] = make_interp_spline(raw_t_s, raw[i], k=3)(t[inside])
    return out


def _double_impact_in_signal(x: np.ndarray, fs_hz: float, *, guard_s: float,
                             frame_s: float = 0.004, jump: float = 4.0,
                             strength: float = 1.2) -> float | None:
    """Time (s after the impact) of a second impact seen in the grip signal, or None.

    After an impact the vibration energy decays, though not monotonically: neighbouring
    modes beat, and a slowly decaying first mode keeps frames after the contact almost as
    energetic as the contact's own. A second impact is taken to be a frame (of ``frame_s``,
    after ``guard_s``) whose energy is at least ``strength`` times the first impact's
    strongest frame *and* ``jump`` times the weakest frame since: a second ball about as
    hard as the first. (Tuned so that none of the virtual lab's 72 clean strokes trips
    it, where 0.99 and 4.8 are the largest of the two ratios; weaker second impacts are left
    to the fit's outlier check.) ``x`` starts at the impact.
    """
    frame = max(int(round(frame_s * fs_hz)), 4)
    n_frames = x.size // frame
    if n_frames < 3:
        return None
    energy = np.sum(x[: n_frames * frame].reshape(n_frames, frame) ** 2, axis=1)
    n_guard = max(int(np.ceil(guard_s / frame_s)), 1)
    first = int(np.argmax(energy[:n_guard + 1]))
    peak = energy[first]
    running_min = np.inf
    for k in range(first + 1, n_frames):
        if k * frame_s >= guard_s and energy[k] > jump * running_min \
                and energy[k] > strength * peak:
            return k * frame / fs_hz
        running_min = min(running_min, energy[k])
    return None


def _read_window(rec, topic: str, sign: float | None, full_scale: float | None,
                 span_s: tuple, t_window_s: np.ndarray, fs_hz: float,
                 reject) -> np.ndarray | None:
    """One sensor's samples over ``span_s``, at the times ``t_window_s`` (in the force's
    direction), or None with the stroke rejected (``missing_channel``, ``gap``); ``clipped``
    rejects but keeps the window."""
    if sign is None:
        reject("missing_channel", f"no channel {topic} in the recording")
        return None
    lo, hi = span_s
    ts, values = rec.samples(topic, lo - 1.0 / fs_hz, hi + 1.0 / fs_hz)
    if ts.size == 0:
        reject("missing_channel", f"{topic} has no samples in the window")
        return None
    values = np.asarray(values, float)
    if ts.size > 1 and np.max(np.diff(ts)) > 1.5 / fs_hz or ts[0] > lo or ts[-1] < hi:
        reject("gap", f"{topic} has missing samples in the window")
        return None
    if np.any(np.abs(values) >= full_scale * (1 - 1e-6)):
        reject("clipped", f"{topic} reaches its full scale {full_scale:g}")
    return np.interp(t_window_s, ts, sign * values)


def _optional_window(rec, topic: str, sign: float, full_scale: float, lo_s: float,
                     hi_s: float, t_window_s: np.ndarray, fs_hz: float) -> np.ndarray:
    """A sensor that informs but does not decide whether a stroke is used (the elbow): its
    window, or NaN where it is incomplete or clipped."""
    faults = []
    window = _read_window(rec, topic, sign, full_scale, (lo_s, hi_s), t_window_s, fs_hz,
                          lambda reason, detail: faults.append(reason))
    return window if window is not None and not faults else np.full(t_window_s.size, np.nan)


def _impact_in_grip(g: np.ndarray, raw_t_s: np.ndarray, t_s: np.ndarray, fs_hz: float, *,
                    search_s: float, onset: bool, contact_guard_s: float,
                    reject) -> tuple[float, float]:
    """The impact in a grip window (``raw_t_s`` from the annotation): its time from the
    annotation (the grip's onset with ``onset``, else 0) and the noise level before it
    (robust standard deviation, m/s^2). Rejects ``no_impact`` and ``double_impact``."""
    shift_s = 0.0
    noise_part = g[raw_t_s < -search_s]
    noise = robust_sd(noise_part)
    in_search = np.abs(raw_t_s) <= search_s
    peak = float(np.max(np.abs(g[in_search]))) if in_search.any() else 0.0
    if peak <= 8.0 * max(noise, 1e-30):
        reject("no_impact", f"grip stays below 8 x noise ({noise:.3g} m/s^2) within "
                            f"{search_s} s of the annotation")
    elif onset:
        # the picker sees the grip through a causal low-pass (``onset_view``: a linear-phase
        # anti-alias filter rings ahead of the impact); the segment is noise before the search
        # region up to the first sample that reaches half the early peak, so that it sees
        # noise then the rise.
        quiet = onset_view(g, raw_t_s < -search_s, fs_hz)
        seg = raw_t_s < search_s
        lp_peak = float(np.max(np.abs(quiet[in_search])))
        cross = np.nonzero(seg & (np.abs(quiet) >= 0.5 * lp_peak) & (raw_t_s >= -search_s))[0]
        end = int(cross[0]) + 1 if cross.size else int(np.sum(seg))
        shift_s = (float(raw_t_s[aic_onset(quiet[:max(end, 8)])])
                   - onset_view_delay_samples() / fs_hz)
    second = _double_impact_in_signal(np.interp(shift_s + t_s[t_s >= 0], raw_t_s, g), fs_hz,
                                      guard_s=contact_guard_s)
    if second is not None:
        reject("double_impact", f"the grip signal rises again {second * 1e3:.1f} ms after "
                                "the impact")
    return shift_s, noise


def extract_strokes(rec, *, pre_s: float = 0.005, post_s: float = 0.100,
                    search_s: float = 0.003, refine: str = "onset", grip: str = "grip",
                    wrist: str = "wrist", elbow: str = "elbow",
                    contact_guard_s: float = 0.008) -> StrokeSet:
    """Cut each annotated stroke of a ``strokes`` recording into grip and wrist windows.

    Parameters
    ----------
    rec : recordings.Recording
        An open recording (``recordings.read``) with ``/events/stroke`` events.
    pre_s, post_s : float
        Window before and after the impact, seconds.
    search_s : float
        How far from the annotation the impact may be (seconds); the raw windows keep this
        margin on both sides so the time can be refined again later.
    refine : {"onset", "none"}
        ``onset``: the impact time is the onset of the grip signal (AIC picker) within
        ``search_s`` of the annotation; ``none``: the annotation as is. A finer alignment on
        the predicted pulse is ``compare.align_to_prediction``.
    grip, wrist, elbow : str
        Sensor names (topics ``/daq/<name>``); the elbow's is read when the recording has it.
    contact_guard_s : float
        Time after the impact during which a rise of the grip signal still belongs to the
        first impact (the contact lasts 3 to 6 ms).

    Returns
    -------
    StrokeSet
        Every annotated stroke, in annotation order, each used or rejected with its
        ``drop_reason``; windows in m/s^2 in the direction of the force on the racket.

    Raises
    ------
    StrokeError
        Invalid settings, a recording that is not of kind ``strokes``, one without stroke
        events, or an event without its speed or impact point.
    """
    if not (pre_s > 0 and post_s > 0 and search_s >= 0):
        raise StrokeError(
            f"pre_s and post_s must be > 0 and search_s >= 0, got {pre_s}, {post_s}, {search_s}"
        )
    if refine not in ("onset", "none"):
        raise StrokeError(f"refine must be 'onset' or 'none', got {refine!r}")
    path = str(getattr(rec, "path", "<recording>"))
    kind = getattr(rec, "kind", "strokes")
    if kind != "strokes":
        raise StrokeError(f"{path}: a strokes recording is needed, this one is kind {kind!r}")
    events = rec.events("stroke")
    if not events:
        raise StrokeError(f"{path}: no /events/stroke events, so there are no strokes to cut")
    fs_hz = float(rec.fs_hz)
    duration_s = float(rec.duration_s)
    n_pre = int(round(pre_s * fs_hz))
    n_post = int(round(post_s * fs_hz))
    t_s = np.arange(-n_pre, n_post) / fs_hz
    margin = search_s + 2.0 / fs_hz
    raw_lo, raw_hi = -pre_s - margin, post_s + margin
    n_raw = int(math.floor((raw_hi - raw_lo) * fs_hz))
    raw_t_s = raw_lo + np.arange(n_raw) / fs_hz

    topics = {name: f"/daq/{name}" for name in (grip, wrist)}
    present = set(getattr(rec, "sensor_topics", rec.channels.keys()))
    signs, full_scale = {}, {}
    for name, topic in topics.items():
        if topic in present:
            signs[name] = _sign_for_direction(rec.channels[topic].get("direction", "+z"))
            full_scale[name] = float(rec.full_scale(topic))

    elbow_topic = f"/daq/{elbow}"
    has_elbow = elbow_topic in present
    if has_elbow:
        elbow_sign = _sign_for_direction(rec.channels[elbow_topic].get("direction", "+z"))
        elbow_scale = float(rec.full_scale(elbow_topic))
    from recordings.rules import stroke_problems

    racket_record = getattr(rec, "racket_properties", None) or None
    annotated = np.array([t for t, _ in events], float)
    rows, raws = [], {grip: [], wrist: [], elbow: []}
    for i, (t_ann, payload) in enumerate(events):
        row = {
            "stroke": i, "t_annotated_s": t_ann, "t_impact_s": np.nan, "shift_s": np.nan,
            "speed_m_s": float(payload.get("relative_speed_m_s", np.nan)),
            "x_mm": float(payload.get("impact_x_mm", np.nan)),
            "y_mm": float(payload.get("impact_y_mm", 0.0)),
            "label": str(payload.get("label", "")),
            "grip_pp_m_s2": np.nan, "wrist_pp_m_s2": np.nan, "grip_noise_m_s2": np.nan,
            "used": True, "drop_reason": "", "drop_detail": "",
        }

        def reject(reason, detail):
            if row["used"]:
                row.update(used=False, drop_reason=reason, drop_detail=detail)

        for key in ("speed_m_s", "x_mm"):
            if not math.isfinite(row[key]):
                raise StrokeError(
                    f"{path}: /events/stroke message {i} at t_s={t_ann:.6f} lacks "
                    f"{'relative_speed_m_s' if key == 'speed_m_s' else 'impact_x_mm'}"
                )
        # what no stroke can be (recordings.rules: `recordings check` reports it, the reader
        # reads it): the stroke is kept, rejected with the rule
        impossible = stroke_problems({"relative_speed_m_s": row["speed_m_s"],
                                      "impact_x_mm": row["x_mm"], "impact_y_mm": row["y_mm"]},
                                     racket_record)
        if impossible:
            label = f" (label {row['label']!r})" if row["label"] else ""
            reject("impossible_annotation", f"{path}: stroke {i}{label}: {impossible[0][1]}")
        windows = {}
        if not (0.0 <= t_ann <= duration_s):
            reject("outside_recording",
                   f"annotation at {t_ann:.6f} s, recording spans 0 to {duration_s:.6f} s")
        elif t_ann + raw_lo < 0.0 or t_ann + raw_hi > duration_s:
            reject("outside_recording",
                   f"window {t_ann + raw_lo:.6f} to {t_ann + raw_hi:.6f} s leaves the recording "
                   f"(0 to {duration_s:.6f} s)")
        else:
            for name, topic in topics.items():
                window = _read_window(rec, topic, signs.get(name), full_scale.get(name),
                                      (t_ann + raw_lo, t_ann + raw_hi), t_ann + raw_t_s,
                                      fs_hz, reject)
                if window is not None:
                    windows[name] = window
            if has_elbow:
                windows[elbow] = _optional_window(rec, elbow_topic, elbow_sign, elbow_scale,
                                                  t_ann + raw_lo, t_ann + raw_hi,
                                                  t_ann + raw_t_s, fs_hz)
        others = annotated[(annotated != t_ann)
                           & (annotated > t_ann - pre_s - search_s)
                           & (annotated < t_ann + post_s + search_s)]
        if others.size:
            reject("double_impact", f"another annotated stroke at {others[0]:.6f} s")

        t_imp = t_ann
        g = windows.get(grip)
        if g is not None:
            shift_s, row["grip_noise_m_s2"] = _impact_in_grip(
                g, raw_t_s, t_s, fs_hz, search_s=search_s, onset=refine == "onset",
                contact_guard_s=contact_guard_s, reject=reject)
            t_imp = t_ann + shift_s
        row["t_onset_s"] = t_imp if (refine == "onset" and row["used"]) else np.nan
        row["t_impact_s"] = t_imp
        row["shift_s"] = t_imp - t_ann
        for name in (grip, wrist, elbow):
            raws[name].append(windows.get(name, np.full(n_raw, np.nan)))
        rows.append(row)

    table = pd.DataFrame(rows, columns=list(_TABLE_COLUMNS)).set_index("stroke")
    raw_grip = np.vstack(raws[grip])
    raw_wrist = np.vstack(raws[wrist])
    offsets = table["shift_s"].to_numpy(float)
    grip_w = _recut(raw_t_s, raw_grip, offsets, t_s)
    wrist_w = _recut(raw_t_s, raw_wrist, offsets, t_s)
    raw_elbow = np.vstack(raws[elbow]) if has_elbow else None
    elbow_w = _recut(raw_t_s, raw_elbow, offsets, t_s) if has_elbow else None
    for column, windows in (("grip_pp_m_s2", grip_w), ("wrist_pp_m_s2", wrist_w)):
        complete = np.all(np.isfinite(windows), axis=1)
        pp = np.full(len(table), np.nan)
        pp[complete] = np.ptp(windows[complete], axis=1)
        table[column] = pp
    return StrokeSet(
        path=path, racket=str(getattr(rec, "racket_id", "")), fs_hz=fs_hz, table=table,
        t_s=t_s, grip_m_s2=grip_w, wrist_m_s2=wrist_w, raw_t_s=raw_t_s,
        raw_grip_m_s2=raw_grip, raw_wrist_m_s2=raw_wrist,
        settings={"pre_s": pre_s, "post_s": post_s, "search_s": search_s, "refine": refine,
                  "grip": grip, "wrist": wrist, "contact_guard_s": contact_guard_s},
        elbow_m_s2=elbow_w, raw_elbow_m_s2=raw_elbow,
    )


def free_decay(strokes: StrokeSet, f_hz: float, *, signal: str = "grip",
               band: tuple = (0.5, 1.6), start_s: float = 0.008, end_s: float | None = None,
               floor: float = 5.0) -> pd.DataFrame:
    """Frequency and damping ratio of one mode in each stroke's free decay, model-free.

    The window is band-passed around ``f_hz`` (``band`` as fractions of it; zero-phase
    4th-order Butterworth), its analytic signal (Hilbert) taken, and over the free decay
    (from ``start_s`` after the impact, after the contact, to ``end_s`` or before the
    window's end by 2.5 / bandwidth, the filter's end transient, and while the envelope
    stays above ``floor`` times the band-limited noise before the impact) straight lines
    are fitted to the log envelope (slope -sigma) and to the unwrapped phase (slope
    2 pi f). ``zeta = sigma / (2 pi f)``.

    Returns one row a used stroke: ``f_hz``, ``zeta``, ``sigma_1_s``, ``r2`` (of the log
    envelope line) and ``n_samples`` used; NaN where too little decay is above the floor.

    Parameters
    ----------
    strokes : StrokeSet
        The session's strokes; only the used ones are analysed.
    f_hz : float
        The mode's frequency, Hz, about which the band is placed.
    signal : {"grip", "wrist"}, optional
        The window analysed.
    band : tuple of float, optional
        ``(low, high)`` as fractions of ``f_hz`` (default 0.5 to 1.6); the band must lie below
        ``PASSBAND_FRACTION`` of the sample rate.
    start_s : float, optional
        Start of the free decay, s after the impact.
    end_s : float, optional
        Its end, s after the impact; None: the window's end less ``max(5 ms, 2.5 /
        bandwidth)``.
    floor : float, optional
        The envelope's floor as a multiple of the band-limited noise.

    Returns
    -------
    pandas.DataFrame
        Indexed by ``stroke``: ``f_hz`` (Hz), ``zeta``, ``sigma_1_s`` (1/s), ``r2`` and
        ``n_samples``; a row needs at least ``max(16, 3 fs / f_hz)`` samples, else NaN.

    Raises
    ------
    StrokeError
        An unknown signal, or a band outside ``(0, PASSBAND_FRACTION fs)``.
    """
    from scipy.signal import hilbert

    from predict.filters import bandpass

    if signal not in ("grip", "wrist"):
        raise StrokeError(f"signal must be 'grip' or 'wrist', got {signal!r}")
    fs = strokes.fs_hz
    lo, hi = band[0] * f_hz, band[1] * f_hz
    if not (0 < lo < hi < PASSBAND_FRACTION * fs):
        raise StrokeError(f"band {band} around f_hz={f_hz} must lie in "
                          f"(0, {PASSBAND_FRACTION:g} fs={PASSBAND_FRACTION * fs:g})")
    used = strokes.select(strokes.used)
    x = used.grip_m_s2 if signal == "grip" else used.wrist_m_s2
    t = used.t_s
    # the zero-phase filter's end transient lasts a few times 1 / bandwidth
    end = (t[-1] - max(0.005, 2.5 / (hi - lo))) if end_s is None else end_s
    rows = []
    if x.shape[0]:
        y = bandpass(x, fs, (lo, hi), axis=1)
        analytic = hilbert(y, axis=1)
    for i in range(x.shape[0]):
        env = np.abs(analytic[i])
        # white noise of the raw level (before the impact), band-limited: sigma sqrt(2 B / fs)
        noise = float(used.table["grip_noise_m_s2"].iloc[i]) if signal == "grip" else \
            float(np.std(x[i][t < 0]))
        noise = noise if np.isfinite(noise) else 0.0
        level = floor * noise * np.sqrt(2.0 * (hi - lo) / fs)
        sel = (t >= start_s) & (t <= end)
        below = np.flatnonzero(sel & (env < level))
        if below.size:
            sel &= t < t[below[0]]
        row = {"stroke": used.table.index[i], "f_hz": np.nan, "zeta": np.nan,
               "sigma_1_s": np.nan, "r2": np.nan, "n_samples": int(sel.sum())}
        if sel.sum() >= max(16, int(3 * fs / f_hz)):
            tt = t[sel]
            log_env = np.log(env[sel])
            slope, intercept = np.polyfit(tt, log_env, 1)
            resid = log_env - (slope * tt + intercept)
            r2 = 1.0 - np.sum(resid ** 2) / max(np.sum((log_env - log_env.mean()) ** 2), 1e-300)
            phase = np.unwrap(np.angle(analytic[i][sel]))
            omega = np.polyfit(tt, phase, 1)[0]
            f_est = abs(omega) / (2 * np.pi)
            row.update(f_hz=f_est, sigma_1_s=-slope, zeta=-slope / abs(omega), r2=r2)
        rows.append(row)
    return pd.DataFrame(rows, columns=["stroke", "f_hz", "zeta", "sigma_1_s", "r2",
                                       "n_samples"]).set_index("stroke")
