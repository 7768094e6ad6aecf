"""Global RFP: known poles come back, conditioning at high order, the estimator contract."""

import numpy as np
import pytest

from ident.frf import FRFSet, modal_to_residues, synthesize
from ident.rfp import (RFP, NotFittedError, RFPError, basis_values, build_system_sk,
                       evaluate_basis, orthonormal_basis)


def _synthetic(n_modes=40, n_frf=12, seed=1, noise=0.0, step_hz=0.5):
    rng = np.random.default_rng(seed)
    f_hz = np.sort(rng.uniform(60, 980, n_modes))
    zeta = rng.uniform(0.002, 0.03, n_modes)
    a = rng.normal(size=(n_frf, n_modes))
    freq = np.arange(step_hz, 1000 + step_hz / 2, step_hz)
    poles, residues = modal_to_residues(f_hz, zeta, a)
    h = synthesize(freq, poles, residues, power=2)
    if noise:
        h = h + noise * np.sqrt(np.mean(np.abs(h) ** 2)) * (
            rng.normal(size=h.shape) + 1j * rng.normal(size=h.shape))
    frfs = FRFSet(freq, h, ["G"] * n_frf, [f"P{i:02d}" for i in range(n_frf)])
    return frfs, poles


def test_basis_is_orthonormal_at_high_degree():
    z = 1j * np.linspace(0.01, 1, 500)
    a, hess, q0 = orthonormal_basis(z, np.ones(500), np.ones(500), 150)
    u = basis_values(a)
    gram = np.real(u.T @ np.conj(u))
    np.testing.assert_allclose(gram, np.eye(151), atol=1e-10)
    # the recurrence reproduces the basis (what the roots and the modal vectors rely on)
    np.testing.assert_allclose(evaluate_basis(hess, q0, z, 150), u, atol=1e-8)


def test_order_80_known_poles_come_back_exactly():
    frfs, true_poles = _synthetic()
    system = build_system_sk(frfs.band((10, 1000)), 80, iterations=10)
    poles = system.solve(80)[0]
    poles = poles[poles.imag > 0]
    nearest = poles[np.argmin(np.abs(poles[:, None] - true_poles[None, :]), axis=0)]
    # round-off of an order-80 root problem: the worst pole lands about 1e-10 off, whether
    # the roots come from the Aberth iteration (ident.roots) or LAPACK's QR on the colleague
    # matrix; the bound leaves room for other BLAS and LAPACK builds
    np.testing.assert_allclose(np.abs(nearest), np.abs(true_poles), rtol=2e-9)
    np.testing.assert_allclose(-nearest.real / np.abs(nearest),
                               -true_poles.real / np.abs(true_poles), rtol=1e-7)
    assert poles.size == 40, poles.size


def test_estimator_selects_the_modes_of_a_noisy_set():
    frfs, true_poles = _synthetic(n_modes=8, noise=1e-3, seed=3)
    est = RFP(band_hz=(20, 1000), max_order=40).fit(frfs)
    f_true = np.sort(np.abs(true_poles)) / (2 * np.pi)
    f_id = est.modes_["f_hz"].to_numpy()
    assert f_id.size == f_true.size, (f_id, f_true)
    np.testing.assert_allclose(f_id, f_true, rtol=1e-4)
    pred = est.predict(frfs.freq_hz[100:200])
    assert pred.shape == (12, 100), pred.shape


def test_unfitted_estimator_raises():
    with pytest.raises(NotFittedError, match="not fitted"):
        RFP().predict([1.0, 2.0])


def test_band_beyond_data_is_an_error():
    frfs, _ = _synthetic(n_modes=4)
    with pytest.raises(RFPError, match="band_hz high edge 5000 Hz is beyond"):
        RFP(band_hz=(10, 5000), max_order=10).fit(frfs)
    with pytest.raises(RFPError, match="0 <= low < high"):
        RFP(band_hz=(900, 800), max_order=10).fit(frfs)


def test_order_too_high_warns_and_caps():
    frfs, _ = _synthetic(n_modes=4, step_hz=5.0)
    with pytest.warns(UserWarning, match="max_order 400 is too high .* using max_order"):
        est = RFP(band_hz=(10, 1000), max_order=400).fit(frfs)
    assert est.orders_[-1] < 400, est.orders_[-1]
