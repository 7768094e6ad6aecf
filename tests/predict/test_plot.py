"""The predictor's figures render (Agg) and are written atomically."""

import pytest

from predict import Racket, beam_model, centreline_sweep, grid_sweep, sweet_spots
from predict import plot

pytestmark = pytest.mark.filterwarnings("ignore:vibration energy reached:RuntimeWarning")


def test_figures_4_5_and_the_face_map(tmp_path):
    rackets = {rid: Racket.from_catalog(rid) for rid in ("IS-10", "TSL")}
    models = {rid: beam_model(r) for rid, r in rackets.items()}
    r, m = rackets["IS-10"], models["IS-10"]
    fig4 = plot.figure4(r, m, [450.0, 509.0, 560.0], path=tmp_path / "f4.png")
    assert len(fig4.axes) == 3
    lines = {rid: centreline_sweep(rackets[rid], models[rid], 30.0, step_mm=10.0) for rid in rackets}
    fig5 = plot.figure5(lines, path=tmp_path / "f5.png")
    assert len(fig5.axes[0].lines) == 2
    grid = grid_sweep(r, m, 30.0, nx=15, ny=9)
    fig6 = plot.face_map(r, grid, sweet_spots(r, m, grid), path=tmp_path / "map.png")
    plot.close(fig4, fig5, fig6)
    for name in ("f4.png", "f5.png", "map.png"):
        assert (tmp_path / name).stat().st_size > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f4.png", "f5.png", "map.png"]
