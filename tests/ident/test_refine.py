"""The local refinement of selected poles (``ident.refine``): FRFs of known poles give them back,
through the exponential window's correction, with the modes outside each band as neighbours,
and under noise it errs less than the global fit it starts from."""

import numpy as np
import pytest

from ident.frf import FRFSet, f_zeta_to_poles, modal_to_residues, synthesize
from ident.refine import _Projection, _to_x, refine_poles

F_HZ = np.array([152.0, 418.0, 460.0, 703.0, 951.0, 1100.0])  # 418/460: both in one band
ZETA = np.array([0.010, 0.003, 0.006, 0.006, 0.004, 0.008])


def _frfs(decay_rate_1_s=0.0, noise=0.0, seed=3, lower=None):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(6, F_HZ.size))
    freq = np.arange(0.5, 1250.0, 0.5)
    poles, residues = modal_to_residues(F_HZ, ZETA, a)
    windowed = poles - decay_rate_1_s  # the exponential window adds 1/tau to every decay
    h = synthesize(freq, windowed, residues, power=2, lower=lower)
    if noise:
        scale = noise * np.sqrt(np.mean(np.abs(h) ** 2, axis=1, keepdims=True))
        h = h + scale * (rng.normal(size=h.shape) + 1j * rng.normal(size=h.shape))
    return FRFSet(freq, h, ["G"] * 6, [f"P{i}" for i in range(6)],
                  decay_rate_1_s=decay_rate_1_s).band((80.0, 1250.0))


def test_known_poles_come_back_through_the_window_from_a_perturbed_start():
    """Noise-free FRFs of six modes (two of them in one band, a rigid-body term below):
    from starts 0.1 % off in frequency and 20 % off in damping, every pole comes back to
    within the search's tolerance (1e-8), with and without the exponential window's decay."""
    start = f_zeta_to_poles(F_HZ * (1 + 1e-3), ZETA * 1.2)
    for decay in (0.0, 8.0):
        frfs = _frfs(decay, lower=np.full(6, -1e-3))
        f_hz, zeta, refined, *_ = refine_poles(frfs, start)
        assert refined.all(), (decay, refined)
        np.testing.assert_allclose(f_hz, F_HZ, rtol=1e-8, err_msg=f"1/tau {decay} 1/s")
        np.testing.assert_allclose(zeta, ZETA, rtol=1e-5, err_msg=f"1/tau {decay} 1/s")


def test_under_noise_the_refined_poles_err_less_than_a_biased_start():
    """With noise of 1 % of each FRF's RMS on every line, a start biased by 1e-4 in frequency
    and 10 % in damping is moved back: the refined errors are far below the start's over ten
    noise draws."""
    start = f_zeta_to_poles(F_HZ * (1 + 1e-4), ZETA * 1.1)
    errors_f, errors_z = [], []
    for seed in range(10):
        f_hz, zeta, refined, *_ = refine_poles(_frfs(noise=0.01, seed=seed), start)
        assert refined.all(), (seed, refined)
        errors_f.append(np.max(np.abs(f_hz / F_HZ - 1)))
        errors_z.append(np.max(np.abs(zeta / ZETA - 1)))
    assert np.median(errors_f) < 1e-4 / 4, errors_f
    assert np.median(errors_z) < 0.1 / 4, errors_z


def test_a_pole_the_data_do_not_have_is_left_as_it_was():
    """A start where the FRFs have no mode, under 1 % noise: the search either runs off or
    fits the noise with a sharp peak (its damping a tenth of the start's); either way the
    start is returned, flagged as not refined, and the true modes beside it still are."""
    start = f_zeta_to_poles(np.append(F_HZ, 600.0), np.append(ZETA, 0.005))
    for seed in range(3):
        f_hz, zeta, refined, _ = refine_poles(_frfs(noise=0.01, seed=seed), start)
        assert not refined[-1], (seed, f_hz, zeta)
        np.testing.assert_allclose([f_hz[-1], zeta[-1]], [600.0, 0.005], rtol=1e-12)
        assert refined[:-1].all(), (seed, refined)


def test_the_jacobian_is_the_residual_s_derivative_at_an_exact_fit():
    """Kaufman's Jacobian drops a term that vanishes with the residual: at the true poles of
    noise-free FRFs it equals central differences of the residual, weighted or not."""
    frfs = _frfs().band((380.0, 500.0))           # the 418/460 Hz pair, searched together
    poles, _ = modal_to_residues(F_HZ, ZETA, np.ones((1, F_HZ.size)))
    omega = 2 * np.pi * frfs.freq_hz
    omega_0 = float(np.sqrt(omega[0] * omega[-1]))
    data = frfs.frf.T
    for weights in (np.ones(6), np.linspace(1.0, 3.0, 6)):
        problem = _Projection(np.vstack([data.real, data.imag]), omega, omega_0, frfs.power,
                              poles[[0, 3, 4, 5]])
        problem.weights = weights
        x = _to_x(poles[[1, 2]], omega_0)
        step = 1e-7
        numeric = np.column_stack([(problem.residual(x + step * e) - problem.residual(x - step * e))
                                   / (2 * step) for e in np.eye(x.size)])
        analytic = problem.jacobian(x)
        scale = np.abs(numeric).max()
        assert np.abs(analytic - numeric).max() < 1e-5 * scale, (np.abs(analytic - numeric).max(),
                                                                  scale)


def test_given_weights_give_the_estimate_again():
    """The weights an estimate was fitted with (``Refined.weights``), given back, reproduce it
    in one pass (to the search's tolerance): what a bootstrap replicate does."""
    frfs = _frfs(noise=0.01)
    start = f_zeta_to_poles(F_HZ * (1 + 1e-4), ZETA * 1.1)
    first = refine_poles(frfs, start)
    again = refine_poles(frfs, start, weights=first.weights)
    np.testing.assert_allclose(again.f_hz, first.f_hz, rtol=1e-6)
    np.testing.assert_allclose(again.zeta, first.zeta, rtol=1e-3)


def test_a_band_with_too_few_lines_is_not_refined():
    frfs = _frfs()
    coarse = FRFSet(frfs.freq_hz[::40], frfs.frf[:, ::40], frfs.responses, frfs.points)
    start = f_zeta_to_poles(F_HZ, ZETA)
    f_hz, zeta, refined, *_ = refine_poles(coarse, start)
    assert not refined[0], refined        # 152 Hz: 132-175 Hz holds 2 lines at 20 Hz
    np.testing.assert_allclose(f_hz[~refined], F_HZ[~refined], rtol=1e-14)  # the start


@pytest.mark.parametrize("bad", [np.array([]), np.zeros(0, complex)])
def test_no_pole_is_no_work(bad):
    f_hz, zeta, refined, *_ = refine_poles(_frfs(), bad)
    assert f_hz.size == zeta.size == refined.size == 0
