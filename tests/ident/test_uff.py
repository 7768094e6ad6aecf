"""UFF 58 FRFs in and out, UFF 55 modes out (through pyuff)."""

from pathlib import Path

import numpy as np
import pyuff
import pytest

from ident import identify_detailed
from ident.uff import UFFError, read_frfs, write_frfs, write_modes

DATA = Path(__file__).parent.parent / "data" / "ident"


def test_pyuff_file_reads_as_accelerance_row():
    frfs, points = read_frfs(DATA / "pyuff_frf.uff")
    assert frfs.kind == "accelerance"
    assert frfs.responses == ("1", "1", "1") and frfs.points == ("1", "2", "3")
    assert frfs.freq_hz[0] == 1.0 and frfs.freq_hz[-1] == 1000.0, frfs.freq_hz[[0, -1]]
    ref = np.genfromtxt(DATA / "meas_point_2.txt", dtype=complex)[1:]
    np.testing.assert_allclose(frfs.frf[1], ref, rtol=1e-5, atol=1e-9)
    assert set(points) == {"1", "2", "3"}


def test_frf_round_trip_keeps_names_kind_and_window(hammer_recording, tmp_path):
    result = identify_detailed(hammer_recording[0], max_order=20, n_boot=0)
    out = write_frfs(tmp_path / "frfs.uff", result.frfs, points=result.model.points)
    back, points = read_frfs(out)
    assert back.responses == result.frfs.responses and back.points == result.frfs.points
    assert back.kind == result.frfs.kind
    np.testing.assert_allclose(back.decay_rate_1_s, result.frfs.decay_rate_1_s, rtol=1e-12)
    np.testing.assert_allclose(back.frf, result.frfs.frf, rtol=1e-4,
                               atol=1e-4 * np.abs(result.frfs.frf).max())
    assert points["P02"]["x_mm"] == pytest.approx(300.0)
    modes = write_modes(tmp_path / "modes.uff", result.model)
    sets = pyuff.UFF(str(modes)).read_sets()
    shapes = [s for s in sets if s["type"] == 55]
    assert len(shapes) == result.model.n_modes, len(shapes)
    np.testing.assert_allclose([s["freq"] for s in shapes], result.model.f_hz, rtol=1e-5)


def test_file_without_frfs_is_an_error(tmp_path):
    path = tmp_path / "nodes.uff"
    pyuff.UFF(str(path)).write_sets([pyuff.prepare_15(node_nums=[1], def_cs=[0], disp_cs=[0],
                                                      color=[1], x=[0.0], y=[0.0], z=[0.0])],
                                    mode="add")
    with pytest.raises(UFFError, match="no dataset 58 with func_type 4"):
        read_frfs(path)


def test_uff_without_driving_point_is_an_error(tmp_path):
    from ident import IdentError, identify

    frfs, _ = read_frfs(DATA / "pyuff_frf.uff")
    cross = frfs.select([1, 2])  # response 1, hammer at 2 and 3: no 1/1
    path = write_frfs(tmp_path / "cross.uff", cross)
    with pytest.raises(IdentError, match="no driving point"):
        identify(path)


def test_pyuff_model_fits_the_measured_frfs():
    from ident import identify

    model = identify(DATA / "pyuff_frf.uff", band_hz=(10, 1000))
    corr = [c["frac"] for c in model.quality["frf_correlation"]]
    assert min(corr) > 0.98, model.quality["frf_correlation"]
    assert np.all(model.modes["mpc_1"] > 0.98), model.modes
    # Measured data: the "driving point" 1/1 has modal constants of alternating sign (a real
    # collocated driving point has A = phi^2 > 0), so its mode shapes are NaN where A < 0.
    a_driving = model.constants("1").loc["1"].to_numpy()
    shapes = model.mode_shapes("1").loc["1"].to_numpy()
    np.testing.assert_allclose(shapes[a_driving > 0] ** 2, a_driving[a_driving > 0], rtol=1e-12)
    assert np.all(np.isnan(shapes[a_driving <= 0])), shapes
