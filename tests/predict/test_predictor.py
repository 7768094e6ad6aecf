"""predict.Predictor: the predictor as one object, its knobs, its cache, its wrist phase."""

import pickle

import numpy as np
import pytest

import predict
from predict import defaults


@pytest.fixture(scope="module")
def model():
    """A made-up model of TSL: two bending modes over a grid on the face, G at 70 mm."""
    import pandas as pd

    from ident import ModalModel

    points = {"G": {"x_mm": 70.0, "y_mm": 0.0, "label": "grip"}}
    for i, x in enumerate(np.arange(340.0, 721.0, 40.0)):
        for j, y in enumerate((-100.0, -50.0, 0.0, 50.0, 100.0)):
            points[f"P{i:02d}{j}"] = {"x_mm": float(x), "y_mm": y, "label": ""}

    def phi(x_mm):
        s = x_mm / 710.0
        return np.array([2.0 * (1 - 6.3 * s + 6.3 * s ** 2), 1.4 * np.cos(3 * np.pi * s)])

    rows = [("G", pid, k, float(a)) for pid, pt in points.items()
            for k, a in enumerate(phi(70.0) * phi(pt["x_mm"]))]
    modes = pd.DataFrame({"f_hz": [200.0, 474.0], "zeta": [0.011, 0.011]})
    constants = pd.DataFrame(rows, columns=["response", "point", "mode", "A_per_kg"])
    return ModalModel("TSL", points, ["G"], modes, constants)


def test_predict_is_predict_strokes_at_the_knobs(model):
    p = predict.Predictor("TSL", model, method="convolution",
                          knobs=predict.Knobs(hand_multiplier=2.0, wrist_multiplier=1.5))
    t_s = np.arange(-20, 600) / 25600.0
    grip, wrist = p.predict([25.0, 30.0], [480.0, 560.0], [0.0, 20.0], t_s)
    batch = predict.predict_strokes(p.racket, model, [25.0, 30.0], [480.0, 560.0], [0.0, 20.0],
                                    t_s=t_s, method="convolution", hand_multiplier=2.0,
                                    wrist_multiplier=1.5)
    np.testing.assert_array_equal(grip, batch.grip_m_s2)
    np.testing.assert_array_equal(wrist, batch.wrist_m_s2)
    # the wrist gain scales the wrist alone; the frequency scale is the scaled model's answer
    g2, w2 = p.with_knobs(wrist_gain=0.25).predict(25.0, 480.0, 0.0, t_s)
    # (one stroke against a batch of two: the sums are grouped differently, 1e-14)
    np.testing.assert_allclose(g2[0], grip[0], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(w2[0], 0.25 * wrist[0], rtol=1e-12, atol=1e-9)
    scaled = p.with_knobs(frequency_scale=1.03)
    g3, _ = scaled.predict(25.0, 480.0, 0.0, t_s)
    batch3 = predict.predict_strokes(p.racket, scaled.held_model, 25.0, 480.0, 0.0, t_s=t_s,
                                     method="convolution", hand_multiplier=2.0,
                                     wrist_multiplier=1.5)
    np.testing.assert_allclose(g3, batch3.grip_m_s2, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(scaled.held_model.f_hz, 1.03 * model.f_hz, rtol=1e-15)
    np.testing.assert_array_equal(scaled.f_hz, model.f_hz)  # f_hz: as identified


def test_copies_share_the_face_cache_and_keep_the_rest(model):
    p = predict.Predictor("TSL", model, method="kawazoe")
    q = p.with_knobs(hand_multiplier=3.0).with_method("convolution")
    assert q._faces is p._faces
    assert (q.method, p.method) == ("convolution", "kawazoe")
    # without hand-arm models the default is the modal method, with them the hand-arm one
    assert predict.Predictor("TSL", model).method == defaults.MODAL_METHOD
    assert (q.knobs.hand_multiplier, p.knobs.hand_multiplier) == (3.0, defaults.HAND_MULTIPLIER)
    assert q.covers(np.array([500.0, 100.0]), np.array([0.0, 0.0])).tolist() == [True, False]
    # a pickled predictor (to worker processes) rebuilds its cache and answers the same
    r = pickle.loads(pickle.dumps(q))
    t_s = np.arange(400) / 25600.0
    np.testing.assert_array_equal(r.predict(30.0, 500.0, 0.0, t_s)[0],
                                  q.predict(30.0, 500.0, 0.0, t_s)[0])


def test_knobs_refuse_what_has_no_meaning(model):
    with pytest.raises(ValueError, match="hand_multiplier must be finite and > 0, got -1"):
        predict.Knobs(hand_multiplier=-1.0)
    with pytest.raises(ValueError, match="arm_mass_kg must be finite and >= 0"):
        predict.Knobs(arm_mass_kg=float("nan"))
    with pytest.raises(ValueError, match=r"wrist_phase_band_hz must satisfy 0 <= low < high"):
        predict.Knobs(wrist_phase_band_hz=(300.0, 100.0))
    with pytest.raises(TypeError, match="unknown knobs \\['zeta'\\]"):
        predict.Predictor("TSL", model).with_knobs(zeta=0.1)
    with pytest.raises(ValueError, match="method must be one of"):
        predict.Predictor("TSL", model, method="fft")
    with pytest.warns(UserWarning, match="the modal model is of racket 'TSL'"):
        predict.Predictor("IS-10", model)


def test_wrist_phase_keeps_half_turns_and_changes_the_shape(model):
    """Peak-to-peak of the predicted wrist with a transmission phase: a half turn is a sign
    change and a full turn nothing, so the peak-to-peak stays; a quarter-ish turn delays the
    first mode against the rest, so it changes."""
    p = predict.Predictor("TSL", model, method="convolution",
                          knobs=predict.Knobs(wrist_multiplier=1.0,
                                              wrist_phase_band_hz=(150.0, 260.0)))
    x_mm = np.array([420.0, 500.0, 580.0])
    plain = p.wrist_pp_m_s2(30.0, x_mm)
    swept = predict.sweep_points(p.racket, model, 30.0, x_mm, 0.0, method="convolution",
                                 **p.knobs.stroke_options())
    np.testing.assert_allclose(plain, swept["wrist_pp_m_s2"], rtol=1e-9)
    pp = {phase: p.with_knobs(wrist_phase_deg=phase).wrist_pp_m_s2(30.0, x_mm)
          for phase in (180.0, 360.0, -72.0)}
    np.testing.assert_allclose(pp[180.0], plain, rtol=1e-12)
    np.testing.assert_allclose(pp[360.0], plain, rtol=1e-9)
    rel = pp[-72.0] / plain - 1
    assert np.all(np.abs(rel) > 1e-3) and np.all(np.abs(rel) < 0.5), rel


def _one_pole_pair(output: str, f_hz: float, zeta: float, residue_on: str, gain: float):
    """A transmission with one pole pair driven by one input only: H(s) = 2 Re(r/(s - p))."""
    from predict.handarm import INPUTS
    from predict.transmission import Transmission

    w = 2 * np.pi * f_hz
    p = complex(-zeta * w, w * np.sqrt(1 - zeta ** 2))
    residues = np.zeros((len(INPUTS), 2), complex)
    k = INPUTS.index(residue_on)
    residues[k] = [gain * 1j, -gain * 1j]  # conjugate pair
    return Transmission(inputs=INPUTS, output=output, poles_rad_s=np.array([p, p.conjugate()]),
                        residues=residues, direct=np.zeros(len(INPUTS)), band_hz=(5.0, 600.0),
                        quality={})


def test_handarm_method_is_the_transmission_applied_to_the_predicted_force(model):
    """The handarm wrist is the linear system's response to the predicted contact force: a
    known pole pair driven by the force gives back scipy's simulation of it; the elbow comes
    along, the grip stays the modal one when the model has none."""
    from scipy import signal

    from predict.handarm import HandArm

    wrist = _one_pole_pair("wrist_m_s2", 40.0, 0.2, "force_n", 3.0)
    elbow = _one_pole_pair("elbow_m_s2", 25.0, 0.3, "moment_n_m", -5.0)
    arm = HandArm({"wrist": wrist, "elbow": elbow})
    modal = predict.Predictor("TSL", model, method="convolution")
    p = modal.with_hand_arm(arm)
    assert p.method == "handarm" and p.signal_names == ("grip", "wrist", "elbow")
    t_s = np.arange(-100, 4000) / 25600.0
    out = p.signals(28.0, 520.0, 10.0, t_s)
    batch = modal.batch(28.0, 520.0, 10.0, t_s)
    np.testing.assert_array_equal(out["grip"], batch.grip_m_s2)
    w = 2 * np.pi * 40.0
    pole = complex(-0.2 * w, w * np.sqrt(1 - 0.04))
    # 2 Re(r / (s - p)) = (2 Re(r) s - 2 Re(r p*)) / (s^2 - 2 Re(p) s + |p|^2), Re(r) = 0
    num = [-2 * (3j * pole.conjugate()).real]
    den = [1.0, -2 * pole.real, abs(pole) ** 2]
    # (the force is zero before the contact, so the system starts at rest at t_s[0])
    _, expected, _ = signal.lsim(signal.lti(num, den), batch.force_n[0], t_s - t_s[0])
    peak = np.max(np.abs(expected))
    np.testing.assert_allclose(out["wrist"][0], expected, atol=2e-3 * peak,
                               err_msg=f"peak {peak:.4g} m/s^2")
    assert np.max(np.abs(out["elbow"])) > 0
    # the default clock of the handarm method holds the arm's slow ringing: 105 ms
    t_default, fs = p.default_clock()
    assert abs(t_default[-1] - t_default[0] - defaults.HANDARM_WINDOW_S) < 2 / fs, t_default[-1]
    # copies keep the models; pickles answer the same; without models the method is refused
    q = pickle.loads(pickle.dumps(p.with_knobs(hand_multiplier=3.0)))
    assert q.hand_arm is arm or q.hand_arm.signals == arm.signals
    assert p.with_hand_arm(None).method == "convolution"
    with pytest.raises(ValueError, match="hand-arm models"):
        predict.Predictor("TSL", model, method="handarm")
