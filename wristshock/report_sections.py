"""The sections of the validation report, built from the results of the pipeline.

Each ``*_section`` function takes results (``RacketResult``, plain DataFrames and dicts) and
returns a list of report blocks (:mod:`wristshock.report`); :func:`build_report` puts them in
the order a lab reads them. The functions compute nothing that the numerical packages own:
what they compute is presentation (a table reshaped, a median over strokes, a comparison of
the three rackets stated in words), and the figures are drawn here or by the ``plot``
modules of ``ident`` and ``predict``.

All matplotlib use is in this module and in the plot modules (never in numerical code); the
figures are ``matplotlib.figure.Figure`` objects made without pyplot, so nothing global is
touched and no window is opened.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wristshock import __version__
from wristshock.report import Code, Figure, Heading, Paragraph, Report, Table

# The paper's Tables 2 and 3 (Kawazoe), for reading the identified modes beside them.
PAPER_MODES = {
    "IS-10": {"f_hz": [205.0, 400.0, 493.0, 532.0], "zeta": [0.014, 0.012, 0.003, 0.013]},
    "TSL": {"f_hz": [200.0, 474.0, 557.0, 581.0], "zeta": [0.011, 0.011, 0.005, 0.004]},
    "EOS120A": {"f_hz": [137.0, 322.0, 391.0, 605.0], "zeta": [0.008, 0.013, 0.006, 0.002]},
}
PAPER_CONCLUSION = (
    "The paper concludes that the racket with active piezoelectric fibres (IS-10) gives a "
    "higher coefficient of restitution and more rebound power over the whole string face, but "
    "is not more effective against the shock vibrations at the handle and the wrist than the "
    "conventional passive rackets (TSL, EOS120A)."
)
RACKET_COLOURS = {"IS-10": "#0969da", "TSL": "#cf222e", "EOS120A": "#1a7f37"}
METHOD_STYLES = {"kawazoe": "-", "convolution": "--"}
TIE_TOLERANCE = 0.05  # two rackets within 5 % on a comfort figure are called on a par
WAVEFORM_WINDOW_S = 0.030  # the measured-against-predicted figures show the first 30 ms


# ------------------------------------------------------------------------------ results
@dataclass(frozen=True)
class StrokeWaves:
    """Measured and predicted waveforms of one stroke, for the Figure-3 analogue.

    ``predicted`` maps a label (``"kawazoe, fitted"``, ``"convolution, default"`` ...) to a pair
    ``(t_s, grip_m_s2, wrist_m_s2)`` of arrays; measured arrays share ``t_s``. Times are from
    the (refined) impact.
    """

    label: str
    t_s: np.ndarray
    grip_m_s2: np.ndarray
    wrist_m_s2: np.ndarray
    predicted: dict
    speed_m_s: float = math.nan
    x_mm: float = math.nan
    y_mm: float = 0.0


@dataclass(frozen=True)
class Profile:
    """Predicted wrist peak-to-peak along the face's long axis (y = 0), the Figure-5 analogue:
    ``pp[label]`` one value per impact location of ``x_mm``, label e.g. ``"kawazoe, fitted"``
    (the predictor with the fitted knobs and, with a fit, the wrist's transmission phase);
    ``gains[label]`` the fitted wrist gain (the scale between the predictor's wrist and the
    measured wrist sensor; 1 when not fitted)."""

    speed_m_s: float
    x_mm: np.ndarray
    pp: dict
    gains: dict = field(default_factory=dict)


@dataclass(frozen=True)
class RacketResult:
    """Everything the report shows about one racket (a hammer test and a stroke session).

    ``hits``: one row a hammer hit, with ``point``, ``t_s``, ``peak_force_n`` and
    ``drop_reason`` (empty or None when accepted). ``strokes``: one row a stroke with
    ``stroke``, ``t_s``, ``x_mm``, ``y_mm``, ``speed_m_s``, ``drop_reason`` and the measured
    ``grip_pp_m_s2``, ``wrist_pp_m_s2`` where known. ``fit``: the FIT.json content (of the primary method);
    ``fits``: method -> FIT.json content of each method fitted.
    ``metrics``: one row a stroke and a predictor variant (``method``, ``multipliers``), with
    columns such as ``nrmse_grip``, ``nrmse_wrist``, ``corr_wrist``, ``pp_err_wrist``,
    ``t_peak_err_wrist_s``. ``sweep``: the SWEEP.csv table. ``sweet_spots``: a DataFrame one
    row a sweet spot (``kind``, ``x_mm``, ``y_mm``). ``ident_figures``: the identification's
    diagnostic figures (stabilization diagram, FRF fits, mode shapes), already rendered.
    ``sections``: the per-racket sections already rendered (:func:`racket_sections`, done in
    the worker process that analysed the racket, so that figures render in parallel); empty
    means "render them when the report is built". ``racket_spec`` (``predict.Racket``),
    ``spots`` (``predict.SweetSpots``) and ``knobs`` (``method`` and the predictor's fitted
    knobs) feed the figures that ``predict.plot`` draws. ``fit_profiles``: method -> the
    fit's cost profile (``total_multiplier``, ``grip_cost``, ``wrist_cost``).
    ``hand_held_model``: the model with the fit's frequency scale (None: ``model``).
    ``recordings``: one dict a recording (``recording``, ``file``, ``kind``, ``fs_hz``, ...).
    """

    racket: str
    model: Any
    hammer_path: Path | None = None
    strokes_path: Path | None = None
    hits: pd.DataFrame | None = None
    strokes: pd.DataFrame | None = None
    fit: dict | None = None
    fits: dict = field(default_factory=dict)
    metrics: pd.DataFrame | None = None
    waveforms: tuple = ()
    profile: Profile | None = None
    sweep: pd.DataFrame | None = None
    sweet_spots: pd.DataFrame | None = None
    face_centre_mm: float | None = None
    ident_figures: tuple = ()
    notes: tuple = ()
    timings_s: dict = field(default_factory=dict)
    sections: dict = field(default_factory=dict)
    racket_spec: Any = None
    spots: Any = None
    knobs: dict = field(default_factory=dict)
    fit_profiles: dict = field(default_factory=dict)
    hand_held_model: Any = None
    recordings: tuple = ()


# ------------------------------------------------------------------------------ helpers
def _new_figure(width_in: float = 7.5, height_in: float = 3.6, **subplots: Any):
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(width_in, height_in), layout="constrained")
    axes = fig.subplots(**subplots) if subplots else fig.subplots()
    return fig, axes


def _is_rejected(reason: Any) -> bool:
    return reason is not None and not (isinstance(reason, float) and math.isnan(reason)) and str(reason) != ""


def _reason_counts(frame: pd.DataFrame | None, column: str = "drop_reason") -> dict:
    if frame is None or column not in frame.columns:
        return {}
    reasons = [str(r) for r in frame[column] if _is_rejected(r)]
    return dict(pd.Series(reasons, dtype=object).value_counts()) if reasons else {}


def _fmt(value: Any, digits: int = 3) -> str:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(value):
        return "n/a"
    text = f"{value:.{digits}g}"
    return f"{value:.0f}" if "e+" in text and abs(value) < 1e7 else text


def _ci_text(entry: Any) -> str:
    """``{"value": v, "ci95": [lo, hi]}`` as ``v [lo, hi]``."""
    if not isinstance(entry, dict):
        return _fmt(entry)
    ci = entry.get("ci95") or [math.nan, math.nan]
    return f"{_fmt(entry.get('value'))} [{_fmt(ci[0])}, {_fmt(ci[1])}]"


def _figure(fig: Any, caption: str) -> Figure:
    return Figure.from_matplotlib(fig, caption, dpi=90)


# ------------------------------------------------------------------------------ sections
def summary_section(results: Sequence[RacketResult]) -> list:
    """One table: per racket what went in and the headline numbers."""
    rows = []
    for r in results:
        hits = (f"{len(r.hits)} ({sum(_reason_counts(r.hits).values())})"
                if r.hits is not None else "n/a")
        strokes = (f"{len(r.strokes)} ({sum(_reason_counts(r.strokes).values())})"
                   if r.strokes is not None else "n/a")
        fit = r.fit or {}
        rows.append({
            "racket": r.racket,
            "hits (rejected)": hits,
            "modes": r.model.n_modes,
            "f1_hz": float(r.model.f_hz[0]) if r.model.n_modes else math.nan,
            "zeta1": float(r.model.zeta[0]) if r.model.n_modes else math.nan,
            "strokes (rejected)": strokes,
            "hand multiplier [95 % CI]": _ci_text(fit.get("hand_held_multiplier", math.nan)),
            "wrist multiplier [95 % CI]": _ci_text(fit.get("wrist_multiplier", math.nan)),
        })
    blocks = [
        Heading("Summary"),
        Paragraph(
            "Each racket was hammer-tested (roving hammer, accelerometer at the grip point G) "
            "and hit by a player with accelerometers at the grip and the wrist. The modal model "
            "identified from the hammer test, with the arm as an equivalent mass at the grip, "
            "predicts each stroke; the hand-held and wrist damping multipliers are fitted to "
            "the measured strokes."
        ),
        Table(pd.DataFrame(rows), caption="The rackets of this report.", significant=4),
    ]
    infos = [info for r in results for info in r.recordings]
    if infos and all(info.get("synthetic") for info in infos):
        blocks.append(Paragraph(
            "Every input recording is synthetic (it says so in its session metadata): the "
            "virtual lab's stand-in for a real racket and player. What this report concludes "
            "holds for those data, not for the real rackets.", "note"))
    return blocks


def recordings_section(results: Sequence[RacketResult]) -> list:
    """The recordings, the hammer hits and the strokes, with the rejected ones and why."""
    blocks: list = [Heading("Recordings, hits and strokes")]
    for r in results:
        blocks.append(Heading(f"{r.racket}: recordings", level=3))
        if r.recordings:
            blocks.append(Table(pd.DataFrame(list(r.recordings)), caption=(
                "Input recordings (checksums under Provenance).")))
        else:
            files = [(label, p) for label, p in (("hammer test", r.hammer_path),
                                                 ("strokes", r.strokes_path)) if p]
            if files:
                blocks.append(Table(pd.DataFrame(
                    [{"recording": label, "file": Path(p).name} for label, p in files]),
                    caption="Input recordings (checksums under Provenance)."))
        if r.hits is not None:
            counts = _reason_counts(r.hits)
            n_bad = sum(counts.values())
            reason_text = ", ".join(f"{n} {k}" for k, n in counts.items()) or "none"
            blocks.append(Paragraph(
                f"Hammer test: {len(r.hits)} hits found, {len(r.hits) - n_bad} used, "
                f"{n_bad} rejected ({reason_text})."))
            rejected = r.hits[[_is_rejected(x) for x in r.hits.get("drop_reason", [None] * len(r.hits))]]
            if len(rejected):
                blocks.append(Table(rejected.reset_index(drop=True),
                                    caption=f"{r.racket}: the rejected hammer hits and why."))
            per_point = _hits_per_point(r.hits)
            if per_point is not None and per_point.shape[1] > 1:
                blocks.append(Table(per_point, caption=(
                    f"{r.racket}: the points with a rejected hit, hits used and rejected (every "
                    "other point kept all its hits).")))
        if r.strokes is not None:
            counts = _reason_counts(r.strokes)
            n_bad = sum(counts.values())
            reason_text = ", ".join(f"{n} {k}" for k, n in counts.items()) or "none"
            blocks.append(Paragraph(
                f"Strokes: {len(r.strokes)} annotated, {len(r.strokes) - n_bad} used, "
                f"{n_bad} rejected ({reason_text})."))
            rejected = r.strokes[[_is_rejected(x) for x in r.strokes.get("drop_reason", [None] * len(r.strokes))]]
            rejected = rejected.drop(columns=[c for c in ("t_impact_s", "shift_s", "wrist_pp_pred_m_s2")
                                              if c in rejected.columns])
            if len(rejected):
                blocks.append(Table(rejected.reset_index(drop=True),
                                    caption=f"{r.racket}: the rejected strokes and why."))
    return blocks


def _hits_per_point(hits: pd.DataFrame) -> pd.DataFrame | None:
    if "point" not in hits.columns:
        return None
    rejected = [_is_rejected(x) for x in hits.get("drop_reason", [None] * len(hits))]
    frame = pd.DataFrame({"point": hits["point"].astype(str), "rejected": rejected})
    table = frame.groupby("point")["rejected"].agg(used=lambda s: int((~s).sum()), rejected="sum")
    table["rejected"] = table["rejected"].astype(int)
    table = table[table["rejected"] > 0].reset_index()
    # Wide is easier to read for 20+ points: one row used, one row rejected.
    return table.set_index("point").T.reset_index().rename(columns={"index": ""})


def modal_section(r: RacketResult) -> list:
    """The modal table with intervals beside the paper's values, and the diagnostic figures."""
    blocks: list = [Heading(f"{r.racket}: modal parameters", level=3)]
    modes = r.model.modes.copy()
    modes.insert(0, "mode", range(1, len(modes) + 1))
    paper = PAPER_MODES.get(r.racket)
    if paper and len(modes):
        modes["paper_f_hz"], modes["paper_zeta"] = _match_paper(modes["f_hz"].to_numpy(float), paper)
    blocks.append(Table(modes, caption=(
        f"{r.racket}: identified modes (free-free, elastic cords), 95 % intervals where the "
        "identification gives them; beside them the paper's mode of Tables 2 and 3 nearest in "
        "frequency (within 10 %; matched by frequency, not by shape)."), significant=4))
    provenance = getattr(r.model, "provenance", {}) or {}
    keys = {k: provenance[k] for k in ("band_hz", "max_order", "model_order", "source", "sha256") if k in provenance}
    if keys:
        blocks.append(Code("\n".join(f"{k}: {v}" for k, v in keys.items()),
                           caption=f"{r.racket}: identification settings."))
    blocks.extend(r.ident_figures)
    if not r.ident_figures and r.model.n_modes:
        from ident import plot as ident_plot

        blocks.append(_figure(ident_plot.plot_mode_shapes(r.model), (
            f"{r.racket}: mass-normalised mode shapes along the centreline, phi = A_Gj / sqrt(A_GG).")))
    return blocks


def _match_paper(f_hz: np.ndarray, paper: dict, rtol: float = 0.10) -> tuple[list, list]:
    f_paper = np.asarray(paper["f_hz"], float)
    out_f, out_z = [], []
    for f in f_hz:
        k = int(np.argmin(np.abs(f_paper - f)))
        close = abs(f_paper[k] - f) <= rtol * f
        out_f.append(float(f_paper[k]) if close else math.nan)
        out_z.append(float(paper["zeta"][k]) if close else math.nan)
    return out_f, out_z


def ident_figures(ident_result: Any) -> list:
    """The identification's diagnostic figures, drawn by ``ident.plot``: the stabilization
    diagram, FRF fits (the driving point, the point nearest the tip, one across the face),
    the mode shapes and their auto-MAC.

    ``ident_result`` is ``ident.identify.IdentResult``.
    """
    from ident import plot as ident_plot

    model = ident_result.model
    racket = model.racket
    figures = [_figure(ident_plot.plot_stabilization(ident_result), (
        f"{racket}: stabilization diagram of the global RFP fit, the poles of each model order "
        "classified against the previous order, the selected modes as vertical lines."))]
    for response, point in _frfs_to_show(ident_result):
        figures.append(_figure(ident_plot.plot_frf(ident_result, response, point), (
            f"{racket}: FRF {response}/{point}, measured (H1) against the identified model, "
            "with the coherence (right axis).")))
    if model.n_modes:
        figures.append(_figure(ident_plot.plot_mode_shapes(model), (
            f"{racket}: mass-normalised mode shapes along the centreline, phi = A_Gj / sqrt(A_GG).")))
        figures.append(_figure(ident_plot.plot_mac(model), (
            f"{racket}: auto-MAC of the identified mode shapes (row G); small off-diagonal "
            "values say the modes are distinct.")))
    return figures


def _frfs_to_show(ident_result: Any) -> list:
    frfs = ident_result.frfs
    points = ident_result.model.points
    pairs = list(dict.fromkeys(zip(frfs.responses, frfs.points)))
    chosen = [pair for pair in pairs if pair[0] == pair[1]][:1]
    others = [pair for pair in pairs if pair not in chosen and pair[1] in points]
    if others:
        chosen.append(max(others, key=lambda pq: float(points[pq[1]]["x_mm"])))
        off_axis = [pq for pq in others if abs(float(points[pq[1]].get("y_mm", 0.0))) > 1.0]
        if off_axis:
            chosen.append(max(off_axis, key=lambda pq: abs(float(points[pq[1]]["y_mm"]))))
    return list(dict.fromkeys(chosen))


def fit_section(r: RacketResult) -> list:
    """The multiplier fit: values with intervals per method, the implied hand-held damping,
    default against fitted NRMSE."""
    blocks: list = [Heading(f"{r.racket}: damping multipliers", level=3)]
    fits = r.fits or ({str((r.fit or {}).get("method", "")): r.fit} if r.fit else {})
    if not fits:
        return blocks + [Paragraph("No stroke session: no multipliers fitted.", "note")]
    rows = []
    for method, fit in fits.items():
        defaults = fit.get("default", {})
        for key in ("hand_held_multiplier", "wrist_multiplier", "arm_mass_kg", "wrist_gain",
                    "wrist_phase_deg", "frequency_scale"):
            entry = fit.get(key)
            if entry is None:
                continue
            ci = (entry.get("ci95") if isinstance(entry, dict) else None) or [math.nan, math.nan]
            fitted = entry.get("fitted", True) if isinstance(entry, dict) else True
            rows.append({"method": method, "parameter": key,
                         "value": entry.get("value") if isinstance(entry, dict) else entry,
                         "ci95_lo": ci[0] if ci[0] is not None else math.nan,
                         "ci95_hi": ci[1] if ci[1] is not None else math.nan,
                         "fitted": "yes" if fitted else "held",
                         "default": defaults.get(key, math.nan)})
        nrmse = fit.get("nrmse", {})
        strokes = fit.get("strokes", {})
        if nrmse:
            blocks.append(Paragraph(
                f"{method}: {strokes.get('n_used', '?')} strokes used of "
                f"{strokes.get('n_annotated', '?')}; mean NRMSE grip "
                f"{_fmt(nrmse.get('fitted', {}).get('grip'))} fitted against "
                f"{_fmt(nrmse.get('default', {}).get('grip'))} with the defaults, wrist "
                f"{_fmt(nrmse.get('fitted', {}).get('wrist'))} against "
                f"{_fmt(nrmse.get('default', {}).get('wrist'))}."))
    primary = r.fit or next(iter(fits.values()))
    blocks.append(Table(pd.DataFrame(rows), caption=(
        f"{r.racket}: fitted multipliers with 95 % intervals "
        f"({primary.get('ci95_method') or 'as reported by the fit'}); 'held' marks a knob kept "
        "at its value. zeta' = hand_held_multiplier x zeta at the grip, zeta'' = "
        "wrist_multiplier x zeta' at the wrist; the wrist prediction is wrist_gain x "
        "(cos(phi) y + sin(phi) H[y]), phi = wrist_phase_deg, H[y] the quadrature of the "
        "predicted wrist y in the fit's first-mode band."), significant=4))
    zeta_hh = _hand_held_zeta(r)
    if zeta_hh is not None:
        blocks.append(Table(zeta_hh, caption=(
            f"{r.racket}: the hand-held damping ratio the fit ({primary.get('method', '')}) implies, "
            "zeta' = alpha_hh zeta, with the interval of the multiplier."), significant=3))
    if r.fit_profiles:
        blocks.append(fit_profile_figure(r, fits))
    if r.metrics is not None and len(r.metrics):
        fig = nrmse_figure(r)
        if fig is not None:
            blocks.append(fig)
    return blocks


def fit_profile_figure(r: RacketResult, fits: dict) -> Figure:
    """The fit's cost against the damping multiplier (grip: alpha_hh; wrist: alpha_hh alpha_w)."""
    fig, axes = _new_figure(7.5, 3.0, ncols=2, sharex=True)
    for i, (method, profile) in enumerate(r.fit_profiles.items()):
        fit = fits.get(method, {})
        hand = (fit.get("hand_held_multiplier") or {}).get("value")
        wrist = (fit.get("wrist_multiplier") or {}).get("value")
        for ax, column, best in ((axes[0], "grip_cost", hand),
                                 (axes[1], "wrist_cost", hand * wrist if hand and wrist else None)):
            ax.loglog(profile["total_multiplier"], profile[column], color=f"C{i}", label=method)
            if best:
                ax.axvline(best, color=f"C{i}", lw=0.8, ls=":")
    axes[0].set_title("grip", fontsize=9)
    axes[1].set_title("wrist", fontsize=9)
    axes[0].set_ylabel("sum of squared NRMSE")
    for ax in axes:
        ax.set_xlabel("damping multiplier")
    axes[0].legend(fontsize=8)
    return _figure(fig, (
        f"{r.racket}: the fit's cost over the strokes against the damping multiplier (grip: "
        "zeta'/zeta; wrist: zeta''/zeta), dotted: the fitted values."))


def _hand_held_zeta(r: RacketResult) -> pd.DataFrame | None:
    entry = (r.fit or {}).get("hand_held_multiplier")
    if not isinstance(entry, dict) or r.model.n_modes == 0:
        return None
    ci = entry.get("ci95") or [math.nan, math.nan]
    zeta = r.model.zeta
    return pd.DataFrame({
        "mode": np.arange(1, len(zeta) + 1), "f_hz": r.model.f_hz, "zeta_free": zeta,
        "zeta_hand_held": zeta * float(entry["value"]),
        "ci95_lo": zeta * float(ci[0] if ci[0] is not None else math.nan),
        "ci95_hi": zeta * float(ci[1] if ci[1] is not None else math.nan),
    })


def _variant_label(row: pd.Series) -> str:
    parts = [str(row[c]) for c in ("method", "multipliers") if c in row and pd.notna(row[c])]
    return ", ".join(parts) or "prediction"


def nrmse_figure(r: RacketResult) -> Figure | None:
    m = r.metrics
    column = "nrmse_wrist" if "nrmse_wrist" in m.columns else None
    if column is None:
        return None
    labels = m.apply(_variant_label, axis=1)
    groups = {label: m.loc[labels == label, column].to_numpy(float) for label in dict.fromkeys(labels)}
    fig, ax = _new_figure(7.0, 3.0)
    import matplotlib

    # `vert` is deprecated from matplotlib 3.11; `orientation` exists from 3.10.
    new_api = tuple(int(p) for p in matplotlib.__version__.split(".")[:2]) >= (3, 10)
    ax.boxplot(list(groups.values()), **({"orientation": "horizontal"} if new_api else {"vert": False}))
    ax.set_yticks(range(1, len(groups) + 1), list(groups.keys()), fontsize=8)
    ax.set_xlabel("wrist NRMSE per stroke")
    return _figure(fig, f"{r.racket}: wrist NRMSE per stroke, each predictor variant.")


def waveform_section(r: RacketResult) -> list:
    """Measured against predicted grip and wrist waveforms for chosen strokes (Figure 3)."""
    blocks: list = [Heading(f"{r.racket}: measured and predicted strokes", level=3)]
    if not r.waveforms:
        return blocks + [Paragraph("No strokes to show.", "note")]
    for w in r.waveforms:
        fig, axes = _new_figure(7.5, 4.6, nrows=2, sharex=True)
        axes[1].set_xlim(w.t_s[0] * 1e3, min(w.t_s[-1], WAVEFORM_WINDOW_S) * 1e3)
        for ax, measured, name, index in ((axes[0], w.grip_m_s2, "grip", 1), (axes[1], w.wrist_m_s2, "wrist", 2)):
            ax.plot(w.t_s * 1e3, measured, color="k", lw=1.3, label="measured")
            span = [np.nanmax(np.abs(measured))]
            for i, (label, waves) in enumerate(w.predicted.items()):
                t_pred, pred = waves[0], waves[index]
                style = "--" if "convolution" in label else "-"
                ax.plot(np.asarray(t_pred) * 1e3, pred, style, lw=1.0, color=f"C{i}", label=label)
                if "fitted" in label:
                    span.append(np.nanmax(np.abs(pred)))
            # The axis follows the measured signal and the fitted predictions; a default
            # prediction far off leaves it (its error is in the metrics table).
            limit = 1.25 * float(np.nanmax(span))
            if np.isfinite(limit) and limit > 0:
                ax.set_ylim(-limit, limit)
            ax.set_ylabel(f"{name} (m/s^2)")
            ax.axhline(0, color="0.7", lw=0.6)
        axes[0].legend(fontsize=7, ncol=2)
        axes[1].set_xlabel("time from impact (ms)")
        blocks.append(_figure(fig, (
            f"{r.racket}, {w.label}: {_fmt(w.speed_m_s)} m/s at x = {_fmt(w.x_mm, 4)} mm, "
            f"y = {_fmt(w.y_mm)} mm. Measured (black) against predicted grip and wrist "
            "acceleration (first 30 ms; the metrics use the whole window), the analogue of the "
            "paper's Figure 3. The vertical axes follow the measured signal and the fitted "
            "predictions; a default prediction far off runs out of them.")))
    return blocks


def metrics_section(results: Sequence[RacketResult]) -> list:
    """The comparison metrics aggregated per racket and predictor variant."""
    blocks: list = [Heading("Prediction against measurement: metrics")]
    frames = [r.metrics.assign(racket=r.racket) for r in results if r.metrics is not None and len(r.metrics)]
    if not frames:
        return blocks + [Paragraph("No per-stroke metrics.", "note")]
    allm = pd.concat(frames, ignore_index=True)
    keys = ["racket"] + [c for c in ("method", "multipliers") if c in allm.columns]
    numeric = [c for c in allm.columns if c not in keys and c != "stroke"
               and pd.api.types.is_numeric_dtype(allm[c])]
    agg = allm.groupby(keys, sort=False)[numeric].median().reset_index()
    agg.insert(len(keys), "strokes", allm.groupby(keys, sort=False).size().to_numpy())
    blocks.append(Paragraph(
        "Per stroke: NRMSE = RMS(predicted - measured) / RMS(measured) over the shock window; "
        "corr = Pearson correlation; pp_err = (predicted - measured) / measured peak-to-peak; "
        "t_peak_err = timing error of the first peak. The table shows medians over the used "
        "strokes of each racket."))
    blocks.append(Table(agg, caption="Median metrics per racket and predictor variant.", significant=3))
    blocks.extend(Paragraph(text, "verdict") for text in metrics_statements(results))
    face = _metrics_over_face(allm, results)
    if face is not None:
        blocks.append(face)
    return blocks


def _primary_fitted(r: RacketResult) -> pd.DataFrame:
    """The per-stroke metrics of the primary method (the one written to fit.json), fitted."""
    m = r.metrics
    method = r.knobs.get("method") or (m["method"].iloc[0] if "method" in m else None)
    if "method" in m.columns and method is not None:
        m = m[m["method"] == method]
    if "multipliers" in m.columns:
        m = m[m["multipliers"] == "fitted"] if (m["multipliers"] == "fitted").any() else m
    return m


def _metrics_over_face(allm: pd.DataFrame, results: Sequence[RacketResult]) -> Figure | None:
    usable = [r for r in results if r.metrics is not None and len(r.metrics) and r.strokes is not None
              and "stroke" in r.strokes.columns]
    signals = [s for s in ("grip", "wrist") if f"nrmse_{s}" in allm.columns]
    if not usable or not signals or "stroke" not in allm.columns:
        return None
    fig, axes = _new_figure(7.5, 2.7 * len(signals) + 0.4, nrows=len(signals), ncols=len(usable),
                            sharex=True, sharey=True, squeeze=False)
    for col, r in enumerate(usable):
        joined = _primary_fitted(r).merge(r.strokes[["stroke", "x_mm", "y_mm"]], on="stroke", how="inner")
        for row, signal in enumerate(signals):
            ax = axes[row][col]
            sc = ax.scatter(joined["y_mm"], joined["x_mm"] - (r.face_centre_mm or 0.0),
                            c=joined[f"nrmse_{signal}"], cmap="viridis", s=18, vmin=0, vmax=1)
            ax.set_title(f"{r.racket}, {signal}", fontsize=9)
            if row == len(signals) - 1:
                ax.set_xlabel("y (mm)")
        axes[0][0].set_ylabel("x from face centre (mm)")
    fig.colorbar(sc, ax=axes.ravel().tolist(), label="NRMSE (1 = no better than zero)")
    return _figure(fig, (
        "NRMSE of the grip and the wrist per stroke over the face, the method written to "
        "fit.json with its fitted multipliers."))


def metrics_statements(results: Sequence[RacketResult]) -> list[str]:
    """What the metrics say, in words, per racket (the fitted primary method)."""
    out = []
    for r in results:
        if r.metrics is None or not len(r.metrics):
            continue
        m = _primary_fitted(r)
        parts = []
        for signal in ("grip", "wrist"):
            if f"nrmse_{signal}" not in m or f"corr_{signal}" not in m:
                continue
            nrmse = float(np.nanmedian(m[f"nrmse_{signal}"]))
            corr = float(np.nanmedian(m[f"corr_{signal}"]))
            verdict = ("follows the measurement" if corr >= 0.8 else
                       "follows it roughly" if corr >= 0.5 else "does not follow the measurement")
            parts.append(f"{signal}: median NRMSE {_fmt(nrmse)}, correlation {_fmt(corr)}, the "
                         f"predicted waveform {verdict}")
        if parts:
            method = r.knobs.get("method", "")
            out.append(f"{r.racket} ({method}, fitted): " + "; ".join(parts) + ".")
    return out


def figure45_section(r: RacketResult) -> list:
    """Figures 4 and 5 analogues: wrist waveforms along the face (``predict.plot.figure4``),
    and the peak-to-peak against x with the measured strokes' peak-to-peak drawn on it."""
    blocks: list = [Heading(f"{r.racket}: wrist shock along the face", level=3)]
    p = r.profile
    if r.racket_spec is not None:
        from predict import plot as predict_plot

        knobs = {k: v for k, v in r.knobs.items() if k != "wrist_gain"}
        speed = p.speed_m_s if p is not None else 30.0
        model = r.hand_held_model if r.hand_held_model is not None else r.model
        blocks.append(_figure(predict_plot.figure4(r.racket_spec, model, speed_m_s=speed, **knobs), (
            f"{r.racket}: predicted wrist acceleration for impacts along the long axis at "
            f"{speed:g} m/s ({knobs.get('method', 'kawazoe')} method, fitted multipliers, no "
            "wrist gain), the analogue of the paper's Figure 4.")))
    if p is None:
        return blocks + [Paragraph("No profile computed.", "note")]
    fig, ax = _new_figure(7.5, 4.0)
    for i, (label, pp) in enumerate(p.pp.items()):
        style = METHOD_STYLES.get(label.split(",")[0], "-")
        ax.plot(p.x_mm, pp, style, color=f"C{i}", label=f"predicted, {label}, {p.speed_m_s:g} m/s")
        gain = p.gains.get(label, 1.0)
        if gain != 1.0:
            ax.plot(p.x_mm, gain * np.asarray(pp), ":", color=f"C{i}", lw=1.0,
                    label=f"x fitted wrist gain {_fmt(gain)}")
    s = r.strokes
    if s is not None and {"x_mm", "wrist_pp_m_s2"} <= set(s.columns):
        used = s[[not _is_rejected(x) for x in s.get("drop_reason", [None] * len(s))]]
        near_axis = used[np.abs(used.get("y_mm", 0.0)) <= 30.0]
        if len(near_axis):
            speeds = near_axis["speed_m_s"].to_numpy(float) if "speed_m_s" in near_axis else None
            sc = ax.scatter(near_axis["x_mm"], near_axis["wrist_pp_m_s2"], c=speeds, cmap="plasma",
                            s=22, edgecolor="k", linewidth=0.4, zorder=3,
                            label="measured strokes, |y| <= 30 mm")
            if speeds is not None:
                fig.colorbar(sc, ax=ax, label="measured speed (m/s)")
            if "wrist_pp_pred_m_s2" in near_axis.columns:
                ax.scatter(near_axis["x_mm"], near_axis["wrist_pp_pred_m_s2"], facecolor="none",
                           edgecolor="0.3", s=22, zorder=2, label="predicted for those strokes (fitted)")
    if r.face_centre_mm:
        ax.axvline(r.face_centre_mm, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("impact location x from the butt (mm)")
    ax.set_ylabel("wrist peak-to-peak (m/s^2)")
    ax.set_yscale("log")
    ax.legend(fontsize=7)
    blocks.append(_figure(fig, (
        f"{r.racket}: wrist peak-to-peak against impact location, predicted along the long "
        f"axis at {p.speed_m_s:g} m/s with each method's fitted multipliers (the analogue of the "
        "paper's Figure 5; with a fit, the wrist's fitted transmission phase is applied to its "
        "first-mode band; dotted: times the fitted wrist gain), with the measured strokes near "
        "the axis drawn on it (colour: their speed, which differs from the curve's; hollow: the "
        "prediction with gain for each of those strokes at its own speed and place). Log scale; "
        "the vertical dotted line is the face centre.")))
    return blocks


def face_section(r: RacketResult) -> list:
    """The face maps of the sweep (``predict.plot.face_map``) with the sweet spots and the
    measured strokes' locations."""
    blocks: list = [Heading(f"{r.racket}: face map and sweet spots", level=3)]
    sw = r.sweep
    if sw is None or sw.empty or r.racket_spec is None:
        return blocks + [Paragraph("No sweep.", "note")]
    from predict import plot as predict_plot

    speed = sw["speed_m_s"].iloc[0] if "speed_m_s" in sw.columns else math.nan
    for column, words in (("wrist_pp_m_s2", "wrist peak-to-peak"), ("cor", "coefficient of restitution")):
        if column not in sw:
            continue
        # The sweet spots (and predict.plot's "within 20 % of the best feel" region) belong on
        # the wrist map; the COR map marks only its own best point.
        spots = r.spots if column == "wrist_pp_m_s2" else None
        fig = predict_plot.face_map(r.racket_spec, sw, spots, column=column)
        ax = fig.axes[0]
        if spots is None and r.spots is not None:
            ax.plot(r.spots.max_cor_y_mm, r.spots.max_cor_x_mm, "mo", ms=8, mec="k", label="largest COR")
        if r.strokes is not None and {"x_mm", "y_mm"} <= set(r.strokes.columns):
            ax.plot(r.strokes["y_mm"], r.strokes["x_mm"], "o", mfc="k", mec="w", mew=0.4,
                    ms=3.5, alpha=0.9, label="measured strokes")
        blocks.append(_figure(fig, (
            f"{r.racket}: {words} over the face swept at {_fmt(speed)} m/s with the fitted "
            "multipliers; the sweet spots marked; black dots: where the measured strokes hit.")))
    if r.sweet_spots is not None and len(r.sweet_spots):
        blocks.append(Table(r.sweet_spots.reset_index(drop=True), caption=f"{r.racket}: sweet spots.",
                            significant=4))
    return blocks


def _centreline(sweep: pd.DataFrame, centre_mm: float, quantity: str, dx_mm: np.ndarray) -> np.ndarray:
    line = sweep[np.isclose(sweep["y_mm"], 0.0)] if "y_mm" in sweep else sweep
    line = line.sort_values("x_mm")
    if len(line) < 2 or quantity not in line:
        return np.full(dx_mm.shape, math.nan)
    x = line["x_mm"].to_numpy(float) - centre_mm
    return np.interp(dx_mm, x, line[quantity].to_numpy(float), left=math.nan, right=math.nan)


def comparison_table(results: Sequence[RacketResult]) -> pd.DataFrame:
    """One row a racket: the figures that the paper's conclusion is about."""
    rows = []
    for r in results:
        row: dict = {"racket": r.racket,
                     "f1_hz": float(r.model.f_hz[0]) if r.model.n_modes else math.nan,
                     "zeta1": float(r.model.zeta[0]) if r.model.n_modes else math.nan}
        entry = (r.fit or {}).get("hand_held_multiplier")
        row["alpha_hh"] = float(entry["value"]) if isinstance(entry, dict) else math.nan
        sw = r.sweep
        if sw is not None and not sw.empty:
            for q, name in (("cor", "cor"), ("rebound_power", "rebound_power"),
                            ("wrist_pp_m_s2", "wrist_pp_m_s2")):
                if q in sw:
                    row[f"{name}_face_mean"] = float(sw[q].mean())
                    if r.face_centre_mm is not None:
                        row[f"{name}_centre"] = float(_centreline(sw, r.face_centre_mm, q, np.array([0.0]))[0])
        s = r.strokes
        if s is not None and {"wrist_pp_m_s2", "speed_m_s"} <= set(s.columns):
            used = s[[not _is_rejected(x) for x in s.get("drop_reason", [None] * len(s))]]
            if len(used):
                row["measured_wrist_pp_per_speed"] = float(np.median(
                    used["wrist_pp_m_s2"].to_numpy(float) / used["speed_m_s"].to_numpy(float)))
                if "grip_pp_m_s2" in used:
                    row["measured_grip_pp_per_speed"] = float(np.median(
                        used["grip_pp_m_s2"].to_numpy(float) / used["speed_m_s"].to_numpy(float)))
        rows.append(row)
    return pd.DataFrame(rows)


def rackets_section(results: Sequence[RacketResult]) -> list:
    """The three rackets compared, and the paper's conclusion about IS-10 tested on these data."""
    blocks: list = [Heading("The rackets compared")]
    table = comparison_table(results)
    blocks.append(Table(table, caption=(
        "Per racket: first mode, fitted hand-held multiplier, COR, rebound power and predicted "
        "wrist peak-to-peak over the swept face (mean) and at the face centre (each racket with "
        "its own fitted multipliers, no wrist gain), and the measured wrist and grip "
        "peak-to-peak per unit impact speed (median over the used strokes, (m/s^2)/(m/s))."),
        significant=4))
    common = _common_centreline(results)
    if common is not None:
        blocks.append(common)
    blocks.append(Paragraph(PAPER_CONCLUSION, "note"))
    blocks.extend(Paragraph(text, "verdict") for text in conclusion_statements(results, table))
    return blocks


def _common_centreline(results: Sequence[RacketResult]) -> Figure | None:
    usable = [r for r in results if r.sweep is not None and not r.sweep.empty and r.face_centre_mm is not None]
    if len(usable) < 2:
        return None
    quantities = [q for q in ("cor", "rebound_power", "wrist_pp_m_s2") if all(q in r.sweep for r in usable)]
    if not quantities:
        return None
    fig, axes = _new_figure(3.0 * len(quantities), 3.2, ncols=len(quantities), squeeze=False)
    dx = np.linspace(-120, 120, 121)
    for ax, q in zip(axes[0], quantities):
        for r in usable:
            ax.plot(dx, _centreline(r.sweep, r.face_centre_mm, q, dx),
                    color=RACKET_COLOURS.get(r.racket), label=r.racket)
        ax.set_title(q, fontsize=9)
        ax.set_xlabel("x from face centre (mm)")
    axes[0][0].legend(fontsize=8)
    return _figure(fig, "The three rackets along the long axis of the face (y = 0), from the sweeps.")


def conclusion_statements(results: Sequence[RacketResult], table: pd.DataFrame | None = None) -> list[str]:
    """The paper's conclusion about IS-10 tested on these data, stated from the numbers.

    Three claims: higher COR over the whole face, more rebound power over the whole face, and
    no less wrist shock than the passive rackets. "Over the whole face" is tested along the
    long axis relative to each face centre (the faces differ in place and size), on the part
    of the axis that all sweeps cover.
    """
    table = comparison_table(results) if table is None else table
    ids = [r.racket for r in results]
    if "IS-10" not in ids or len(ids) < 2:
        return ["The comparison needs IS-10 and at least one other racket; these data do not have them."]
    others = [r for r in results if r.racket != "IS-10"]
    is10 = next(r for r in results if r.racket == "IS-10")
    statements = []
    for q, words in (("cor", "coefficient of restitution"), ("rebound_power", "rebound power")):
        frac = _fraction_above(is10, others, q)
        if frac is None:
            continue
        if frac >= 0.999:
            verdict = f"supported: IS-10 has the highest {words} at every compared point of the long axis"
        elif frac >= 0.5:
            verdict = (f"partly supported: IS-10 has the highest {words} at {frac:.0%} of the compared "
                       "points of the long axis, not everywhere")
        else:
            verdict = (f"not supported: IS-10 has the highest {words} at only {frac:.0%} of the "
                       "compared points of the long axis")
        statements.append(f"Higher {words} over the face: {verdict} (predicted from the identified "
                          "models).")
    rows = table.set_index("racket")
    for column, words in (("wrist_pp_m_s2_face_mean", "predicted wrist peak-to-peak over the face"),
                          ("measured_wrist_pp_per_speed", "measured wrist peak-to-peak per unit speed")):
        if column not in rows or not np.isfinite(rows[column]).all():
            continue
        values = rows[column]
        rank = int((values < values["IS-10"]).sum()) + 1
        best = values.idxmin()
        ratio = values["IS-10"] / values.drop("IS-10").min()
        if abs(ratio - 1.0) <= TIE_TOLERANCE:
            verdict = (f"IS-10 is on a par with the best passive racket on {words} "
                       f"({_fmt(values['IS-10'], 4)} against {_fmt(values.drop('IS-10').min(), 4)}, "
                       f"ratio {ratio:.2f}, within {TIE_TOLERANCE:.0%}): consistent with the paper, "
                       "the active racket is not more effective against the wrist shock")
        elif rank == 1:
            verdict = (f"IS-10 has the least {words} ({_fmt(values['IS-10'], 4)} against the best passive "
                       f"racket's {_fmt(values.drop('IS-10').min(), 4)}): on this measure these data do "
                       "not support 'not so effective on the shock'")
        else:
            verdict = (f"IS-10 ranks {rank} of {len(values)} on {words} ({_fmt(values['IS-10'], 4)}; "
                       f"{best} has the least, {_fmt(values[best], 4)}; ratio to the best passive racket "
                       f"{ratio:.2f}): consistent with the paper, the active racket is not more "
                       "effective against the wrist shock")
        statements.append(verdict + ".")
    poor = [r.racket for r in results if r.metrics is not None and len(r.metrics)
            and "corr_wrist" in r.metrics
            and float(np.nanmedian(_primary_fitted(r)["corr_wrist"])) < 0.5]
    if poor:
        statements.append(
            f"Caution: for {', '.join(poor)} the predicted wrist waveform does not follow the "
            "measured one (median correlation below 0.5, see the metrics), so the predicted "
            "wrist ranking rests on the paper's wrist model rather than on these measurements; "
            "the measured ranking is what these data say.")
    return statements


def _fraction_above(is10: RacketResult, others: Sequence[RacketResult], quantity: str) -> float | None:
    every = [is10, *others]
    if any(r.sweep is None or r.sweep.empty or quantity not in r.sweep or r.face_centre_mm is None for r in every):
        return None
    dx = np.linspace(-150, 150, 301)
    lines = np.array([_centreline(r.sweep, r.face_centre_mm, quantity, dx) for r in every])
    covered = np.all(np.isfinite(lines), axis=0)
    if covered.sum() < 3:
        return None
    lines = lines[:, covered]
    return float(np.mean(lines[0] > lines[1:].max(axis=0)))


def provenance_section(results: Sequence[RacketResult], settings: dict, inputs: dict,
                       command: str | None = None, timings_s: dict | None = None) -> list:
    """Input checksums, tool and library versions, every parameter, the command."""
    import platform

    import matplotlib
    import scipy

    blocks: list = [Heading("Provenance")]
    if inputs:
        blocks.append(Table(pd.DataFrame(
            [{"file": str(name), "bytes": info.get("bytes"), "sha256": info.get("sha256"),
              **({"generator": info["generator"]} if info.get("generator") else {})}
             for name, info in inputs.items()]), caption=(
                "Input files, their SHA-256 checksums and, for synthetic data, the command "
                "that made them.")))
    versions = {
        "wristshock": __version__, "python": platform.python_version(), "numpy": np.__version__,
        "scipy": scipy.__version__, "pandas": pd.__version__, "matplotlib": matplotlib.__version__,
    }
    blocks.append(Code("\n".join(f"{k} {v}" for k, v in versions.items()), caption="Tool and library versions."))
    if command:
        blocks.append(Code(command, caption="The command that wrote this report."))
    blocks.append(Code(_flatten(settings), caption="Every parameter of the pipeline (defaults included)."))
    for r in results:
        prov = getattr(r.model, "provenance", {}) or {}
        if prov:
            blocks.append(Code(_flatten(prov), caption=f"{r.racket}: the modal model's provenance."))
        fit_params = {k: v for k, v in (r.fit or {}).items() if k in ("settings", "parameters", "provenance")}
        if fit_params:
            blocks.append(Code(_flatten(fit_params), caption=f"{r.racket}: the fit's settings."))
    timings = dict(timings_s or {})
    for r in results:
        for step, seconds in r.timings_s.items():
            timings[f"{r.racket} {step}"] = seconds
    if timings:
        blocks.append(Table(pd.DataFrame({"step": list(timings), "seconds": list(timings.values())}),
                            caption="Run time per step.", significant=3))
    return blocks


def _flatten(data: Any, prefix: str = "") -> str:
    lines: list[str] = []

    def walk(value: Any, key: str) -> None:
        if isinstance(value, dict):
            if not value:
                lines.append(f"{key} = {{}}")
            for k, v in value.items():
                walk(v, f"{key}.{k}" if key else str(k))
        else:
            lines.append(f"{key} = {value}")

    walk(data, prefix)
    return "\n".join(lines)


def racket_sections(r: RacketResult) -> dict:
    """The sections of one racket, rendered: ``modal``, ``fit``, ``waveforms``, ``face``."""
    return {"modal": modal_section(r), "fit": fit_section(r), "waveforms": waveform_section(r),
            "face": figure45_section(r) + face_section(r)}


def build_report(results: Sequence[RacketResult], *, settings: dict, inputs: dict,
                 title: str = "wristshock validation report", command: str | None = None,
                 timings_s: dict | None = None) -> Report:
    """The validation report for one or more rackets, in reading order."""
    names = ", ".join(r.racket for r in results)
    report = Report(title, subtitle=f"Rackets: {names}. wristshock {__version__}.")
    report = report.add(summary_section(results), recordings_section(results))
    report = report.add(Heading("Modal identification"))
    rendered = {r.racket: r.sections or racket_sections(r) for r in results}
    for r in results:
        report = report.add(rendered[r.racket]["modal"])
    report = report.add(Heading("The damping-multiplier fit"))
    for r in results:
        report = report.add(rendered[r.racket]["fit"])
    report = report.add(Heading("Measured against predicted strokes"))
    for r in results:
        report = report.add(rendered[r.racket]["waveforms"])
    report = report.add(metrics_section(results))
    report = report.add(Heading("Wrist shock over the face"))
    for r in results:
        report = report.add(rendered[r.racket]["face"])
    if len(results) > 1:
        report = report.add(rackets_section(results))
    notes = [n for r in results for n in r.notes]
    if notes:
        report = report.add(Heading("Notes and warnings"), [Paragraph(n, "warning") for n in notes])
    report = report.add(provenance_section(results, settings, inputs, command, timings_s))
    return report
