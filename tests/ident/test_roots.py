"""Roots in a three-term basis: known roots come back, LAPACK agrees, the fallback holds."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import recordings
from ident import roots as R
from ident.identify import frfs_from_recording
from ident.rfp import RFP, orthonormal_basis, poles_over_orders

SAMPLE = Path(__file__).parent.parent.parent / "recordings" / "samples" / "IS-10_hammer.mcap"


def _basis(n_points=400, degree=80, seed=0):
    """The recurrence of a real orthonormal basis on the imaginary axis, as the RFP builds it."""
    rng = np.random.default_rng(seed)
    z = 1j * np.linspace(0.05, 1.0, n_points)
    rho = rng.uniform(0.5, 2.0, n_points)  # an uneven weight, as the SK weighting gives
    _, hess, _ = orthonormal_basis(z, np.ones(n_points), rho, degree)
    alpha = np.diagonal(hess).copy()
    beta = np.diagonal(hess, -1).copy()
    gamma = np.append(np.diagonal(hess, 1), 0.0)
    return hess, alpha, beta, gamma


def _times_z(c, alpha, beta, gamma):
    """Coefficients of z D from those of D (z q_k = gamma_{k-1} q_{k-1} + alpha_k q_k
    + beta_k q_{k+1}), one degree more."""
    n = c.size
    zc = np.zeros(n + 1)
    zc[:n] += alpha[:n] * c
    zc[1:] += beta[:n] * c
    zc[: n - 1] += gamma[: n - 1] * c[1:]
    return zc


def _coefficients_of(roots, alpha, beta, gamma):
    """Coefficients of prod (z - r) in the basis, in real arithmetic: a real factor z - r for
    each real root, z^2 - 2 Re(r) z + |r|^2 for each root with Im r > 0 (its conjugate is
    implied; roots with Im r < 0 are skipped)."""
    c = np.ones(1)
    for r in np.asarray(roots, complex):
        if r.imag == 0:
            c = _times_z(c, alpha, beta, gamma) - np.append(r.real * c, 0.0)
        elif r.imag > 0:
            zc = _times_z(c, alpha, beta, gamma)
            c = (_times_z(zc, alpha, beta, gamma) - 2 * r.real * np.append(zc, 0.0)
                 + abs(r) ** 2 * np.append(c, [0.0, 0.0]))
    return c


def _pairs(f, zeta):
    w = np.asarray(f, float)
    s = w * (-np.asarray(zeta) + 1j * np.sqrt(1 - np.asarray(zeta) ** 2))
    return np.concatenate([s, s.conj()])


def _match(got, want):
    """Relative distance of each wanted root to the nearest root found."""
    return np.abs(got[:, None] - want[None, :]).min(axis=0) / np.abs(want)


def test_known_roots_come_back():
    _, alpha, beta, gamma = _basis()
    # 8 modes spread over the band: the product's coefficients (by repeated multiplication,
    # which cancels) hold these roots to about 1e-12; more roots, less (12 modes: 6e-10)
    want = _pairs(np.linspace(0.15, 0.9, 8), np.linspace(0.002, 0.05, 8))
    coefs = _coefficients_of(want, alpha, beta, gamma)
    (got,), converged, _ = R.three_term_roots(alpha, beta, gamma, coefs[None], [want.size])
    err = _match(got, want)
    lapack = _match(np.linalg.eigvals(R.comrade_matrix(alpha, beta, gamma, coefs)), want)
    assert converged.all(), converged
    assert err.max() < 1e-10, f"worst relative root error {err.max():.2e}"
    assert err.max() < 10 * lapack.max(), (err.max(), lapack.max())


def test_ill_conditioned_roots_stop_at_round_off():
    """40 roots whose coefficients hold them only to 5e-7: the iteration stops when D is at
    its rounding level (instead of running to the sweep limit) and is as close as LAPACK."""
    _, alpha, beta, gamma = _basis()
    rng = np.random.default_rng(4)
    want = _pairs(np.sort(rng.uniform(0.1, 0.95, 20)), rng.uniform(0.002, 0.05, 20))
    coefs = _coefficients_of(want, alpha, beta, gamma)
    (got,), converged, _ = R.three_term_roots(alpha, beta, gamma, coefs[None], [want.size])
    err = _match(got, want).max()
    lapack = _match(np.linalg.eigvals(R.comrade_matrix(alpha, beta, gamma, coefs)), want).max()
    assert converged.all(), converged
    assert err < 2 * lapack, f"Aberth {err:.2e} against LAPACK {lapack:.2e}"


def test_all_orders_agree_with_lapack_and_converge():
    hess, alpha, beta, gamma = _basis(seed=2)
    rng = np.random.default_rng(5)
    orders = np.arange(2, 61, 2)
    coefs = np.zeros((orders.size, 61))
    for i, m in enumerate(orders):
        coefs[i, :m] = rng.standard_normal(m) * 0.3
        coefs[i, m] = 1.0
    got, converged, sweeps = R.three_term_roots(alpha, beta, gamma, coefs, orders)
    assert converged.all(), np.flatnonzero(~converged)
    worst = 0.0
    for i, m in enumerate(orders):
        want = np.linalg.eigvals(R.comrade_matrix(alpha, beta, gamma, coefs[i, : m + 1]))
        assert got[i].size == m
        worst = max(worst, _match(got[i], want).max())
    assert worst < 1e-10, f"worst relative difference to LAPACK {worst:.2e}"


def test_unconverged_orders_fall_back_to_lapack():
    _, alpha, beta, gamma = _basis()
    coefs = _coefficients_of(_pairs([0.3, 0.6], [0.01, 0.02]), alpha, beta, gamma)
    (got,), converged, _ = R.three_term_roots(alpha, beta, gamma, coefs[None], [4], max_iter=1)
    assert not converged.any()
    want = np.linalg.eigvals(R.comrade_matrix(alpha, beta, gamma, coefs))
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), rtol=1e-12)


def test_a_zero_in_the_recurrence_falls_back_to_lapack():
    _, alpha, beta, gamma = _basis()
    beta = beta.copy()
    beta[2] = 0.0  # q_3 undefined: the kernel's NaN must end in LAPACK's eigenvalues
    coefs = np.array([[0.3, -0.2, 0.5, 0.1, 1.0]])
    (got,), converged, _ = R.three_term_roots(alpha, beta, gamma, coefs, [4])
    want = np.linalg.eigvals(R.comrade_matrix(alpha, beta, gamma, coefs[0]))
    assert not converged.any()
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), rtol=1e-12)


def test_orders_in_any_sequence_give_the_same_roots():
    _, alpha, beta, gamma = _basis(seed=3)
    rng = np.random.default_rng(6)
    orders = np.array([10, 4, 30, 6])
    coefs = np.zeros((4, 31))
    for i, m in enumerate(orders):
        coefs[i, :m] = rng.standard_normal(m) * 0.3
        coefs[i, m] = 1.0
    mixed, ok_mixed, _ = R.three_term_roots(alpha, beta, gamma, coefs, orders)
    order = np.argsort(orders)
    sorted_, ok_sorted, _ = R.three_term_roots(alpha, beta, gamma, coefs[order], orders[order])
    for k, i in enumerate(order):
        assert _match(mixed[i], sorted_[k]).max() < 1e-10, orders[i]
    assert ok_mixed.all() and ok_sorted.all()


def test_real_and_double_roots():
    _, alpha, beta, gamma = _basis()
    want_real = np.array([-0.3, 0.45, -1.7])
    want_pair = _pairs([0.5], [0.03])
    coefs = _coefficients_of(np.concatenate([want_real, want_pair, want_pair]),
                             alpha, beta, gamma)
    (got,), _, _ = R.three_term_roots(alpha, beta, gamma, coefs[None], [7])
    real = got[got.imag == 0]
    # real roots are real exactly, as LAPACK returns them (the diagram keeps Im > 0 only)
    np.testing.assert_allclose(np.sort(real.real), np.sort(want_real), rtol=1e-12)
    # a double root is found to the square root of round-off, whichever path found it
    assert _match(got, want_pair).max() < 1e-6, got


def test_roots_far_outside_the_batch_radius():
    """A small leading coefficient sends a root far out (3e5, where |q_60| would reach 1e328
    unscaled), beyond the radius of the batched evaluation: its steps take the rescaling path.
    All roots agree with LAPACK, and exact arithmetic puts Newton's step at the far root at
    round-off."""
    from ident import _roots_kernel as K

    _, alpha, beta, gamma = _basis()
    m = 60
    coefs = np.random.default_rng(9).standard_normal(m + 1)
    coefs[m] = 1e-6
    (got,), converged, _ = R.three_term_roots(alpha, beta, gamma, coefs[None], [m])
    radius = K._batch_radius(alpha[:m], beta[:m], np.append(0.0, gamma[: m - 1]), coefs, m)
    want = np.linalg.eigvals(R.comrade_matrix(alpha, beta, gamma, coefs))
    assert converged.all(), converged
    far = got[np.abs(got) > radius]
    assert far.size and np.abs(far).min() > 1e5, (far, radius)
    err = _match(got, want)
    assert err.max() < 1e-12, f"worst relative difference to LAPACK {err.max():.2e}"
    step = max(abs(_exact_ratio(alpha, beta, gamma, coefs, z) / z) for z in far)
    assert step < 1e-15, f"exact Newton step at the far root: {step:.1e} of the root"


def test_an_order_that_fails_falls_back_and_the_next_converges():
    """An order that does not converge (a root of multiplicity three converges only linearly;
    ten sweeps are allowed) gets LAPACK's roots, and the next order (which then starts afresh,
    not from the unfinished roots) converges."""
    _, alpha, beta, gamma = _basis()
    triple = _coefficients_of(_pairs([0.5, 0.5, 0.5], [0.03, 0.03, 0.03]), alpha, beta, gamma)
    want = _pairs([0.2, 0.45, 0.8], [0.02, 0.01, 0.03])
    coefs = np.stack([triple, _coefficients_of(want, alpha, beta, gamma)])
    roots, converged, sweeps = R.three_term_roots(alpha, beta, gamma, coefs, [6, 6],
                                                  max_iter=10)
    assert not converged[0] and converged[1], (converged, sweeps)
    lapack = np.linalg.eigvals(R.comrade_matrix(alpha, beta, gamma, triple))
    np.testing.assert_allclose(np.sort_complex(roots[0]), np.sort_complex(lapack), rtol=1e-12)
    assert _match(roots[1], want).max() < 1e-12, roots[1]


def _exact_ratio(alpha, beta, gamma, coefs, z):
    """D(z) / D'(z) in exact rational arithmetic (complex numbers as pairs of Fractions)."""
    from fractions import Fraction as F

    def mul(u, v):
        return (u[0] * v[0] - u[1] * v[1], u[0] * v[1] + u[1] * v[0])

    zf = (F(z.real), F(z.imag))
    q_prev, q, dq_prev, dq = (F(0), F(0)), (F(1), F(0)), (F(0), F(0)), (F(0), F(0))
    p, dp = (F(coefs[0]), F(0)), (F(0), F(0))
    for k in range(coefs.size - 1):
        zk = (zf[0] - F(alpha[k]), zf[1])
        g = F(gamma[k - 1]) if k else F(0)
        b = F(beta[k])
        zq, zdq = mul(zk, q), mul(zk, dq)
        q_next = ((zq[0] - g * q_prev[0]) / b, (zq[1] - g * q_prev[1]) / b)
        dq_next = ((q[0] + zdq[0] - g * dq_prev[0]) / b, (q[1] + zdq[1] - g * dq_prev[1]) / b)
        q_prev, q, dq_prev, dq = q, q_next, dq, dq_next
        c = F(coefs[k + 1])
        p = (p[0] + c * q[0], p[1] + c * q[1])
        dp = (dp[0] + c * dq[0], dp[1] + c * dq[1])
    den = dp[0] ** 2 + dp[1] ** 2
    return complex(float((p[0] * dp[0] + p[1] * dp[1]) / den),
                   float((p[1] * dp[0] - p[0] * dp[1]) / den))


def test_newton_ratios_are_exact_near_and_far():
    """D/D' of both evaluations against exact rational arithmetic: the batched one inside its
    radius, the scalar one far outside, where it rescales (|q_k| passes 1e150 at degree 60)."""
    from ident import _roots_kernel as K

    _, alpha, beta, gamma = _basis()
    m = 60
    coefs = np.random.default_rng(8).standard_normal(m + 1)
    inv_beta, gamma_prev = 1.0 / beta[:m], np.append(0.0, gamma[: m - 1])
    radius = K._batch_radius(alpha[:m], beta[:m], gamma_prev, coefs, m)
    assert 10 < radius < 1e4, radius
    near = np.array([0.3 + 0.8j, -5.0 - 1.0j, 0.5 * radius + 0.1j])
    ratio, at_noise = np.empty(3, complex), np.empty(3, bool)
    K._newton_steps(alpha[:m], inv_beta, gamma_prev, coefs, m, near.real.copy(),
                    near.imag.copy(), np.arange(3), 3, np.empty((15, 3)), ratio, at_noise)
    exact = np.array([_exact_ratio(alpha, beta, gamma, coefs, z) for z in near])
    np.testing.assert_allclose(ratio, exact, rtol=1e-11)
    far = 5e4 + 3e3j
    scalar = K._newton_step(alpha[:m], inv_beta, gamma_prev, coefs, m, far)[0]
    exact_far = _exact_ratio(alpha, beta, gamma, coefs, far)
    assert abs(scalar / exact_far - 1) < 1e-12, (scalar, exact_far)


def test_bad_requests_are_refused():
    _, alpha, beta, gamma = _basis(degree=10)
    with pytest.raises(ValueError, match="leading coefficient of order 3 .row 0. is 0"):
        R.three_term_roots(alpha, beta, gamma, np.array([[1.0, 2.0, 3.0, 0.0]]), [3])
    with pytest.raises(ValueError, match="order 2 .row 1. are not all finite"):
        R.three_term_roots(alpha, beta, gamma, np.array([[1.0, 1.0, 0.0], [1.0, np.nan, 1.0]]),
                           [1, 2])
    with pytest.raises(ValueError, match="orders must be >= 1"):
        R.three_term_roots(alpha, beta, gamma, np.ones((1, 3)), [0])
    with pytest.raises(ValueError, match=r"coefs must be \(1, >= 6\)"):
        R.three_term_roots(alpha, beta, gamma, np.ones((1, 3)), [5])
    with pytest.raises(ValueError, match="at least 20 long"):
        R.three_term_roots(alpha, beta, gamma, np.ones((1, 21)), [20])


def test_diagram_is_the_same_with_lapack_roots(monkeypatch):
    """The whole stabilization diagram of a sample hammer test: Aberth roots against LAPACK's
    on the colleague matrix."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the sample's rejected hits: not the point here
        frfs, *_ = frfs_from_recording(recordings.read(SAMPLE))
    est = RFP(band_hz=(80, 1200), max_order=60).fit(frfs)
    system = est.system_
    assert system.recurrence() is not None, "the RFP's denominator basis should be three-term"
    orders = np.asarray(est.orders_)
    dens = np.zeros((orders.size, orders.max() + 1))
    for i, m in enumerate(orders):
        dens[i, : m + 1] = system._denominator(int(m))
    found = system.denominator_roots(orders, dens)
    assert found.converged.all(), f"orders left to LAPACK: {orders[~found.converged]}"
    assert found.sweeps.max() <= 20, found.sweeps
    fast = poles_over_orders(system, est.orders_, est.band_hz_, frfs.decay_rate_1_s)
    monkeypatch.setattr(type(system), "recurrence", lambda self: None)
    slow = poles_over_orders(system, est.orders_, est.band_hz_, frfs.decay_rate_1_s)
    worst = 0.0
    for (m, p_fast, s_fast), (_, p_slow, s_slow) in zip(fast, slow):
        assert p_fast.size == p_slow.size, (m, p_fast, p_slow)
        if p_fast.size:
            worst = max(worst, np.max(np.abs(p_fast - p_slow) / np.abs(p_slow)))
            np.testing.assert_allclose(s_fast, s_slow, rtol=1e-6, atol=1e-9 * np.abs(s_slow).max())
    assert worst < 1e-12, f"worst relative pole difference {worst:.2e}"


@pytest.mark.parametrize("seed", [0, 2])
def test_lapack_method_is_as_accurate_as_the_kernel(seed):
    """Known roots (which the product's coefficients hold to about 1e-12): LAPACK's polished
    eigenvalues are as close as Aberth's, and the polish brings them near Aberth's."""
    _, alpha, beta, gamma = _basis(seed=seed)
    want = _pairs(np.linspace(0.15, 0.9, 8), np.linspace(0.002, 0.05, 8))
    coefs = _coefficients_of(want, alpha, beta, gamma)
    (kernel,), _, _ = R.three_term_roots(alpha, beta, gamma, coefs[None], [want.size],
                                         method="compiled")
    (polished,), converged, sweeps = R.three_term_roots(alpha, beta, gamma, coefs[None],
                                                        [want.size], method="lapack")
    raw = np.linalg.eigvals(R.comrade_matrix(alpha, beta, gamma, coefs))
    assert not converged.any() and sweeps.max() == 0, (converged, sweeps)
    err, err_kernel = _match(polished, want).max(), _match(kernel, want).max()
    assert err <= 2 * err_kernel, f"polished {err:.2e}, kernel {err_kernel:.2e}"
    moved, apart = _match(polished, kernel).max(), _match(raw, kernel).max()
    assert moved < 0.5 * apart, (
        f"polished roots {moved:.1e} from the kernel's, unpolished {apart:.1e}")


def test_both_methods_give_the_sample_diagrams_roots_to_round_off():
    """Every in-band root of a sample hammer test's 30 orders: LAPACK's polished roots
    against the kernel's (unpolished, they differ by up to 7e-14)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the sample's rejected hits: not the point here
        frfs, *_ = frfs_from_recording(recordings.read(SAMPLE))
    system = RFP(band_hz=(80, 1200), max_order=60).fit(frfs).system_
    orders = np.arange(2, 61, 2)
    dens = np.zeros((orders.size, 61))
    for i, m in enumerate(orders):
        dens[i, : m + 1] = system._denominator(int(m))
    rec = system.recurrence()
    kernel = R.three_term_roots(*rec, dens, orders, method="compiled").roots
    polished = R.three_term_roots(*rec, dens, orders, method="lapack").roots
    worst = 0.0
    for m, k, p in zip(orders, kernel, polished):
        assert k.size == p.size == m
        inside = np.abs(k) <= 1.0  # the band, in the basis's scaled variable
        worst = max(worst, _match(p, k[inside]).max(initial=0.0))
    assert worst < 1e-14, f"worst relative difference of the methods {worst:.2e}"


def test_the_default_method_follows_the_environment(monkeypatch):
    import os

    monkeypatch.setenv(R.METHOD_ENV, "lapack")
    assert R.default_method() == "lapack"
    with R.method_for_this_run("compiled"):  # the user's setting wins
        assert R.default_method() == "lapack"
    monkeypatch.delenv(R.METHOD_ENV)
    with R.method_for_this_run("lapack"):
        assert R.default_method() == "lapack"
    assert R.METHOD_ENV not in os.environ
    monkeypatch.setenv(R.METHOD_ENV, "fast")
    with pytest.raises(ValueError, match=r"WRISTSHOCK_ROOTS must be one of .*got 'fast'"):
        R.default_method()
    with pytest.raises(ValueError, match="method must be one of"):
        R.three_term_roots(np.zeros(2), np.ones(2), -np.ones(2), np.ones((1, 3)), [2],
                           method="numba")


@pytest.mark.slow
def test_the_command_line_never_imports_numba(tmp_path):
    """``wristshock ident`` in a process of its own: LAPACK's roots, numba never loaded (its
    import and the kernel's load would cost about a second a run)."""
    import os
    import subprocess
    import sys

    code = ("import sys; from wristshock.cli import main; status = main(sys.argv[1:]); "
            "sys.exit(status or 3 * ('numba' in sys.modules))")
    env = {k: v for k, v in os.environ.items() if k != R.METHOD_ENV}
    done = subprocess.run([sys.executable, "-c", code, "ident", str(SAMPLE), "-o",
                           str(tmp_path / "m.json"), "--no-progress"], env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
