"""The ball/racket impact: contact time, impulse, half-sine force, its spectrum, COR, power.

Kawazoe's approximate nonlinear impact (docs/physics.rst section 2). Every function works on numpy
arrays element-wise, so a whole sweep is one call.

Notes
-----
With ``m = m_B M_r / (m_B + M_r)`` (ball and reduced mass of the racket-arm system) and the
pre-impact relative speed ``V = V_B0 - V_R0``::

    K_GB(V)  = K_30 (V / 30 m/s)^p               ball/string stiffness, rising with speed
    T_c      = pi sqrt(m / K_GB)                 half the natural period
    J        = (1 + e_BG) m V                    impulse
    S_0(t)   = F_max sin(pi t / T_c), 0<=t<=T_c, F_max = pi J / (2 T_c)
    |S_0(f)| = 2 F_max T_c |cos(pi f T_c)| / (pi |1 - (2 f T_c)^2|)   (one-sided amplitude of
               the Fourier transform int S_0(t) e^{-i 2 pi f t} dt, N s; |S_0(0)| = J)
    E_v      = 1/2 sum_k phi_jk^2 |S_0(f_k)|^2   energy left in the racket modes
    e_r      = sqrt(e_BG^2 - 2 E_v / (m V^2))    apparent COR with the vibration loss
    e_A      = (e_r - m_B/M_r) / (1 + m_B/M_r)   rebound power (apparent COR of a fixed racket)

``E_v`` is capped at the energy the ball/string collision leaves in the relative motion,
``1/2 m V^2 e_BG^2`` (then e_r = 0): beyond it the fixed half-sine pulse is no longer a
possible force, and a warning says so.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

MAX_SPEED_M_S = 80.0


@dataclass(frozen=True)
class Ball:
    """Ball and string bed: mass, head-clamped COR and the speed law of the stiffness.

    Defaults from docs/physics.rst: ``m_B`` 57 g (ITF 56.0-59.4 g), ``e_BG`` 0.82 (Kawazoe),
    ``K_GB = 55.2 kN/m (V / 30 m/s)^1.51`` (fitted to 3.8 ms at 20 m/s and 2.8 ms at 30 m/s).
    """

    mass_kg: float = 0.057
    e_bg: float = 0.82
    k_30_n_m: float = 55.2e3
    k_exponent: float = 1.51
    k_reference_speed_m_s: float = 30.0

    def __post_init__(self) -> None:
        if not 0.0 < self.mass_kg < 1.0:
            raise ValueError(f"ball mass_kg must be in (0, 1) kg, got {self.mass_kg!r}")
        if not 0.0 < self.e_bg <= 1.0:
            raise ValueError(f"ball e_bg must be in (0, 1], got {self.e_bg!r}")
        if not self.k_30_n_m > 0:
            raise ValueError(f"ball k_30_n_m must be > 0, got {self.k_30_n_m!r}")

    def stiffness_n_m(self, speed_m_s) -> np.ndarray:
        """Equivalent ball/string stiffness K_GB at the impact speed (N/m).

        Parameters
        ----------
        speed_m_s : float or array_like
            Impact speed(s) V = V_B0 - V_R0, m/s.

        Returns
        -------
        numpy.ndarray
            ``K_30 (V / V_ref)^p``, N/m, of the shape of ``speed_m_s``.
        """
        v = np.asarray(speed_m_s, float)
        return self.k_30_n_m * (v / self.k_reference_speed_m_s) ** self.k_exponent


def check_speed(speed_m_s, name: str = "speed_m_s") -> np.ndarray:
    """The speeds as an array, refused unless 0 < V <= 80 m/s (the fastest serves are ~70).

    Parameters
    ----------
    speed_m_s : float or array_like
        Impact speed(s), m/s.
    name : str, optional
        The argument's name in the error message.

    Returns
    -------
    numpy.ndarray
        The speeds as floats, m/s, of the shape given.

    Raises
    ------
    ValueError
        A speed is not finite, is 0 or less, or is above :data:`MAX_SPEED_M_S` (80 m/s); the
        message gives the first such value.
    """
    v = np.asarray(speed_m_s, float)
    bad = ~np.isfinite(v) | (v <= 0) | (v > MAX_SPEED_M_S)
    if np.any(bad):
        value = float(v[bad].flat[0]) if v.ndim else float(v)
        raise ValueError(f"{name} must satisfy 0 < V <= {MAX_SPEED_M_S:g} m/s, got {value!r}")
    return v


def effective_mass_kg(ball_mass_kg: float, reduced_mass_kg) -> np.ndarray:
    """m = m_B M_r / (m_B + M_r).

    Parameters
    ----------
    ball_mass_kg : float
        The ball's mass m_B, kg.
    reduced_mass_kg : float or array_like
        The racket-arm system's reduced mass M_r at the impact point(s), kg.

    Returns
    -------
    numpy.ndarray
        The effective mass of the ball/racket pair, kg, of the shape of ``reduced_mass_kg``.
    """
    m_r = np.asarray(reduced_mass_kg, float)
    return ball_mass_kg * m_r / (ball_mass_kg + m_r)


def contact_time_s(mass_kg, stiffness_n_m) -> np.ndarray:
    """Half the natural period of the ball/string/racket system: pi sqrt(m / K).

    Parameters
    ----------
    mass_kg : float or array_like
        The effective mass m, kg (:func:`effective_mass_kg`).
    stiffness_n_m : float or array_like
        The ball/string stiffness K, N/m; broadcasts with ``mass_kg``.

    Returns
    -------
    numpy.ndarray
        The contact time T_c, s.
    """
    return np.pi * np.sqrt(np.asarray(mass_kg, float) / np.asarray(stiffness_n_m, float))


def half_sine_force(t_s, peak_force_n, contact_time_s) -> np.ndarray:
    """S_0(t) = F_max sin(pi t / T_c) on 0 <= t < T_c, zero elsewhere (broadcasts).

    Parameters
    ----------
    t_s : float or array_like
        Times from the start of the contact, s.
    peak_force_n : float or array_like
        The peak force F_max, N.
    contact_time_s : float or array_like
        The contact time T_c, s.

    Returns
    -------
    numpy.ndarray
        The force, N, of the broadcast shape of the three arguments.
    """
    t = np.asarray(t_s, float)
    tc = np.asarray(contact_time_s, float)
    inside = (t >= 0) & (t < tc)
    return np.where(inside, np.asarray(peak_force_n, float) * np.sin(np.pi * t / tc), 0.0)


def half_sine_spectrum(freq_hz, peak_force_n, contact_time_s) -> np.ndarray:
    """``|S_0(f)|`` of the half-sine pulse (N s), continuous through f = 1/(2 T_c).

    Written as ``F_max T_c / 2 |sinc((1-u)/2) + sinc((1+u)/2)|`` with ``u = 2 f T_c``, which is
    the docs/physics.rst form ``2 F_max T_c |cos(pi u/2)| / (pi |1 - u^2|)`` without its 0/0.

    Parameters
    ----------
    freq_hz : float or array_like
        Frequencies, Hz.
    peak_force_n : float or array_like
        The peak force F_max, N.
    contact_time_s : float or array_like
        The contact time T_c, s.

    Returns
    -------
    numpy.ndarray
        The one-sided amplitude of the Fourier transform, N s (the impulse J at f = 0), of the
        broadcast shape of the three arguments.
    """
    u = 2.0 * np.asarray(freq_hz, float) * np.asarray(contact_time_s, float)
    return (0.5 * np.asarray(peak_force_n, float) * np.asarray(contact_time_s, float)
            * np.abs(np.sinc(0.5 * (1.0 - u)) + np.sinc(0.5 * (1.0 + u))))


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields explicitly
class ImpactResult:
    """The impact at one or many points (arrays of one shape, SI)."""

    speed_m_s: np.ndarray
    reduced_mass_kg: np.ndarray
    effective_mass_kg: np.ndarray
    stiffness_n_m: np.ndarray
    contact_time_s: np.ndarray
    impulse_n_s: np.ndarray
    peak_force_n: np.ndarray
    vibration_energy_j: np.ndarray
    available_energy_j: np.ndarray
    cor: np.ndarray
    rebound_power: np.ndarray
    energy_capped: np.ndarray


def impact(reduced_mass_kg, speed_m_s, *, ball: Ball = Ball(), phi_j=None, f_hz=None,
           self_consistent: bool = False) -> ImpactResult:
    """The impact for reduced masses and speeds (broadcast together).

    Parameters
    ----------
    reduced_mass_kg, speed_m_s : array_like
        Reduced mass of the racket-arm system at the impact point (kg), and V = V_B0 - V_R0
        (m/s, checked by :func:`check_speed`).
    ball : Ball, optional
        The ball and string bed (default :class:`Ball`'s defaults).
    phi_j : array_like (..., n_modes), optional
        Mass-normalised mode shapes at the impact point (1/sqrt(kg)); none means no modes.
    f_hz : array_like (n_modes,), optional
        The modes' natural frequencies, Hz; none (or empty) means no modes, and then no
        vibration energy.
    self_consistent : bool
        Off (the paper): the impulse uses e_BG. On: the impulse uses the COR it produces,
        ``J = (1 + e_r) m V``, solved exactly (E_v scales with J^2, so the fixed point of
        ``e_r^2 = e_BG^2 - kappa (1 + e_r)^2`` is a quadratic's root).

    Returns
    -------
    ImpactResult
        Arrays of the broadcast shape of ``reduced_mass_kg`` and ``speed_m_s``: the speed (m/s),
        reduced and effective masses (kg), stiffness (N/m), contact time (s), impulse (N s), peak
        force (N), the vibration energy and the energy available (J), the COR e_r, the rebound
        power e_A, and ``energy_capped`` (bool), True where the vibration energy was capped.

    Warns
    -----
    RuntimeWarning
        Where the vibration energy reached the energy available (capped there, e_r = 0).
    """
    v = check_speed(speed_m_s)
    m_r = np.asarray(reduced_mass_kg, float)
    v, m_r = np.broadcast_arrays(v, m_r)
    m = effective_mass_kg(ball.mass_kg, m_r)
    k = ball.stiffness_n_m(v)
    tc = contact_time_s(m, k)
    e_bg = ball.e_bg
    impulse = (1.0 + e_bg) * m * v
    f_max = np.pi * impulse / (2.0 * tc)
    if phi_j is None or f_hz is None or np.size(f_hz) == 0:
        e_v = np.zeros_like(v)
    else:
        spectrum = half_sine_spectrum(np.asarray(f_hz, float), f_max[..., None], tc[..., None])
        e_v = 0.5 * np.sum(np.asarray(phi_j, float) ** 2 * spectrum**2, axis=-1)
    available = 0.5 * m * v**2 * e_bg**2
    if self_consistent:
        kappa = 2.0 * e_v / (m * v**2 * (1.0 + e_bg) ** 2)
        disc = e_bg**2 * (1.0 + kappa) - kappa
        capped = disc < 0
        e_r = np.where(capped, 0.0, (-kappa + np.sqrt(np.maximum(disc, 0.0))) / (1.0 + kappa))
        e_r = np.maximum(e_r, 0.0)
        capped = capped | (e_r <= 0)
        scale = ((1.0 + e_r) / (1.0 + e_bg)) ** 2
        e_v = np.minimum(e_v * scale, available)
        impulse = (1.0 + e_r) * m * v
        f_max = np.pi * impulse / (2.0 * tc)
    else:
        capped = e_v > available
        e_v = np.minimum(e_v, available)
        e_r = np.sqrt(np.maximum(e_bg**2 - 2.0 * e_v / (m * v**2), 0.0))
    if np.any(capped):
        warnings.warn(
            f"vibration energy reached the energy available in {int(np.count_nonzero(capped))} "
            "impact(s); capped there (e_r = 0): the modal constants are implausibly large",
            RuntimeWarning, stacklevel=2)
    ratio = ball.mass_kg / m_r
    power = (e_r - ratio) / (1.0 + ratio)
    return ImpactResult(speed_m_s=v, reduced_mass_kg=m_r, effective_mass_kg=m, stiffness_n_m=k,
                        contact_time_s=tc, impulse_n_s=impulse, peak_force_n=f_max,
                        vibration_energy_j=e_v, available_energy_j=available, cor=e_r,
                        rebound_power=power, energy_capped=capped)

