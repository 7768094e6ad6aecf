"""The intervals' parts: the local refit that estimates the fit's bias, and its place in the
interval."""

import numpy as np
import pandas as pd

from ident.frf import FRFSet, modal_to_residues, synthesize
from ident.uncertainty import LOCAL_BAND_RATIO, local_refit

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


def test_intervals_carry_the_fit_bias(hammer_recording):
    from ident.identify import identify_detailed

    modes = identify_detailed(hammer_recording[0]).model.modes
    assert isinstance(modes, pd.DataFrame)
    half_f = (modes["f_ci95_hi_hz"] - modes["f_ci95_lo_hz"]).to_numpy() / 2
    bias_f = modes["f_bias_hz"].to_numpy()
    assert np.all(np.isfinite(bias_f)), modes
    # the bias is the difference of two estimates of the same mode: small against the mode
    assert np.all(np.abs(bias_f) <= 1e-4 * modes["f_hz"].to_numpy()), bias_f
    assert np.all(half_f >= np.abs(bias_f)), (half_f, bias_f)
