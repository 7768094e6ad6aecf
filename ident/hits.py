"""Hammer hits: detection in the force channel, attribution to points, quality checks.

The result is a hit table (a DataFrame, one row a hit, like the drop log of MNE's epochs):
rejected hits stay in it with their ``drop_reason`` and a ``drop_detail`` that says what was
found, the rule it broke and the setting (and ``wristshock ident`` option) that changes it;
nothing is silently dropped.

Notes
-----
The data may have gaps (NaN samples: a recording of several files laid end to end, or a
salvaged one); each stretch of finite samples is a *segment*, and no pulse, hit or record
crosses from one segment to another.

Detection is a level trigger on the force's excursion from its baseline (the median of its
segment), the polarity taken from the largest excursion. The trigger is ``trigger_n`` or, by
default, ``trigger_noise_factor`` times the force's noise (a robust standard deviation, from
the median absolute deviation) and at least ``trigger_min_fraction`` of the strongest
excursion: a pulse below it is noise, not a hit. A *pulse* is a run of samples above the
trigger (runs closer than ``merge_gap_s`` are one pulse). A pulse that starts within
``double_window_s`` of the end of the previous one belongs to the same hit (a second impact, or
the force channel's ringing after a hard hit); a *double hit* is one whose later pulses reach
``double_fraction`` of its first pulse's peak. A pulse after a quiet ``double_window_s`` starts
a new hit.

A hit's record starts ``pretrigger_s`` before its trigger (the first sample above it), or
where its data start when they start later (the recording's start, a file's start after a
gap, the end of the previous hit's last pulse): a triggered acquisition's short pre-trigger is
used as it is, as long as it holds ``min_pretrigger_s``. Every record is ``record_s`` long; by
default 0.95 times the shortest time between two hits of a segment less the pre-trigger, at
most ``max_record_s``, and at most what the median hit has between its record's start and the
end of its segment (a triggered file's record length; a recording cut short loses its last
hit, not every record's length).

Reasons, checked in this order (the first one found is the ``drop_reason``, all are listed in
``reasons``, each explained in ``drop_detail``):

- ``no_point``: the hit comes before the first ``/events/point`` event;
- ``short_pretrigger``: less than ``min_pretrigger_s`` of data before the trigger;
- ``overload``: a sample of the force or of a response channel within the record at or beyond
  the channel's full scale;
- ``double_hit``: a second pulse within ``double_window_s``;
- ``low_force``: a peak below ``low_force_fraction`` of the median peak of the test;
- ``not_decayed``: the response's RMS over the last 5 % of the record above
  ``not_decayed_ratio`` of its peak, or a record that runs past the end of its data or into
  the next hit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ident.robust import robust_sd

REASONS = ("no_point", "short_pretrigger", "overload", "double_hit", "low_force", "not_decayed")
HIT_COLUMNS = ["hit", "t_s", "point", "start_sample", "n_samples", "pretrigger_s",
               "peak_force_n", "pulse_width_s", "second_peak_n", "overloaded", "decay_ratio",
               "reasons", "drop_reason", "drop_detail", "accepted"]

#: the ``wristshock ident`` option of each setting that has one: the command line makes its
#: options from this table, and the drop details name them
OPTIONS = {
    "pretrigger_s": "--pretrigger",
    "min_pretrigger_s": "--min-pretrigger",
    "trigger_n": "--trigger",
    "record_s": "--record",
    "double_window_s": "--double-window",
    "double_fraction": "--double-fraction",
    "low_force_fraction": "--low-force-fraction",
    "not_decayed_ratio": "--not-decayed-ratio",
    "exp_window_tau_s": "--exp-window",
    "force_window_s": "--force-window",
}


#: the automatic record length: this fraction of the shortest time between two hits (less the
#: pre-trigger), so that a record ends before the next hit's pre-trigger
RECORD_GAP_FRACTION = 0.95
#: the automatic force window: this many times the longest accepted pulse after the trigger,
#: plus FORCE_WINDOW_MARGIN_S
FORCE_WINDOW_PULSES = 2.0
FORCE_WINDOW_MARGIN_S = 0.001


class HitError(ValueError):
    """Hit detection that cannot proceed (names the channel, the rule and the value)."""


@dataclass(frozen=True)
class HitSettings:
    """Parameters of hit detection, of the quality checks and of the records' windows (times
    in seconds, forces in newtons).

    Attributes
    ----------
    trigger_n : the trigger level above the force's baseline; None: ``trigger_noise_factor``
        times the force's noise, and at least ``trigger_min_fraction`` of the strongest hit.
    pretrigger_s : how much of a record comes before its trigger; a hit with less data before
        it uses what it has, down to ``min_pretrigger_s`` (a note says so).
    record_s : the records' length; None: see the module's Notes (at most ``max_record_s``).
    merge_gap_s, double_window_s, double_fraction : pulses and double hits (module Notes).
    low_force_fraction, not_decayed_ratio : the quality checks (module Notes).
    exp_window_tau_s : the exponential window's time constant; None: the weakest window that
        brings the records' tails to ``exp_window_target`` of their start (none when they are
        there already); ``math.inf``: no window.
    force_window_s : the force window's length after the trigger (then a half-cosine taper
        of ``force_taper_s`` to 0); None: ``FORCE_WINDOW_PULSES`` times the longest accepted
        pulse plus ``FORCE_WINDOW_MARGIN_S``.
    """

    trigger_n: float | None = None
    trigger_noise_factor: float = 12.0
    trigger_min_fraction: float = 5e-4
    pretrigger_s: float = 0.01
    min_pretrigger_s: float = 0.0002
    record_s: float | None = None
    max_record_s: float = 2.0
    merge_gap_s: float = 0.0005
    double_window_s: float = 0.05
    double_fraction: float = 0.05
    low_force_fraction: float = 0.3
    not_decayed_ratio: float = 0.2
    exp_window_tau_s: float | None = None
    exp_window_target: float = 0.001
    force_window_s: float | None = None
    force_taper_s: float = 0.001

    def __post_init__(self) -> None:
        for name in ("pretrigger_s", "min_pretrigger_s", "max_record_s", "merge_gap_s",
                     "double_window_s", "double_fraction", "low_force_fraction",
                     "not_decayed_ratio", "trigger_min_fraction", "force_taper_s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value >= 0):
                raise HitError(f"HitSettings.{name} must be a number >= 0, got {value!r}")
        for name in ("trigger_n", "record_s", "force_window_s"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, (int, float))
                                          and np.isfinite(value) and value > 0):
                raise HitError(f"HitSettings.{name} must be a number > 0 or None, got {value!r}")
        if not self.trigger_noise_factor > 0:
            raise HitError(f"HitSettings.trigger_noise_factor must be > 0, got "
                           f"{self.trigger_noise_factor!r}")
        if not 0 < self.exp_window_target < 1:
            raise HitError(f"HitSettings.exp_window_target must be in (0, 1), got "
                           f"{self.exp_window_target!r}")
        tau = self.exp_window_tau_s
        if tau is not None and not (isinstance(tau, (int, float)) and tau > 0
                                    and not math.isnan(tau)):
            raise HitError(f"HitSettings.exp_window_tau_s must be > 0 (math.inf: no window) or "
                           f"None (automatic), got {tau!r}")
        if self.min_pretrigger_s > self.pretrigger_s:
            raise HitError(f"HitSettings.min_pretrigger_s ({self.min_pretrigger_s:g} s) must "
                           f"not exceed pretrigger_s ({self.pretrigger_s:g} s)")


    def force_window_end_s(self, pretrigger_s: float, longest_pulse_s: float) -> float:
        """Where the force window's taper begins, in seconds from the start of a record.

        The record's trigger comes ``pretrigger_s`` after its start, and its pulses last up
        to ``longest_pulse_s``.

        Parameters
        ----------
        pretrigger_s : float
            The time from the record's start to its trigger, in seconds.
        longest_pulse_s : float
            The longest accepted pulse, in seconds (used only when ``force_window_s`` is
            None).

        Returns
        -------
        float
            ``pretrigger_s + force_window_s``, or by default ``pretrigger_s +
            FORCE_WINDOW_PULSES * longest_pulse_s + FORCE_WINDOW_MARGIN_S``, in seconds.
        """
        if self.force_window_s is not None:
            return pretrigger_s + float(self.force_window_s)
        return pretrigger_s + FORCE_WINDOW_PULSES * longest_pulse_s + FORCE_WINDOW_MARGIN_S


def _segments(valid: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) of each run of True in ``valid``."""
    edges = np.diff(np.concatenate([[0], valid.astype(np.int8), [0]]))
    return [(int(a), int(b)) for a, b in zip(np.flatnonzero(edges == 1),
                                             np.flatnonzero(edges == -1))]


def _pulses(force_p: np.ndarray, trigger: float, merge_gap: int, seg_starts: np.ndarray):
    """(start, stop, peak_index) of each run above ``trigger``; runs closer than
    ``merge_gap`` samples within one segment are merged."""
    above = force_p > trigger  # NaN (no data) is never above
    if not np.any(above):
        return []
    edges = np.diff(np.concatenate([[0], above.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1)
    segment = np.searchsorted(seg_starts, starts, side="right") - 1
    merged = []
    for a, b, k in zip(starts, stops, segment):
        if merged and a - merged[-1][1] <= merge_gap and merged[-1][2] == k:
            merged[-1][1] = b
        else:
            merged.append([a, b, k])
    return [(int(a), int(b), int(a + np.argmax(force_p[a:b])), int(k)) for a, b, k in merged]


def _opt(name: str, value) -> str:
    """``--double-fraction 0.05`` for a drop detail."""
    shown = "auto" if value is None else f"{value:g}"
    return f"{OPTIONS[name]} {shown}"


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
    force_n : (n_samples,) array_like of float
        Hammer force (N) on the common sample clock, sample 0 at t = 0; NaN where there is no
        data (a gap).
    fs_hz : float
        The sample rate in Hz.
    responses : dict of str to array_like
        Response name -> acceleration (m/s^2), same length (NaN in the gaps too).
    full_scale : dict of str to float
        Channel name (``"hammer"`` and each response) -> full scale in its unit (N, m/s^2).
    point_events : list of (float, str)
        ``(t_s, point)``, the roving hammer's point from ``t_s`` (seconds) on.
    settings : HitSettings, optional
        Detection, checks and records (default ``HitSettings()``).

    Returns
    -------
    DataFrame
        The columns ``HIT_COLUMNS``: per hit the trigger time ``t_s``, the point,
        the record (``start_sample``, ``n_samples``, and ``pretrigger_s``, the data it holds
        before the trigger), ``peak_force_n`` (above the baseline), ``pulse_width_s``,
        ``second_peak_n`` (largest later pulse in the double-hit window, 0 if none),
        ``overloaded`` (channels at full scale, comma-separated), ``decay_ratio``,
        ``reasons`` (comma-separated), ``drop_reason`` (None for an accepted hit),
        ``drop_detail`` (what was found, the rule and the option, for each reason; "" for an
        accepted hit) and ``accepted``. ``attrs`` hold the trigger, the polarity, the
        pre-trigger and record length asked and used, the force's noise and ``notes``
        (texts: what a short pre-trigger costs).

    Raises
    ------
    HitError
        The force has no samples, a response's length differs from it, no sample has data in
        every channel, or nothing rises above the trigger.
    """
    s = settings or HitSettings()
    force = np.asarray(force_n, float)
    n_total = force.size
    if n_total == 0:
        raise HitError("the force channel 'hammer' has no samples")
    valid = np.isfinite(force)
    for name, x in responses.items():
        x = np.asarray(x, float)
        if x.shape != force.shape:
            raise HitError(f"response {name!r} has {x.size} samples, the force {n_total}")
        valid &= np.isfinite(x)
    segments = _segments(valid)
    if not segments:
        raise HitError("the force channel 'hammer' has no sample where every channel has one")
    seg_starts = np.array([a for a, _ in segments])
    excursion = np.full(n_total, np.nan)
    for a, b in segments:
        excursion[a:b] = force[a:b] - np.median(force[a:b])
    polarity = 1.0 if np.nanmax(excursion) >= -np.nanmin(excursion) else -1.0
    force_p = polarity * excursion
    sigma = robust_sd(force_p[valid])  # the quiet channel's noise
    strongest = float(np.nanmax(force_p))
    trigger = s.trigger_n if s.trigger_n is not None else max(
        s.trigger_noise_factor * sigma, s.trigger_min_fraction * strongest)
    pulses = _pulses(force_p, trigger, int(round(s.merge_gap_s * fs_hz)), seg_starts)
    if not pulses:
        raise HitError(f"no hit in the force channel: nothing above the trigger {trigger:.4g} N "
                       f"over the baseline (the strongest excursion is {strongest:.4g} N; "
                       f"{OPTIONS['trigger_n']} sets the trigger)")
    # group pulses into hits (within one segment)
    window = int(round(s.double_window_s * fs_hz))
    groups: list[list] = []
    for pulse in pulses:
        if groups and pulse[0] - groups[-1][-1][1] <= window and pulse[3] == groups[-1][0][3]:
            groups[-1].append(pulse)
        else:
            groups.append([pulse])
    pre = int(round(s.pretrigger_s * fs_hz))
    min_pre = int(math.ceil(s.min_pretrigger_s * fs_hz - 1e-9))
    trig = np.array([g[0][0] for g in groups])
    seg_k = np.array([g[0][3] for g in groups])
    seg_a = np.array([segments[k][0] for k in seg_k])
    seg_b = np.array([segments[k][1] for k in seg_k])
    # a record's start: the pre-trigger, or where its data start (segment, previous pulse)
    prev_pulse_end = np.array([groups[i - 1][-1][1] if i and seg_k[i - 1] == seg_k[i] else 0
                               for i in range(len(groups))])
    starts = np.maximum(trig - pre, np.maximum(seg_a, prev_pulse_end))
    if s.record_s is not None:
        n_rec = int(round(s.record_s * fs_hz))
    else:
        same = seg_k[1:] == seg_k[:-1]
        gaps = np.diff(trig)[same]
        longest = int(round(s.max_record_s * fs_hz))
        n_rec = longest if gaps.size == 0 else min(longest,
                                                   int(RECORD_GAP_FRACTION * gaps.min()) - pre)
        room = np.sort(seg_b - starts)
        n_rec = min(n_rec, int(room[(room.size - 1) // 2]))
        n_rec = max(n_rec, 16)
    events = sorted((float(t), str(p)) for t, p in point_events)
    ev_t = np.array([t for t, _ in events])
    # the first pulse of a hit is its main impact; its peak decides low force
    peaks = np.array([force_p[g[0][2]] for g in groups])
    median_peak = float(np.median(peaks))
    rows = []
    for i, g in enumerate(groups):
        start = int(starts[i])
        stop = start + n_rec
        main = g[0]
        peak = float(force_p[main[2]])
        second = max((float(force_p[p[2]]) for p in g[1:]), default=0.0)
        details: dict[str, list[str]] = {}

        def reject(reason: str, detail: str) -> None:
            details.setdefault(reason, []).append(detail)

        t_trig = g[0][0] / fs_hz
        k = np.searchsorted(ev_t, t_trig, side="right") - 1
        point = events[k][1] if k >= 0 else None
        if point is None:
            reject("no_point", "it comes before the first /events/point event, so no point is "
                               "known for it (recordings import: --hit-point ID@T_S, "
                               "--events-file, --point-from-name or --file-points)")
        avail = int(trig[i] - start)
        if avail < min_pre:
            where = ("the previous hit's last pulse ends" if start == prev_pulse_end[i]
                     and start > seg_a[i] else "its data start")
            reject("short_pretrigger",
                   f"{1e3 * avail / fs_hz:.3g} ms of data before its trigger ({where} there), "
                   f"less than {_opt('min_pretrigger_s', s.min_pretrigger_s)} s")
        lo, hi = start, min(stop, int(seg_b[i]))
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
            reject("overload", f"{', '.join(overloaded)} at or beyond full scale within its "
                               "record: the data are clipped (no setting of ident changes "
                               "that; if the recorded full scale is wrong, import again with "
                               "--full-scale)")
        if second > max(trigger, s.double_fraction * peak):
            reject("double_hit",
                   f"a second pulse of {second:.3g} N ({100 * second / peak:.3g} % of its peak "
                   f"{peak:.3g} N) within {_opt('double_window_s', s.double_window_s)} s, above "
                   f"{_opt('double_fraction', s.double_fraction)} of the peak and above the "
                   f"trigger {trigger:.3g} N ({OPTIONS['trigger_n']})")
        if peak < s.low_force_fraction * median_peak:
            reject("low_force",
                   f"its peak {peak:.3g} N is below "
                   f"{_opt('low_force_fraction', s.low_force_fraction)} x the median peak "
                   f"{median_peak:.3g} N")
        if decay > s.not_decayed_ratio:
            reject("not_decayed",
                   f"the response's RMS over the record's last 5 % is {decay:.3g} of its peak, "
                   f"above {_opt('not_decayed_ratio', s.not_decayed_ratio)} (a longer "
                   f"{OPTIONS['record_s']} than {n_rec / fs_hz:.4g} s lets it decay)")
        if stop > seg_b[i] and "short_pretrigger" not in details:
            reject("not_decayed",
                   f"its record of {n_rec / fs_hz:.4g} s runs past the end of its data, "
                   f"{(seg_b[i] - start) / fs_hz:.4g} s after the record's start (a shorter "
                   f"{OPTIONS['record_s']})")
        nxt = i + 1
        if nxt < len(groups) and seg_k[nxt] == seg_k[i] and trig[nxt] < stop:
            reject("not_decayed",
                   f"its record of {n_rec / fs_hz:.4g} s runs into the next hit, "
                   f"{(trig[nxt] - trig[i]) / fs_hz:.4g} s after its trigger (a shorter "
                   f"{OPTIONS['record_s']})")
        reasons = list(details)
        rows.append({
            "hit": i, "t_s": t_trig, "point": point, "start_sample": start, "n_samples": n_rec,
            "pretrigger_s": avail / fs_hz, "peak_force_n": peak,
            "pulse_width_s": (main[1] - main[0]) / fs_hz,
            "second_peak_n": second, "overloaded": ",".join(overloaded), "decay_ratio": decay,
            "reasons": ",".join(reasons),
            "drop_reason": reasons[0] if reasons else None,
            "drop_detail": "; ".join(f"{r}: {', and '.join(d)}" for r, d in details.items()),
            "accepted": not reasons,
        })
    table = pd.DataFrame(rows, columns=HIT_COLUMNS)
    for column in ("point", "drop_reason"):  # None, not NaN, for "no point" / "accepted"
        table[column] = pd.Series([r[column] for r in rows], dtype=object, index=table.index)
    notes = _pretrigger_notes(table, pre, min_pre, s.min_pretrigger_s, fs_hz)
    table.attrs.update(trigger_n=float(trigger), polarity=polarity, fs_hz=float(fs_hz),
                       pretrigger_s=pre / fs_hz, record_s=n_rec / fs_hz,
                       force_noise_n=sigma, min_pretrigger_s=min_pre / fs_hz,
                       n_segments=len(segments), notes=notes)
    return table


def _pretrigger_notes(table: pd.DataFrame, pre: int, min_pre: int, min_pre_s: float,
                      fs_hz: float) -> list[str]:
    """What a pre-trigger shorter than asked costs, said once for the hits that have one."""
    short = table[table["accepted"] & (table["pretrigger_s"] * fs_hz < pre - 0.5)]
    if short.empty:
        return []
    lo_ms, hi_ms = 1e3 * short["pretrigger_s"].min(), 1e3 * short["pretrigger_s"].max()
    span = f"{lo_ms:.3g} ms" if np.isclose(lo_ms, hi_ms) else f"{lo_ms:.3g} to {hi_ms:.3g} ms"
    n_offset = max(1, int(round(short["pretrigger_s"].min() * fs_hz)) - 2)
    one = len(short) == 1
    which = f"hit {int(short['hit'].iloc[0])} has" if one else f"{len(short)} hits have"
    its = "its record starts" if one else "their records start"
    return [f"{which} {span} of data before the trigger, less than the pre-trigger of "
            f"{1e3 * pre / fs_hz:.3g} ms ({OPTIONS['pretrigger_s']}; a triggered acquisition's "
            f"short pre-trigger, or the start of the recording or of a file): used as it is. "
            f"What it costs: {its} where the data start, and so do the force window and the "
            "exponential window, whose correction (1/tau added to every pole's decay rate by "
            "the window and taken off again) does not depend on where a record starts, so "
            "the damping is not biased by it; the force's offset is taken from "
            f"{n_offset} sample(s) before the trigger instead of {max(1, pre - 2)}; a hit "
            f"needs at least {OPTIONS['min_pretrigger_s']} {min_pre_s:g} s ({min_pre} "
            "samples)"]


def rejections_text(table: pd.DataFrame, point: str | None = None) -> str:
    """``hit 0 at 0.00058 s: short_pretrigger: ...`` for each rejected hit (of ``point``).

    Parameters
    ----------
    table : DataFrame
        A hit table of :func:`find_hits`.
    point : str or None, optional
        Only the hits at this point id; None (default): every hit.

    Returns
    -------
    str
        The rejected hits' texts joined by ``"; "`` into one line; ``"no hit"`` when there is
        none.
    """
    rows = table if point is None else table[table["point"] == point]
    rows = rows[~rows["accepted"]]
    if rows.empty:
        return "no hit"
    return "; ".join(f"hit {int(r.hit)} at {r.t_s:.6g} s: {r.drop_detail}"
                     for r in rows.itertuples())


def hit_counts(table: pd.DataFrame) -> dict:
    """``{"detected", "used", "rejected": {reason: count}}`` for MODEL.json ``quality.hits``.

    Parameters
    ----------
    table : DataFrame
        A hit table of :func:`find_hits`.

    Returns
    -------
    dict
        ``detected`` (all hits) and ``used`` (accepted hits) counts, and ``rejected``: the
        number of hits of each drop reason of ``REASONS`` (``no_point`` only when some hit
        has it).
    """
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
    the channels' directions); each record's offset over its pre-trigger (the samples before
    its trigger less 2) is removed.

    Parameters
    ----------
    table : DataFrame
        A hit table of :func:`find_hits` (its ``attrs["fs_hz"]`` gives the sample rate).
    force_n : (n_samples,) array_like of float
        The hammer force in N, on the clock the table was found on.
    responses : dict of str to array_like
        Response name -> acceleration in m/s^2, on the same clock.
    accepted_only : bool, optional
        Only the accepted hits (default True); False: every hit.

    Returns
    -------
    force : (n_hits, n) ndarray of float
        The force records in N, n = the table's ``n_samples``, each less its offset.
    responses : (n_hits, n_resp, n) ndarray of float
        The response records in m/s^2, in the order of ``responses``, as recorded (no offset
        removed).
    rows : DataFrame
        The table's rows of those hits: the hits asked for whose records lie within the data.
    """
    rows = table[table["accepted"]] if accepted_only else table
    rows = rows[(rows["start_sample"] >= 0)
                & (rows["start_sample"] + rows["n_samples"] <= len(force_n))]
    n = int(table["n_samples"].iloc[0]) if len(table) else 0
    idx = rows["start_sample"].to_numpy(int)[:, None] + np.arange(n)[None, :]
    force = np.asarray(force_n, float)[idx]
    resp = np.stack([np.asarray(x, float)[idx] for x in responses.values()], axis=1) \
        if responses else np.zeros((len(rows), 0, n))
    # remove each record's offset (taken over its pre-trigger)
    fs_hz = table.attrs.get("fs_hz", 1)
    pre = np.maximum(1, np.round(rows["pretrigger_s"].to_numpy(float) * fs_hz).astype(int) - 2)
    offset = np.array([np.median(f[:p]) for f, p in zip(force, pre)]).reshape(-1, 1)
    return force - offset, resp, rows
