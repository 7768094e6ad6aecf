"""LSFD with fixed poles: real modal constants in the receptance convention, any FRF kind."""

import numpy as np
import pytest

from ident.constants import fit_constants, mpc
from ident.frf import FRFSet, modal_to_residues, synthesize


@pytest.mark.parametrize("kind,power", [("accelerance", 2), ("mobility", 1), ("receptance", 0)])
@pytest.mark.parametrize("decay", [0.0, 4.0])
def test_constants_come_back_in_receptance_convention(kind, power, decay):
    f_hz = np.array([150.0, 400.0, 800.0, 1500.0])  # the last one is outside the band
    zeta = np.array([0.01, 0.004, 0.006, 0.01])
    a = np.array([[2.0, -1.5, 0.7, 3.0], [1.0, 0.5, -0.9, 2.0], [0.3, 1.1, 0.2, -1.0]])
    freq = np.arange(1.0, 1001.0, 1.0)
    poles, residues = modal_to_residues(f_hz, zeta, a)
    # windowed data: H_w(s) = H(s + decay) (the exponential window of frf.py)
    s_shift = freq - 1j * decay / (2 * np.pi)  # s + decay = i 2 pi (f - i decay / 2 pi)
    h = synthesize(s_shift, poles, residues, power=power) + 1.0 / 0.3 * (power == 2)
    frfs = FRFSet(freq, h, ["G"] * 3, ["G", "P01", "P02"], kind=kind, decay_rate_1_s=decay)
    fit = fit_constants(frfs.band((50, 1000)), poles[:3])
    np.testing.assert_allclose(fit.a_real, a[:, :3], rtol=2e-3, atol=2e-3)
    assert fit.correlation["frac"].min() > 0.9999, fit.correlation
    np.testing.assert_allclose(fit.mpc["mpc"], 1.0, atol=1e-4)


def test_mpc_of_complex_mode_is_below_one():
    v = np.array([[1.0 + 0j, 1j, -1.0]]).T
    assert mpc(v)[0] < 0.5, mpc(v)
    np.testing.assert_allclose(mpc(np.array([[1.0, -2.0, 0.5]]).T * np.exp(0.3j)), 1.0)
