"""The ball/string contact of the virtual lab: a hysteretic power law with a rate-dependent
modulus, tuned on a clamped head.

Law (compression ``delta`` >= 0 of ball and strings at the contact, force F >= 0):

- loading, on the virgin curve:  ``F = K delta^p``
- unloading (and reloading below the largest compression ``delta_m`` reached so far):
  ``F = K delta_m^p (delta / delta_m)^q``

with ``p = 1.5`` (Hertz-like, ball on strings) and ``q = (p + 1) / e^2 - 1``, so that the
energy returned over the energy stored is ``(p + 1)/(q + 1) = e^2`` whatever the speed: the
ball/string COR on a clamped head is ``e = 0.82`` at every speed, as Kawazoe measured above
about 20 m/s. The ball's rubber and the string bed stiffen with the rate of loading; the law
takes this as a modulus ``K = K_30 (V_0 / 30 m/s)^beta`` fixed by the approach speed ``V_0``
at first contact (a constant within one impact, so the law stays conservative on each branch
and the energy balance closes). ``beta`` and ``K_30`` are solved in closed form so that the
clamped-head contact times are 3.8 ms at 20 m/s and 2.8 ms at 30 m/s.

Closed forms on a clamped head (ball mass m, approach speed V)::

    delta_m = (m (p + 1) V^2 / (2 K))^(1/(p+1))
    T_c = delta_m / V * (J(p + 1) + J(q + 1) / e),   J(s) = int_0^1 (1 - u^s)^(-1/2) du
                                                          = B(1/s, 1/2) / s

This differs on purpose from the predictor's model (a linear spring and a half-sine force):
the pulse here is asymmetric (steeper loading) and its peak is about 1.35 times the half-sine
peak of the same impulse and duration.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.optimize
import scipy.special

BALL_MASS_KG = 0.057
E_CLAMPED = 0.82
P_LOADING = 1.5
TARGETS_S = {20.0: 3.8e-3, 30.0: 2.8e-3}


def _J(s: float) -> float:
    return float(scipy.special.beta(1.0 / s, 0.5) / s)


@dataclass(frozen=True)
class ContactLaw:
    """Parameters of the hysteretic contact (SI)."""

    p: float
    q: float
    k30: float  # N / m^p at 30 m/s
    beta: float
    ball_mass_kg: float = BALL_MASS_KG

    @property
    def e(self) -> float:
        return float(np.sqrt((self.p + 1) / (self.q + 1)))

    def modulus(self, approach_speed_m_s: float) -> float:
        """K (N/m^p) for an impact starting at ``approach_speed_m_s``.

        Parameters
        ----------
        approach_speed_m_s : float
            The ball's speed relative to the strings at first contact, in m/s; its sign is
            ignored.

        Returns
        -------
        float
            The modulus ``K = K_30 (|V_0| / 30 m/s)^beta``, in N/m^p.
        """
        return self.k30 * (abs(approach_speed_m_s) / 30.0) ** self.beta

    def force(self, delta_m: float, delta_max_m: float, K: float) -> float:
        """Contact force for compression ``delta_m`` with largest compression ``delta_max_m``.

        Parameters
        ----------
        delta_m : float
            The compression of ball and strings now, in metres (0 or less: no contact).
        delta_max_m : float
            The largest compression reached so far in this impact, in metres; at or below
            ``delta_m`` the force follows the virgin (loading) curve, above it the unloading
            curve.
        K : float
            The modulus of the impact, in N/m^p (:meth:`modulus`).

        Returns
        -------
        float
            The force in newtons, >= 0.
        """
        if delta_m <= 0.0:
            return 0.0
        if delta_m >= delta_max_m:
            return K * delta_m**self.p
        return K * delta_max_m**self.p * (delta_m / delta_max_m) ** self.q

    def clamped(self, speed_m_s: float) -> dict[str, float]:
        """Contact time, largest compression, peak force and COR on a clamped (rigid) head.

        Parameters
        ----------
        speed_m_s : float
            The ball's approach speed, in m/s (> 0).

        Returns
        -------
        dict of str to float
            ``contact_time_s`` (s), ``delta_max_m`` (m), ``peak_force_n`` (N) and ``cor``
            (the ball/string COR ``e``, the same at every speed), from the closed forms of
            the module's docstring.
        """
        m = self.ball_mass_kg
        K = self.modulus(speed_m_s)
        dm = (m * (self.p + 1) * speed_m_s**2 / (2 * K)) ** (1 / (self.p + 1))
        tc = dm / speed_m_s * (_J(self.p + 1) + _J(self.q + 1) / self.e)
        return {"contact_time_s": tc, "delta_max_m": dm, "peak_force_n": K * dm**self.p,
                "cor": self.e}


@lru_cache(maxsize=1)
def tuned_contact_law() -> ContactLaw:
    """The law tuned to T_c(20 m/s) = 3.8 ms, T_c(30 m/s) = 2.8 ms, e = 0.82 (clamped head).

    Returns
    -------
    ContactLaw
        The tuned law (SI units), the same object at every call (cached).
    """
    p = P_LOADING
    q = (p + 1) / E_CLAMPED**2 - 1
    (v1, t1), (v2, t2) = sorted(TARGETS_S.items())
    # T_c ~ K^(-1/(p+1)) V^(-(p-1)/(p+1)) and K ~ V^beta: T_c ~ V^(-(beta + p - 1)/(p + 1))
    slope = np.log(t1 / t2) / np.log(v2 / v1)
    beta = slope * (p + 1) - p + 1

    def err(log_k: float) -> float:
        law = ContactLaw(p, q, float(np.exp(log_k)), beta)
        return law.clamped(v2)["contact_time_s"] - t2

    log_k = scipy.optimize.brentq(err, 0.0, 60.0, xtol=1e-12)
    return ContactLaw(p, q, float(np.exp(log_k)), float(beta))
