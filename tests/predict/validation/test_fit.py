"""The fit of the damping multipliers: known multipliers must come back, within the interval."""

import json

import numpy as np
import pytest

import recordings
import predict
from predict import Knobs
from predict.validation import FitError, FitOptions, MultiplierFit, extract_strokes


def fit_multipliers(strokes, predictor, **options):
    # the toy lab has no hand and no arm: the multipliers alone, unless a test asks
    options.setdefault("fit_hand_arm", False)
    return MultiplierFit(FitOptions(**options)).fit(strokes, predictor)


@pytest.fixture(scope="module")
def toy_fit(session, toy):
    strokes = extract_strokes(recordings.read(session.path))
    # the toy's wrist is the model's: the whole waveform must give the multipliers back
    return fit_multipliers(strokes, toy, fit_wrist_gain=True, n_boot=200,
                           objective="waveform")


def test_decay_objective_gets_them_too(session, toy):
    strokes = extract_strokes(recordings.read(session.path))
    fit = fit_multipliers(strokes, toy, n_boot=100, fit_wrist_gain=False)
    np.testing.assert_allclose(fit.hand_multiplier.value, session.truth["hand_multiplier"],
                               rtol=0.01)
    # the wrist from 40 ms on only: the toy's wrist has decayed to a few per cent by then
    np.testing.assert_allclose(fit.wrist_multiplier.value, session.truth["wrist_multiplier"],
                               rtol=0.05)
    lo, hi = fit.hand_multiplier.ci95
    # nearly noise-free strokes give a very narrow interval: let it miss by 0.05 % at most
    # (the sub-sample alignment of the toy's pulse)
    truth = session.truth["hand_multiplier"]
    assert lo - 5e-4 * truth <= truth <= hi + 5e-4 * truth, (lo, hi)
    assert fit.settings["objective"] == "decay" and fit.settings["band_hz"] is not None


def test_known_multipliers_come_back(toy_fit, session):
    truth = session.truth
    got = [toy_fit.hand_multiplier.value, toy_fit.wrist_multiplier.value, toy_fit.wrist_gain.value]
    np.testing.assert_allclose(got, [truth["hand_multiplier"], truth["wrist_multiplier"],
                                     truth["wrist_gain"]], rtol=3e-3)
    for name in ("hand_multiplier", "wrist_multiplier", "wrist_gain"):
        (lo, hi), value = getattr(toy_fit, name).ci95, getattr(toy_fit, name).value
        assert lo <= value <= hi and hi - lo < 0.02 * value, (name, lo, value, hi)
    assert toy_fit.arm_mass_kg.ci95 is None and toy_fit.arm_mass_kg.value == 1.0


def test_fitted_predictor_beats_the_default(toy_fit):
    fitted, default = toy_fit.nrmse["fitted"], toy_fit.nrmse["default"]
    assert fitted["grip"] < 0.05 and fitted["wrist"] < 0.05, fitted
    assert fitted["grip"] < 0.5 * default["grip"], (fitted, default)
    assert fitted["wrist"] < 0.5 * default["wrist"], (fitted, default)
    np.testing.assert_array_less(toy_fit.strokes.loc[toy_fit.strokes["used"], "grip_nrmse"],
                                 toy_fit.strokes.loc[toy_fit.strokes["used"], "grip_nrmse_default"])


def test_fit_json_follows_the_contract(toy_fit, tmp_path):
    path = tmp_path / "fit.json"
    toy_fit.to_json(path)
    data = json.loads(path.read_text())
    assert data["format"] == "wristshock-fit/2"
    for key in ("hand_held_multiplier", "wrist_multiplier"):
        assert set(data[key]) >= {"value", "ci95"}
        lo, hi = data[key]["ci95"]
        assert lo <= data[key]["value"] <= hi
    strokes = data["strokes"]
    assert strokes["rejected_by_reason"] == {"clipped": 1, "double_impact": 1, "no_impact": 1,
                                             "outside_recording": 1}
    assert strokes["n_used"] + strokes["n_rejected"] == strokes["n_annotated"] == 30
    assert {r["reason"] for r in strokes["rejected"]} == set(strokes["rejected_by_reason"])
    assert len(data["per_stroke"]) == strokes["n_used"]
    assert {"grip_nrmse", "wrist_corr", "grip_t_peak_error_s", "grip_nrmse_default",
            "x_mm", "speed_m_s"} <= set(data["per_stroke"][0])
    assert toy_fit.grip_residual_m_s2.shape == (strokes["n_used"], toy_fit.t_s.size)
    assert not list(tmp_path.glob("*.partial"))


def test_an_interval_always_holds_its_estimate():
    """Issue 24: the bootstrap's replicates are a mixture over analysis settings; where the
    nominal setting (the estimate's) lies at their edge, the percentile interval ended before
    the estimate (IS-10 kawazoe wrist multiplier 1.0882 in [0.93377, 1.0879])."""
    from predict.validation.fit import _interval
    from predict.validation.result import Estimate

    rng = np.random.default_rng(0)
    # fourteen settings centred below the nominal one, which drew few of the replicates
    replicates = np.concatenate([c + rng.normal(0, 0.004, 30)
                                 for c in np.linspace(0.935, 1.076, 14)]
                                + [1.088 + rng.normal(0, 0.004, 10)])
    assert np.percentile(replicates, 97.5) < 1.088      # the percentile interval misses it
    lo, hi = _interval(replicates, 1.088)
    assert (lo, hi) == (float(np.percentile(replicates, 2.5)), 1.088), (lo, hi)
    inside = _interval(replicates, 1.0)                 # an interval that held it: unchanged
    assert inside == (float(np.percentile(replicates, 2.5)),
                      float(np.percentile(replicates, 97.5)))
    with pytest.raises(FitError, match=r"the 95 % interval must hold its estimate, got 1\.0882 "
                                       r"outside 0\.93377 to 1\.0879"):
        Estimate(1.0882, (0.93377, 1.0879), True)


def test_a_fit_json_whose_interval_misses_its_estimate_is_refused(toy_fit, tmp_path):
    from predict.validation.result import read_fit

    data = json.loads(toy_fit.to_json())
    value = data["wrist_multiplier"]["value"]
    data["wrist_multiplier"]["ci95"] = [0.5 * value, 0.9 * value]
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(data))
    with pytest.raises(FitError, match=rf"{path}: wrist_multiplier: the 95 % interval must hold "
                                       r"its estimate"):
        read_fit(path)


def test_interval_covers_the_truth_in_noise(clean_session, toy):
    strokes = extract_strokes(recordings.read(clean_session.path))
    noisy = strokes.with_impact_times(strokes.table["t_impact_s"].to_numpy())
    rng = np.random.default_rng(5)
    scale = np.nanstd(noisy.grip_m_s2, axis=1, keepdims=True)
    noisy = noisy.__class__(**{**noisy.__dict__,
                               "raw_grip_m_s2": noisy.raw_grip_m_s2
                               + 0.3 * scale * rng.standard_normal(noisy.raw_grip_m_s2.shape)})
    noisy = noisy.with_impact_times(noisy.table["t_impact_s"].to_numpy())
    fit = fit_multipliers(noisy, toy, n_boot=300, reject_outliers=False, fit_wrist_gain=False)
    lo, hi = fit.hand_multiplier.ci95
    assert lo < clean_session.truth["hand_multiplier"] < hi, (lo, fit.hand_multiplier.value, hi)
    assert hi - lo > 1e-3


def test_arm_mass_can_be_fitted(tmp_path, toy, make_session):
    sess = make_session(tmp_path / "arm.mcap", toy, n_strokes=10, seed=4, arm_mass_kg=0.6,
                        hand_multiplier=2.5, wrist_multiplier=3.0, wrist_gain=1.0)
    strokes = extract_strokes(recordings.read(sess.path))
    # the arm mass shows in the amplitudes, so the waveform objective (model amplitudes)
    fit = fit_multipliers(strokes, toy, fit_arm_mass=True, n_boot=20, objective="waveform",
                          fit_wrist_gain=False)
    np.testing.assert_allclose([fit.arm_mass_kg.value, fit.hand_multiplier.value, fit.wrist_multiplier.value],
                               [0.6, 2.5, 3.0], rtol=0.02)
    lo, hi = fit.arm_mass_kg.ci95
    assert lo <= fit.arm_mass_kg.value <= hi


def test_predict_package_fit_recovers_its_own_multipliers(tsl_session, tsl_model):
    import predict

    strokes = extract_strokes(recordings.read(tsl_session.path))
    lab = predict.Predictor("TSL", tsl_model, method="convolution")
    fit = fit_multipliers(strokes, lab, fit_wrist_gain=True, n_boot=100)
    np.testing.assert_allclose([fit.hand_multiplier.value, fit.wrist_multiplier.value, fit.wrist_gain.value],
                               [2.8, 2.2, 0.7], rtol=0.01)


def test_errors_name_the_problem(session, toy):
    strokes = extract_strokes(recordings.read(session.path))
    with pytest.raises(FitError, match="at least 3 are needed"):
        fit_multipliers(strokes.select(np.arange(strokes.n_strokes) < 3), toy)
    with pytest.raises(TypeError, match="zeta"):
        FitOptions(zeta=0.1)
    with pytest.raises(FitError, match=r"hand_multiplier must lie in \(0.05, 200.0\), got 500.0"):
        FitOptions(start=Knobs(hand_multiplier=500.0))
    with pytest.raises(FitError, match="start must be a predict.Knobs, got dict"):
        FitOptions(start={"hand_multiplier": 2.5})
    with pytest.raises(FitError, match="n_boot must be an integer >= 20 .*got 5"):
        FitOptions(n_boot=5)
    with pytest.raises(FitError, match="objective must be one of"):
        FitOptions(objective="peaks")


def test_frequency_scale_removes_the_bias_of_shifted_modes(tmp_path, toy, make_session):
    """Held modes 2 % above the model's: a fixed-frequency waveform fit over-damps, a free
    one not; the default (decay objective, frequency free) gets it right too."""
    shifted = type(toy)(f_hz=toy.f_hz * 1.02, zeta=toy.zeta)
    sess = make_session(tmp_path / "shifted.mcap", shifted, n_strokes=12, seed=9,
                        hand_multiplier=2.5, wrist_multiplier=3.0, wrist_gain=1.0)
    strokes = extract_strokes(recordings.read(sess.path), post_s=0.08)
    fixed = fit_multipliers(strokes, toy, n_boot=50, objective="waveform", fit_frequency=False,
                            fit_wrist_gain=False)
    free = fit_multipliers(strokes, toy, n_boot=50, objective="waveform", fit_wrist_gain=False)
    decay = fit_multipliers(strokes, toy, n_boot=50, fit_wrist_gain=False)  # decay, frequency free
    np.testing.assert_allclose(decay.hand_multiplier.value, 2.5, rtol=0.01)
    assert fixed.hand_multiplier.value > 1.1 * 2.5, fixed.hand_multiplier.value
    np.testing.assert_allclose(free.frequency_scale.value, 1.02, rtol=1e-3)
    np.testing.assert_allclose([free.hand_multiplier.value, free.wrist_multiplier.value], [2.5, 3.0],
                               rtol=0.01)
    assert free.nrmse["fitted"]["grip"] < 0.5 * fixed.nrmse["fitted"]["grip"]
    assert free.to_dict()["frequency_scale"]["fitted"] is True


@pytest.fixture(scope="module")
def turned_session(tmp_path_factory, toy, make_session):
    """The toy's wrist turned by a known transmission phase (70 degrees) and gain (0.6)."""
    path = tmp_path_factory.mktemp("turned") / "turned.mcap"
    return make_session(path, toy, n_strokes=20, seed=21, hand_multiplier=2.8,
                        wrist_multiplier=2.0, wrist_gain=0.6, wrist_phase_deg=70.0)


def test_wrist_phase_and_gain_come_back(turned_session, toy, tmp_path):
    strokes = extract_strokes(recordings.read(turned_session.path))
    fit = fit_multipliers(strokes, toy, fit_wrist_gain=True, n_boot=100)
    np.testing.assert_allclose(fit.wrist_phase_deg.value, 70.0, atol=2.0)
    np.testing.assert_allclose(fit.wrist_gain.value, 0.6, rtol=0.03)
    np.testing.assert_allclose(fit.hand_multiplier.value, 2.8, rtol=0.01)
    np.testing.assert_allclose(fit.wrist_multiplier.value, 2.0, rtol=0.05)
    lo, hi = fit.wrist_phase_deg.ci95
    assert lo - 1.0 <= 70.0 <= hi + 1.0 and hi - lo < 10.0, (lo, fit.wrist_phase_deg.value, hi)
    lo, hi = fit.wrist_gain.ci95
    assert 0 < lo <= fit.wrist_gain.value <= hi, (lo, fit.wrist_gain.value, hi)
    # every stroke's own phase (the stroke table) sees the same transmission
    per_stroke = fit.strokes.loc[fit.strokes["used"], "wrist_phase_deg"].to_numpy(float)
    np.testing.assert_allclose(np.median(per_stroke), 70.0, atol=1.0)
    np.testing.assert_allclose(per_stroke, 70.0, atol=6.0)  # the noise, in the late window
    # in the band the turned predictor matches; over the whole window the second mode (out
    # of the band, where the prediction is only scaled by cos(phi)) is left
    # (0.06: the noise, in the late window where the wrist has decayed)
    assert fit.nrmse["fitted"]["wrist_band"] < 0.1, fit.nrmse
    assert fit.nrmse["fitted"]["wrist"] < 0.5 * fit.nrmse["default"]["wrist"], fit.nrmse
    data = json.loads(fit.to_json(tmp_path / "fit.json"))
    assert data["wrist_phase_deg"]["fitted"] is True
    np.testing.assert_allclose(data["wrist_phase_deg"]["value"], fit.wrist_phase_deg.value)
    assert data["wrist_phase_deg"]["ci95"] == list(fit.wrist_phase_deg.ci95)
    assert set(data) >= {"hand_held_multiplier", "wrist_multiplier", "arm_mass_kg",
                         "wrist_gain", "frequency_scale", "nrmse", "strokes", "per_stroke"}


def test_without_the_phase_a_quadrature_wrist_does_not_fit(turned_session, toy):
    """The paper's wrist model (a signed gain only) on the turned wrist: the band's residual
    stays large; the same session with the phase fits (the test above)."""
    strokes = extract_strokes(recordings.read(turned_session.path))
    fit = fit_multipliers(strokes, toy, fit_wrist_gain=True, fit_wrist_phase=False, n_boot=20,
                          vary_settings=False)
    assert fit.wrist_phase_deg.value == 0.0 and fit.wrist_phase_deg.ci95 is None
    # (about 0.99: a signed gain cannot follow a signal 70 degrees off)
    assert fit.nrmse["fitted"]["wrist_band"] > 0.8, fit.nrmse
    with pytest.raises(FitError, match="fit_wrist_phase needs fit_wrist_gain"):
        FitOptions(fit_wrist_gain=False, fit_wrist_phase=True)


def test_fit_json_round_trips_through_fit_result(toy_fit, tmp_path):
    """FIT.json read back is the same fit: ``FitResult.from_dict(d, base).to_dict() == d``,
    and the predictor it describes is the fitted one."""
    from predict.validation.result import FitResult, read_fit

    path = tmp_path / "fit.json"
    toy_fit.to_json(path)
    data = read_fit(path)
    back = FitResult.from_dict(data, toy_fit.base, where=str(path))
    assert back.to_dict() == data
    assert back.knobs() == toy_fit.knobs(), (back.knobs(), toy_fit.knobs())
    assert back.n_used == toy_fit.n_used and back.rejected_by_reason == toy_fit.rejected_by_reason
    # an entry that breaks the format is refused naming the file, not with a bare KeyError
    broken = dict(data, strokes=dict(data["strokes"], rejected=[{"stroke": 99}]))
    with pytest.raises(FitError, match=f"^{path}: not a FIT.json this version reads "
                                       r"\(KeyError: 't_s'\)"):
        FitResult.from_dict(broken, toy_fit.base, where=str(path))


def test_the_six_knobs_are_named_once():
    """The knobs' names are ``predict.Knobs``' fields; the fit's bounds, its start values,
    its estimates and FIT.json's keys derive from them, and no collection in the library
    lists four of them or more again (an AST count over the packages)."""
    import ast
    import subprocess
    from pathlib import Path

    from predict.predictor import KNOB_NAMES, Knobs
    from predict.validation.options import BOUNDS, FitOptions
    from predict.validation.result import FIT_KEY_OF

    assert KNOB_NAMES == ("hand_multiplier", "wrist_multiplier", "arm_mass_kg",
                          "frequency_scale", "wrist_gain", "wrist_phase_deg")
    assert tuple(BOUNDS) == KNOB_NAMES and tuple(FitOptions().start.values()) == KNOB_NAMES
    assert tuple(FIT_KEY_OF) == KNOB_NAMES and tuple(Knobs().values()) == KNOB_NAMES
    root = Path(__file__).resolve().parents[3]
    files = subprocess.run(["git", "ls-files", "*.py"], cwd=root, capture_output=True,
                           text=True, check=False).stdout.split()
    names = set(KNOB_NAMES) | set(FIT_KEY_OF.values())
    listed = []
    for f in files:
        if f.split("/")[0] not in ("recordings", "ident", "predict", "lab", "wristshock"):
            continue
        for node in ast.walk(ast.parse((root / f).read_text(encoding="utf-8"))):
            items = (node.keys if isinstance(node, ast.Dict) else node.elts
                     if isinstance(node, (ast.Tuple, ast.List, ast.Set)) else [])
            hits = {i.value for i in items if isinstance(i, ast.Constant)} & names
            if len(hits) >= 4:
                listed.append(f"{f}:{node.lineno} {sorted(hits)}")
    assert listed == [], listed
