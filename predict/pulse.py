"""The contact force's shape: the paper's half-sine, or a Hertzian pulse with hysteresis.

Kawazoe's force is a half-sine, S_0(t) = F_max sin(pi t / T_c): the pulse of a linear spring
K_GB. A ball on strings is stiffer the more it is squashed; with a power-law contact
F = K d^p on loading (Hertz: p = 3/2) and F = F_max (d / d_max)^q on unloading, the energy
returned over the energy stored is (p + 1) / (q + 1), which is e_BG^2, so that
q = (p + 1) / e_BG^2 - 1 (2.72 for e_BG = 0.82). Against a rigid mass such a pulse has one
shape whatever the speed, mass and stiffness (the equations scale): rising slowly (d^p), its
peak at 0.48 T_c, falling faster, and its peak 2.13 J / T_c where the half-sine's is
(pi / 2) J / T_c = 1.57 J / T_c for the same impulse J and contact time.

``hertz_shape`` integrates the scaled equations once (``scipy.integrate.solve_ivp``) and
tabulates the unit pulse f(tau) on 0 <= tau <= 1 (integral 1) and its Fourier transform
G(u) = int f(tau) e^{-i u tau} dtau; a stroke's force is then (J / T_c) f(t / T_c) and its
transform J G(w T_c). The contact time and the impulse stay the predictor's
(``predict.impact``: T_c from K_GB and the reduced mass, J = (1 + e_BG) m V).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.integrate

#: Hertz's exponent of the loading contact law
HERTZ_P = 1.5
PULSES = ("half-sine", "hertz")
#: the transform's table: u = w T_c from 0 to this, in this many steps
_U_MAX = 400.0
_N_U = 8001
_N_TAU = 1001


@dataclass(frozen=True, eq=False)
class UnitPulse:
    """A unit pulse on 0 <= tau <= 1 and its transform tabulated in u = w T_c."""

    tau: np.ndarray
    f: np.ndarray
    u: np.ndarray
    g: np.ndarray

    def force(self, t_s, impulse_n_s, contact_time_s) -> np.ndarray:
        """(J / T_c) f(t / T_c), 0 outside the contact; shapes broadcast.

        Parameters
        ----------
        t_s : float or array_like
            Times from the start of the contact, s.
        impulse_n_s : float or array_like
            The impulse J, N s.
        contact_time_s : float or array_like
            The contact time T_c, s.

        Returns
        -------
        numpy.ndarray
            The force, N, of the broadcast shape of the three arguments.
        """
        tc = np.asarray(contact_time_s, float)
        tau = np.asarray(t_s, float) / tc
        inside = (tau >= 0) & (tau <= 1)
        return np.where(inside, np.asarray(impulse_n_s, float) / tc
                        * np.interp(np.clip(tau, 0, 1), self.tau, self.f), 0.0)

    def transform(self, freq_hz, impulse_n_s, contact_time_s) -> np.ndarray:
        """J G(w T_c) (N s, complex, e^{-i w t}); shapes broadcast. Beyond the table's
        u = w T_c the pulse's content is negligible and is set to 0.

        Parameters
        ----------
        freq_hz : float or array_like
            Frequencies f, Hz (w = 2 pi f).
        impulse_n_s : float or array_like
            The impulse J, N s.
        contact_time_s : float or array_like
            The contact time T_c, s.

        Returns
        -------
        numpy.ndarray of complex
            The force's Fourier transform, N s (J at f = 0), of the broadcast shape of the three
            arguments.
        """
        u = 2 * np.pi * np.asarray(freq_hz, float) * np.asarray(contact_time_s, float)
        inside = u <= self.u[-1]
        uu = np.clip(u, 0, self.u[-1])
        g = np.interp(uu, self.u, self.g.real) + 1j * np.interp(uu, self.u, self.g.imag)
        return np.asarray(impulse_n_s, float) * np.where(inside, g, 0.0)


@lru_cache(maxsize=4)
def hertz_shape(e_bg: float, p: float = HERTZ_P) -> UnitPulse:
    """The unit Hertzian pulse with hysteresis for the ball/string COR ``e_bg`` (module
    notes).

    Parameters
    ----------
    e_bg : float
        The ball/string coefficient of restitution, which sets the unloading exponent
        ``q = (p + 1) / e_bg^2 - 1``.
    p : float, optional
        The loading exponent of F = K d^p (default :data:`HERTZ_P`, Hertz's 3/2).

    Returns
    -------
    UnitPulse
        The shape f(tau) on 1001 points of 0 <= tau <= 1 (integral 1) and its transform G(u) on
        u = w T_c from 0 to 400; cached for the last four arguments.
    """
    q = (p + 1.0) / e_bg**2 - 1.0

    def load(t, y):
        return [y[1], -max(y[0], 0.0) ** p]

    def turn(t, y):
        return y[1]
    turn.terminal, turn.direction = True, -1
    first = scipy.integrate.solve_ivp(load, (0.0, 20.0), [0.0, 1.0], events=turn, rtol=1e-10,
                                      atol=1e-12, dense_output=True)
    t_max = float(first.t_events[0][0])
    d_max = float(first.y_events[0][0][0])
    f_max = d_max**p

    def unload(t, y):
        return [y[1], -f_max * (max(y[0], 0.0) / d_max) ** q]

    def part(t, y):
        return y[0]
    part.terminal, part.direction = True, -1
    second = scipy.integrate.solve_ivp(unload, (t_max, t_max + 20.0), [d_max, 0.0],
                                       events=part, rtol=1e-10, atol=1e-12, dense_output=True)
    t_end = float(second.t_events[0][0])
    tau = np.linspace(0.0, 1.0, _N_TAU)
    t = tau * t_end
    d = np.where(t <= t_max, first.sol(np.minimum(t, t_max))[0],
                 second.sol(np.clip(t, t_max, t_end))[0])
    d = np.maximum(d, 0.0)
    force = np.where(t <= t_max, d**p, f_max * (d / d_max) ** q)
    force = force / np.trapezoid(force, tau)
    u = np.linspace(0.0, _U_MAX, _N_U)
    # the transform by the trapezoid rule over the fine tau grid, in blocks of u
    g = np.empty(u.size, complex)
    w = np.full(tau.size, tau[1] - tau[0])
    w[[0, -1]] *= 0.5
    for i in range(0, u.size, 2000):
        g[i:i + 2000] = np.exp(-1j * np.outer(u[i:i + 2000], tau)) @ (force * w)
    return UnitPulse(tau=tau, f=force, u=u, g=g)
