"""The missing-mode check and the residual's second look, on hammer tests with known modes."""

import json
import re
import warnings

import numpy as np
import pytest

from ident import identify_detailed
from ident.missing import check_missing_modes
from wristshock import cli



def _weak_shapes(test_modes, factor: float) -> dict:
    """The test modes with the third one (703 Hz) seen ``factor`` times as strongly at both
    accelerometers: a mode that hardly shows in any FRF, as a torsion mode seen through a
    sensor near the axis."""
    shapes = test_modes["shapes"]()
    for r in ("G", "T"):
        shapes[r] = shapes[r] * np.array([1.0, 1.0, factor, 1.0])
    return shapes


@pytest.fixture(scope="module")
def clean(hammer_recording):
    return identify_detailed(hammer_recording[0], n_boot=0)


def test_no_peak_is_unexplained_when_every_mode_is_there(clean):
    data = clean.frfs.band(clean.rfp.band_hz_)
    check = check_missing_modes(data, clean.constants.poles, band_hz=clean.band_hz)
    assert check.unexplained_hz == [], check.peaks
    assert clean.model.quality["missing_mode_check"]["unexplained_peaks"] == [], \
        clean.model.quality["missing_mode_check"]


@pytest.mark.parametrize("lost", range(4))
def test_a_mode_left_out_is_named_within_1_percent(clean, test_modes, lost):
    data = clean.frfs.band(clean.rfp.band_hz_)
    poles = np.delete(clean.constants.poles, lost)
    check = check_missing_modes(data, poles, band_hz=clean.band_hz)
    f_lost = test_modes["f_hz"][lost]
    found = np.array(check.unexplained_hz)
    assert found.size == 1, (f_lost, check.peaks)
    np.testing.assert_allclose(found[0], f_lost, rtol=0.01,
                               err_msg=f"peaks {check.peaks.to_dict('records')}")
    row = check.peaks.loc[~check.peaks["explained"]].iloc[0]
    # the trial damping that explains most is the lost mode's (on the grid of 0.1 % to 3 %)
    assert row["zeta"] / test_modes["zeta"][lost] == pytest.approx(1.0, rel=0.8), row


def test_lost_weak_mode_is_reported_in_model_warning_and_output(make_recording, test_modes,
                                                                 tmp_path, capsys):
    f_true = test_modes["f_hz"]
    path = tmp_path / "weak.mcap"
    make_recording(path, faults=False, noise_scale=100.0, shapes=_weak_shapes(test_modes, 0.03))
    out = tmp_path / "weak.json"
    with warnings.catch_warnings():
        warnings.simplefilter("always")  # the command prints its warnings on stderr
        status = cli.main(["ident", str(path), "-o", str(out), "--no-progress"])
    assert status == 0
    captured = capsys.readouterr()
    assert re.search(r"warning: .*peak at 70[23]\.\d Hz that no identified mode",
                     captured.err), captured.err
    data = json.loads(out.read_text())
    f_hz = np.array([m["f_hz"] for m in data["modes"]])
    for f in f_true[[0, 1, 3]]:  # the strong modes are all there
        assert np.min(np.abs(f_hz / f - 1)) < 1e-3, (f, f_hz)
    peaks = [p["f_hz"] for p in data["quality"]["missing_mode_check"]["unexplained_peaks"]]
    in_model = np.min(np.abs(f_hz / f_true[2] - 1)) < 1e-3
    assert not in_model, f_hz  # this one is too weak to be identified ...
    assert len(peaks) == 1 and abs(peaks[0] / f_true[2] - 1) < 0.01, peaks  # ... but named
    assert "diagram" in data["quality"]["missing_mode_check"]["advice"]
    assert "missing-mode check: the FRFs have a peak at 70" in captured.out, captured.out


def test_weak_mode_with_a_noisy_vector_is_kept_by_the_residual(make_recording, test_modes,
                                                              tmp_path):
    path = tmp_path / "weaker.mcap"
    make_recording(path, faults=False, noise_scale=100.0, shapes=_weak_shapes(test_modes, 0.05))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing is left unexplained
        result = identify_detailed(path, n_boot=0)
    modes = result.model.modes
    np.testing.assert_allclose(modes["f_hz"], test_modes["f_hz"], rtol=1e-3)
    np.testing.assert_allclose(modes["zeta"], test_modes["zeta"], rtol=0.1)
    assert list(modes["selection"]) == ["stable", "stable", "residual", "stable"], modes
    assert result.model.quality["missing_mode_check"]["modes_rescued_by_residual_hz"] == \
        pytest.approx([test_modes["f_hz"][2]], rel=1e-3)


@pytest.mark.parametrize("noise_scale", [30.0, 300.0])
def test_noise_adds_no_mode_and_no_false_alarm(make_recording, test_modes, tmp_path,
                                               noise_scale):
    path = tmp_path / f"noisy{noise_scale:g}.mcap"
    make_recording(path, faults=False, noise_scale=noise_scale, seed=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = identify_detailed(path, n_boot=0)
    np.testing.assert_allclose(result.model.f_hz, test_modes["f_hz"], rtol=1e-3)
    assert result.missing.unexplained_hz == [], result.missing.peaks


def test_a_mode_close_to_a_stronger_one_left_out_is_named():
    # 604.5 Hz beside 600 Hz (0.75 %, 1.5 half-power bandwidths of 3 Hz): the residual's
    # peak sits between the two bandwidths' reach of its neighbour, not at the neighbour
    from ident.frf import FRFSet, modal_to_residues, synthesize

    f_hz = np.array([300.0, 600.0, 604.5, 900.0])
    zeta = np.array([0.005, 0.005, 0.005, 0.005])
    rng = np.random.default_rng(7)
    shapes = rng.normal(size=(6, f_hz.size)) * np.array([1.0, 1.0, 0.3, 1.0])
    freq = np.arange(80.0, 1200.0, 0.5)
    poles, residues = modal_to_residues(f_hz, zeta, shapes)
    h = synthesize(freq, poles, residues, power=2)
    h = h + 1e-3 * np.median(np.abs(h)) * (rng.normal(size=h.shape) + 1j * rng.normal(size=h.shape))
    frfs = FRFSet(freq, h, ["G"] * 6, [f"P{i}" for i in range(6)])
    check = check_missing_modes(frfs, poles)
    assert check.unexplained_hz == [], check.peaks
    check = check_missing_modes(frfs, np.delete(poles, 2))
    found = np.array(check.unexplained_hz)
    assert found.size == 1 and abs(found[0] / f_hz[2] - 1) < 0.003, check.peaks.to_dict("records")
