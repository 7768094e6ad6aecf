"""The report's verdict: the held-out validation judged against stated targets.

:func:`verdict_table` turns the VALIDATION.json form of each racket (``wristshock-validation/1``,
:class:`wristshock.results.ValidationSummary`) into one row a racket, signal and method, with
the held-out figures beside the in-sample NRMSE and the floor, and a pass or fail for each
figure that has a target; :func:`verdict_statements` says in words what passes and where the
model fails; :func:`measured_along_face` draws the analogue of Kawazoe's Fig. 5 with the
measured strokes and their held-out predictions; :func:`validated_racket_data` gives the
rackets' comparison the default (validated) method's sweep. :func:`verdict_section` lays them
out as the report's first section after the summary.

Targets (:data:`TARGETS`, the project's, held out by stroke, each racket):

- NRMSE: grip <= 0.25 or within 0.05 above the floor (the annotation errors and the sensor
  noise set a floor no model can beat; a floor above the held-out NRMSE is no lower bound,
  and excuses nothing), wrist <= 0.35, elbow <= 0.40;
- peak-to-peak: the median predicted over measured ratio within 0.8 to 1.25, its rank
  correlation over strokes >= 0.9. The issue states these for the wrist; the report judges
  every signal by them (a designer reads a peak-to-peak at the grip and the elbow too);
- correlation: no target (it is shown; the NRMSE already holds the waveform's agreement).

Conventions: NRMSE = RMS(predicted - measured) / RMS(measured) over the stroke's window (1 is
predicting nothing); every figure is the held-out one unless its column says in-sample.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace

import pandas as pd

from predict.defaults import SIGNALS
from predict.methods import Method
from wristshock.report import Block, Figure, Heading, Paragraph, Table
from wristshock.report import format_number as _fmt
from wristshock.results import RacketResult, ValidationSummary

#: the held-out targets of issue 12 (module notes): NRMSE at most ``nrmse`` (or, where given,
#: within ``floor_margin`` of the floor), the peak-to-peak ratio in ``pp_ratio``, the rank
#: correlation at least ``pp_spearman``
TARGETS = {
    "grip": {"nrmse": 0.25, "floor_margin": 0.05, "pp_ratio": (0.8, 1.25), "pp_spearman": 0.9},
    "wrist": {"nrmse": 0.35, "pp_ratio": (0.8, 1.25), "pp_spearman": 0.9},
    "elbow": {"nrmse": 0.40, "pp_ratio": (0.8, 1.25), "pp_spearman": 0.9},
}
#: the paper's method, drawn beside the validated one for contrast
PAPER_METHOD = Method.KAWAZOE.value
#: a held-out NRMSE this much above the in-sample one is reported as overfitting
OVERFIT_MARGIN = 0.05
#: the pipeline's note when a racket's strokes could not be validated (``pipeline``)
NOT_RUN = "the held-out validation was not run"
_JUDGED = {"nrmse": "NRMSE", "pp_ratio": "peak-to-peak ratio", "pp_spearman": "peak-to-peak rank"}


# ------------------------------------------------------------------------------ the table
def _judge(signal: str, figures: Mapping, floor_nrmse: float) -> dict:
    """Pass (True), fail (False) or not judged (None) for each figure with a target."""
    target = TARGETS.get(signal, {})

    def finite(key):
        value = figures.get(key)
        return None if value is None or not math.isfinite(float(value)) else float(value)

    out: dict = {}
    nrmse = finite("nrmse")
    if "nrmse" in target:
        if nrmse is None:
            out["nrmse"] = None
        else:
            # the floor excuses an NRMSE just above it; one below it is no lower bound there
            # (the model beats it), and excuses nothing
            near_floor = ("floor_margin" in target and math.isfinite(floor_nrmse)
                          and floor_nrmse <= nrmse <= floor_nrmse + target["floor_margin"])
            out["nrmse"] = bool(nrmse <= target["nrmse"] or near_floor)
            out["nrmse_by_floor"] = bool(nrmse > target["nrmse"] and near_floor)
    ratio = finite("pp_ratio")
    if "pp_ratio" in target:
        lo, hi = target["pp_ratio"]
        out["pp_ratio"] = None if ratio is None else bool(lo <= ratio <= hi)
    rho = finite("pp_spearman")
    if "pp_spearman" in target:
        out["pp_spearman"] = None if rho is None else bool(rho >= target["pp_spearman"])
    return out


def _target_text(signal: str) -> dict:
    target = TARGETS.get(signal, {})
    nrmse = f"<= {_fmt(target['nrmse'])}" if "nrmse" in target else ""
    if "floor_margin" in target:
        nrmse += f" or at most floor + {_fmt(target['floor_margin'])}"
    lo, hi = target.get("pp_ratio", (math.nan, math.nan))
    return {"nrmse": nrmse,
            "pp_ratio": f"{_fmt(lo)} to {_fmt(hi)}" if "pp_ratio" in target else "",
            "pp_spearman": f">= {_fmt(target['pp_spearman'])}" if "pp_spearman" in target else ""}


def verdict_table(validations: Mapping[str, Mapping]) -> pd.DataFrame:
    """One row a racket, signal and method (the default method first) of the held-out figures.

    ``validations``: racket -> the VALIDATION.json form. Columns: ``racket``, ``signal``,
    ``method``, ``default`` (the file's default method), ``nrmse``, ``nrmse_in_sample``,
    ``floor_nrmse``, ``corr``, ``pp_ratio``, ``pp_spearman``, ``n_strokes``, and for each
    judged figure ``<figure>_pass`` (True, False, or None when the figure is missing),
    ``nrmse_by_floor`` (the NRMSE passes only by being near the floor), and ``passed``: every
    judged figure passes.

    Parameters
    ----------
    validations : mapping of str to mapping
        Racket -> its VALIDATION.json form (``wristshock-validation/1``).

    Returns
    -------
    pandas.DataFrame
        The rows by racket, then signal (grip, wrist, elbow), then method; a figure that is
        missing is NaN. ``passed`` is False when a figure with a target is missing.
    """
    rows = []
    for racket, data in validations.items():
        default = str(data.get("default_method", ""))
        methods = data.get("methods") or {}
        order = sorted(methods, key=lambda m: (m != default, list(methods).index(m)))
        floor = data.get("floor") or {}
        for signal in SIGNALS:
            floor_nrmse = float((floor.get(signal) or {}).get("nrmse") or math.nan)
            for method in order:
                figures = methods[method].get(signal)
                if figures is None:
                    continue
                judged = _judge(signal, figures, floor_nrmse)
                row = {"racket": racket, "signal": signal, "method": method,
                       "default": method == default}
                for key in ("nrmse", "nrmse_in_sample"):
                    row[key] = _number(figures.get(key))
                row["floor_nrmse"] = floor_nrmse
                for key in ("corr", "pp_ratio", "pp_spearman"):
                    row[key] = _number(figures.get(key))
                row["n_strokes"] = figures.get("n_strokes")
                by_floor = judged.pop("nrmse_by_floor", False)
                for key, verdict in judged.items():
                    row[f"{key}_pass"] = verdict
                row["nrmse_by_floor"] = by_floor
                row["passed"] = all(v is True for v in judged.values())
                rows.append(row)
    return pd.DataFrame(rows)


def _number(value) -> float:
    return math.nan if value is None else float(value)


def _verdict(value) -> bool | None:
    """A ``*_pass`` cell as True, False or None (not judged: None, NaN or no column)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    return bool(value)


def _mark(value: float, verdict, digits: int = 3, by_floor: bool = False) -> str:
    """A judged figure with its mark: ``0.274 pass``, ``0.941 FAIL``, ``0.46 pass (floor)``
    (``n/a`` when missing)."""
    if verdict is None:
        return f"{_fmt(value, digits)}" if math.isfinite(value) else "n/a"
    mark = "pass (floor)" if verdict and by_floor else "pass" if verdict else "FAIL"
    return f"{_fmt(value, digits)} {mark}"


def display_table(table: pd.DataFrame) -> pd.DataFrame:
    """The verdict table as the report shows it: each judged figure with its mark, the
    default method starred, the target beside each signal.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`verdict_table`.

    Returns
    -------
    pandas.DataFrame
        One row a row of ``table``, every cell text (``0.274 pass``, ``0.941 FAIL``, ``0.46
        pass (floor)``, ``n/a``), the ``verdict`` ``pass`` or ``FAIL``.
    """
    rows = []
    for _, r in table.iterrows():
        targets = _target_text(r["signal"])
        rows.append({
            "racket": r["racket"], "signal": r["signal"],
            "method": f"{r['method']} *" if r["default"] else r["method"],
            "NRMSE held out": _mark(r["nrmse"], _verdict(r.get("nrmse_pass")),
                                    by_floor=bool(r.get("nrmse_by_floor", False))),
            "NRMSE in-sample": _fmt(r["nrmse_in_sample"]),
            "floor": _fmt(r["floor_nrmse"]),
            "NRMSE target": targets["nrmse"],
            "corr": _fmt(r["corr"]),
            "p-p ratio": _mark(r["pp_ratio"], _verdict(r.get("pp_ratio_pass"))),
            "p-p rank": _mark(r["pp_spearman"], _verdict(r.get("pp_spearman_pass"))),
            "strokes": "" if r["n_strokes"] is None or pd.isna(r["n_strokes"])
            else str(int(r["n_strokes"])),
            "verdict": "pass" if bool(r["passed"]) else "FAIL",
        })
    return pd.DataFrame(rows)


def thresholds_text() -> str:
    """The targets the verdict judges by, in words."""
    parts = []
    for signal in SIGNALS:
        t = _target_text(signal)
        parts.append(f"{signal} NRMSE {t['nrmse']}")
    lo, hi = TARGETS["wrist"]["pp_ratio"]
    return ("Targets (held out by stroke, each racket): " + ", ".join(parts)
            + f"; peak-to-peak ratio (median predicted / measured) {_fmt(lo)} to {_fmt(hi)} and "
            f"its rank correlation over strokes >= {_fmt(TARGETS['wrist']['pp_spearman'])}, "
            "stated for the wrist and applied here to every signal. The correlation has no "
            "target. 'pass (floor)': the NRMSE misses its target but lies at most 0.05 above "
            "the floor; a floor above the NRMSE is no lower bound and excuses nothing. A row "
            "passes when every judged figure does.")


# ------------------------------------------------------------------------------ in words
def failures(rows: pd.DataFrame) -> list[str]:
    """``"wrist NRMSE 0.94 (target <= 0.35)"`` for each failed figure of ``rows``.

    Parameters
    ----------
    rows : pandas.DataFrame
        Rows of a :func:`verdict_table`.

    Returns
    -------
    list of str
        One entry a figure whose ``<figure>_pass`` is False, row by row; a missing figure
        (not judged) is not a failure here.
    """
    out = []
    for _, r in rows.iterrows():
        targets = _target_text(r["signal"])
        for key, words in _JUDGED.items():
            if _verdict(r.get(f"{key}_pass")) is False:
                out.append(f"{r['signal']} {words} {_fmt(r[key])} (target {targets[key]})")
    return out


def verdict_statements(table: pd.DataFrame) -> list[tuple[str, str]]:
    """``(kind, text)`` paragraphs: per racket what the default method meets and where it
    fails, where it overfits, and how the paper's method does beside it.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`verdict_table`.

    Returns
    -------
    list of tuple of (str, str)
        ``kind`` a :class:`~wristshock.report.Paragraph` kind (``"verdict"``, ``"warning"``
        or ``"note"``); first how many rackets the default method passes on. Empty for an
        empty table.
    """
    if table.empty:
        return []
    out = []
    for racket, rows in table.groupby("racket", sort=False):
        default_rows = rows[rows["default"]]
        if default_rows.empty:
            continue
        method = default_rows["method"].iloc[0]
        failed = failures(default_rows)
        if failed:
            out.append(("warning", f"{racket}, default method {method} (held out): the model "
                        f"fails {len(failed)} of its targets: " + "; ".join(failed) + "."))
        else:
            out.append(("verdict", f"{racket}, default method {method} (held out): every "
                        "target met."))
        for _, r in default_rows[default_rows["nrmse_by_floor"].astype(bool)].iterrows():
            out.append(("warning", f"{racket}, {method}: the {r['signal']} NRMSE "
                        f"{_fmt(r['nrmse'])} misses its target "
                        f"{_fmt(TARGETS[r['signal']]['nrmse'])} and passes only by lying at "
                        f"most {_fmt(TARGETS[r['signal']]['floor_margin'])} above the floor "
                        f"{_fmt(r['floor_nrmse'])}."))
        above = default_rows[default_rows["floor_nrmse"] > default_rows["nrmse"]]
        if len(above):
            out.append(("warning", f"{racket}: the floor lies above the held-out NRMSE of "
                        f"{method} (" + ", ".join(
                            f"{r['signal']} floor {_fmt(r['floor_nrmse'])} against "
                            f"{_fmt(r['nrmse'])}" for _, r in above.iterrows())
                        + "), so there it is no lower bound and excuses no NRMSE: the floor "
                        "perturbs the annotated impact time and place, while the held-out "
                        "strokes are scored at their extracted impact times."))
        gap = default_rows["nrmse"] - default_rows["nrmse_in_sample"]
        over = default_rows[gap > OVERFIT_MARGIN]
        if len(over):
            out.append(("warning", f"{racket}, {method}: the held-out NRMSE exceeds the "
                        "in-sample one by more than " + _fmt(OVERFIT_MARGIN) + " ("
                        + ", ".join(f"{r['signal']} {_fmt(r['nrmse'])} against "
                                    f"{_fmt(r['nrmse_in_sample'])}" for _, r in over.iterrows())
                        + "): the fit learns the strokes it is scored on; the in-sample figure "
                        "overstates it."))
        paper = rows[rows["method"] == PAPER_METHOD]
        if len(paper) and method != PAPER_METHOD:
            wrist = paper[paper["signal"] == "wrist"]
            failed = failures(paper)
            text = (f"{racket}, the paper's method ({PAPER_METHOD}): "
                    + (f"fails {len(failed)} targets" if failed else "meets every target"))
            if len(wrist):
                text += (f"; wrist held-out NRMSE {_fmt(wrist['nrmse'].iloc[0])} and correlation "
                         f"{_fmt(wrist['corr'].iloc[0])}, against "
                         f"{_fmt(default_rows.loc[default_rows['signal'] == 'wrist', 'nrmse'].min())}"
                         f" for {method}")
            out.append(("note", text + "."))
    defaults = table[table["default"]]
    n_rackets = defaults["racket"].nunique()
    n_passed = int(defaults.groupby("racket")["passed"].all().sum())
    out.insert(0, ("verdict" if n_passed == n_rackets else "warning",
                   f"The default (validated) method meets every target on {n_passed} of "
                   f"{n_rackets} rackets."))
    return out


# ------------------------------------------------------------------------------ the ablation
def ablation_table(validations: Mapping[str, Mapping]) -> pd.DataFrame | None:
    """VALIDATION.json's ``ablation`` of each racket, one row a racket and step: the change
    the step makes on the one before it and the held-out median NRMSE per signal; None when
    no racket has one.

    Parameters
    ----------
    validations : mapping of str to mapping
        Racket -> its VALIDATION.json form.

    Returns
    -------
    pandas.DataFrame or None
        Columns ``racket``, ``step``, ``change`` and a column a signal the steps have.
    """
    rows = []
    for racket, data in validations.items():
        for step in data.get("ablation") or ():
            row = {"racket": racket, "step": step.get("step", ""),
                   "change": step.get("change", "")}
            row.update({s: _number(step.get(s)) for s in SIGNALS if s in step})
            rows.append(row)
    return pd.DataFrame(rows) if rows else None


# ------------------------------------------------------------------------------ the figure
def measured_along_face(racket: str, summary: ValidationSummary,
                        measured: pd.DataFrame | None = None,
                        face_centre_mm: float | None = None) -> Figure | None:
    """The analogue of Kawazoe's Fig. 5 with measured strokes: the wrist (and elbow)
    peak-to-peak of each measured stroke against its impact location along the face, with its
    held-out prediction by the default method and by the paper's, and the two methods
    (fitted on all the strokes) along the long axis at the strokes' median speed.

    ``measured``: the stroke table (``x_mm``, ``wrist_pp_m_s2``), used for the measured
    points when ``summary`` holds no per-stroke scores (a VALIDATION.json given as a file).
    None when there is nothing to draw.

    Parameters
    ----------
    racket : str
        The racket's id, which begins the caption.
    summary : ValidationSummary
        The racket's held-out validation (its ``strokes`` and ``axis``).
    measured : pandas.DataFrame, optional
        The used strokes.
    face_centre_mm : float, optional
        The face centre, mm from the butt, drawn as a dotted line; None: not drawn.

    Returns
    -------
    Figure or None
        One panel a signal (wrist, and elbow where scored), peak-to-peak in m/s^2 on a log
        scale against x in mm from the butt.
    """
    from matplotlib.ticker import FuncFormatter

    from wristshock.figures import block, new_figure, readable_log_axis

    scores = summary.strokes
    default = summary.default_method
    shown = list(dict.fromkeys((default, PAPER_METHOD)))
    if scores is not None and len(scores):
        signals = [s for s in ("wrist", "elbow") if (scores["signal"] == s).any()]
    elif measured is not None and "wrist_pp_m_s2" in measured:
        signals = ["wrist"]
    else:
        return None
    if not signals:
        return None
    fig, axes = new_figure(7.5, 3.3 * len(signals), nrows=len(signals), squeeze=False,
                           sharex=True)
    styles = {default: ("C0", "o"), PAPER_METHOD: ("C3", "s")}
    for ax, signal in zip(axes[:, 0], signals):
        axis = summary.axis
        if axis is not None:
            for method in shown:
                line = (axis.pp.get(signal) or {}).get(method)
                if line is not None:
                    ax.plot(axis.x_mm, line, color=styles[method][0], lw=1.2,
                            ls="-" if method == default else "--",
                            label=f"{method}, fitted on all strokes, {_fmt(axis.speed_m_s)} m/s")
        if scores is not None and len(scores):
            rows = scores[scores["signal"] == signal]
            first = rows[rows["method"] == rows["method"].iloc[0]]
            ax.scatter(first["x_mm"], first["pp_measured_m_s2"], color="k", s=16, zorder=4,
                       label="measured strokes")
            for method in shown:
                held = rows[rows["method"] == method]
                if not len(held):
                    continue
                colour, marker = styles[method]
                ax.scatter(held["x_mm"], held["pp_predicted_m_s2"], marker=marker, s=22,
                           facecolor=colour if method == default else "none", edgecolor=colour,
                           linewidth=0.8, zorder=3, label=f"held-out prediction, {method}")
        else:
            ax.scatter(measured["x_mm"], measured["wrist_pp_m_s2"], color="k", s=16, zorder=4,
                       label="measured strokes")
        if face_centre_mm:
            ax.axvline(face_centre_mm, color="0.6", lw=0.8, ls=":")
        ax.set_yscale("log")
        readable_log_axis(ax)
        # plain numbers on the log axis (6, 10, 40), not 6 x 10^0
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _: ""))
        ax.set_ylabel(f"{signal} peak-to-peak (m/s^2)")
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("impact location x from the butt (mm)")
    per_stroke = ("each measured stroke (black) with its held-out prediction (filled: "
                  f"{default}, the default method; hollow: {PAPER_METHOD}, the paper's), "
                  "whatever its speed and y" if scores is not None and len(scores) else
                  "the measured strokes (black; the given VALIDATION.json holds no per-stroke "
                  "predictions)")
    return block(fig, (
        f"{racket}: peak-to-peak against impact location along the face, the analogue of "
        f"Kawazoe's Fig. 5 with measured strokes: {per_stroke}; lines: {default} (solid) and "
        f"{PAPER_METHOD} (dashed), fitted on all the strokes, along the long axis (y = 0) at "
        "the strokes' median speed. Log scale; "
        "the dotted line is the face centre."))


# ------------------------------------------------------------------------------ comparison
def validated_racket_data(results: Sequence[RacketResult]) -> tuple[list, str]:
    """The rackets' comparison data (``comparison.RacketData``) with the default (validated)
    method's sweep and held-out wrist correlation where a racket was validated, and a label
    of the methods used (``"handarm (validated)"``, ``"convolution"``...).

    A racket with a player's view takes the player's sweep and wrist correlation instead;
    one without either keeps its pipeline result's (``comparison.RacketData.of``).

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.

    Returns
    -------
    data : list of wristshock.comparison.RacketData
        One a racket, in order.
    label : str
        The method in words when all rackets share it, else ``"<racket> <method>"`` for
        each, joined by commas.
    """
    from wristshock import comparison

    data, labels = [], []
    for r in results:
        d = comparison.RacketData.of(r)
        v = r.validation
        view = r.player_view
        if view is not None:
            wrist = (view.figures.get("player") or {}).get("wrist") or {}
            d = replace(d, sweep=view.sweep, wrist_corr=float(wrist.get("corr", math.nan)))
            labels.append("the player method, each racket by the player fitted on the other "
                          "rackets' strokes" if view.left_out else
                          f"the player method ({view.label})")
        elif v is not None and v.sweep is not None:
            wrist = (v.methods.get(v.default_method) or {}).get("wrist") or {}
            d = replace(d, sweep=v.sweep, wrist_corr=float(wrist.get("corr", math.nan)))
            labels.append(f"{v.default_method} (the validated default method, fitted on all "
                          "the strokes)")
        else:
            labels.append(r.method or "")
        data.append(d)
    distinct = list(dict.fromkeys(labels))
    label = distinct[0] if len(distinct) == 1 else ", ".join(
        f"{r.racket} {lab}" for r, lab in zip(results, labels))
    return data, label


# ------------------------------------------------------------------------------ the section
def verdict_section(results: Sequence[RacketResult]) -> list[Block]:
    """The verdict (module notes): the targets, the table, what fails, the Figure 5 analogue
    of each racket. Empty when no racket was validated.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.

    Returns
    -------
    list of Block
        Also the ablation when there is one, and a note on the method the sweeps come from.
        With strokes but no validation, a heading and a warning that every figure is
        in-sample, instead of empty.
    """
    validated = {r.racket: r for r in results if r.validation is not None}
    if not validated:
        if any(r.strokes is not None for r in results):
            reasons = [n for r in results for n in r.notes if NOT_RUN in n]
            return [Heading("The verdict: held-out validation"), Paragraph(
                "The held-out validation was not run: every figure of this report is in-sample "
                "(the strokes that fitted the model score it)."
                + (" " + " ".join(reasons) if reasons else ""), "warning")]
        return []
    table = verdict_table({k: r.validation.data for k, r in validated.items()})
    folds = sorted({r.validation.folds for r in validated.values()})
    how = (f"{'/'.join(str(f) for f in folds)}-fold cross-validation over the strokes: "
           "everything fitted from strokes (multipliers, frequency scale, wrist gain and phase, "
           "the hand-arm models) is fitted on the other folds and scores the held-out one"
           if all(folds) else "a given fit scoring every stroke")
    blocks: list[Block] = [
        Heading("The verdict: held-out validation"),
        Paragraph(
            f"How well each method predicts strokes it was not fitted to ({how}). Per racket, "
            "signal and method: the median held-out NRMSE and correlation over strokes, the "
            "median predicted over measured peak-to-peak and its rank correlation over "
            "strokes, beside the in-sample NRMSE and the floor (the NRMSE the annotation "
            "errors and the sensor noise alone give; no model can be expected below it). "
            "* marks the default method, the one that validates best."),
        Paragraph(thresholds_text(), "note"),
        Table(display_table(table), caption=(
            "Held-out validation per racket, signal and method, each judged figure with its "
            "pass or FAIL; NRMSE = RMS(predicted - measured) / RMS(measured), 1 is predicting "
            "nothing."), significant=3),
    ]
    blocks.extend(Paragraph(text, kind) for kind, text in verdict_statements(table))
    ablation = ablation_table({k: r.validation.data for k, r in validated.items()})
    if ablation is not None:
        blocks.append(Table(ablation, caption=(
            "Where the error goes: the ablation, held out on the same folds, each step one "
            "change on the step before it, with the median held-out NRMSE per signal."),
            significant=3))
    for racket, r in validated.items():
        figure = measured_along_face(racket, r.validation, r.used_strokes, r.face_centre_mm)
        if figure is not None:
            blocks.append(figure)
    shown = [f"{r.racket}: {r.sweep_method}" for r in results if r.sweep_method]
    if shown:
        blocks.append(Paragraph(
            "The sweeps, face maps and sweet spots of this report come from the method that a "
            "verdict validates: " + "; ".join(shown) + (
                " (the player method where a player is available, validated by racket in the "
                "next section; else the per-session default)" if any(
                    r.player_view is not None for r in results) else "") + ".", "note"))
    return blocks


__all__ = ["PAPER_METHOD", "TARGETS", "ablation_table", "display_table", "failures",
           "measured_along_face",
           "thresholds_text", "validated_racket_data", "verdict_section", "verdict_statements",
           "verdict_table"]
