"""The local refinement of selected poles (``ident.refine``): FRFs of known poles give them back,
through the exponential window's correction, with the modes outside each band as neighbours,
and under noise it errs less than the global fit it starts from."""

import numpy as np
import pytest

from ident.frf import FRFSet, f_zeta_to_poles, modal_to_residues, poles_to_f_zeta, synthesize
from ident.refine import MAX_MOVE, refine_poles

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
        f_hz, zeta, refined, *_ = refine_poles(frfs, start, modes_hz=F_HZ)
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
        f_hz, zeta, refined, *_ = refine_poles(_frfs(noise=0.01, seed=seed), start, modes_hz=F_HZ)
        assert refined.all(), (seed, refined)
        errors_f.append(np.max(np.abs(f_hz / F_HZ - 1)))
        errors_z.append(np.max(np.abs(zeta / ZETA - 1)))
    assert np.median(errors_f) < 1e-4 / 4, errors_f
    assert np.median(errors_z) < 0.1 / 4, errors_z


def test_a_pole_the_data_do_not_have_is_left_as_it_was():
    """A start where the FRFs have no mode: the search runs off (beyond ``MAX_MOVE``) or finds
    nothing; the start is returned, flagged as not refined."""
    start = f_zeta_to_poles(np.array([600.0]), np.array([0.005]))
    f_hz, zeta, refined, *_ = refine_poles(_frfs(), start, modes_hz=np.append(F_HZ, 600.0))
    f0, z0 = poles_to_f_zeta(start)
    assert not refined[0] or abs(f_hz[0] / 600.0 - 1) <= MAX_MOVE, (f_hz, refined)
    if not refined[0]:
        assert (f_hz[0], zeta[0]) == (f0[0], z0[0]), (f_hz, zeta)


def test_a_band_with_too_few_lines_is_not_refined():
    frfs = _frfs()
    coarse = FRFSet(frfs.freq_hz[::40], frfs.frf[:, ::40], frfs.responses, frfs.points)
    start = f_zeta_to_poles(F_HZ, ZETA)
    f_hz, zeta, refined, *_ = refine_poles(coarse, start, modes_hz=F_HZ)
    assert not refined[0], refined        # 152 Hz: 132-175 Hz holds 2 lines at 20 Hz
    np.testing.assert_allclose(f_hz[~refined], F_HZ[~refined], rtol=1e-14)  # the start


@pytest.mark.parametrize("bad", [np.array([]), np.zeros(0, complex)])
def test_no_pole_is_no_work(bad):
    f_hz, zeta, refined, *_ = refine_poles(_frfs(), bad)
    assert f_hz.size == zeta.size == refined.size == 0
