"""The sections of the validation report: the pipeline's results laid out as report blocks.

Each ``*_section`` function takes results (:mod:`wristshock.results`) and returns a list of
blocks (:mod:`wristshock.report`): headings, the paragraphs that explain what is shown,
tables reshaped for reading, and the figures that :mod:`wristshock.figures` draws. The
verdicts in words come from :mod:`wristshock.comparison`. :func:`build_report` puts the
sections in the order a lab reads them; the sections of one racket (:func:`racket_sections`)
can be built beforehand, in the process that analysed the racket, so that its figures
render in parallel.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from wristshock import __version__, comparison, figures, report_validation
from wristshock.report import (
    Block,
    Code,
    Contents,
    Figure,
    Heading,
    Paragraph,
    Report,
    Table,
    separating_digits,
)
from wristshock.report import format_number as _fmt
from wristshock.results import (
    RacketResult,
    ci95_or_nan,
    fit_parameters,
    reason_counts,
    rejected_mask,
)


def _ci_text(estimate) -> str:
    """An estimate as ``v [lo, hi]`` (``n/a`` when there is none), with the digits that tell
    the three apart."""
    if estimate is None:
        return "n/a"
    lo, hi = ci95_or_nan(estimate)
    n = separating_digits(estimate.value, lo, hi)
    return f"{_fmt(estimate.value, n)} [{_fmt(lo, n)}, {_fmt(hi, n)}]"


def _interval_digits(frame: pd.DataFrame, groups, minimum: int) -> dict[str, int]:
    """Table ``digits`` for each group ``(estimate, lo, hi)`` of columns present in ``frame``:
    as many significant digits as tell every estimate from its bounds."""
    out = {}
    for est, lo, hi in groups:
        if {est, lo, hi} <= set(frame.columns) and len(frame):
            n = separating_digits(frame[est], frame[lo], frame[hi], minimum=minimum)
            out.update({est: n, lo: n, hi: n})
    return out


def _count_text(frame: pd.DataFrame | None) -> str:
    """``rows (rejected)`` of a hit or stroke table."""
    if frame is None:
        return "n/a"
    return f"{len(frame)} ({sum(reason_counts(frame).values())})"


# ------------------------------------------------------------------------------ all rackets
def summary_section(results: Sequence[RacketResult]) -> list[Block]:
    """One table: per racket what went in and the headline numbers.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.

    Returns
    -------
    list of Block
        The heading, a paragraph on what was done, the table (first mode in Hz, counts of
        hits and strokes with the rejected, the fitted multipliers with their intervals),
        and a note when every input recording is synthetic.
    """
    rows, digits = [], {"f1_hz": 3, "zeta1": 2}
    for r in results:
        estimates = r.fit.estimates if r.fit is not None else {}
        modes = r.model.modes if r.model.n_modes else None
        for column, (est, lo, hi) in (("f1_hz", ("f_hz", "f_ci95_lo_hz", "f_ci95_hi_hz")),
                                      ("zeta1", ("zeta", "zeta_ci95_lo", "zeta_ci95_hi"))):
            # the first mode's figures to the digits its interval supports, no more
            if modes is not None and {est, lo, hi} <= set(modes.columns):
                first = modes.iloc[0]
                digits[column] = max(digits[column], separating_digits(
                    first[est], first[lo], first[hi], minimum=digits[column]))
        rows.append({
            "racket": r.racket,
            "hits (rejected)": _count_text(r.hits),
            "modes": r.model.n_modes,
            "f1_hz": float(r.model.f_hz[0]) if r.model.n_modes else math.nan,
            "zeta1": float(r.model.zeta[0]) if r.model.n_modes else math.nan,
            "strokes (rejected)": _count_text(r.strokes),
            "hand multiplier [95 % CI]": _ci_text(estimates.get("hand_held_multiplier")),
            "wrist multiplier [95 % CI]": _ci_text(estimates.get("wrist_multiplier")),
        })
    blocks: list[Block] = [
        Heading("Summary"),
        Paragraph(
            "Each racket was hammer-tested (roving hammer, accelerometer at the grip point G) "
            "and hit by a player with accelerometers at the grip and the wrist. The modal model "
            "identified from the hammer test, with the arm as an equivalent mass at the grip, "
            "predicts each stroke; the hand-held and wrist damping multipliers are fitted to "
            "the measured strokes."
        ),
        Table(pd.DataFrame(rows), caption=(
            "The rackets of this report: the first mode's frequency and damping ratio to the "
            "digits their 95 % intervals tell apart (the intervals under 'Modal "
            "identification')."), significant=3, digits=digits),
    ]
    infos = [info for r in results for info in r.recordings]
    if infos and all(info.synthetic for info in infos):
        blocks.append(Paragraph(
            "Every input recording is synthetic (it says so in its session metadata): the "
            "virtual lab's stand-in for a real racket and player. What this report concludes "
            "holds for those data, not for the real rackets.", "note"))
    return blocks


def _rejections(frame: pd.DataFrame, what: str, counted: str, racket: str,
                hidden: Sequence[str] = ()) -> list[Block]:
    """A sentence with the counts by reason, and the rejected rows with their reasons."""
    counts = reason_counts(frame)
    n_bad = sum(counts.values())
    reason_text = ", ".join(f"{n} {k}" for k, n in counts.items()) or "none"
    blocks: list[Block] = [Paragraph(
        f"{what}: {len(frame)} {counted}, {len(frame) - n_bad} used, "
        f"{n_bad} rejected ({reason_text}).")]
    rejected = frame[rejected_mask(frame)]
    rejected = rejected.drop(columns=[c for c in hidden if c in rejected.columns])
    if len(rejected):
        noun = "hammer hits" if what == "Hammer test" else "strokes"
        blocks.append(Table(rejected.reset_index(drop=True),
                            caption=f"{racket}: the rejected {noun} and why."))
    return blocks


def recordings_section(results: Sequence[RacketResult]) -> list[Block]:
    """The recordings, the hammer hits and the strokes, with the rejected ones and why.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.

    Returns
    -------
    list of Block
        A heading, then per racket its recordings, the hits (with the points that lost
        one) and the strokes, used and rejected.
    """
    blocks: list[Block] = [Heading("Recordings, hits and strokes")]
    for r in results:
        blocks.append(Heading(f"{r.racket}: recordings", level=3))
        if r.recordings:
            table = pd.DataFrame([info.__dict__ for info in r.recordings])
        else:
            table = pd.DataFrame([{"recording": label, "file": Path(p).name} for label, p in
                                  (("hammer test", r.hammer_path), ("strokes", r.strokes_path))
                                  if p])
        if len(table):
            blocks.append(Table(table, caption="Input recordings (checksums under Provenance)."))
        if r.hits is not None:
            blocks.extend(_rejections(r.hits, "Hammer test", "hits found", r.racket))
            per_point = _hits_per_point(r.hits)
            if per_point is not None and per_point.shape[1] > 1:
                blocks.append(Table(per_point, caption=(
                    f"{r.racket}: the points with a rejected hit, hits used and rejected (every "
                    "other point kept all its hits).")))
        if r.strokes is not None:
            blocks.extend(_rejections(r.strokes, "Strokes", "annotated", r.racket,
                                      hidden=("t_impact_s", "shift_s", "wrist_pp_pred_m_s2")))
    return blocks


def _hits_per_point(hits: pd.DataFrame) -> pd.DataFrame | None:
    """Hits used and rejected at each point that lost one, one column a point."""
    if "point" not in hits.columns:
        return None
    frame = pd.DataFrame({"point": hits["point"].astype(str), "rejected": rejected_mask(hits)})
    table = frame.groupby("point")["rejected"].agg(used=lambda s: int((~s).sum()), rejected="sum")
    table["rejected"] = table["rejected"].astype(int)
    table = table[table["rejected"] > 0].reset_index()
    # Wide is easier to read for 20+ points: one row used, one row rejected.
    return table.set_index("point").T.reset_index().rename(columns={"index": ""})


def metrics_section(results: Sequence[RacketResult]) -> list[Block]:
    """The comparison metrics aggregated per racket and predictor variant.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.

    Returns
    -------
    list of Block
        A heading, what the metrics are, their medians over the used strokes, a verdict a
        racket on how its prediction follows the measurement, and the NRMSE over the face;
        a note when no racket has metrics.
    """
    blocks: list[Block] = [Heading("Prediction against measurement: metrics")]
    frames = [r.metrics.assign(racket=r.racket) for r in results
              if r.metrics is not None and len(r.metrics)]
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
    blocks.append(Table(agg, caption="Median metrics per racket and predictor variant.",
                        significant=3))
    statements = [comparison.prediction_statements(r) for r in results]
    blocks.extend(Paragraph(text, "verdict") for text in statements if text)
    face = figures.metrics_over_face(results)
    if face is not None:
        blocks.append(face)
    return blocks


def rackets_section(results: Sequence[RacketResult]) -> list[Block]:
    """The rackets compared, and the paper's conclusion about IS-10 tested on these data.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.
        Each compared by the sweep of the method its verdict validates
        (``report_validation.validated_racket_data``).

    Returns
    -------
    list of Block
        The comparison table (:func:`wristshock.comparison.comparison_table`), the rackets
        along the long axis, the paper's conclusion and the verdicts on it.
    """
    data, method = report_validation.validated_racket_data(results)
    table = comparison.comparison_table(data)
    blocks: list[Block] = [Heading("The rackets compared"), Table(table, caption=(
        "Per racket: first mode, fitted hand-held multiplier, COR, rebound power and predicted "
        "wrist peak-to-peak over the swept face (mean) and at the face centre (each racket with "
        "its own fitted multipliers, no wrist gain), and the measured wrist and grip "
        "peak-to-peak per unit impact speed (median over the used strokes, (m/s^2)/(m/s)). "
        f"Predicted wrist figures by the method: {method}."),
        significant=4)]
    along = figures.rackets_along_axis(data)
    if along is not None:
        blocks.append(along)
    blocks.append(Paragraph(comparison.PAPER_CONCLUSION, "note"))
    blocks.extend(Paragraph(text, "verdict")
                  for text in comparison.conclusion_statements(data, table))
    return blocks


def provenance_section(results: Sequence[RacketResult], settings: Mapping, inputs: Mapping,
                       command: str | None = None,
                       timings_s: Mapping[str, float] | None = None) -> list[Block]:
    """Input checksums, tool and library versions, every parameter, the command.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.
    settings : mapping
        Every parameter of the pipeline, nested; written as ``a.b.c = value`` lines.
    inputs : mapping
        File name -> ``sha256``, ``bytes`` and, for a synthetic recording, ``generator``;
        the checksums are written as ``sha256sum`` prints them.
    command : str, optional
        The command line that wrote the report; None: not shown.
    timings_s : mapping of str to float, optional
        The run's step -> seconds, before each racket's own steps.

    Returns
    -------
    list of Block
        Also each racket's model provenance and fit settings.
    """
    import platform

    import matplotlib
    import scipy

    blocks: list[Block] = [Heading("Provenance")]
    if inputs:
        # as ``sha256sum`` prints them, so that ``sha256sum -c`` checks a copy of the inputs
        checksums = "\n".join(f"{info.get('sha256')}  {name}" for name, info in inputs.items())
        blocks.append(Code(checksums, caption="Input files and their SHA-256 checksums."))
        blocks.append(Table(pd.DataFrame(
            [{"file": str(name), "bytes": info.get("bytes"),
              **({"generator": info["generator"]} if info.get("generator") else {})}
             for name, info in inputs.items()]), caption=(
                "Input files, their sizes and, for synthetic data, the command that made "
                "them.")))
    versions = {
        "wristshock": __version__, "python": platform.python_version(), "numpy": np.__version__,
        "scipy": scipy.__version__, "pandas": pd.__version__, "matplotlib": matplotlib.__version__,
    }
    blocks.append(Code("\n".join(f"{k} {v}" for k, v in versions.items()),
                       caption="Tool and library versions."))
    if command:
        blocks.append(Code(command, caption="The command that wrote this report."))
    blocks.append(Code(_flatten(settings),
                       caption="Every parameter of the pipeline (defaults included)."))
    for r in results:
        prov = getattr(r.model, "provenance", {}) or {}
        if prov:
            blocks.append(Code(_flatten(prov), caption=f"{r.racket}: the modal model's provenance."))
        fit = r.fit
        records = {} if fit is None else {k: v for k, v in (("settings", fit.settings),
                                                            ("provenance", fit.provenance))
                                          if v is not None}
        if records:
            blocks.append(Code(_flatten(records), caption=f"{r.racket}: the fit's settings."))
    timings = dict(timings_s or {})
    for r in results:
        for step, seconds in r.timings_s.items():
            timings[f"{r.racket} {step}"] = seconds
    if timings:
        blocks.append(Table(pd.DataFrame({"step": list(timings), "seconds": list(timings.values())}),
                            caption="Run time per step.", significant=3))
    return blocks


def _flatten(data: object, prefix: str = "") -> str:
    """Nested dicts as ``a.b.c = value`` lines."""
    lines: list[str] = []

    def walk(value: object, key: str) -> None:
        if isinstance(value, Mapping):
            if not value:
                lines.append(f"{key} = {{}}")
            for k, v in value.items():
                walk(v, f"{key}.{k}" if key else str(k))
        else:
            lines.append(f"{key} = {value}")

    walk(data, prefix)
    return "\n".join(lines)


# ------------------------------------------------------------------------------ one racket
def modal_section(r: RacketResult, ident_figures: Sequence[Figure] = ()) -> list[Block]:
    """The modal table with intervals beside the paper's values, and the identification's
    diagnostic figures (``ident_figures``; without them, the mode shapes alone).

    Parameters
    ----------
    r : RacketResult
        One racket's results.
    ident_figures : sequence of Figure, optional
        The identification's figures (:func:`wristshock.figures.ident_figures`).

    Returns
    -------
    list of Block
        A level-3 heading, the modes (Hz, damping ratio, 95 % intervals, the paper's
        nearest mode), how the selection saw each, the missing-mode check's advice, the
        identification's settings and the figures.
    """
    blocks: list[Block] = [Heading(f"{r.racket}: modal parameters", level=3)]
    modes = r.model.modes.copy()
    modes.insert(0, "mode", range(1, len(modes) + 1))
    paper = comparison.match_paper_modes(r.racket, modes["f_hz"].to_numpy(float))
    if paper is not None:
        modes["paper_f_hz"], modes["paper_zeta"] = paper
    # What a reader compares (estimate, interval, the paper's value) in one table narrow
    # enough for the page; how the selection saw each mode in a second one.
    main = [c for c in MODAL_COLUMNS if c in modes.columns] + \
        [c for c in modes.columns if c.startswith("mpc_")]
    diagnostics = ["mode", "f_hz"] + [c for c in modes.columns if c not in main]
    table = modes[main]
    blocks.append(Table(table, caption=(
        f"{r.racket}: identified modes (free-free, elastic cords), 95 % intervals where the "
        "identification gives them (empty: not available), with the digits that tell them "
        "from the estimate; beside them the paper's mode of Tables 2 and 3 nearest in "
        "frequency (within 10 %; matched by frequency, not by shape); mpc: the modal phase "
        "collinearity of each response row (1: a real, classically damped shape)."),
        significant=4, digits=_interval_digits(table, MODAL_INTERVALS, minimum=4)))
    if len(diagnostics) > 2:
        blocks.append(Table(modes[diagnostics], caption=(
            f"{r.racket}: how the automatic selection saw each mode: the spread of f and zeta "
            "over the stable orders of the stabilization diagram, the number of those orders "
            "and the selection's verdict."), significant=4))
    check = (r.model.quality or {}).get("missing_mode_check", {})
    if check.get("advice"):
        blocks.append(Paragraph(f"{r.racket}, missing-mode check: {check['advice']}.",
                                kind="warning"))
    provenance = getattr(r.model, "provenance", {}) or {}
    keys = {k: provenance[k] for k in ("band_hz", "max_order", "model_order", "source", "sha256")
            if k in provenance}
    if keys:
        blocks.append(Code("\n".join(f"{k}: {v}" for k, v in keys.items()),
                           caption=f"{r.racket}: identification settings."))
    blocks.extend(ident_figures)
    if not ident_figures and r.model.n_modes:
        blocks.append(figures.mode_shapes(r.model, r.racket))
    return blocks


#: the modal table's columns in reading order (those present), then the ``mpc_`` of each row
MODAL_COLUMNS = ("mode", "f_hz", "f_ci95_lo_hz", "f_ci95_hi_hz", "paper_f_hz", "zeta",
                 "zeta_ci95_lo", "zeta_ci95_hi", "paper_zeta")
MODAL_INTERVALS = (("f_hz", "f_ci95_lo_hz", "f_ci95_hi_hz"),
                   ("zeta", "zeta_ci95_lo", "zeta_ci95_hi"))


def _fit_table(r: RacketResult) -> pd.DataFrame:
    """One row a method and a fitted parameter: value, interval, fitted or held, default."""
    rows = []
    for method, fit in r.fits.items():
        for key in fit_parameters():
            estimate = fit.estimates.get(key)
            if estimate is None:
                continue
            lo, hi = ci95_or_nan(estimate)
            rows.append({"method": method, "parameter": key, "value": estimate.value,
                         "ci95_lo": lo, "ci95_hi": hi,
                         "fitted": "yes" if estimate.fitted else "held",
                         "default": fit.defaults.get(key, math.nan)})
    return pd.DataFrame(rows)


def _hand_held_zeta(r: RacketResult) -> pd.DataFrame | None:
    """zeta' = alpha_hh zeta of every mode, with the multiplier's interval."""
    fit = r.fit
    if fit is None or "hand_held_multiplier" not in fit.estimates or r.model.n_modes == 0:
        return None
    estimate = fit.estimates["hand_held_multiplier"]
    lo, hi = ci95_or_nan(estimate)
    zeta = r.model.zeta
    return pd.DataFrame({
        "mode": np.arange(1, len(zeta) + 1), "f_hz": r.model.f_hz, "zeta_free": zeta,
        "zeta_hand_held": zeta * estimate.value, "ci95_lo": zeta * lo, "ci95_hi": zeta * hi,
    })


def fit_section(r: RacketResult) -> list[Block]:
    """The multiplier fit: values with intervals per method, the implied hand-held damping,
    default against fitted NRMSE, the cost profile and the NRMSE per stroke.

    Parameters
    ----------
    r : RacketResult
        One racket's results.

    Returns
    -------
    list of Block
        A level-3 heading and a note alone when nothing was fitted.
    """
    blocks: list[Block] = [Heading(f"{r.racket}: damping multipliers", level=3)]
    if not r.fits:
        return blocks + [Paragraph("No stroke session: no multipliers fitted.", "note")]
    for method, fit in r.fits.items():
        if not fit.nrmse:
            continue
        fitted, default = fit.nrmse.get("fitted", {}), fit.nrmse.get("default", {})
        used = "?" if fit.n_used is None else fit.n_used
        annotated = "?" if fit.n_annotated is None else fit.n_annotated
        blocks.append(Paragraph(
            f"{method}: {used} strokes used of {annotated}; mean NRMSE grip "
            f"{_fmt(fitted.get('grip'))} fitted against {_fmt(default.get('grip'))} with the "
            f"defaults, wrist {_fmt(fitted.get('wrist'))} against {_fmt(default.get('wrist'))}."))
    primary = r.fit
    fit_table = _fit_table(r)
    blocks.append(Table(fit_table, digits=_interval_digits(
        fit_table, [("value", "ci95_lo", "ci95_hi")], minimum=4), caption=(
        f"{r.racket}: fitted multipliers with 95 % intervals "
        f"({primary.ci95_method or 'as reported by the fit'}); 'held' marks a knob kept "
        "at its value. zeta' = hand_held_multiplier x zeta at the grip, zeta'' = "
        "wrist_multiplier x zeta' at the wrist; the wrist prediction is wrist_gain x "
        "(cos(phi) y + sin(phi) H[y]), phi = wrist_phase_deg, H[y] the quadrature of the "
        "predicted wrist y in the fit's first-mode band."), significant=4))
    zeta_hh = _hand_held_zeta(r)
    if zeta_hh is not None:
        blocks.append(Table(zeta_hh, caption=(
            f"{r.racket}: the hand-held damping ratio the fit ({primary.method}) implies, "
            "zeta' = alpha_hh zeta, with the interval of the multiplier."), significant=3,
            digits=_interval_digits(zeta_hh, [("zeta_hand_held", "ci95_lo", "ci95_hi")],
                                    minimum=3)))
    for figure in (figures.fit_profile(r), figures.nrmse_boxes(r)):
        if figure is not None:
            blocks.append(figure)
    return blocks


def waveform_section(r: RacketResult) -> list[Block]:
    """Measured against predicted waveforms for chosen strokes (Kawazoe's Fig. 3): with a
    held-out validation, the validated method's held-out prediction of the grip, the wrist and
    the elbow beside the paper's; without, each method fitted on all the strokes (in sample).

    Parameters
    ----------
    r : RacketResult
        One racket's results.

    Returns
    -------
    list of Block
        A level-3 heading and a figure a chosen stroke; the in-sample figures, after a note,
        unless every chosen stroke has its held-out windows.
    """
    blocks: list[Block] = [Heading(f"{r.racket}: measured and predicted strokes", level=3)]
    if not r.waveforms:
        return blocks + [Paragraph("No strokes to show.", "note")]
    held = [figures.held_out_waves(r.racket, w, r.validation, report_validation.PAPER_METHOD)
            for w in r.waveforms] \
        if r.validation is not None and r.validation.waves else []
    if held and all(f is not None for f in held):
        return blocks + held
    return blocks + [Paragraph(
        "No held-out prediction of these strokes: the methods drawn are fitted on all the "
        "strokes, these included (in sample).", "note")] + [
        figures.stroke_waves(r.racket, w) for w in r.waveforms]


def along_face_section(r: RacketResult) -> list[Block]:
    """Figures 4 and 5 analogues: wrist waveforms along the face, and the peak-to-peak
    against x with the measured strokes' peak-to-peak drawn on it.

    Parameters
    ----------
    r : RacketResult
        One racket's results.

    Returns
    -------
    list of Block
        A level-3 heading, the figures there are, and a note without a profile.
    """
    blocks: list[Block] = [Heading(f"{r.racket}: wrist shock along the face", level=3)]
    waves = figures.figure4(r)
    if waves is not None:
        blocks.append(waves)
    profile = figures.axis_profile(r)
    return blocks + [profile if profile is not None else Paragraph("No profile computed.", "note")]


def _sweet_spot_table(spots) -> pd.DataFrame:
    """``predict.SweetSpots`` as a table, one row a sweet spot."""
    return pd.DataFrame([
        {"kind": "least wrist peak-to-peak (feel)", "x_mm": spots.feel_x_mm,
         "y_mm": spots.feel_y_mm, "value": spots.feel_wrist_pp_m_s2, "unit": "m/s^2",
         "note": f"within 20 %: {spots.feel_region_size:.3g} {spots.feel_region_unit}"},
        {"kind": "node of the first mode", "x_mm": spots.node_x_mm, "y_mm": 0.0,
         "value": np.nan, "unit": "", "note": "on the centreline"},
        {"kind": "centre of percussion (grip)", "x_mm": spots.cop_x_mm, "y_mm": 0.0,
         "value": np.nan, "unit": "", "note": "rigid-body term vanishes"},
        {"kind": "largest COR", "x_mm": spots.max_cor_x_mm, "y_mm": spots.max_cor_y_mm,
         "value": spots.max_cor, "unit": "", "note": ""},
    ])


def face_section(r: RacketResult) -> list[Block]:
    """The face maps of the sweep with the sweet spots and the measured strokes' locations,
    and the table of the sweet spots.

    Parameters
    ----------
    r : RacketResult
        One racket's results.

    Returns
    -------
    list of Block
        A level-3 heading, the maps and the sweet spots (mm from the butt and across the
        axis); a note without a sweep.
    """
    blocks: list[Block] = [Heading(f"{r.racket}: face map and sweet spots", level=3)]
    maps = figures.face_maps(r)
    if not maps:
        return blocks + [Paragraph("No sweep.", "note")]
    blocks.extend(maps)
    if r.spots is not None:
        how = f" (the method {r.sweep_method})" if r.sweep_method else ""
        blocks.append(Table(_sweet_spot_table(r.spots), caption=f"{r.racket}: sweet spots{how}.",
                            significant=4))
    return blocks


@dataclass(frozen=True)
class RacketSections:
    """The sections of one racket, rendered, in the report's four places."""

    modal: tuple[Block, ...]
    fit: tuple[Block, ...]
    waveforms: tuple[Block, ...]
    face: tuple[Block, ...]


def racket_sections(r: RacketResult, ident_figures: Sequence[Figure] = ()) -> RacketSections:
    """The sections of one racket, with its figures rendered now.

    Parameters
    ----------
    r : RacketResult
        One racket's results.
    ident_figures : sequence of Figure, optional
        The identification's figures (:func:`modal_section`).

    Returns
    -------
    RacketSections
        The along-face and face sections together as ``face``.
    """
    return RacketSections(modal=tuple(modal_section(r, ident_figures)),
                          fit=tuple(fit_section(r)), waveforms=tuple(waveform_section(r)),
                          face=tuple(along_face_section(r) + face_section(r)))


def build_report(results: Sequence[RacketResult], *, settings: Mapping, inputs: Mapping,
                 title: str = "wristshock validation report", command: str | None = None,
                 timings_s: Mapping[str, float] | None = None,
                 sections: Mapping[str, RacketSections] | None = None,
                 runs: Mapping | None = None) -> Report:
    """The validation report for one or more rackets, in reading order.

    ``sections``: racket -> its sections already rendered (:func:`racket_sections`); the
    rackets without are rendered here. ``settings`` and ``inputs`` (file name -> ``bytes``,
    ``sha256``, ``generator``) go to the provenance. ``runs``: racket -> the run's players
    (``wristshock.players.PlayersRun``), for the section on one player and every racket.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.
    settings : mapping
        Every parameter of the pipeline (:func:`provenance_section`).
    inputs : mapping
        The input files (:func:`provenance_section`).
    title : str, optional
        The report's title.
    command : str, optional
        The command line that wrote the report; None: not shown.
    timings_s : mapping of str to float, optional
        The run's step -> seconds.
    sections : mapping of str to RacketSections, optional
        Racket -> its sections already rendered.
    runs : mapping, optional
        Racket -> ``PlayersRun`` or None; the first that is not None is used.

    Returns
    -------
    Report
        The verdict at a glance, the contents, the summary, the held-out verdicts, the
        player's section, the recordings, then per part every racket (modes, fit, strokes),
        the metrics, the face, the rackets compared (two rackets or more), the run's notes
        and the provenance.
    """
    names = ", ".join(r.racket for r in results)
    report = Report(title, subtitle=f"Rackets: {names}. wristshock {__version__}.")
    from wristshock import report_players
    from wristshock.report_glance import glance_section

    run = next((v for v in (runs or {}).values() if v is not None), None)
    # the verdict at a glance first, then the contents, then the sections
    report = report.add(glance_section(results, run), Contents(), summary_section(results),
                        report_validation.verdict_section(results),
                        report_players.players_section(results, run),
                        recordings_section(results))
    rendered = {r.racket: (sections or {}).get(r.racket) or racket_sections(r) for r in results}
    for heading, part in (("Modal identification", "modal"),
                          ("The damping-multiplier fit", "fit"),
                          ("Measured against predicted strokes", "waveforms")):
        report = report.add(Heading(heading))
        for r in results:
            report = report.add(getattr(rendered[r.racket], part))
    report = report.add(metrics_section(results))
    report = report.add(Heading("Wrist shock over the face"))
    for r in results:
        report = report.add(rendered[r.racket].face)
    if len(results) > 1:
        report = report.add(rackets_section(results))
    notes = [n for r in results for n in r.notes]
    if notes:
        report = report.add(Heading("Notes and warnings"), [Paragraph(n, "warning") for n in notes])
    return report.add(provenance_section(results, settings, inputs, command, timings_s))


__all__ = ["RacketSections", "along_face_section", "build_report", "face_section",
           "fit_section", "metrics_section", "modal_section", "provenance_section",
           "racket_sections", "rackets_section", "recordings_section", "summary_section",
           "waveform_section"]
