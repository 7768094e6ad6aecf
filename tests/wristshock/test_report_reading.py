"""The report for a reader: the verdict at a glance, the held-out waveforms of the validated
method, and figures that carry their units and say what they leave out.

Made-up validations whose passes and failures are known by hand, and the beam model's
centreline shapes checked against the caption that names the flat ones. (The held-out
windows are tested with the cross-validation, tests/predict/validation/test_crossval.py.)
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from wristshock import figures, report_glance, report_players
from wristshock.report import Heading, Paragraph, Table
from wristshock.results import RacketResult, ValidationSummary

# the beam model's sweeps cap an impact or two near the tip (a warning the sweep's test checks)
pytestmark = pytest.mark.filterwarnings("ignore:vibration energy reached:RuntimeWarning")


def _figures(nrmse, ratio=1.0, rho=0.95):
    return {"nrmse": nrmse, "corr": 0.9, "pp_ratio": ratio, "pp_spearman": rho,
            "nrmse_in_sample": nrmse, "n_strokes": 20}


def _validation(racket: str, **methods) -> dict:
    return {"format": "wristshock-validation/1", "racket": racket, "folds": 5,
            "n_strokes_used": 20, "default_method": "handarm", "methods": methods,
            "floor": {"grip": {"nrmse": 0.1}, "wrist": {"nrmse": 0.1}, "elbow": {"nrmse": 0.1}}}


def _result(racket, validation=None, player=None):
    from ident import ModalModel

    # the glance reads these fields of a ``PlayerView`` only
    view = None if player is None else SimpleNamespace(
        racket=racket, left_out=True, figures={"player": player},
        strokes=pd.DataFrame({"stroke": [0]}))
    return RacketResult(racket=racket, model=ModalModel.__new__(ModalModel),
                        validation=None if validation is None else ValidationSummary(
                            data=validation), player_view=view)


def test_the_glance_says_per_racket_what_passed_and_what_failed():
    passes = _validation("TSL", handarm={s: _figures(0.2) for s in ("grip", "wrist", "elbow")})
    fails = _validation("IS-10", handarm={"grip": _figures(0.2), "wrist": _figures(0.2),
                                          "elbow": _figures(0.2, ratio=0.79)})
    good = {"grip": {"nrmse": 0.2}, "wrist": {"nrmse": 0.2, "pp_ratio": 1.0},
            "elbow": {"nrmse": 0.2}}
    bad = {"grip": {"nrmse": 0.316}, "wrist": {"nrmse": 0.2, "pp_ratio": 1.3},
           "elbow": {"nrmse": 0.2}}
    results = [_result("TSL", passes, good), _result("IS-10", fails, bad)]
    run = SimpleNamespace(result=SimpleNamespace(ranking={"measured": ["TSL", "IS-10"],
                                                          "predicted": ["IS-10", "TSL"]}))
    blocks = report_glance.glance_section(results, run)
    assert isinstance(blocks[0], Heading) and blocks[0].text == "At a glance", blocks
    sentence, table = blocks[1], blocks[2]
    assert isinstance(sentence, Paragraph) and sentence.kind == "warning", sentence
    assert "meets every target on 1 of 2 rackets" in sentence.text, sentence.text
    assert "does NOT rank the rackets by wrist shock as measured" in sentence.text, sentence.text
    assert isinstance(table, Table)
    rows = table.frame.set_index("racket")
    assert rows.loc["TSL", "by stroke"] == "pass" and rows.loc["IS-10", "by stroke"] == "FAIL"
    assert rows.loc["IS-10", "what fails (by stroke)"] == \
        "elbow peak-to-peak ratio 0.79 (target 0.8 to 1.25)", rows
    assert rows.loc["IS-10", "what fails (player)"] == (
        "grip NRMSE 0.316 (target <= 0.3); wrist peak-to-peak ratio 1.3 (target 0.85 to 1.2)"), rows
    assert rows.loc["TSL", "player, held out by racket"] == "pass", rows


def test_the_glance_agrees_with_the_player_section():
    bad = {"grip": {"nrmse": 0.41}, "wrist": {"nrmse": 0.29, "pp_ratio": 1.0},
           "elbow": {"nrmse": 0.36}}
    failed = report_players.failures(bad)
    assert failed == ["grip NRMSE 0.41 (target <= 0.3)", "elbow NRMSE 0.36 (target <= 0.35)"]
    # exactly at the target passes, as the held-out table judges it
    assert report_players.failures({"grip": {"nrmse": 0.30}}) == []


def test_without_a_held_out_verdict_the_first_screen_says_so():
    from predict import Racket, beam_model

    plain = RacketResult(racket="TSL", model=beam_model(Racket.from_catalog("TSL")))
    blocks = report_glance.glance_section([plain])
    assert blocks[0].text == "At a glance" and blocks[1].kind == "warning", blocks
    assert "Nothing in this report is held out" in blocks[1].text, blocks[1].text
    assert blocks[2].frame["held out"].tolist() == ["not run"], blocks[2].frame


# ------------------------------------------------------------------------------ the figures
def test_a_log_axis_within_one_decade_gets_several_labels():
    fig, ax = figures.new_figure(4, 3)
    ax.plot([3.0, 40.0], [3.0, 40.0])
    ax.set_yscale("log")
    figures.readable_log_axis(ax)
    fig.canvas.draw()
    labels = [t.get_text() for t in ax.get_yticklabels()
              if t.get_text() and 3.0 <= t.get_position()[1] <= 40.0]
    assert labels == ["5", "10", "20"], labels


def test_mode_shapes_name_the_modes_flat_on_the_centreline():
    from predict import Racket, beam_model

    model = beam_model(Racket.from_catalog("IS-10"))
    flat = figures.flat_on_centreline(model)
    shapes = model.mode_shapes(model.responses[0])
    on_axis = [p for p in shapes.index if abs(float(model.points[p].get("y_mm", 0.0))) < 1e-6]
    # a torsion mode of the beam has A_GG = 0 at the grip point: its phi is 0/0 there, NaN
    largest = np.abs(np.nan_to_num(shapes.loc[on_axis].to_numpy(float))).max(axis=0)
    expected = [float(f) for f, a in zip(model.f_hz, largest) if a < 0.05 * largest.max()]
    # the beam model's torsion modes do not move on the centreline at all
    assert flat == expected and len(flat) >= 1, (flat, largest)
    caption = figures.mode_shapes(model, "IS-10").caption
    assert f"The modes at {', '.join(f'{f:.1f}' for f in flat)} Hz are flat lines here" \
        in caption and "torsion" in caption, caption


def test_the_face_map_bar_matches_the_map_and_the_units_do_not_share_a_side():
    from predict import Racket, beam_model, grid_sweep, sweet_spots
    from predict import plot

    racket = Racket.from_catalog("IS-10")
    model = beam_model(racket)
    grid = grid_sweep(racket, model, 30.0, nx=15, ny=9)
    strokes = pd.DataFrame({"x_mm": [500.0, 520.0], "y_mm": [0.0, 10.0]})
    fig = plot.face_map(racket, grid, sweet_spots(racket, model, grid), strokes=strokes)
    fig.canvas.draw()
    ax, cax = fig.axes[0], fig.axes[0].child_axes[0]
    map_box, bar_box = ax.get_position(), cax.get_window_extent().transformed(
        fig.transFigure.inverted())
    # the map's drawn box (after the equal aspect) against the bar
    drawn = ax.get_window_extent().transformed(fig.transFigure.inverted())
    np.testing.assert_allclose([bar_box.y0, bar_box.y1], [drawn.y0, drawn.y1], atol=2e-3,
                               err_msg=f"bar {bar_box}, map {drawn} (position {map_box})")
    assert cax.yaxis.get_ticks_position() == "left", cax.yaxis.get_ticks_position()
    labels = [h.get_label() for h in ax.get_legend().legend_handles]
    assert "within 20 % of the best feel" in labels and "measured strokes" in labels, labels
    plot.close(fig)
