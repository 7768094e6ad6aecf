"""The impact: contact time, impulse, force pulse and spectrum, vibration energy, COR."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from predict import Ball, half_sine_force, half_sine_spectrum, impact, predict_stroke, racket_arm
from predict.impact import effective_mass_kg


@pytest.mark.parametrize("speed_m_s, expected_s", [(20.0, 3.8e-3), (30.0, 2.8e-3)])
def test_contact_time_of_is10_at_the_face_centre(is10, models, speed_m_s, expected_s):
    model = models.line()
    stroke = predict_stroke(is10, model, speed_m_s, is10.face_centre_mm)
    np.testing.assert_allclose(stroke.contact_time_s, expected_s, atol=0.1e-3)


@pytest.mark.parametrize("speed_m_s", [20.0, 30.0, 45.0])
def test_integral_of_the_force_is_the_impulse(is10, models, speed_m_s):
    model = models.line()
    stroke = predict_stroke(is10, model, speed_m_s, is10.face_centre_mm, fs_hz=200_000.0,
                            n_samples=2000)
    m = effective_mass_kg(0.057, stroke.reduced_mass_kg)
    np.testing.assert_allclose(np.trapezoid(stroke.force_n, stroke.t_s), (1 + 0.82) * m * speed_m_s,
                               rtol=0.01)
    np.testing.assert_allclose(stroke.impulse_n_s, (1 + 0.82) * m * speed_m_s, rtol=1e-12)


def test_peak_force_is_in_the_published_range_at_speeds_of_play(is10, models):
    # 100 to 150 kgf at the speeds of play (docs/physics.rst sanity figures)
    stroke = predict_stroke(is10, models.line(), 30.0, is10.face_centre_mm)
    assert 100.0 <= stroke.peak_force_n / 9.80665 <= 150.0, stroke.peak_force_n / 9.80665


@pytest.mark.parametrize("contact_time_s", [2.0e-3, 2.8e-3, 4.5e-3])
def test_spectrum_formula_matches_the_fourier_integral(contact_time_s):
    t = np.linspace(0.0, contact_time_s, 20001)
    force = half_sine_force(t, 1000.0, contact_time_s + 1e-12)
    f = np.array([0.0, 50.0, 205.0, 0.5 / contact_time_s, 400.0, 1.5 / contact_time_s, 900.0])
    numeric = np.abs(np.trapezoid(force[None, :] * np.exp(-2j * np.pi * f[:, None] * t), t, axis=1))
    formula = half_sine_spectrum(f, 1000.0, contact_time_s)
    np.testing.assert_allclose(formula, numeric, rtol=1e-5, atol=1e-9)
    # docs/physics.rst's written form where it has no 0/0
    u = 2 * f * contact_time_s
    ok = np.abs(1 - u**2) > 1e-6
    u = u[ok]
    written = 2 * 1000.0 * contact_time_s * np.abs(np.cos(np.pi * u / 2)) / (np.pi * np.abs(1 - u**2))
    np.testing.assert_allclose(formula[ok], written, rtol=1e-9, atol=1e-12)


def test_no_modes_gives_the_head_clamped_cor(is10):
    system = racket_arm(is10)
    m_r = system.reduced_mass_kg(np.linspace(0.40, 0.60, 5))
    result = impact(m_r, 30.0)
    np.testing.assert_allclose(result.cor, 0.82, rtol=1e-15)
    np.testing.assert_allclose(result.vibration_energy_j, 0.0)
    ratio = 0.057 / m_r
    np.testing.assert_allclose(result.rebound_power, (0.82 - ratio) / (1 + ratio))


def test_vibration_energy_is_the_energy_an_undamped_mode_keeps():
    """E_v = 1/2 phi^2 |S_0(f)|^2: the energy q'^2/2 + w^2 q^2/2 of q'' + w^2 q = phi S_0."""
    phi, f_hz, m_r, v = 2.0, 300.0, 0.18, 30.0
    result = impact([m_r], v, phi_j=[[phi]], f_hz=[f_hz])
    tc, fm, w = result.contact_time_s[0], result.peak_force_n[0], 2 * np.pi * f_hz

    def rhs(t, z):
        return [z[1], phi * fm * np.sin(np.pi * t / tc) - w**2 * z[0]]

    sol = solve_ivp(rhs, (0.0, tc), [0.0, 0.0], rtol=1e-10, atol=1e-14)
    q, dq = sol.y[:, -1]
    np.testing.assert_allclose(result.vibration_energy_j[0], 0.5 * (dq**2 + w**2 * q**2), rtol=1e-6)
    m = effective_mass_kg(0.057, m_r)
    np.testing.assert_allclose(result.cor[0] ** 2, 0.82**2 - 2 * result.vibration_energy_j[0] / (m * v**2))


@settings(max_examples=60, deadline=None)
@given(phi=st.lists(st.floats(-30.0, 30.0), min_size=1, max_size=6),
       speed=st.floats(1.0, 80.0), m_r=st.floats(0.05, 1.0))
def test_vibration_energy_never_exceeds_the_energy_available(phi, speed, m_r):
    f_hz = np.linspace(100.0, 900.0, len(phi))
    for self_consistent in (False, True):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # the cap announces itself
            result = impact([m_r], speed, phi_j=[phi], f_hz=f_hz, self_consistent=self_consistent)
        m = effective_mass_kg(0.057, m_r)
        assert result.vibration_energy_j[0] <= 0.5 * m * speed**2 * 0.82**2 * (1 + 1e-12)
        assert 0.0 <= result.cor[0] <= 0.82


def test_energy_cap_warns():
    with pytest.warns(RuntimeWarning, match=r"vibration energy reached the energy available in 1"):
        result = impact([0.18], 30.0, phi_j=[[500.0]], f_hz=[100.0])
    assert result.cor[0] == 0.0 and result.energy_capped[0]


def test_self_consistent_cor_is_a_fixed_point():
    phi, f_hz = [[2.5, -1.0]], [250.0, 500.0]
    plain = impact([0.18], 30.0, phi_j=phi, f_hz=f_hz)
    fixed = impact([0.18], 30.0, phi_j=phi, f_hz=f_hz, self_consistent=True)
    m = effective_mass_kg(0.057, 0.18)
    np.testing.assert_allclose(fixed.impulse_n_s, (1 + fixed.cor) * m * 30.0)
    e_v = 0.5 * np.sum(np.asarray(phi) ** 2 * half_sine_spectrum(
        np.asarray(f_hz), fixed.peak_force_n[:, None], fixed.contact_time_s[:, None]) ** 2)
    np.testing.assert_allclose(fixed.cor**2, 0.82**2 - 2 * e_v / (m * 900.0), rtol=1e-10)
    assert fixed.cor[0] > plain.cor[0]  # a smaller impulse loses less to the modes


@pytest.mark.parametrize("speed", [0.0, -5.0, 80.5, float("nan")])
def test_bad_speed_names_the_value(speed):
    with pytest.raises(ValueError, match=rf"speed_m_s must satisfy 0 < V <= 80 m/s, got {speed!r}"):
        impact(0.18, speed)


def test_stiffness_law():
    ball = Ball()
    np.testing.assert_allclose(ball.stiffness_n_m(30.0), 55.2e3)
    np.testing.assert_allclose(ball.stiffness_n_m(60.0), 55.2e3 * 2**1.51)
