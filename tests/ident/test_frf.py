"""Windows, the exponential-window damping correction, H1/H2/coherence, the FRF set."""

import numpy as np
import pytest

from ident.constants import fit_constants
from ident.frf import (FRFError, FRFSet, correct_poles, exponential_window, f_zeta_to_poles,
                       force_window, frf_estimates, frfs_from_hits, poles_to_f_zeta)
from ident.rfp import RFP


def test_exponential_window_takes_seconds():
    w = exponential_window(1000, 1000.0, tau_s=0.25)
    t_s = np.arange(1000) / 1000.0
    np.testing.assert_allclose(w, np.exp(-t_s / 0.25), rtol=1e-12)
    from scipy.signal import windows

    np.testing.assert_allclose(w, windows.exponential(1000, center=0, tau=250.0, sym=False),
                               rtol=1e-12)


def test_force_window_keeps_pulse_and_tapers():
    w = force_window(100, 1000.0, end_s=0.02, taper_s=0.01)
    assert w[:21].min() == 1.0, w[:21]
    np.testing.assert_allclose(w[25], 0.5, atol=1e-12)
    assert w[31:].max() == 0.0, w[31:]


@pytest.mark.parametrize("bad", [0.0, -1.0, np.inf])
def test_exponential_window_rejects_bad_tau(bad):
    with pytest.raises(FRFError, match="tau_s must be finite and > 0"):
        exponential_window(10, 100.0, bad)


def test_pole_conversions_round_trip():
    f_hz, zeta = np.array([100.0, 900.0]), np.array([0.01, 0.3])
    f2, z2 = poles_to_f_zeta(f_zeta_to_poles(f_hz, zeta))
    np.testing.assert_allclose(f2, f_hz, rtol=1e-14)
    np.testing.assert_allclose(z2, zeta, rtol=1e-12)


def _sdof_records(fs_hz, n, f_hz, zeta, a_per_kg, n_hits=3, seed=0):
    """Impulse-like force and the exact accelerance response of one mode (time domain)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs_hz
    lam = f_zeta_to_poles([f_hz], [zeta])[0]
    r = a_per_kg / (2j * lam.imag)  # receptance residue
    # displacement impulse response h(t) = 2 Re(R e^{lam t}); accelerance = d2/dt2 -> lam^2
    h_acc = 2 * np.real(r * lam**2 * np.exp(lam * t))
    force, resp = [], []
    for _ in range(n_hits):
        f = np.zeros(n)
        f[10] = rng.uniform(50, 100) * fs_hz  # a unit-area impulse of 50..100 N s / dt
        force.append(f)
        resp.append([np.convolve(f, h_acc)[:n] / fs_hz])
    return np.array(force), np.array(resp)


def test_exponential_window_correction_is_exact():
    fs_hz, n = 4096.0, 4096
    f_hz, zeta, a = 200.0, 0.002, 3.0
    force, resp = _sdof_records(fs_hz, n, f_hz, zeta, a)
    tau_s = 0.1
    frfs = frfs_from_hits(force, resp, ["G"] * 3, ["G"], fs_hz, tau_s=tau_s,
                          force_end_s=0.01)
    assert frfs.decay_rate_1_s == pytest.approx(1 / tau_s)
    est = RFP(band_hz=(50, 600), max_order=8).fit(frfs)
    assert len(est.modes_) == 1, est.modes_
    f_id, zeta_id = est.modes_["f_hz"].iloc[0], est.modes_["zeta"].iloc[0]
    # the windowed data alone would give a damping ratio 5 times larger
    np.testing.assert_allclose(f_id, f_hz, rtol=1e-4)
    np.testing.assert_allclose(zeta_id, zeta, rtol=0.02)
    fit = fit_constants(frfs.band((50, 600)), est.poles_)
    np.testing.assert_allclose(fit.a_real[0, 0], a, rtol=0.02)


def test_correct_poles_adds_decay_rate():
    np.testing.assert_allclose(correct_poles(np.array([-3 + 10j]), 2.0), [-1 + 10j])


def test_h1_h2_coherence_noise_free():
    rng = np.random.default_rng(1)
    f = rng.normal(size=(4, 64)) + 1j * rng.normal(size=(4, 64))
    h = rng.normal(size=64) + 1j * rng.normal(size=64)
    x = (f * h)[:, None, :]
    h1, h2, coh = frf_estimates(f, x)
    np.testing.assert_allclose(h1[0], h, rtol=1e-12)
    np.testing.assert_allclose(h2[0], h, rtol=1e-12)
    np.testing.assert_allclose(coh[0], 1.0, rtol=1e-12)


def test_h1_below_h2_with_response_noise():
    rng = np.random.default_rng(2)
    f = rng.normal(size=(20, 32)) + 1j * rng.normal(size=(20, 32))
    x = (f * 2.0 + 0.5 * (rng.normal(size=(20, 32)) + 1j * rng.normal(size=(20, 32))))[:, None, :]
    h1, h2, coh = frf_estimates(f, x)
    assert np.all(np.abs(h1) <= np.abs(h2) + 1e-12), (np.abs(h1), np.abs(h2))
    assert np.all(coh < 1), coh


def test_frfset_validates_shapes_and_kind():
    with pytest.raises(FRFError, match="frf must have shape"):
        FRFSet(np.arange(1.0, 5.0), np.zeros((1, 3)), ["G"], ["G"])
    with pytest.raises(FRFError, match="kind must be one of"):
        FRFSet(np.arange(1.0, 5.0), np.zeros((1, 4)), ["G"], ["G"], kind="inertance")
    with pytest.raises(FRFError, match="strictly increasing"):
        FRFSet(np.array([1.0, 1.0, 2.0]), np.zeros((1, 3)), ["G"], ["G"])
