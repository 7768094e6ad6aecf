"""The axis profile of the report uses the fitted predictor whole: gain and phase."""

import numpy as np

import predict
from ident import ModalModel
from wristshock import pipeline


def test_phased_profile_keeps_half_turns_and_changes_the_shape(demo_outputs):
    model = ModalModel.load(demo_outputs / "IS-10" / "model.json")
    racket = predict.Racket.from_catalog("IS-10")
    settings = pipeline.Settings()
    knobs = {"hand_multiplier": 2.5, "wrist_multiplier": 1.0, "arm_mass_kg": 1.0}
    line = predict.centreline_sweep(racket, model, settings.speed_m_s, step_mm=100.0,
                                    method="convolution", **knobs)
    x_mm, plain = line["x_mm"].to_numpy(), line["wrist_pp_m_s2"].to_numpy()
    pp = {phase: pipeline.phased_wrist_pp(racket, model, settings.speed_m_s, x_mm,
                                          method="convolution", knobs=knobs, phase_deg=phase,
                                          band_hz=(150.0, 260.0))
          for phase in (180.0, 360.0, -72.0)}
    # a half turn is a sign change and a full turn nothing: the peak-to-peak is the same
    np.testing.assert_allclose(pp[180.0], plain, rtol=1e-12)
    np.testing.assert_allclose(pp[360.0], plain, rtol=1e-9)
    # a quarter-ish turn delays the first mode against the rest: another peak-to-peak
    rel = pp[-72.0] / plain - 1
    assert np.all(np.abs(rel) > 1e-3) and np.all(np.abs(rel) < 0.5), rel
