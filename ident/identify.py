"""From a hammer test (or measured FRFs) to a ModalModel: the whole data reduction.

``identify(source)`` dispatches on the source like MNE's ``read_raw``: a ``hammer_test``
recording (path to an MCAP file or a ``recordings.Recording``) or a UFF file of FRFs (dataset
58). Steps: hits -> quality checks -> windows -> H1 FRFs -> global RFP over model orders ->
stabilization diagram -> automatic pole selection, with a second look at the residual and the
missing-mode check (:mod:`ident.missing`) -> each selected pole refined on its own band
(:mod:`ident.refine`) -> modal constants (LSFD with residuals) -> bootstrap intervals of the
refined poles (:mod:`ident.uncertainty`) ->
:class:`ident.ModalModel`. Residual peaks that no identified mode explains are warned about
and kept in MODEL.json's ``quality.missing_mode_check``.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from ident import hits as hits_mod
from ident.constants import ConstantsFit, fit_constants
from ident.frf import PASSBAND_FRACTION, FRFSet, frfs_from_hits
from ident.missing import MissingModeCheck, second_look
from ident.model import ModalModel
from ident.refine import refined_selection
from ident.rfp import RFP, check_band
from ident.uncertainty import INTERVAL_METHOD, bootstrap_intervals, intervals_unavailable
from recordings.files import sha256_file

try:  # the tool version for the provenance
    from importlib.metadata import version as _pkg_version

    TOOL_VERSION = _pkg_version("wristshock")
except Exception:  # noqa: BLE001 - not installed: still usable from a checkout
    TOOL_VERSION = "unknown"

UFF_SUFFIXES = {".uff", ".unv", ".uf"}
DEFAULT_MAX_ORDER = 60
FIT_BAND_MARGIN = 1.2


class IdentError(ValueError):
    """A source that cannot be identified (names the file, the rule and the value)."""


@dataclass(frozen=True)
class IdentResult:
    """Everything the identification produced (the plots and the report use it)."""

    model: ModalModel
    frfs: FRFSet            # all lines
    band_hz: tuple
    rfp: RFP
    constants: ConstantsFit
    hits: pd.DataFrame | None
    source: str
    modes: pd.DataFrame | None = None  # the selected modes of the fit (inside and outside the band)
    missing: "MissingModeCheck | None" = None  # the missing-mode check of those modes



def _auto_tau_s(resp: np.ndarray, fs_hz: float, target: float = 0.001) -> float | None:
    """The weakest exponential window that brings the records' tails to ``target`` of their
    start (None when the responses have decayed that far already)."""
    n = resp.shape[-1]
    k = max(8, n // 20)
    head = np.sqrt(np.mean(resp[..., :k] ** 2 + resp[..., k:2 * k] ** 2, axis=-1) / 2)
    tail = np.sqrt(np.mean(resp[..., -k:] ** 2, axis=-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = float(np.nanmedian(tail / head))
    if not np.isfinite(ratio) or ratio <= target:
        return None
    record_s = n / fs_hz
    return record_s / np.log(ratio / target)


def _common_span(rec, topics: list[str], where: str) -> tuple[dict, float]:
    """Each channel's samples on one clock over the span that every one of them covers, NaN
    where a channel has no sample (a gap), and the span's start (s).

    A recording of several files laid end to end (``recordings import FILE...``) has gaps
    between them, the same in every channel: the hits are found and cut within each stretch
    of data (:mod:`ident.hits`). A salvaged recording may have lost the end of some channels
    and not of others (its chunks interleave them): the hammer test is then reduced over the
    span they share, with a warning that says the spans and what was left out; a gap that
    only some channels have (a chunk lost in the middle) leaves the hits there out, with a
    warning. A channel with no sample is an error that names it.
    """
    fs_hz = float(rec.fs_hz)
    pieces = {}
    for topic in topics:
        t_s, x = rec.samples(topic)
        if x.size == 0:
            raise IdentError(f"{where}: channel {topic} holds no sample (lost when the file was "
                             "cut?); ident needs the force and every response; record the "
                             "test again, or import the channels that hold data without it")
        pieces[topic] = (np.round(np.asarray(t_s, float) * fs_hz).astype(np.int64), x)
    start = max(int(idx[0]) for idx, _ in pieces.values())
    stop = min(int(idx[-1]) + 1 for idx, _ in pieces.values())
    if stop <= start:
        raise IdentError(f"{where}: the channels share no common span ("
                         + ", ".join(f"{t} {idx[0] / fs_hz:g}-{(idx[-1] + 1) / fs_hz:g} s"
                                     for t, (idx, _) in pieces.items())
                         + "); ident needs the force and the responses at the same time")
    if any(int(idx[0]) != start or int(idx[-1]) + 1 != stop for idx, _ in pieces.values()):
        spans = ", ".join(f"{t} {idx[0] / fs_hz:g}-{(idx[-1] + 1) / fs_hz:g} s"
                          for t, (idx, _) in pieces.items())
        warnings.warn(f"{where}: the channels cover different spans ({spans}; a salvaged "
                      f"recording?): identified on the span all of them cover, "
                      f"{start / fs_hz:g} to {stop / fs_hz:g} s; hits outside it are left out",
                      stacklevel=3)
    out = {}
    for topic, (idx, x) in pieces.items():
        values = np.full(stop - start, np.nan)
        keep = (idx >= start) & (idx < stop)
        values[idx[keep] - start] = x[keep]
        out[topic] = values
    holes = {t: np.isnan(v) for t, v in out.items()}
    first = next(iter(holes.values()))
    differ = [t for t, h in holes.items() if not np.array_equal(h, first)]
    if differ:
        lost = ", ".join(f"{t} {int(h.sum()) / fs_hz:g} s" for t, h in holes.items())
        warnings.warn(f"{where}: the channels have gaps at different times (no data in "
                      f"{lost}; a salvaged recording?): the hits where any channel has no "
                      "data are left out", stacklevel=3)
    return out, start / fs_hz


class RecordingFRFs(NamedTuple):
    """What :func:`frfs_from_recording` finds in a hammer test."""

    frfs: FRFSet             # the H1 FRFs of the accepted hits
    hit_table: pd.DataFrame  # every hit, accepted or not, with its drop reason
    points: dict             # point id -> its metadata (``x_mm``, ``y_mm``, ``label``)
    responses: list          # the response (accelerometer) points


def frfs_from_recording(rec, *, hit_settings: hits_mod.HitSettings | None = None
                        ) -> RecordingFRFs:
    """Hits, checks and H1 FRFs of a ``hammer_test`` recording (:class:`RecordingFRFs`).

    Parameters
    ----------
    rec : recordings.Recording
        A recording of kind ``hammer_test``: one force channel (N), one or more acceleration
        channels (m/s^2) and ``/events/point`` events naming the hammer's point.
    hit_settings : HitSettings, optional
        Hit detection, quality checks and the records' windows (default ``HitSettings()``).

    Returns
    -------
    RecordingFRFs
        The H1 accelerance FRFs (m/s^2/N) of the accepted hits, the table of every hit (times
        in seconds on the recording's clock), the points' metadata (coordinates in mm) and
        the response point ids.

    Raises
    ------
    IdentError
        Not a hammer test, a missing or doubled channel, no point events, no accepted hit at
        a response point (no driving point), or a response point without metadata.
    """
    where = str(getattr(rec, "path", "<recording>"))
    if rec.kind != "hammer_test":
        raise IdentError(f"{where}: ident needs a recording of kind 'hammer_test', got {rec.kind!r}")
    force_topic, resp_topics = None, []
    for topic, meta in rec.channels.items():
        if meta.get("quantity") == "force":
            if force_topic is not None:
                raise IdentError(f"{where}: more than one force channel ({force_topic}, {topic})")
            force_topic = topic
        elif meta.get("quantity") == "acceleration":
            resp_topics.append(topic)
    if force_topic is None:
        raise IdentError(f"{where}: a hammer test needs a force channel (quantity 'force'), "
                         f"found {sorted(rec.channels)}")
    if not resp_topics:
        raise IdentError(f"{where}: a hammer test needs an acceleration channel, found none")
    fs_hz = float(rec.fs_hz)
    span, t0_s = _common_span(rec, [force_topic, *resp_topics], where)
    force = span[force_topic]
    responses, full_scale, names = {}, {"hammer": rec.full_scale(force_topic)}, []
    for topic in resp_topics:
        point = rec.channels[topic].get("point", topic.rsplit("/", 1)[-1])
        if point in responses:
            raise IdentError(f"{where}: two response channels at point {point!r}")
        responses[point] = span[topic]
        full_scale[point] = rec.full_scale(topic)
        names.append(point)
    # the hits are found on the common span's samples: its clock starts at t0_s
    events = [(t - t0_s, e.get("point")) for t, e in rec.events("/events/point")]
    if not events:
        raise IdentError(f"{where}: no /events/point events: the hits cannot be attributed to points")
    settings = hit_settings or hits_mod.HitSettings()
    table = hits_mod.find_hits(force, fs_hz, responses=responses, full_scale=full_scale,
                               point_events=events, settings=settings)
    for note in table.attrs.get("notes", ()):
        warnings.warn(f"{where}: {note}", stacklevel=3)
    hit_points = set(table.loc[table["accepted"], "point"])
    driving = [r for r in names if r in hit_points]
    if not driving:
        why = "; ".join(f"point {r}: {hits_mod.rejections_text(table, r)}" for r in names)
        raise IdentError(
            f"{where}: no driving point: no accepted hit at a response point {names} "
            f"(accepted hits at {sorted(hit_points)}); mode shapes cannot be scaled. {why}")
    for point in sorted(set(p for _, p in events) - hit_points):
        warnings.warn(f"{where}: point {point} has no accepted hit "
                      f"({hits_mod.rejections_text(table, point)}); it is left out of the "
                      "model", stacklevel=3)
    if t0_s:
        table = table.assign(t_s=table["t_s"] + t0_s)  # back on the recording's clock
    force_rec, resp_rec, used = hits_mod.cut_records(table, force, responses)
    if used.empty:
        raise IdentError(f"{where}: no accepted hit")
    tau_s = settings.exp_window_tau_s
    if tau_s is None:
        tau_s = _auto_tau_s(resp_rec, fs_hz, target=settings.exp_window_target)
    elif math.isinf(tau_s):
        tau_s = None
    end_s = settings.force_window_end_s(float(used["pretrigger_s"].max()),
                                        float(used["pulse_width_s"].max()))
    frfs = frfs_from_hits(
        force_rec, resp_rec, list(used["point"]), names, fs_hz, tau_s=tau_s,
        force_end_s=end_s, force_taper_s=settings.force_taper_s,
        meta={"source": where, "fs_hz": fs_hz})
    points = {p: dict(v) for p, v in rec.points.items()}
    for r in names:
        if r not in points:
            raise IdentError(f"{where}: response point {r!r} is not in the points metadata")
    return RecordingFRFs(frfs, table, points, names)


def _default_band(frfs: FRFSet, from_recording: bool) -> tuple[float, float]:
    if not from_recording:
        # a file written by ident.uff.write_frfs names the band it was identified in
        band = (frfs.meta or {}).get("band_hz")
        return tuple(band) if band else (float(frfs.freq_hz[0]), float(frfs.freq_hz[-1]))
    fs_hz = float(frfs.meta.get("fs_hz", 2 * frfs.freq_hz[-1]))
    return 80.0, float(min(1200.0, 0.4 * fs_hz))


STEPS = ("hits and FRFs", "poles", "selection", "constants", "bootstrap", "model")


def identify_detailed(source, *, band_hz=None, max_order=None, progress: bool = False,
                      n_boot: int = 20, hit_settings=None) -> IdentResult:
    """:func:`identify` returning every intermediate result (FRFs, hits, diagram, fit).

    Parameters
    ----------
    source : path or recordings.Recording
        As :func:`identify`.
    band_hz : (float, float), optional
        As :func:`identify` (Hz).
    max_order : int, optional
        As :func:`identify`.
    progress : bool, optional
        As :func:`identify`.
    n_boot : int, optional
        Bootstrap replicates of the 95 % intervals (over each point's hits; 20 by default);
        0: no intervals.
    hit_settings : HitSettings, optional
        As :func:`identify`.

    Returns
    -------
    IdentResult
        The model and what made it: the FRFs, the fitted band (Hz), the RFP fit with its
        stabilization diagram, the modal-constant fit, the hit table (None for FRFs read
        from a file) and the missing-mode check.

    Notes
    -----
    This function owns the progress bar (one step each of ``STEPS``); the numerical steps
    it calls take none.
    """
    from tqdm import tqdm

    bar = tqdm(total=len(STEPS), desc="ident", unit="step", disable=not progress, leave=False)
    steps = iter(STEPS)

    def step() -> None:
        bar.set_postfix_str(next(steps))

    try:
        step()
        frfs, table, points, responses, rec_racket, where, sha = _read_source(source, hit_settings)
        bar.update(1)
        # the driving point of a FRF file: a response that was also hit
        if table is None and not any(r in frfs.points for r in responses):
            raise IdentError(f"{where}: no driving point: no FRF has the same response and "
                             f"force point (responses {responses}, points "
                             f"{sorted(set(frfs.points))})")
        band = check_band(frfs, band_hz if band_hz is not None
                          else _default_band(frfs, table is not None))
        order = DEFAULT_MAX_ORDER if max_order is None else int(max_order)
        fit_band = _fit_band(frfs, band, table is not None)
        step()
        est = RFP(band_hz=fit_band, max_order=order).fit(frfs)
        bar.update(1)
        step()
        data = frfs.band(est.band_hz_)
        selection = second_look(est, data, band) if len(est.modes_) else None
        modes = selection.modes if selection is not None else est.modes_
        keep = np.flatnonzero((modes["f_hz"] >= band[0]) & (modes["f_hz"] <= band[1])) \
            if len(modes) else np.zeros(0, int)
        if keep.size == 0:
            warnings.warn(f"{where}: no stable mode found in {band[0]:g}-{band[1]:g} Hz",
                          stacklevel=2)
        refinement = None
        if selection is not None and keep.size:
            refinement = refined_selection(data, selection, keep)
            selection, modes = refinement.selection, refinement.selection.modes
        unexplained = selection.check.unexplained_hz if selection is not None else []
        if unexplained:
            warnings.warn(f"{where}: {missing_mode_note(unexplained)}", stacklevel=2)
        bar.update(1)
        step()
        fit = fit_constants(data, selection.poles) if selection is not None else None
        bar.update(1)
        step()
        no_ci = intervals_unavailable(data) if keep.size else None
        if no_ci is not None:
            warnings.warn(f"{where}: {no_ci}", stacklevel=2)
        if keep.size and n_boot > 0 and no_ci is None:
            first = int(modes["first_order"].iloc[keep].min())
            # every replicate repeats the estimator: the refinement from the global fit's
            # poles (the global estimator, where a mode was not refined)
            start = refinement.start_poles
            ci = bootstrap_intervals(
                data, orders=[o for o in est.orders_ if o >= first],
                ref_poles=start[keep], system=est.system_,
                synthesized=fit.synthesized, components=est.components_, n_boot=n_boot,
                estimate_f_hz=modes["f_hz"].to_numpy(float)[keep],
                estimate_zeta=modes["zeta"].to_numpy(float)[keep],
                modes_hz=np.abs(start) / (2 * np.pi),
                refined=modes["refined"].to_numpy(bool)[keep], all_poles=start,
                refine_weights=refinement.weights)
        else:
            ci = pd.DataFrame(index=range(keep.size),
                              columns=["f_ci95_lo_hz", "f_ci95_hi_hz", "zeta_ci95_lo",
                                       "zeta_ci95_hi"], dtype=float)
        bar.update(1)
        step()
        model = _build_model(frfs, est, modes, selection, fit, ci, table, points, responses,
                             rec_racket, where, sha, band, order, keep, fit_band, no_ci)
        bar.update(1)
    finally:
        bar.close()
    return IdentResult(model=model, frfs=frfs, band_hz=band, rfp=est, constants=fit,
                       hits=table, source=where, modes=modes,
                       missing=selection.check if selection is not None else None)


def missing_mode_note(unexplained_hz) -> str:
    """The warning for residual peaks that no identified mode explains.

    Parameters
    ----------
    unexplained_hz : sequence of float
        The peaks' frequencies in Hz.

    Returns
    -------
    str
        The text: the peaks' frequencies and where to look (the stabilization diagram).
    """
    where = ", ".join(f"{f:.1f} Hz" for f in unexplained_hz)
    return (f"the FRFs have {'a peak' if len(unexplained_hz) == 1 else 'peaks'} at {where} "
            "that no identified mode explains (a mode too weak for the automatic selection?); "
            "look at the stabilization diagram there (wristshock ident --plots)")


class _Source(NamedTuple):
    """The FRFs of a source and what the model needs about it."""

    frfs: FRFSet
    hit_table: pd.DataFrame | None  # None for FRFs read from a UFF file
    points: dict
    responses: list
    racket: str | None
    where: str                      # the source's name in messages
    sha256: str | None


def _read_source(source, hit_settings) -> _Source:
    """The FRFs of ``source`` and what the model needs about it (:class:`_Source`)."""
    import recordings

    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such file")
        sha = sha256_file(path)
        if path.suffix.lower() in UFF_SUFFIXES:
            from ident.uff import read_frfs

            frfs, points = read_frfs(path)
            return _Source(frfs, None, points, list(dict.fromkeys(frfs.responses)), path.stem,
                           str(path), sha)
        rec = recordings.read(path)
        frfs, table, points, responses = frfs_from_recording(rec, hit_settings=hit_settings)
        return _Source(frfs, table, points, responses, rec.racket_id, str(path), sha)
    if hasattr(source, "kind") and hasattr(source, "samples"):
        frfs, table, points, responses = frfs_from_recording(source, hit_settings=hit_settings)
        path = getattr(source, "path", None)
        sha = sha256_file(Path(path)) if path is not None and Path(path).is_file() else None
        return _Source(frfs, table, points, responses, source.racket_id,
                       str(getattr(source, "path", "<recording>")), sha)
    raise IdentError(f"source must be a path (MCAP recording or UFF 58 file) or a "
                     f"recordings.Recording, got {type(source).__name__}")


def _fit_band(frfs: FRFSet, band, from_recording: bool) -> tuple[float, float]:
    """A band 20 % wider than the one reported (as far as the data go): a strong mode just
    outside the reported band is then a mode of the fit, not a residual term it cannot be."""
    top = float(frfs.freq_hz[-1])
    if from_recording:
        top = min(top, PASSBAND_FRACTION * float(frfs.meta.get("fs_hz", 2 * top)))
    return band[0] / FIT_BAND_MARGIN, max(band[1], min(band[1] * FIT_BAND_MARGIN, top))


def _build_model(frfs, est, all_modes, selection, fit, ci, table, points, responses, racket,
                 where, sha, band, order, keep, fit_band, no_ci=None):
    modes = all_modes.iloc[keep]
    table_modes = pd.DataFrame({
        "f_hz": modes["f_hz"].to_numpy(float),
        "zeta": modes["zeta"].to_numpy(float),
        "f_ci95_lo_hz": ci["f_ci95_lo_hz"].to_numpy(float),
        "f_ci95_hi_hz": ci["f_ci95_hi_hz"].to_numpy(float),
        "zeta_ci95_lo": ci["zeta_ci95_lo"].to_numpy(float),
        "zeta_ci95_hi": ci["zeta_ci95_hi"].to_numpy(float),
        # the estimate's bias estimates d (ident.uncertainty: the refined pole on a wider band,
        # or for a mode not refined the local refit, minus the estimate)
        "f_bias_hz": ci["f_bias_hz"].to_numpy(float) if "f_bias_hz" in ci else np.nan,
        "zeta_bias": ci["zeta_bias"].to_numpy(float) if "zeta_bias" in ci else np.nan,
        "f_spread_hz": modes["f_spread_hz"].to_numpy(float),
        "zeta_spread": modes["zeta_spread"].to_numpy(float),
        "n_stable_orders": modes["n_stable"].to_numpy(int),
        "selection": modes["selection"].to_numpy(str) if "selection" in modes else "stable",
        # refined on the mode's own band (ident.refine); False: the global fit's estimate
        "refined": modes["refined"].to_numpy(bool) if "refined" in modes else False,
    })
    if fit is not None:
        for response in responses:
            rows = fit.mpc[fit.mpc["response"] == response].sort_values("mode")
            table_modes[f"mpc_{response}"] = rows["mpc"].to_numpy(float)[keep]
        constants = fit.table()
        renumber = {int(k): i for i, k in enumerate(keep)}
        constants = constants[constants["mode"].isin(list(renumber))].copy()
        constants["mode"] = constants["mode"].map(renumber).astype(int)
        constants = constants.reset_index(drop=True)
        correlation = [
            {"response": r, "point": p, "frac": float(c), "nrmse": float(e)}
            for r, p, c, e in fit.correlation[["response", "point", "frac", "nrmse"]].itertuples(
                index=False)]
    else:
        constants = pd.DataFrame({"response": pd.Series(dtype=str), "point": pd.Series(dtype=str),
                                  "mode": pd.Series(dtype=int), "A_per_kg": pd.Series(dtype=float)})
        correlation = []
    used_points = sorted(set(frfs.points) | set(responses))
    model_points = {p: {"x_mm": float(points[p]["x_mm"]), "y_mm": float(points[p].get("y_mm", 0.0)),
                        "label": str(points[p].get("label", ""))} for p in used_points}
    quality = {"frf_correlation": correlation,
               "intervals": {"available": no_ci is None and bool(np.isfinite(
                   table_modes[["f_ci95_lo_hz", "zeta_ci95_lo"]].to_numpy(float)).any()),
                             **({"note": no_ci} if no_ci is not None else {})}}
    if selection is not None:
        quality["missing_mode_check"] = missing_mode_quality(selection)
    if table is not None:
        quality["hits"] = hits_mod.hit_counts(table)
        quality["hits"]["by_point"] = {
            str(p): {"used": int(g["accepted"].sum()), "rejected": int((~g["accepted"]).sum())}
            for p, g in table.groupby("point")}
        if table.attrs.get("notes"):
            quality["hits"]["notes"] = list(table.attrs["notes"])
    provenance = {
        "source": where, "sha256": sha, "band_hz": [float(band[0]), float(band[1])],
        "fit_band_hz": [float(fit_band[0]), float(fit_band[1])],
        "modes_outside_band_hz": [float(f) for i, f in enumerate(all_modes["f_hz"])
                                  if i not in set(keep.tolist())],
        "max_order": int(est.orders_[-1]), "requested_max_order": int(order),
        "orders": [int(o) for o in est.orders_],
        "method": "global RFP (orthonormal polynomials, Sanathanan-Koerner weights), "
                  "stabilization diagram, each selected pole refined on its own band "
                  "(pole-residue least squares), LSFD with residuals",
        "frf_kind": frfs.kind, "estimator": frfs.meta.get("estimator", "given"),
        "exp_window_tau_s": float(1.0 / frfs.decay_rate_1_s) if frfs.decay_rate_1_s > 0 else None,
        **({"force_window_end_s": float(frfs.meta["force_window_end_s"]),
            "record_s": float(table.attrs["record_s"]),
            "pretrigger_s": float(table.attrs["pretrigger_s"]),
            "trigger_n": float(table.attrs["trigger_n"])} if table is not None else {}),
        "ci95": INTERVAL_METHOD,
        "tool": "wristshock ident", "tool_version": TOOL_VERSION,
    }
    return ModalModel(racket=str(racket), points=model_points, responses=list(responses),
                      modes=table_modes, modal_constants=constants, provenance=provenance,
                      quality=quality)


def missing_mode_quality(selection) -> dict:
    """MODEL.json ``quality.missing_mode_check``: the unexplained peaks, the rescued modes.

    Parameters
    ----------
    selection : ident.missing.Selection
        The modes after :func:`ident.missing.second_look`, with their missing-mode check.

    Returns
    -------
    dict
        ``unexplained_peaks`` (per peak ``f_hz`` and ``nearest_mode_hz`` in Hz,
        ``zeta_trial``, ``noise_ratio``, ``contrast``), ``modes_rescued_by_residual_hz``,
        ``noise_from``, ``method`` and, when there is an unexplained peak, ``advice`` (the
        text of :func:`missing_mode_note`).
    """
    check = selection.check
    peaks = check.peaks.loc[~check.peaks["explained"]]
    out = {
        "unexplained_peaks": [
            {"f_hz": float(r.f_hz), "zeta_trial": float(r.zeta),
             "noise_ratio": float(r.noise_ratio), "contrast": float(r.contrast),
             "nearest_mode_hz": float(r.nearest_mode_hz)}
            for r in peaks.itertuples()],
        "modes_rescued_by_residual_hz": list(selection.rescued_hz),
        "noise_from": check.noise_source,
        "method": "chi-square gain of one more mode over the band (LSFD with the fit's poles, "
                  "noise-whitened); a peak strong against the noise, sharp against its "
                  "neighbourhood and away from every identified mode is unexplained",
    }
    if out["unexplained_peaks"]:
        out["advice"] = missing_mode_note([p["f_hz"] for p in out["unexplained_peaks"]])
    return out


def identify(source, *, band_hz=None, max_order=None, progress: bool = False,
             hit_settings: hits_mod.HitSettings | None = None) -> ModalModel:
    """Modal identification of a hammer test or of measured FRFs.

    Parameters
    ----------
    source : path or recordings.Recording
        A ``hammer_test`` MCAP recording, or a UFF file (``.uff``/``.unv``/``.uf``) of FRFs
        (dataset 58, func_type 4).
    band_hz : (float, float), optional
        The fitted band ``(lo, hi)`` in Hz; default 80 Hz to min(1200 Hz, 0.4 fs) for a
        recording; for a FRF file the band its id lines name (:func:`ident.uff.write_frfs`),
        else all its lines.
    max_order : int, optional
        Highest model order of the stabilization diagram (number of poles, default 60); capped
        with a warning when the band has too few lines.
    progress : bool, optional
        Show a progress bar on stderr (default False).
    hit_settings : ident.HitSettings, optional
        Hit detection, quality checks and the records' windows (default ``HitSettings()``;
        a recording only).

    Returns
    -------
    ModalModel
        Modes sorted by frequency (window-corrected damping, 95 % intervals, spread across
        orders, MPC), real modal constants in 1/kg of the receptance convention.
    """
    return identify_detailed(source, band_hz=band_hz, max_order=max_order,
                             progress=progress, hit_settings=hit_settings).model
