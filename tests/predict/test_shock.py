"""Grip and wrist shock: rigid-body term, modal terms by both methods, interpolation, errors."""

import numpy as np
import pytest
from scipy import signal

from ident import ModelError
from predict import (ImpactPointError, MeasuredAreaError, predict_stroke, predict_strokes,
                     racket_arm)


def test_zero_constants_leave_the_rigid_term_alone(is10, zero_model):
    stroke = predict_stroke(is10, zero_model, 30.0, 470.0, 20.0)
    system = racket_arm(is10, 1.0)
    rigid = float(system.rigid_accel_per_n(0.470, 0.020, 0.070, 0.0))
    np.testing.assert_allclose(stroke.grip_m_s2, rigid * stroke.force_n, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(stroke.wrist_m_s2, rigid * stroke.force_n, rtol=1e-12, atol=1e-9)
    assert np.max(np.abs(stroke.grip_m_s2)) > 100.0  # the rigid term is not nothing
    assert stroke.cor == 0.82 and stroke.vibration_energy_j == 0.0  # no modes excited: e_r = e_BG
    for method in ("kawazoe", "convolution"):
        s = predict_stroke(is10, zero_model, 30.0, 470.0, 20.0, method=method)
        np.testing.assert_allclose(s.grip_m_s2, stroke.grip_m_s2, atol=1e-9)


def test_grip_is_still_at_the_centre_of_percussion(is10, zero_model):
    system = racket_arm(is10, 1.0)
    # analytic: x_j = x_c + I_c / (M (x_c - x_i)) for the grip point x_i = 70 mm
    cop_m = system.x_c_m + system.I_c_kg_m2 / (system.mass_kg * (system.x_c_m - 0.070))
    np.testing.assert_allclose(system.centre_of_percussion_m(0.070), cop_m)
    stroke = predict_stroke(is10, zero_model, 30.0, cop_m * 1e3)
    peak_force = np.max(stroke.force_n)
    assert peak_force > 1000.0
    np.testing.assert_allclose(stroke.grip_m_s2, 0.0, atol=1e-9 * peak_force)
    off = predict_stroke(is10, zero_model, 30.0, cop_m * 1e3 + 50.0)
    assert np.max(np.abs(off.grip_m_s2)) > 1e-3 * peak_force


def _mode_amplitude_after_contact(t, a, tc, f_hz, zeta):
    """Least-squares amplitude of exp(-zeta w t) (c1 sin wd t + c2 cos wd t) after contact."""
    w = 2 * np.pi * f_hz
    wd = w * np.sqrt(1 - zeta**2)
    after = t > tc + 1e-5
    env = np.exp(-zeta * w * t[after])
    basis = np.column_stack([env * np.sin(wd * t[after]), env * np.cos(wd * t[after])])
    (c1, c2), *_ = np.linalg.lstsq(basis, a[after], rcond=None)
    return np.hypot(c1, c2)


F_HZ = [90.0, 205.0, 320.0, 540.0, 760.0, 1080.0]  # 2 f T_c from 0.5 to 6 at 30 m/s


def _amplitudes(is10, model, f_hz, zeta):
    runs = {m: predict_stroke(is10, model, 30.0, 470.0, method=m, fs_hz=100_000.0, n_samples=3000)
            for m in ("kawazoe", "convolution")}
    tc, t = runs["kawazoe"].contact_time_s, runs["kawazoe"].t_s
    grip = {m: _mode_amplitude_after_contact(t, s.grip_m_s2, tc, f_hz, 2.5 * zeta)
            for m, s in runs.items()}
    wrist = {m: _mode_amplitude_after_contact(t, s.wrist_m_s2, tc, f_hz, 7.5 * zeta)
             for m, s in runs.items()}
    return runs["kawazoe"], grip, wrist


@pytest.mark.parametrize("f_hz", F_HZ)
def test_equation2_and_the_exact_method_agree_on_each_mode_amplitude(is10, models, f_hz):
    """Equation 2 leaves out the phase of the force spectrum, not its magnitude: with light
    damping the amplitudes after the contact agree (the gap is of order zeta w T_c)."""
    zeta = 1e-5
    model = models.line(f_hz=(f_hz,), zeta=(zeta,), a_gg=(4.0,), a_face=(-2.0,))
    stroke, grip, wrist = _amplitudes(is10, model, f_hz, zeta)
    scale = 2 * np.pi * f_hz * 2.0 * stroke.impulse_n_s  # w A J: the largest possible amplitude
    np.testing.assert_allclose(grip["convolution"], grip["kawazoe"], rtol=2e-3, atol=1e-4 * scale)
    np.testing.assert_allclose(wrist["convolution"], wrist["kawazoe"], rtol=2e-3, atol=1e-4 * scale)


@pytest.mark.parametrize("f_hz", F_HZ)
def test_exact_amplitude_with_real_damping_is_the_duhamel_integral(is10, models, f_hz):
    """With hand-held damping the exact amplitude is |w^2/w_d| A |int e^{-lambda tau} S_0|, which
    equation 2 approximates by w A |S_0(f)| (a few per cent apart at zeta' = 3.5 %)."""
    zeta = 0.014
    model = models.line(f_hz=(f_hz,), zeta=(zeta,), a_gg=(4.0,), a_face=(-2.0,))
    stroke, grip, _ = _amplitudes(is10, model, f_hz, zeta)
    w, z = 2 * np.pi * f_hz, 2.5 * zeta
    wd = w * np.sqrt(1 - z**2)
    lam = -z * w + 1j * wd
    tau = np.linspace(0.0, stroke.contact_time_s, 20001)
    s0 = stroke.peak_force_n * np.sin(np.pi * tau / stroke.contact_time_s)
    duhamel = np.abs(np.trapezoid(np.exp(-lam * tau) * s0, tau))
    np.testing.assert_allclose(grip["convolution"], w**2 / wd * 2.0 * duhamel, rtol=2e-3)


def test_exact_method_matches_a_numerical_solution_of_the_mode(is10, models):
    f_hz, zeta, a_face = 205.0, 0.014, -2.0
    model = models.line(f_hz=(f_hz,), zeta=(zeta,), a_gg=(4.0,), a_face=(a_face,))
    stroke = predict_stroke(is10, model, 30.0, 470.0, method="convolution", fs_hz=200_000.0,
                            n_samples=4000)
    rigid = float(racket_arm(is10).rigid_accel_per_n(0.470, 0.0, 0.070))
    w, z = 2 * np.pi * f_hz, 2.5 * zeta
    # acceleration per newton of one mode: A s^2 / (s^2 + 2 z w s + w^2)
    system = signal.lti([a_face, 0.0, 0.0], [1.0, 2 * z * w, w**2])
    _, modal, _ = signal.lsim(system, stroke.force_n, stroke.t_s)
    np.testing.assert_allclose(stroke.grip_m_s2 - rigid * stroke.force_n, modal,
                               atol=2e-3 * np.max(np.abs(modal)))


def test_equation2_waveform_and_the_damping_multipliers(is10, models):
    """After the contact the grip is -w A |S_0(f)| exp(-zeta' w t) sin(w t) with
    zeta' = 2.5 zeta, and the wrist the same with zeta'' = 3 zeta'."""
    from predict import half_sine_spectrum
    model = models.line()
    stroke = predict_stroke(is10, model, 30.0, 470.0, method="kawazoe")
    after = stroke.t_s >= stroke.contact_time_s
    t, w = stroke.t_s[after], 2 * np.pi * 205.0
    amp = w * -2.0 * half_sine_spectrum(205.0, stroke.peak_force_n, stroke.contact_time_s)
    for accel, zeta in ((stroke.grip_m_s2, 2.5 * 0.014), (stroke.wrist_m_s2, 7.5 * 0.014)):
        np.testing.assert_allclose(accel[after], -amp * np.exp(-zeta * w * t) * np.sin(w * t),
                                   rtol=1e-10, atol=1e-9 * abs(amp))
    late = stroke.t_s > 0.02
    assert np.max(np.abs(stroke.wrist_m_s2[late])) < 0.5 * np.max(np.abs(stroke.grip_m_s2[late]))


def test_modal_constants_are_interpolated_along_and_across(is10, models):
    points = {"G": (70.0, 0.0), "A": (400.0, -100.0), "B": (600.0, -100.0),
              "C": (400.0, 100.0), "D": (600.0, 100.0)}
    # A varies linearly in x and y: A = 1 + 0.01 (x - 400) + 0.02 y  (bilinear-free, so exact)
    constants = {"G": [4.0]}
    for p, (x, y) in list(points.items())[1:]:
        constants[p] = [1.0 + 0.01 * (x - 400.0) + 0.02 * y]
    model = models.make(points, constants, [205.0], [0.01])
    from predict.stroke import face_modes
    modes = face_modes(model)
    a, phi = modes.at([500.0, 450.0, 550.0], [0.0, 50.0, -25.0])
    np.testing.assert_allclose(a[:, 0], [2.0, 2.5, 2.0], rtol=1e-12)
    np.testing.assert_allclose(phi[:, 0], a[:, 0] / 2.0, rtol=1e-12)
    with pytest.raises(MeasuredAreaError, match=r"impact point \(x_mm=650, y_mm=0\) is outside the area"):
        predict_stroke(is10, model, 30.0, 650.0)


def test_a_sliver_from_the_handle_to_the_rim_is_not_measured_area(is10, models):
    """The hammer-test layout: the axis from the butt to the tip every 26 mm, and off-axis
    points on the face only from x = 430 mm. A point near the throat at y = -65 mm lies in the
    convex hull (in a triangle joining handle points to the rim point at (510, -100)) but no
    point was measured within 100 mm of it: refused. Between the axis and the face points, a
    linear field comes back exactly."""
    points = {"G": (70.0, 0.0)}
    points |= {f"P{i:02d}": (10.0 + 26.0 * i, 0.0) for i in range(27)}
    points |= {f"F{i}{s}": (x, s_y * y) for i, (x, y) in enumerate(
        [(430.0, 60.0), (510.0, 60.0), (510.0, 100.0), (590.0, 60.0), (640.0, 45.0)])
        for s, s_y in (("a", 1.0), ("b", -1.0))}
    constants = {p: [1.0 + 0.01 * (x - 400.0) + 0.02 * y] for p, (x, y) in points.items()}
    constants["G"] = [4.0]
    model = models.make(points, constants, [205.0], [0.01])
    from predict.stroke import face_modes
    modes = face_modes(model)
    # the widest gap: from (430, 60) to its nearest neighbour, the axis point at x = 426 mm
    assert modes.layout == "2d" and abs(modes.alpha_mm - 2 * np.hypot(4.0, 60.0)) < 1e-9, \
        modes.alpha_mm
    assert not modes.inside(360.0, -65.0), "a sliver across the throat corner"
    with pytest.raises(MeasuredAreaError, match=r"\(x_mm=360, y_mm=-65\).*circumradius of at "
                                                r"most 120 mm"):
        predict_stroke(is10, model, 30.0, 360.0, -65.0)
    a, _ = modes.at([500.0, 450.0, 600.0], [-30.0, 20.0, 40.0])
    np.testing.assert_allclose(a[:, 0], [1.4, 1.9, 3.8], rtol=1e-12)


def test_a_centreline_model_refuses_off_axis_impacts(is10, models):
    model = models.line()
    predict_stroke(is10, model, 30.0, 500.0, 0.0)
    with pytest.raises(MeasuredAreaError, match=r"y_mm=30\).*line of its points"):
        predict_stroke(is10, model, 30.0, 500.0, 30.0)


def test_model_without_the_driving_point_is_refused(is10, models):
    model = models.make({"G": (70.0, 0.0), "P": (400.0, 0.0), "Q": (600.0, 0.0)},
                        {"P": [1.0], "Q": [1.0]}, [205.0], [0.01])
    with pytest.raises(ModelError, match=r"no driving point for response 'G'"):
        predict_stroke(is10, model, 30.0, 500.0)


@pytest.mark.parametrize("x_mm, y_mm", [(200.0, 0.0), (509.0, 140.0), (700.0, 0.0)])
def test_impact_outside_the_face_names_the_point(is10, zero_model, x_mm, y_mm):
    with pytest.raises(ImpactPointError, match=rf"\(x_mm={x_mm:g}, y_mm={y_mm:g}\) is outside the face"):
        predict_stroke(is10, zero_model, 30.0, x_mm, y_mm)


@pytest.mark.parametrize("speed", [0.0, -3.0, 81.0])
def test_bad_speed_is_refused(is10, zero_model, speed):
    with pytest.raises(ValueError, match=rf"0 < V <= 80 m/s, got {speed!r}"):
        predict_stroke(is10, zero_model, speed, 500.0)


def test_batch_matches_single_strokes_and_takes_a_time_axis(is10, models):
    model = models.line(f_hz=(205.0, 480.0), zeta=(0.014, 0.01), a_gg=(4.0, 1.0), a_face=(-2.0, 0.7))
    speeds = np.array([18.0, 30.0, 42.0])
    x = np.array([420.0, 500.0, 560.0])
    t_s = np.arange(-64, 1000) / 25_600.0  # a measured clock, contact at sample 64
    for method in ("kawazoe", "convolution"):
        batch = predict_strokes(is10, model, speeds, x, 0.0, t_s=t_s, method=method,
                                hand_multiplier=3.0, wrist_multiplier=2.0, arm_mass_kg=0.8)
        assert batch.grip_m_s2.shape == (3, len(t_s)) and batch.force_n.shape == (3, len(t_s))
        assert np.all(batch.grip_m_s2[:, :64] == 0) and np.all(batch.force_n[:, :64] == 0)
        for i in range(3):
            one = predict_stroke(is10, model, speeds[i], x[i], t_s=t_s, method=method,
                                 hand_multiplier=3.0, wrist_multiplier=2.0, arm_mass_kg=0.8)
            np.testing.assert_allclose(batch.wrist_m_s2[i], one.wrist_m_s2, rtol=1e-12, atol=1e-9)
            np.testing.assert_allclose(batch.cor[i], one.cor)
        assert not batch.grip_m_s2.flags.writeable


def test_bad_multiplier_is_refused(is10, models):
    with pytest.raises(ValueError, match=r"hand_multiplier must be > 0, got -1.0"):
        predict_stroke(is10, models.line(), 30.0, 500.0, hand_multiplier=-1.0)
    with pytest.raises(ValueError, match=r"wrist_multiplier = 40.0 makes a damping ratio"):
        predict_stroke(is10, models.line(), 30.0, 500.0, wrist_multiplier=40.0)
    with pytest.raises(ValueError, match=r"method must be one of \('kawazoe', 'convolution'\), got 'exact'"):
        predict_stroke(is10, models.line(), 30.0, 500.0, method="exact")
