"""The figures of `wristshock ident --plots` are written."""

from ident import identify_detailed, plot


def test_all_figures_written(hammer_recording, tmp_path):
    result = identify_detailed(hammer_recording[0], max_order=20, n_boot=0)
    paths = plot.write_all(result, tmp_path / "plots")
    names = {p.name for p in paths}
    assert {"frf_G_G.png", "stabilization.png", "mode_shapes.png", "mac.png"} <= names, names
    assert all(p.stat().st_size > 1000 for p in paths), [(p, p.stat().st_size) for p in paths]
