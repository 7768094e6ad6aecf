"""The rackets compared: the paper's three claims about IS-10 tested on small made-up sweeps.

Each made-up racket has a sweep along its long axis only (y = 0), with a face centre of its
own, so that the verdicts can be worked out by hand: the fraction of the common axis where
IS-10 is above the others, the ranking by wrist shock, the tie within 5 %.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from wristshock import comparison as cmp


def _axis_sweep(centre_mm: float, half_mm: float, *, cor, power=None, wrist=None,
                step_mm: float = 1.0) -> pd.DataFrame:
    """A sweep along the long axis from centre - half to centre + half; ``cor``, ``power``
    and ``wrist`` are functions of the distance from the face centre (mm)."""
    dx = np.arange(-half_mm, half_mm + step_mm / 2, step_mm)
    frame = pd.DataFrame({"x_mm": centre_mm + dx, "y_mm": 0.0, "speed_m_s": 30.0,
                          "cor": cor(dx)})
    frame["rebound_power"] = (power or cor)(dx)
    frame["wrist_pp_m_s2"] = (wrist or (lambda d: 100.0 + 0 * d))(dx)
    return frame


def _racket(racket: str, centre_mm: float, half_mm: float = 100.0, **sweep) -> cmp.RacketData:
    return cmp.RacketData(racket=racket, f1_hz=200.0, zeta1=0.01, hand_held_multiplier=2.5,
                          sweep=_axis_sweep(centre_mm, half_mm, **sweep), face_centre_mm=centre_mm)


def _flat(value: float):
    return lambda dx: value + 0 * dx


def test_centreline_is_relative_to_the_face_centre_and_nan_outside():
    sweep = _axis_sweep(500.0, 100.0, cor=lambda dx: 0.4 + 1e-3 * dx, step_mm=10.0)
    got = cmp.centreline(sweep, 500.0, "cor", np.array([-50.0, 0.0, 35.0, 150.0]))
    np.testing.assert_allclose(got[:3], [0.35, 0.4, 0.435], rtol=1e-12)
    assert math.isnan(got[3]), got
    # off-axis rows are not on the centreline
    shifted = pd.concat([sweep, sweep.assign(y_mm=40.0, cor=9.0)], ignore_index=True)
    np.testing.assert_allclose(cmp.centreline(shifted, 500.0, "cor", np.array([0.0])), [0.4])


def test_fraction_above_counts_the_common_part_of_the_axis():
    # IS-10 above TSL only where dx > 0; TSL's sweep covers dx in [-100, 100] around its own
    # centre, IS-10's dx in [-150, 150]: the common part has 201 points, 100 of them dx > 0
    is10 = _racket("IS-10", 510.0, half_mm=150.0, cor=lambda dx: 0.45 + 1e-4 * dx)
    tsl = _racket("TSL", 530.0, half_mm=100.0, cor=_flat(0.45))
    frac = cmp.fraction_above(is10, [tsl], "cor")
    np.testing.assert_allclose(frac, 100 / 201, rtol=1e-12)
    text = " ".join(cmp.conclusion_statements([is10, tsl]))
    assert "coefficient of restitution over the face: not supported: IS-10 has the highest " \
           "coefficient of restitution at only 50% of the compared points" in text, text
    # a sweep without the quantity, or with fewer than three common points, gives no fraction
    assert cmp.fraction_above(is10, [cmp.RacketData("TSL")], "cor") is None
    far = _racket("TSL", 530.0, half_mm=0.5, cor=_flat(0.4))
    assert cmp.fraction_above(is10, [far], "cor") is None


@pytest.mark.parametrize("drop, verdict", [
    (0.0, "supported: IS-10 has the highest rebound power at every compared point"),
    (0.02, "partly supported: IS-10 has the highest rebound power at 83% of the compared points"),
])
def test_rebound_power_verdict_follows_the_fraction(drop, verdict):
    # IS-10 0.01 above the others up to dx = 100.5 mm and ``drop`` lower beyond: with 0.02 it
    # is below there; the common part of the axis is the comparison's [-150, 150], 301
    # points, 251 of them at dx <= 100 (83 %)
    is10 = _racket("IS-10", 500.0, half_mm=200.0, cor=_flat(0.5),
                   power=lambda dx: np.where(dx <= 100.5, 0.41, 0.41 - drop))
    others = [_racket(r, c, half_mm=200.0, cor=_flat(0.4), power=_flat(0.4))
              for r, c in (("TSL", 520.0), ("EOS120A", 490.0))]
    frac = cmp.fraction_above(is10, others, "rebound_power")
    np.testing.assert_allclose(frac, 1.0 if drop == 0 else 251 / 301, rtol=1e-12)
    text = " ".join(cmp.conclusion_statements([is10, *others]))
    assert f"Higher rebound power over the face: {verdict}" in text, (frac, text)


def _three(wrist_is10: float, wrist_tsl: float = 100.0, wrist_eos: float = 120.0):
    return [_racket("IS-10", 510.0, cor=_flat(0.47), wrist=_flat(wrist_is10)),
            _racket("TSL", 530.0, cor=_flat(0.45), wrist=_flat(wrist_tsl)),
            _racket("EOS120A", 500.0, cor=_flat(0.44), wrist=_flat(wrist_eos))]


@pytest.mark.parametrize("wrist_is10, expected", [
    (150.0, ("IS-10 ranks 3 of 3 on predicted wrist peak-to-peak over the face (150 m/s^2; "
             "TSL has the least, 100 m/s^2; ratio to the best passive racket 1.50)")),
    (110.0, ("IS-10 ranks 2 of 3 on predicted wrist peak-to-peak over the face (110 m/s^2; "
             "TSL has the least, 100 m/s^2; ratio to the best passive racket 1.10)")),
    (80.0, ("IS-10 has the least predicted wrist peak-to-peak over the face (80 m/s^2 "
            "against the best passive racket's 100 m/s^2): on this measure these data do not "
            "support")),
    (98.0, ("IS-10 is on a par with the best passive racket on predicted wrist peak-to-peak "
            "over the face (98 against 100 m/s^2, ratio 0.98, within 5%)")),
    (104.9, "IS-10 is on a par with the best passive racket"),
])
def test_wrist_shock_is_ranked_with_a_tie_band(wrist_is10, expected):
    text = " ".join(cmp.conclusion_statements(_three(wrist_is10)))
    assert expected in text, text
    assert "coefficient of restitution over the face: supported" in text, text


def test_measured_shock_per_speed_uses_only_the_used_strokes():
    rackets = _three(100.0)
    speeds = np.array([20.0, 25.0, 30.0])
    strokes = {"IS-10": [10.0, 12.0, 14.0], "TSL": [5.0, 6.0, 7.0], "EOS120A": [8.0, 8.0, 8.0]}
    with_strokes = []
    for r in rackets:
        used = pd.DataFrame({"speed_m_s": speeds, "wrist_pp_m_s2": np.array(strokes[r.racket]) * speeds,
                             "grip_pp_m_s2": 4 * np.array(strokes[r.racket]) * speeds})
        with_strokes.append(cmp.RacketData(**{**r.__dict__, "used_strokes": used}))
    table = cmp.comparison_table(with_strokes).set_index("racket")
    np.testing.assert_allclose(table["measured_wrist_pp_per_speed"], [12.0, 6.0, 8.0], rtol=1e-12)
    np.testing.assert_allclose(table["measured_grip_pp_per_speed"], [48.0, 24.0, 32.0], rtol=1e-12)
    np.testing.assert_allclose(table["wrist_pp_m_s2_face_mean"], [100.0, 100.0, 120.0], rtol=1e-12)
    np.testing.assert_allclose(table["cor_centre"], [0.47, 0.45, 0.44], rtol=1e-12)
    text = " ".join(cmp.conclusion_statements(with_strokes))
    assert ("IS-10 ranks 3 of 3 on measured wrist peak-to-peak per unit speed (12 (m/s^2)/(m/s); "
            "TSL has the least, 6 (m/s^2)/(m/s); ratio to the best passive racket 2.00)"
            ) in text, text


def test_a_prediction_that_does_not_follow_is_cautioned():
    rackets = _three(150.0)
    poor = [cmp.RacketData(**{**r.__dict__, "wrist_corr": c})
            for r, c in zip(rackets, (0.9, 0.3, math.nan))]
    text = " ".join(cmp.conclusion_statements(poor))
    assert "Caution: for TSL the predicted wrist waveform does not follow" in text, text
    assert "Caution" not in " ".join(cmp.conclusion_statements(rackets))


def test_the_comparison_needs_is10_and_another_racket():
    only = [_racket("TSL", 530.0, cor=_flat(0.45)), _racket("EOS120A", 500.0, cor=_flat(0.44))]
    assert cmp.conclusion_statements(only) == [
        "The comparison needs IS-10 and at least one other racket; these data do not have them."]
    assert "needs IS-10" in cmp.conclusion_statements(_three(100.0)[:1])[0]


def test_paper_modes_are_matched_by_frequency_within_ten_percent():
    f_paper, zeta_paper = cmp.match_paper_modes("IS-10", np.array([204.0, 300.0, 480.0]))
    np.testing.assert_allclose(f_paper, [205.0, np.nan, 493.0])
    np.testing.assert_allclose(zeta_paper, [0.014, np.nan, 0.003])
    assert cmp.match_paper_modes("NOPE", np.array([200.0])) is None
