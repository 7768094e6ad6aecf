"""The intervals' parts: the local refit that estimates the fit's bias, and its place in the
interval."""

import numpy as np
import pandas as pd

from ident.frf import FRFSet, modal_to_residues, synthesize
from ident.refine import LOCAL_BAND_RATIO, local_band
from ident.uncertainty import debiased_square, local_refit

F_HZ = np.array([152.0, 418.0, 460.0, 703.0, 951.0, 1400.0])  # 418/460: both in one band
ZETA = np.array([0.010, 0.003, 0.006, 0.006, 0.004, 0.008])


def _frfs(decay_rate_1_s=0.0):
    rng = np.random.default_rng(3)
    a = rng.normal(size=(6, F_HZ.size))
    freq = np.arange(0.5, 1200.0, 0.5)
    poles, residues = modal_to_residues(F_HZ, ZETA, a)
    windowed = poles - decay_rate_1_s  # the exponential window adds 1/tau to every decay
    h = synthesize(freq, windowed, residues, power=2)
    return FRFSet(freq, h, ["G"] * 6, [f"P{i}" for i in range(6)],
                  decay_rate_1_s=decay_rate_1_s).band((80.0, 1200.0))


def test_local_refit_gives_back_known_modes_with_the_window_corrected():
    for decay in (0.0, 8.0):
        poles, _ = modal_to_residues(F_HZ, ZETA, np.ones((1, F_HZ.size)))
        inside = F_HZ * LOCAL_BAND_RATIO <= 1200.0
        f_hz, zeta = local_refit(_frfs(decay), poles[inside] * (1 + 1e-4))
        np.testing.assert_allclose(f_hz, F_HZ[inside], rtol=1e-7,
                                   err_msg=f"window 1/tau {decay} 1/s")
        np.testing.assert_allclose(zeta, ZETA[inside], rtol=1e-5,
                                   err_msg=f"window 1/tau {decay} 1/s")


def test_local_refit_of_a_mode_it_cannot_see_is_nan():
    # a pole where the data have no mode: the nearest pole of the refit is not within tol
    f_hz, zeta = local_refit(_frfs(), np.array([-3.0 + 2j * np.pi * 600.0]))
    assert np.isnan(f_hz[0]) and np.isnan(zeta[0]), (f_hz, zeta)


def test_the_local_band_keeps_its_edges_off_the_neighbouring_modes():
    # IS-10's B3 with T3 1 % below it and T4 at the 1.15 edge: T3 stays in, the upper edge
    # moves to halfway between B3 and T4; a mode alone keeps f/1.15 .. 1.15 f
    modes = [754.5, 1052.6, 1063.6, 1225.7]
    lo, hi = local_band(1063.6, modes)
    assert lo == 1063.6 / LOCAL_BAND_RATIO, lo
    np.testing.assert_allclose(hi, np.sqrt(1063.6 * 1225.7), rtol=1e-12)
    assert local_band(400.0, [205.0, 400.0, 754.5]) == (400.0 / LOCAL_BAND_RATIO,
                                                        400.0 * LOCAL_BAND_RATIO)


def test_a_bias_estimate_loses_its_own_noise():
    # E[d^2] = b^2 + s_d^2: a bias of 3 seen with noise 1 is 2.83; one within its noise is 0
    got = debiased_square(np.array([3.0, -0.5, np.nan, 2.0]), np.array([1.0, 1.0, 1.0, np.nan]))
    np.testing.assert_allclose(got, [8.0, 0.0, 0.0, 4.0])


def test_intervals_carry_the_fit_bias(hammer_recording):
    from ident.identify import identify_detailed

    modes = identify_detailed(hammer_recording[0]).model.modes
    assert isinstance(modes, pd.DataFrame)
    for value, lo, hi, bias_of in (("f_hz", "f_ci95_lo_hz", "f_ci95_hi_hz", "f_bias_hz"),
                                   ("zeta", "zeta_ci95_lo", "zeta_ci95_hi", "zeta_bias")):
        half = (modes[hi] - modes[lo]).to_numpy() / 2
        bias = modes[bias_of].to_numpy()
        assert np.all(np.isfinite(bias)), modes
        # the bias is the difference of two estimates of the same mode: small against it
        limit = 1e-4 if value == "f_hz" else 0.05
        assert np.all(np.abs(bias) <= limit * modes[value].to_numpy()), (value, bias)
        assert np.all(half > 0), (value, half)
