"""Sweeps along the centreline and over the face, and the sweet spots."""

import numpy as np
import pytest

from predict import (SWEEP_COLUMNS, Racket, beam_model, centreline_sweep, grid_sweep,
                     predict_strokes, racket_arm, sweet_spots)

# The uniform-beam stand-in moves its tip far more than a racket does, so near the tip the
# half-sine pulse would put more energy into the modes than the impact has: the predictor caps
# it there and says so. That is tested in test_impact.py; here it is only noise.
pytestmark = pytest.mark.filterwarnings("ignore:vibration energy reached:RuntimeWarning")


@pytest.fixture(scope="module")
def racket():
    return Racket.from_catalog("IS-10")


@pytest.fixture(scope="module")
def beam(racket):
    return beam_model(racket)


def test_centreline_sweep_rows_match_single_predictions(racket, beam):
    sweep = centreline_sweep(racket, beam, 30.0, step_mm=10.0)
    assert tuple(sweep.columns) == SWEEP_COLUMNS
    assert np.all(sweep["y_mm"] == 0) and np.all(sweep["speed_m_s"] == 30.0)
    a, _ = racket.face_semi_axes_m
    assert sweep["x_mm"].min() >= racket.face_centre_mm - a * 1e3 - 1e-9
    batch = predict_strokes(racket, beam, 30.0, sweep["x_mm"].to_numpy(), 0.0)
    np.testing.assert_allclose(sweep["wrist_pp_m_s2"], np.ptp(batch.wrist_m_s2, axis=1))
    np.testing.assert_allclose(sweep["cor"], batch.cor)
    assert np.all(sweep["wrist_wh_rms_m_s2"] > 0)


def test_sweet_spots_on_the_centreline(racket, beam):
    sweep = centreline_sweep(racket, beam, 30.0, step_mm=2.0)
    spots = sweet_spots(racket, beam, sweep)
    system = racket_arm(racket, 1.0)
    np.testing.assert_allclose(spots.cop_x_mm, system.centre_of_percussion_m(0.070) * 1e3)
    # the beam's first mode has its node at 0.7759 L (free-free uniform beam)
    np.testing.assert_allclose(spots.node_x_mm, 0.77588 * racket.length_mm, atol=1.0)
    best = sweep["wrist_pp_m_s2"].min()
    assert spots.feel_wrist_pp_m_s2 == best
    within = np.count_nonzero(sweep["wrist_pp_m_s2"] <= 1.2 * best)
    np.testing.assert_allclose(spots.feel_region_size, within * 2.0)
    assert spots.feel_region_unit == "mm"
    assert spots.max_cor == sweep["cor"].max()
    # feel and the largest COR sit between the centre of percussion and the node
    lo, hi = sorted((spots.cop_x_mm, spots.node_x_mm))
    assert lo - 10 <= spots.feel_x_mm <= hi + 10, spots
    assert lo - 10 <= spots.max_cor_x_mm <= hi + 10, spots


def test_grid_sweep_covers_the_face_at_several_speeds(racket, beam):
    sweep = grid_sweep(racket, beam, [20.0, 30.0], nx=21, ny=11)
    assert tuple(sweep.columns) == SWEEP_COLUMNS
    assert set(sweep["speed_m_s"]) == {20.0, 30.0}
    assert np.all(racket.on_face(sweep["x_mm"], sweep["y_mm"]))
    one = sweep[sweep["speed_m_s"] == 30.0]
    assert (one["y_mm"] == 0).any()  # odd ny: the centreline is a row
    spots = sweet_spots(racket, beam, one)
    assert spots.feel_region_unit == "cm^2" and spots.feel_region_size > 0
    with pytest.raises(ValueError, match=r"sweep at one speed, got speeds \[20.0, 30.0\]"):
        sweet_spots(racket, beam, sweep)
    # faster balls shake the wrist harder
    slow = sweep[sweep["speed_m_s"] == 20.0]["wrist_pp_m_s2"].to_numpy()
    assert np.all(one["wrist_pp_m_s2"].to_numpy() > slow)
