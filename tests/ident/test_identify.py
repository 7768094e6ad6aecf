"""The whole identification against known answers, the command line, and bad input."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import recordings
from ident import HitSettings, IdentError, ModalModel, identify, identify_detailed
from ident.rfp import RFPError
from wristshock import cli

DATA = Path(__file__).parent.parent / "data" / "ident"
PYUFF_F_HZ = np.array([51.5, 142.2, 278.7, 460.4, 687.2, 958.5])  # PROVENANCE.md


def _mac(a, b):
    return float(np.dot(a, b) ** 2 / (np.dot(a, a) * np.dot(b, b)))


def test_known_modes_and_constants_come_back(hammer_recording):
    path, truth = hammer_recording
    model = identify(path)
    f_true = np.array([m["f_hz"] for m in truth["modes"]])
    z_true = np.array([m["zeta"] for m in truth["modes"]])
    assert model.n_modes == f_true.size, model.modes
    np.testing.assert_allclose(model.f_hz, f_true, rtol=1e-3)
    np.testing.assert_allclose(model.zeta, z_true, rtol=0.05)
    table = model.constants("G")
    for k in range(f_true.size):
        est = np.array([table.loc[p, k] for p in truth["modal_constants"]["G"]])
        ref = np.array([v[k] for v in truth["modal_constants"]["G"].values()])
        np.testing.assert_allclose(np.linalg.norm(est), np.linalg.norm(ref), rtol=0.03)
        assert _mac(est, ref) >= 0.99, (k, est, ref)
    lo, hi = model.modes["f_ci95_lo_hz"].to_numpy(), model.modes["f_ci95_hi_hz"].to_numpy()
    assert np.all(np.isfinite(lo) & (lo <= hi)), model.modes
    np.testing.assert_allclose((lo + hi) / 2, model.f_hz, atol=3 * (hi - lo).max() + 1e-6)
    np.testing.assert_allclose(hi - lo, 0, atol=1e-3 * f_true.min())
    hits = model.quality["hits"]
    assert hits["used"] == 12, hits
    assert {k: v for k, v in hits["rejected"].items() if v} == {
        "double_hit": 1, "overload": 1, "low_force": 1}, hits


def test_recording_object_is_a_source(hammer_recording):
    path, _ = hammer_recording
    model = identify(recordings.read(path), max_order=30)
    assert model.n_modes == 4, model.modes
    assert model.provenance["sha256"], model.provenance


def test_cli_pyuff_frfs_give_the_six_published_modes(tmp_path, capsys):
    out = tmp_path / "pyuff_model.json"
    status = cli.main(["ident", str(DATA / "pyuff_frf.uff"), "-o", str(out), "--band", "10",
                       "1000", "--no-progress"])
    assert status == 0
    model = ModalModel.load(out)
    assert model.n_modes == 6, model.modes
    np.testing.assert_allclose(model.f_hz, PYUFF_F_HZ, rtol=1e-3)
    assert np.all(model.zeta < 0.001), model.zeta
    text = capsys.readouterr().out
    assert "958." in text and "wrote" in text, text
    data = json.loads(out.read_text())
    assert data["format"] == "wristshock-modal/1"
    assert len(data["modal_constants"]["1"]["1"]) == 6, data["modal_constants"]


def test_cli_help_works(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["ident", "--help"])
    assert exc.value.code == 0
    assert "--max-order" in capsys.readouterr().out


def test_wrong_kind_is_an_error(make_recording, tmp_path):
    path = tmp_path / "strokes.mcap"
    make_recording(path, kind="strokes", hits_per_point=1)
    with pytest.raises(IdentError, match="kind 'hammer_test', got 'strokes'"):
        identify(path)


def test_cli_bad_input_exits_2(make_recording, tmp_path, capsys):
    path = tmp_path / "strokes.mcap"
    make_recording(path, kind="strokes", hits_per_point=1)
    status = cli.main(["ident", str(path), "-o", str(tmp_path / "m.json"), "--no-progress"])
    assert status == 2
    assert "wristshock ident: error:" in capsys.readouterr().err
    assert not (tmp_path / "m.json").exists()


def test_no_driving_point_is_an_error(make_recording, tmp_path):
    path = tmp_path / "nodrive.mcap"
    make_recording(path, hit_driving_point=False, hits_per_point=1, faults=False)
    with pytest.raises(IdentError, match="no driving point"):
        identify(path)


def test_no_driving_point_names_each_hit_its_reason_and_the_option(make_recording, tmp_path):
    path = tmp_path / "lowforce.mcap"
    make_recording(path, hits_per_point=1, faults=False)
    # every hit is "weak" against twice the median peak
    with pytest.raises(IdentError) as caught:
        identify_detailed(path, hit_settings=HitSettings(low_force_fraction=2.0))
    text = str(caught.value)
    assert "no driving point: no accepted hit at a response point ['G', 'T']" in text, text
    assert "point G: hit 0 at " in text, text
    assert "low_force: its peak " in text and "is below --low-force-fraction 2 x the median " \
        "peak" in text, text
    assert text.endswith("point T: no hit"), text
    assert "\n" not in text


def test_point_without_accepted_hit_warns(make_recording, tmp_path):
    path = tmp_path / "onehit.mcap"
    make_recording(path, hits_per_point=1)  # P04's only hit is a double hit
    with pytest.warns(UserWarning) as caught:
        model = identify(path, max_order=30)
    texts = [str(w.message) for w in caught]
    # the warning names the hit, its reason, what was found and the option that changes it
    (text,) = [t for t in texts if "point P04 has no accepted hit" in t]
    assert "point P04 has no accepted hit (hit 4 at " in text, text
    assert ": double_hit: a second pulse of " in text, text
    assert "above --double-fraction 0.05 of the peak" in text, text
    assert text.endswith("); it is left out of the model"), text
    # one hit a point: no intervals, and the note says so
    assert any("95 % intervals not available" in t for t in texts), texts
    assert "P04" not in model.constants("G").index


def test_band_beyond_nyquist_is_an_error(hammer_recording):
    with pytest.raises(RFPError, match="beyond Nyquist 4096 Hz"):
        identify(hammer_recording[0], band_hz=(40, 5000))


def test_order_too_high_warns(hammer_recording):
    with pytest.warns(UserWarning, match="max_order 200 is too high"):
        model = identify(hammer_recording[0], band_hz=(100, 200), max_order=200)
    assert model.provenance["max_order"] < 200, model.provenance
    assert model.n_modes == 1, model.modes


def test_not_a_source_is_an_error():
    with pytest.raises(IdentError, match="source must be a path"):
        identify(42)


def test_the_frf_figure_marks_where_the_model_was_not_fitted(hammer_recording):
    """The FRF overlay shades the frequencies outside the fitted band, and says the band."""
    from matplotlib.patches import Rectangle

    from ident import plot as ident_plot

    path, _ = hammer_recording
    result = identify_detailed(path)
    fig = ident_plot.plot_frf(result, "G", "G")
    ax = fig.axes[0]
    lo, hi = (float(f) for f in result.band_hz)
    shaded = sorted((p.get_x(), p.get_x() + p.get_width()) for p in ax.patches
                    if isinstance(p, Rectangle))
    assert shaded == [(0.0, lo), (hi, max(ax.get_xlim()[1], hi))], (shaded, lo, hi)
    labels = ax.get_legend_handles_labels()[1]
    assert f"outside the fitted band ({lo:.0f} to {hi:.0f} Hz)" in labels, labels
    import matplotlib.pyplot as plt

    plt.close(fig)
