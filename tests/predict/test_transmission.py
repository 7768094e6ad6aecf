"""predict.transmission: a system with known poles and residues comes back from its strokes."""

import numpy as np
import pytest
from scipy import signal

from predict.transmission import (Transmission, TransmissionError, identify_transmission,
                                  pole_responses)

FS_HZ = 4000.0
POLES = np.array([2 * np.pi * 40.0 * (-0.2 + 1j * np.sqrt(1 - 0.04)),
                  2 * np.pi * 150.0 * (-0.08 + 1j * np.sqrt(1 - 0.0064))])


def _known(inputs=("force_n", "moment_n_m")):
    upper_res = np.array([[3.0 + 40.0j, -1.0 + 5.0j], [-20.0 - 8.0j, 6.0 + 30.0j]])
    poles = np.concatenate([POLES, np.conj(POLES)])
    residues = np.concatenate([upper_res, np.conj(upper_res)], axis=1)
    return Transmission(inputs=inputs, output="wrist_m_s2", poles_rad_s=poles,
                        residues=residues, direct=np.array([0.01, 0.0]), band_hz=(5.0, 500.0),
                        quality={})


def _pulses(n_strokes, seed):
    """Half-sine pulses of 3 to 6 ms and random amplitudes, two inputs of different shape."""
    rng = np.random.default_rng(seed)
    t_s = np.arange(-0.005, 0.12, 1 / FS_HZ)
    out = []
    for _ in range(n_strokes):
        tc = rng.uniform(0.003, 0.006)
        pulse = np.where((t_s >= 0) & (t_s <= tc), np.sin(np.pi * np.clip(t_s, 0, None) / tc), 0.0)
        out.append((rng.uniform(500, 1500) * pulse, rng.uniform(-200, 200) * pulse ** 2))
    u = np.array(out).transpose(1, 0, 2)
    return t_s, {"force_n": u[0], "moment_n_m": u[1]}


def test_the_response_is_the_exact_convolution():
    """pole_responses (first-order hold) against scipy's lsim of the same system."""
    model = _known()
    t_s, u = _pulses(2, seed=1)
    y = model.respond(u, FS_HZ)
    num, den = signal.invres(model.residues[0], model.poles_rad_s, [model.direct[0]])
    num2, _ = signal.invres(model.residues[1], model.poles_rad_s, [model.direct[1]])
    for row in range(2):
        t0 = t_s - t_s[0]
        _, y0, _ = signal.lsim((np.real(num), np.real(den)), u["force_n"][row], t0)
        _, y1, _ = signal.lsim((np.real(num2), np.real(den)), u["moment_n_m"][row], t0)
        np.testing.assert_allclose(y[row], y0 + y1, rtol=1e-6, atol=1e-6 * np.abs(y0 + y1).max())
    # the frequency response is what the poles and residues say
    h = model.frequency_response([0.0, 40.0])
    assert h.shape == (2, 2)


def test_known_poles_and_residues_come_back():
    truth = _known()
    t_s, u = _pulses(8, seed=2)
    rng = np.random.default_rng(3)
    y = truth.respond(u, FS_HZ)
    y = y + 0.002 * np.abs(y).max() * rng.standard_normal(y.shape)
    model = identify_transmission(u, y, FS_HZ, output_name="wrist_m_s2", n_poles=4,
                                  band_hz=(5.0, 500.0))
    upper = model.poles_rad_s.imag > 0
    order = np.argsort(model.f_hz[upper])
    np.testing.assert_allclose(model.f_hz[upper][order], [40.0, 150.0], rtol=0.01,
                               err_msg=f"poles {model.poles_rad_s}")
    np.testing.assert_allclose(model.zeta[upper][order], [0.2, 0.08], rtol=0.05,
                               err_msg=f"damping {model.zeta}")
    # strokes it did not see
    _, u_new = _pulses(5, seed=9)
    y_new = truth.respond(u_new, FS_HZ)
    y_hat = model.respond(u_new, FS_HZ)
    nrmse = np.sqrt(np.sum((y_hat - y_new) ** 2, axis=1) / np.sum(y_new ** 2, axis=1))
    assert np.max(nrmse) < 0.02, nrmse
    # at another clock the same model gives the same waveform: it is continuous-time
    t_fine = np.arange(0.0, 0.1, 0.5 / FS_HZ)
    smooth = np.exp(-((t_fine - 0.01) / 0.002) ** 2)
    coarse = model.respond({"force_n": smooth[None, ::2], "moment_n_m": 0 * smooth[None, ::2]},
                           FS_HZ)[0]
    fine = model.respond({"force_n": smooth[None, :], "moment_n_m": 0 * smooth[None, :]},
                         2 * FS_HZ)[0]
    np.testing.assert_allclose(fine[::2], coarse, atol=1e-3 * np.abs(coarse).max())
    # the file form round-trips
    again = Transmission.from_dict(model.to_dict())
    np.testing.assert_allclose(again.respond(u_new, FS_HZ), y_hat, rtol=1e-12, atol=1e-9)


def test_bad_requests_are_refused():
    t_s, u = _pulses(3, seed=4)
    y = _known().respond(u, FS_HZ)
    with pytest.raises(TransmissionError, match="more strokes than inputs"):
        identify_transmission({k: v[:2] for k, v in u.items()}, y[:2], FS_HZ,
                              output_name="wrist_m_s2", n_poles=4, band_hz=(5.0, 500.0))
    with pytest.raises(TransmissionError, match="n_poles must be an even number"):
        identify_transmission(u, y, FS_HZ, output_name="wrist_m_s2", n_poles=3,
                              band_hz=(5.0, 500.0))
    with pytest.raises(TransmissionError, match="needs the inputs \\['moment_n_m'\\]"):
        _known().respond({"force_n": u["force_n"]}, FS_HZ)
    with pytest.raises(TransmissionError, match="FIT.json: a transmission model must have"):
        Transmission.from_dict({"inputs": ["force_n"]})
    with pytest.raises(TransmissionError, match="every pole must be stable"):
        Transmission(inputs=("force_n",), output="wrist_m_s2", poles_rad_s=np.array([1.0]),
                     residues=np.array([[1.0]]), direct=np.zeros(1), band_hz=(1, 2), quality={})
    assert pole_responses(np.zeros((1, 1, 8)), POLES, FS_HZ).shape == (1, 2, 1, 8)


def test_a_hand_arm_model_of_low_coherence_is_warned_about():
    """A signal the inputs do not explain: an output of pure noise has a multiple coherence
    near n_inputs / n_strokes, and the fit says so, naming the file and the signal."""
    from predict.validation.handarm import MIN_COHERENCE, check_coherence

    rng = np.random.default_rng(5)
    u = {"force_n": rng.normal(size=(30, 400)), "moment_n_m": rng.normal(size=(30, 400))}
    y = rng.normal(size=(30, 400))
    model = identify_transmission(u, y, 1600.0, output_name="wrist_m_s2", n_poles=2,
                                  band_hz=(5.0, 600.0), refine=False)
    coherence = model.quality["coherence_median"]
    assert coherence < MIN_COHERENCE, coherence
    with pytest.warns(UserWarning, match=r"S\.mcap: the hand-arm model of the wrist has a "
                                         r"median multiple coherence of 0\.\d\d"):
        check_coherence(model, "wrist", "S.mcap")


def test_the_pole_refinements_jacobian_is_the_residuals_derivative():
    """The variable-projection Jacobian (Golub and Pereyra) against central differences of
    the projected residual, for a pair and a real pole, on strokes of a known system."""
    from scipy.special import expit

    from predict.transmission import MAX_ZETA, _LinearFit, pole_response_derivatives

    t_s, u_dict = _pulses(6, seed=11)
    y = _known().respond(u_dict, FS_HZ)
    y = y + 0.01 * np.abs(y).max() * np.random.default_rng(12).standard_normal(y.shape)
    u = np.stack([u_dict["force_n"], u_dict["moment_n_m"]])
    weights = 1.0 / np.sqrt(np.sum(y * y, axis=1))
    # off the truth, so that the residual is not small: 45 Hz at zeta 0.15, a real pole
    x0 = np.array([np.log(2 * np.pi * 45.0), np.log(0.15 / (MAX_ZETA - 0.15)),
                   np.log(2 * np.pi * 120.0)])

    def poles(x):
        wn, zeta = np.exp(x[0]), MAX_ZETA * expit(x[1])
        return np.array([wn * complex(-zeta, np.sqrt(1 - zeta * zeta)), -np.exp(x[2])])

    def dp_dx(x):
        p = poles(x)
        wn, zeta = np.exp(x[0]), MAX_ZETA * expit(x[1])
        return [(0, p[0]), (0, -wn * (1 + 1j * zeta / np.sqrt(1 - zeta ** 2))
                            * zeta * (1 - zeta / MAX_ZETA)), (1, p[1])]

    fit = _LinearFit(u, y, poles(x0), FS_HZ, weights)
    jac = fit.jacobian(dp_dx(x0))
    h = 1e-6
    for j in range(3):
        step = np.zeros(3)
        step[j] = h
        numeric = (_LinearFit(u, y, poles(x0 + step), FS_HZ, weights).resid
                   - _LinearFit(u, y, poles(x0 - step), FS_HZ, weights).resid) / (2 * h)
        err = np.linalg.norm(jac[:, j] - numeric) / np.linalg.norm(numeric)
        assert err < 1e-6, f"parameter {j}: relative error {err:.2e}"
    # the responses' derivative in p itself
    p = poles(x0)
    z = pole_responses(u, p, FS_HZ)
    dz = pole_response_derivatives(u, p, FS_HZ, z)
    hp = 1e-5 * abs(p[0])
    numeric = (pole_responses(u, p + hp, FS_HZ) - pole_responses(u, p - hp, FS_HZ)) / (2 * hp)
    err = np.abs(dz - numeric).max() / np.abs(numeric).max()
    assert err < 1e-5, f"d z / d p: relative error {err:.2e}"
