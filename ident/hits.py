"""Hammer hits: detection in the force channel, attribution to points, quality checks.

The result is a hit table (a DataFrame, one row a hit, like the drop log of MNE's epochs):
rejected hits stay in it with their ``drop_reason``; nothing is silently dropped.

Notes
-----
Detection is a level trigger on the force (polarity taken from its largest sample) with a
pre-trigger. A *pulse* is a run of samples above the trigger (runs closer than
``merge_gap_s`` are one pulse). A pulse that starts more than ``double_window_s`` after the
previous pulse starts a new hit; a later pulse inside that window is a second impact of the
same hit (a *double hit* when its peak exceeds ``double_fraction`` of the hit's peak).
Reasons, checked in this order (the first one found is the ``drop_reason``, all are listed in
``reasons``):

- ``no_point``: the hit comes before the first ``/events/point`` event;
- ``short_pretrigger``: the record would start before the recording or inside the previous
  hit's record;
- ``overload``: a sample of the force or of a response channel within the record at or beyond
  the channel's full scale;
- ``double_hit``: a second pulse within ``double_window_s``;
- ``low_force``: a peak below ``low_force_fraction`` of the median peak of the test;
- ``not_decayed``: the response's RMS over the last 5 % of the record above
  ``not_decayed_ratio`` of its peak.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

REASONS = ("no_point", "short_pretrigger", "overload", "double_hit", "low_force", "not_decayed")
HIT_COLUMNS = ["hit", "t_s", "point", "start_sample", "n_samples", "peak_force_n",
               "pulse_width_s", "second_peak_n", "overloaded", "decay_ratio", "reasons",
               "drop_reason", "accepted"]


class HitError(ValueError):
    """Hit detection that cannot proceed (names the channel, the rule and the value)."""


@dataclass(frozen=True)
class HitSettings:
    """Parameters of hit detection and of the quality checks (times in seconds).

    ``trigger_n`` None: 12 times the force noise (robust, from the median absolute deviation),
    and at least 0.05 % of the largest force. ``record_s`` None: 0.95 times the shortest gap
    between hits less the pre-trigger, at most ``max_record_s``.
    """

    trigger_n: float | None = None
    pretrigger_s: float = 0.01
    record_s: float | None = None
    max_record_s: float = 2.0
    merge_gap_s: float = 0.0005
    double_window_s: float = 0.05
    double_fraction: float = 0.05
    low_force_fraction: float = 0.3
    not_decayed_ratio: float = 0.2

    def __post_init__(self) -> None:
        for name in ("pretrigger_s", "max_record_s", "merge_gap_s", "double_window_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise HitError(f"HitSettings.{name} must be >= 0, got {value!r}")
        if self.record_s is not None and not self.record_s > 0:
            raise HitError(f"HitSettings.record_s must be > 0 or None, got {self.record_s!r}")


def _pulses(force_p: np.ndarray, trigger: float, merge_gap: int):
    """(start, stop, peak_index) of each run above ``trigger``; runs closer than
    ``merge_gap`` samples are merged."""
    above = force_p > trigger
    if not np.any(above):
        return []
    edges = np.diff(np.concatenate([[0], above.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1)
    merged = []
    for a, b in zip(starts, stops):
        if merged and a - merged[-1][1] <= merge_gap:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    return [(a, b, a + int(np.argmax(force_p[a:b]))) for a, b in merged]


def noise_sigma(x: np.ndarray) -> float:
    """Robust standard deviation of a mostly quiet channel (median absolute deviation)."""
    x = np.asarray(x, float)
    return float(1.4826 * np.median(np.abs(x - np.median(x))))


def find_hits(
    force_n: np.ndarray,
    fs_hz: float,
    *,
    responses: dict[str, np.ndarray],
    full_scale: dict[str, float],
    point_events: list[tuple[float, str]],
    settings: HitSettings | None = None,
) -> pd.DataFrame:
    """Detect and check the hits of one hammer test.

    Parameters
    ----------
    force_n : hammer force (N) on the common sample clock, sample 0 at t = 0.
    responses : response name -> acceleration (m/s^2), same length.
    full_scale : channel name (``"hammer"`` and each response) -> full scale in its unit.
    point_events : ``(t_s, point)``, the roving hammer's point from ``t_s`` on.

    Returns
    -------
    DataFrame with the columns ``HIT_COLUMNS``: per hit the trigger time ``t_s``, the point,
    the record (``start_sample``, ``n_samples``), ``peak_force_n``, ``pulse_width_s``,
    ``second_peak_n`` (largest later pulse in the double-hit window, 0 if none),
    ``overloaded`` (channels at full scale, comma-separated), ``decay_ratio``, ``reasons``
    (comma-separated), ``drop_reason`` (None for an accepted hit) and ``accepted``.
    """
    s = settings or HitSettings()
    force = np.asarray(force_n, float)
    n_total = force.size
    if n_total == 0:
        raise HitError("the force channel 'hammer' has no samples")
    polarity = 1.0 if force.max() >= -force.min() else -1.0
    force_p = polarity * force
    sigma = noise_sigma(force_p)
    trigger = s.trigger_n if s.trigger_n is not None else max(12 * sigma, 5e-4 * force_p.max())
    pulses = _pulses(force_p, trigger, int(round(s.merge_gap_s * fs_hz)))
    if not pulses:
        raise HitError(f"no hit in the force channel: nothing above the trigger {trigger:.4g} N")
    # group pulses into hits
    window = int(round(s.double_window_s * fs_hz))
    groups: list[list] = []
    for pulse in pulses:
        if groups and pulse[0] - groups[-1][0][0] <= window:
            groups[-1].append(pulse)
        else:
            groups.append([pulse])
    pre = int(round(s.pretrigger_s * fs_hz))
    trig = np.array([g[0][0] for g in groups])
    if s.record_s is not None:
        n_rec = int(round(s.record_s * fs_hz))
    else:
        gaps = np.diff(trig)
        longest = int(round(s.max_record_s * fs_hz))
        n_rec = longest if gaps.size == 0 else min(longest, int(0.95 * gaps.min()) - pre)
        n_rec = max(n_rec, 16)
    events = sorted((float(t), str(p)) for t, p in point_events)
    ev_t = np.array([t for t, _ in events])
    # the first pulse of a hit is its main impact; its peak decides low force
    peaks = np.array([force_p[g[0][2]] for g in groups])
    median_peak = float(np.median(peaks))
    rows = []
    prev_end = -1
    for i, g in enumerate(groups):
        start = int(g[0][0]) - pre
        stop = start + n_rec
        main = g[0]
        peak = float(force_p[main[2]])
        second = max((float(force_p[p[2]]) for p in g[1:]), default=0.0)
        reasons = []
        t_trig = g[0][0] / fs_hz
        k = np.searchsorted(ev_t, t_trig, side="right") - 1
        point = events[k][1] if k >= 0 else None
        if point is None:
            reasons.append("no_point")
        if start < 0 or start < prev_end:
            reasons.append("short_pretrigger")
        lo, hi = max(start, 0), min(stop, n_total)
        overloaded = []
        if np.any(np.abs(force[lo:hi]) >= full_scale["hammer"] * (1 - 1e-6)):
            overloaded.append("hammer")
        decay = 0.0
        for name, x in responses.items():
            seg = np.asarray(x[lo:hi], float)
            if np.any(np.abs(seg) >= full_scale[name] * (1 - 1e-6)):
                overloaded.append(name)
            if seg.size:
                tail = seg[-max(1, seg.size // 20):]
                peak_x = np.max(np.abs(seg))
                if peak_x > 0:
                    decay = max(decay, float(np.sqrt(np.mean(tail**2)) / peak_x))
        if overloaded:
            reasons.append("overload")
        if second > max(trigger, s.double_fraction * peak):
            reasons.append("double_hit")
        if peak < s.low_force_fraction * median_peak:
            reasons.append("low_force")
        if decay > s.not_decayed_ratio:
            reasons.append("not_decayed")
        if stop > n_total and "short_pretrigger" not in reasons:
            reasons.append("not_decayed")  # the record is cut by the end of the recording
        rows.append({
            "hit": i, "t_s": t_trig, "point": point, "start_sample": start, "n_samples": n_rec,
            "peak_force_n": peak, "pulse_width_s": (main[1] - main[0]) / fs_hz,
            "second_peak_n": second, "overloaded": ",".join(overloaded), "decay_ratio": decay,
            "reasons": ",".join(dict.fromkeys(reasons)),
            "drop_reason": reasons[0] if reasons else None, "accepted": not reasons,
        })
        prev_end = stop
    table = pd.DataFrame(rows, columns=HIT_COLUMNS)
    for column in ("point", "drop_reason"):  # None, not NaN, for "no point" / "accepted"
        table[column] = pd.Series([r[column] for r in rows], dtype=object, index=table.index)
    table.attrs.update(trigger_n=float(trigger), polarity=polarity, fs_hz=float(fs_hz),
                       pretrigger_s=pre / fs_hz, record_s=n_rec / fs_hz,
                       force_noise_n=sigma)
    return table


def hit_counts(table: pd.DataFrame) -> dict:
    """``{"detected", "used", "rejected": {reason: count}}`` for MODEL.json ``quality.hits``."""
    rejected = table.loc[~table["accepted"], "drop_reason"].value_counts()
    return {
        "detected": int(len(table)),
        "used": int(table["accepted"].sum()),
        "rejected": {reason: int(rejected.get(reason, 0)) for reason in REASONS
                     if reason != "no_point" or rejected.get(reason, 0)},
    }


def cut_records(table: pd.DataFrame, force_n: np.ndarray, responses: dict[str, np.ndarray],
                *, accepted_only: bool = True):
    """Records of the hits: force (n_hits, n), responses (n_hits, n_resp, n), the rows used.

    The force keeps the channel's sign (the FRF's sign, hence the modal constants', follows
    the channels' directions); each record's offset over the pre-trigger is removed.
    """
    rows = table[table["accepted"]] if accepted_only else table
    rows = rows[(rows["start_sample"] >= 0)
                & (rows["start_sample"] + rows["n_samples"] <= len(force_n))]
    n = int(table["n_samples"].iloc[0]) if len(table) else 0
    idx = rows["start_sample"].to_numpy(int)[:, None] + np.arange(n)[None, :]
    force = np.asarray(force_n, float)[idx]
    resp = np.stack([np.asarray(x, float)[idx] for x in responses.values()], axis=1) \
        if responses else np.zeros((len(rows), 0, n))
    # remove each record's offset (taken over the pre-trigger)
    pre = max(1, int(round(table.attrs.get("pretrigger_s", 0) * table.attrs.get("fs_hz", 1))) - 2)
    force = force - np.median(force[:, :pre], axis=1, keepdims=True)
    return force, resp, rows
