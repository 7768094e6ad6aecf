"""The racket-arm system: the racket free in space with the arm's equivalent mass at the grip.

Notes
-----
Kawazoe's arm model (docs/physics.rst section 2): racket, forearm and arm are freely hinged, so
during the few milliseconds of impact the arm acts as a point mass ``M_H`` at the grip axis
``x_H``. The system then has::

    M   = M_R + M_H
    x_c = (M_R x_G + M_H x_H) / M
    I_c = I_GY + M_R (x_G - x_c)^2 + M_H (x_H - x_c)^2

The hand mass sits on the long axis, so it adds nothing to the roll inertia ``I_GX``.
Positions are metres from the butt along the long axis (x) and across the face (y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from predict.catalog import Racket


@dataclass(frozen=True)
class RacketArm:
    """Rigid-body properties of the racket with the arm mass attached (SI)."""

    mass_kg: float
    x_c_m: float
    I_c_kg_m2: float
    I_GX_kg_m2: float
    arm_mass_kg: float
    arm_x_m: float

    def __post_init__(self) -> None:
        if not (self.mass_kg > 0 and self.I_c_kg_m2 > 0 and self.I_GX_kg_m2 > 0):
            raise ValueError(f"racket-arm system needs positive mass and inertias, got {self}")

    def reduced_mass_kg(self, x_m, y_m=0.0) -> np.ndarray:
        """Reduced (effective) mass at impact points: 1/M_r = 1/M + (x-x_c)^2/I_c + y^2/I_GX.

        Parameters
        ----------
        x_m : float or array_like
            Impact points' distance from the butt along the long axis, m.
        y_m : float or array_like, optional
            Their distance across the face from the long axis, m (default 0, the centreline);
            broadcasts with ``x_m``.

        Returns
        -------
        numpy.ndarray
            The reduced mass at each point, kg, of the broadcast shape of ``x_m`` and ``y_m``.
        """
        x = np.asarray(x_m, float)
        y = np.asarray(y_m, float)
        return 1.0 / (1.0 / self.mass_kg + (x - self.x_c_m) ** 2 / self.I_c_kg_m2
                      + y**2 / self.I_GX_kg_m2)

    def rigid_accel_per_n(self, x_j_m, y_j_m, x_i_m: float, y_i_m: float = 0.0) -> np.ndarray:
        """Rigid-body acceleration at point i per newton of force at j (1/kg), eq. 1 of the paper.

        ``1/M + (x_j - x_c)(x_i - x_c)/I_c + y_j y_i / I_GX``; positive in the direction of the
        force on the racket.

        Parameters
        ----------
        x_j_m, y_j_m : float or array_like
            The force's point (the impact), m from the butt along the long axis and m across it;
            they broadcast together.
        x_i_m : float
            The response point's distance from the butt along the long axis, m.
        y_i_m : float, optional
            Its distance across the long axis, m (default 0, on the axis).

        Returns
        -------
        numpy.ndarray
            The acceleration per unit force, (m/s^2)/N = 1/kg, of the broadcast shape of ``x_j_m``
            and ``y_j_m``.
        """
        x_j = np.asarray(x_j_m, float)
        y_j = np.asarray(y_j_m, float)
        return (1.0 / self.mass_kg + (x_j - self.x_c_m) * (x_i_m - self.x_c_m) / self.I_c_kg_m2
                + y_j * y_i_m / self.I_GX_kg_m2)

    def centre_of_percussion_m(self, x_i_m: float) -> float:
        """Impact point on the axis where the rigid-body acceleration at x_i vanishes:
        ``x_j = x_c + I_c / (M (x_c - x_i))``.

        Parameters
        ----------
        x_i_m : float
            The response point on the long axis (the grip), m from the butt.

        Returns
        -------
        float
            The centre of percussion for that point, m from the butt.

        Raises
        ------
        ValueError
            ``x_i_m`` is the centre of mass (within 1e-12 m), which has no centre of percussion.
        """
        if math.isclose(x_i_m, self.x_c_m, abs_tol=1e-12):
            raise ValueError(f"x_i_m = {x_i_m!r} is the centre of mass: no centre of percussion")
        return self.x_c_m + self.I_c_kg_m2 / (self.mass_kg * (self.x_c_m - x_i_m))


def racket_arm(racket: Racket, arm_mass_kg: float = 1.0, arm_x_mm: float | None = None) -> RacketArm:
    """The racket-arm system for an arm equivalent mass ``arm_mass_kg`` at the grip axis
    (``racket.grip_axis_from_butt_mm`` unless ``arm_x_mm`` is given).

    Parameters
    ----------
    racket : Racket
        The racket's rigid-body properties.
    arm_mass_kg : float, optional
        The arm's equivalent point mass, kg, 0 to 20 (default 1; 0 is the free racket).
    arm_x_mm : float, optional
        Where the arm's mass sits, mm from the butt along the long axis; None: the racket's grip
        axis.

    Returns
    -------
    RacketArm
        Mass, centre of mass and pitch inertia of racket plus arm (SI); the roll inertia is the
        racket's.

    Raises
    ------
    ValueError
        ``arm_mass_kg`` is not finite or outside 0 to 20 kg.
    """
    if not (math.isfinite(arm_mass_kg) and 0.0 <= arm_mass_kg <= 20.0):
        raise ValueError(f"arm_mass_kg must be between 0 and 20 kg, got {arm_mass_kg!r}")
    x_h = racket.grip_axis_m if arm_x_mm is None else float(arm_x_mm) * 1e-3
    m_r, x_g = racket.mass_kg, racket.cg_m
    mass = m_r + arm_mass_kg
    x_c = (m_r * x_g + arm_mass_kg * x_h) / mass
    i_c = racket.I_GY_kg_m2 + m_r * (x_g - x_c) ** 2 + arm_mass_kg * (x_h - x_c) ** 2
    return RacketArm(mass_kg=mass, x_c_m=x_c, I_c_kg_m2=i_c, I_GX_kg_m2=racket.I_GX_kg_m2,
                     arm_mass_kg=float(arm_mass_kg), arm_x_m=x_h)
