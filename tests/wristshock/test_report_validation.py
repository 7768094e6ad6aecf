"""The report's verdict: the held-out figures of small made-up VALIDATION.json forms judged
against issue 12's targets, the statements that say where the model fails, the Figure 5
analogue drawn, and the rackets' comparison given the validated method's sweep.

The made-up figures sit on either side of each target, so that every pass and fail is known
by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from wristshock import report_validation as rv
from wristshock.report import Figure, Paragraph, Table
from wristshock.results import AxisPeaks, RacketResult, ValidationSummary


def _figures(nrmse, corr=0.9, ratio=1.0, rho=0.95, in_sample=None, n=20):
    return {"nrmse": nrmse, "corr": corr, "pp_ratio": ratio, "pp_spearman": rho,
            "nrmse_in_sample": nrmse if in_sample is None else in_sample, "n_strokes": n}


def _validation(**methods) -> dict:
    """A VALIDATION.json form; the floor: grip 0.22, wrist 0.10, elbow 0.12."""
    return {"format": "wristshock-validation/1", "racket": "TSL", "folds": 5,
            "n_strokes_used": 20, "default_method": "handarm", "methods": methods,
            "floor": {"grip": {"nrmse": 0.22}, "wrist": {"nrmse": 0.10},
                      "elbow": {"nrmse": 0.12}}}


GOOD = _validation(
    handarm={"grip": _figures(0.26), "wrist": _figures(0.30), "elbow": _figures(0.38)},
    kawazoe={"grip": _figures(0.60, corr=-0.1), "wrist": _figures(0.95, corr=0.25, ratio=0.25,
                                                                   rho=0.62)})


def _row(table, racket, signal, method):
    rows = table[(table["racket"] == racket) & (table["signal"] == signal)
                 & (table["method"] == method)]
    assert len(rows) == 1, (racket, signal, method, table)
    return rows.iloc[0]


def test_every_target_met_passes_and_the_grip_may_lean_on_the_floor():
    table = rv.verdict_table({"TSL": GOOD})
    # the default method first within each signal, every signal of every method
    assert list(table["method"][:2]) == ["handarm", "kawazoe"], table
    assert len(table) == 5, table
    grip = _row(table, "TSL", "grip", "handarm")
    # 0.26 > 0.25, but at most 0.05 above the floor 0.22: a pass
    assert grip["nrmse_pass"] is True or grip["nrmse_pass"] == True, grip  # noqa: E712
    np.testing.assert_allclose(grip["floor_nrmse"], 0.22)
    assert all(bool(_row(table, "TSL", s, "handarm")["passed"]) for s in rv.SIGNALS), table
    paper = _row(table, "TSL", "wrist", "kawazoe")
    assert (bool(paper["nrmse_pass"]), bool(paper["pp_ratio_pass"]),
            bool(paper["pp_spearman_pass"]), bool(paper["passed"])) == (False, False, False,
                                                                           False), paper


@pytest.mark.parametrize("signal, figures, failed", [
    ("wrist", _figures(0.36), "nrmse"),
    ("wrist", _figures(0.30, ratio=0.79), "pp_ratio"),
    ("wrist", _figures(0.30, ratio=1.26), "pp_ratio"),
    ("wrist", _figures(0.30, rho=0.89), "pp_spearman"),
    ("grip", _figures(0.28), "nrmse"),        # above 0.25 and 0.06 above the floor
    ("grip", _figures(0.21), None),           # below 0.25: the floor 0.22 does not matter
    ("elbow", _figures(0.41), "nrmse"),
    ("elbow", _figures(0.30, rho=0.5), "pp_spearman"),
])
def test_one_figure_past_its_target_fails_that_cell_and_the_row(signal, figures, failed):
    methods = {s: _figures(0.2) for s in rv.SIGNALS}
    methods[signal] = figures
    table = rv.verdict_table({"TSL": _validation(handarm=methods)})
    row = _row(table, "TSL", signal, "handarm")
    verdicts = {k: bool(row[f"{k}_pass"]) for k in ("nrmse", "pp_ratio", "pp_spearman")}
    assert verdicts == {k: k != failed for k in verdicts}, (signal, figures, verdicts)
    if failed is None:
        assert bool(row["passed"]) and not bool(row["nrmse_by_floor"]), row
        return
    assert not bool(row["passed"]), row
    shown = rv.display_table(table)
    cell = {"nrmse": "NRMSE held out", "pp_ratio": "p-p ratio", "pp_spearman": "p-p rank"}[failed]
    marks = shown.loc[shown["signal"] == signal, cell].iloc[0]
    assert marks.endswith("FAIL"), (cell, marks)
    statements = dict((text, kind) for kind, text in rv.verdict_statements(table))
    failing = [t for t in statements if t.startswith("TSL, default method handarm")]
    assert failing and statements[failing[0]] == "warning", statements
    assert "fails 1 of its targets" in failing[0], failing


def test_missing_figures_are_not_judged_and_a_missing_signal_is_absent():
    methods = {"grip": _figures(0.2), "wrist": dict(_figures(0.2), pp_spearman=None)}
    table = rv.verdict_table({"TSL": _validation(handarm=methods)})
    assert set(table["signal"]) == {"grip", "wrist"}, table
    wrist = _row(table, "TSL", "wrist", "handarm")
    assert wrist["pp_spearman_pass"] is None and math.isnan(wrist["pp_spearman"]), wrist
    shown = rv.display_table(table)
    assert shown.loc[shown["signal"] == "wrist", "p-p rank"].iloc[0] == "n/a", shown


def test_statements_say_where_it_fails_overfits_and_how_the_paper_does():
    bad = _validation(
        handarm={"grip": _figures(0.40, in_sample=0.30), "wrist": _figures(0.30)},
        kawazoe={"grip": _figures(0.60), "wrist": _figures(0.95, corr=0.25, ratio=0.25)})
    table = rv.verdict_table({"TSL": bad, "IS-10": GOOD})
    statements = rv.verdict_statements(table)
    text = " | ".join(t for _, t in statements)
    assert statements[0] == ("warning", "The default (validated) method meets every target on "
                                        "1 of 2 rackets."), statements
    assert "TSL, default method handarm (held out): the model fails 1 of its targets: grip " \
           "NRMSE 0.4 (target <= 0.25 or at most floor + 0.05)." in text, text
    assert "TSL, handarm: the held-out NRMSE exceeds the in-sample one by more than 0.05 " \
           "(grip 0.4 against 0.3)" in text, text
    assert "IS-10, default method handarm (held out): every target met." in text, text
    assert "TSL, the paper's method (kawazoe): fails 3 targets; wrist held-out NRMSE 0.95 " \
           "and correlation 0.25, against 0.3 for handarm." in text, text


def test_thresholds_are_stated():
    text = rv.thresholds_text()
    for part in ("grip NRMSE <= 0.25 or at most floor + 0.05", "wrist NRMSE <= 0.35",
                 "elbow NRMSE <= 0.4", "0.8 to 1.25", ">= 0.9"):
        assert part in text, (part, text)


def _summary(with_scores=True) -> ValidationSummary:
    rng = np.random.default_rng(0)
    x_mm = rng.uniform(450.0, 600.0, 12)
    rows = []
    for method, scale in (("handarm", 1.0), ("kawazoe", 0.25)):
        for signal in ("wrist", "elbow"):
            for stroke, x in enumerate(x_mm):
                measured = 400.0 + x
                rows.append({"method": method, "fold": stroke % 5, "stroke": stroke,
                             "signal": signal, "nrmse": 0.3, "corr": 0.9,
                             "pp_predicted_m_s2": scale * measured, "pp_measured_m_s2": measured,
                             "x_mm": x, "y_mm": 0.0, "speed_m_s": 30.0})
    x_axis = np.linspace(440.0, 610.0, 9)
    axis = AxisPeaks(speed_m_s=30.0, x_mm=x_axis, pp={
        "wrist": {"handarm": 400.0 + x_axis, "kawazoe": 100.0 + 0 * x_axis},
        "elbow": {"handarm": 300.0 + x_axis}})
    return ValidationSummary(data=GOOD, strokes=pd.DataFrame(rows) if with_scores else None,
                             axis=axis)


@pytest.mark.parametrize("with_scores", [True, False])
def test_the_figure5_analogue_is_drawn(with_scores):
    measured = pd.DataFrame({"x_mm": [500.0, 550.0], "wrist_pp_m_s2": [900.0, 950.0]})
    figure = rv.measured_along_face("TSL", _summary(with_scores), measured, 520.0)
    assert isinstance(figure, Figure) and figure.data.startswith(b"\x89PNG"), figure
    assert "Kawazoe's Fig. 5" in figure.caption and "handarm" in figure.caption, figure.caption
    if with_scores:
        assert "held-out prediction" in figure.caption, figure.caption
    else:
        assert "no per-stroke predictions" in figure.caption, figure.caption


def test_the_verdict_section_leads_with_the_table_and_the_targets():
    from ident import ModalModel

    model = ModalModel.__new__(ModalModel)  # the section reads no modal figure
    result = RacketResult(racket="TSL", model=model, validation=_summary())
    blocks = rv.verdict_section([result])
    kinds = [type(b).__name__ for b in blocks]
    assert kinds[:4] == ["Heading", "Paragraph", "Paragraph", "Table"], kinds
    assert isinstance(blocks[3], Table) and "verdict" in blocks[3].frame.columns
    assert any(isinstance(b, Figure) for b in blocks), kinds
    assert any(isinstance(b, Paragraph) and b.kind == "verdict" for b in blocks), kinds
    # no validation but strokes: said plainly that every figure is in-sample
    plain = RacketResult(racket="TSL", model=model, strokes=pd.DataFrame({"stroke": [0]}))
    blocks = rv.verdict_section([plain])
    assert "not run" in blocks[1].text and blocks[1].kind == "warning", blocks
    assert rv.verdict_section([RacketResult(racket="TSL", model=model)]) == []


def test_a_pass_by_the_floor_is_marked_and_a_floor_above_the_error_excuses_nothing():
    data = _validation(handarm={"grip": _figures(0.46), "wrist": _figures(0.24)})
    data["floor"]["grip"]["nrmse"] = 0.43
    table = rv.verdict_table({"TSL": data})
    grip = _row(table, "TSL", "grip", "handarm")
    assert bool(grip["nrmse_pass"]) and bool(grip["nrmse_by_floor"]), grip
    assert not bool(_row(table, "TSL", "wrist", "handarm")["nrmse_by_floor"])
    shown = rv.display_table(table)
    assert shown.loc[shown["signal"] == "grip", "NRMSE held out"].iloc[0] == "0.46 pass (floor)"
    text = " | ".join(t for _, t in rv.verdict_statements(table))
    assert "the grip NRMSE 0.46 misses its target 0.25 and passes only by lying at most 0.05 " \
           "above the floor 0.43" in text, text
    # a floor above the held-out NRMSE (the sample strokes' grip: 0.86 against 0.46) is no
    # lower bound: the grip is judged by 0.25 alone, and fails
    data["floor"]["grip"]["nrmse"] = 0.86
    table = rv.verdict_table({"TSL": data})
    grip = _row(table, "TSL", "grip", "handarm")
    assert not bool(grip["nrmse_pass"]) and not bool(grip["nrmse_by_floor"]), grip
    text = " | ".join(t for _, t in rv.verdict_statements(table))
    assert "the floor lies above the held-out NRMSE of handarm (grip floor 0.86 against " \
           "0.46), so there it is no lower bound" in text, text
    assert "fails 1 of its targets: grip NRMSE 0.46" in text, text


def test_a_validation_that_could_not_run_says_why():
    from ident import ModalModel
    from wristshock import pipeline

    note = (f"OWN-1: UserWarning: {pipeline.VALIDATION_NOT_RUN}: strokes.mcap: 9 usable "
            "strokes for 5 folds")
    r = RacketResult(racket="OWN-1", model=ModalModel.__new__(ModalModel),
                     strokes=pd.DataFrame({"stroke": [0]}), notes=(note,))
    blocks = rv.verdict_section([r])
    assert blocks[1].kind == "warning" and note in blocks[1].text, blocks[1]


def test_the_ablation_is_tabled_per_racket_and_step():
    data = dict(GOOD, ablation=[
        {"step": "paper", "change": "equation 2", "grip": 1.4, "wrist": 1.02},
        {"step": "handarm", "change": "hand-arm models", "grip": 0.46, "wrist": 0.23,
         "elbow": 0.31}])
    table = rv.ablation_table({"TSL": data, "IS-10": GOOD})
    assert list(table["step"]) == ["paper", "handarm"], table
    np.testing.assert_allclose(table["wrist"], [1.02, 0.23])
    assert math.isnan(table["elbow"].iloc[0]), table
    assert rv.ablation_table({"IS-10": GOOD}) is None


def test_the_comparison_takes_the_validated_methods_sweep():
    from types import SimpleNamespace

    # what the comparison reads of a modal model
    model = SimpleNamespace(f_hz=np.array([200.0]), zeta=np.array([0.01]), n_modes=1)
    sweep = pd.DataFrame({"x_mm": [500.0, 520.0], "y_mm": 0.0, "wrist_pp_m_s2": [1.0, 2.0]})
    validated = pd.DataFrame({"x_mm": [500.0, 520.0], "y_mm": 0.0,
                              "wrist_pp_m_s2": [600.0, 700.0]})
    plain = RacketResult(racket="IS-10", model=model, sweep=sweep)
    checked = RacketResult(racket="TSL", model=model, sweep=sweep,
                           validation=ValidationSummary(data=GOOD, sweep=validated))
    data, label = rv.validated_racket_data([plain, checked])
    assert [d.racket for d in data] == ["IS-10", "TSL"], data
    np.testing.assert_allclose(data[0].sweep["wrist_pp_m_s2"], [1.0, 2.0])
    np.testing.assert_allclose(data[1].sweep["wrist_pp_m_s2"], [600.0, 700.0])
    np.testing.assert_allclose(data[1].wrist_corr, 0.9)   # the held-out wrist correlation
    assert "TSL handarm (the validated default method" in label, label
