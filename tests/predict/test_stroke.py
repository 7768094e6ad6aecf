"""The predictor's time axis against the model's modes."""

import warnings

import numpy as np
import pytest

from predict import predict_stroke


def test_a_time_axis_too_coarse_for_the_highest_mode_is_warned(is10, models):
    model = models.line(f_hz=(205.0, 1063.7), zeta=(0.014, 0.006), a_gg=(4.0, 1.0),
                        a_face=(-2.0, 0.5))
    with pytest.warns(UserWarning, match=r"sampling at 2000 Hz is below twice the model's "
                                         r"highest mode \(1063.7 Hz\).*2723 Hz or more"):
        predict_stroke(is10, model, 30.0, is10.face_centre_mm, fs_hz=2000.0, n_samples=64)
    # at 2.2 kHz the highest mode is resolved: no warning, and the same waveform samples as a
    # finer clock at the common instants (the waveform is exact at every sample)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        coarse = predict_stroke(is10, model, 30.0, is10.face_centre_mm, fs_hz=2200.0,
                                n_samples=64, method="convolution")
        fine = predict_stroke(is10, model, 30.0, is10.face_centre_mm, fs_hz=4400.0,
                              n_samples=128, method="convolution")
    np.testing.assert_allclose(coarse.grip_m_s2, fine.grip_m_s2[::2], rtol=1e-9, atol=1e-9)
