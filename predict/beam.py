"""A stand-in modal model from a uniform free-free beam, for examples, tests and benchmarks.

Not a racket: a racket's mass sits mostly in the head and its frame tapers. It gives a
ModalModel with the right structure (G row with the driving point, points along and across
the face) and plausible magnitudes, for when no hammer test is at hand, or to ask "how would
a frame with these modes feel?" before it is built.

Notes
-----
Bending mode n: ``phi(x) = psi_n(x / L) / sqrt(M_R)``, the free-free shape
``psi = cosh bx + cos bx - s (sinh bx + sin bx)`` scaled so that its mean square over the
length is 1 (mass normalisation of a uniform beam of mass M_R), the same across the face.
Torsion mode n: ``phi(x, y) = y sqrt(2) cos(n pi x / L) / sqrt(I_GX)``, a free-free shaft's
twist, zero on the axis.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from ident.model import ModalModel
from predict.catalog import Racket

# Table 2 (frequencies) and Table 3 (damping ratios) of the paper, four modes per racket.
TABLE2_F_HZ = {"IS-10": (205.0, 400.0, 493.0, 532.0), "TSL": (200.0, 474.0, 557.0, 581.0),
               "EOS120A": (137.0, 322.0, 391.0, 605.0)}
TABLE3_ZETA = {"IS-10": (0.014, 0.012, 0.003, 0.013), "TSL": (0.011, 0.011, 0.005, 0.004),
               "EOS120A": (0.008, 0.013, 0.006, 0.002)}


def _beta(n: int) -> float:
    """n-th root (n >= 1) of cos(b) cosh(b) = 1, the free-free bending eigenvalue b = beta L."""
    guess = (n + 0.5) * np.pi
    return brentq(lambda b: np.cos(b) * np.cosh(b) - 1.0, guess - 0.3, guess + 0.3)


def _bending_shape(n: int, xi: np.ndarray) -> np.ndarray:
    b = _beta(n)
    s = (np.cosh(b) - np.cos(b)) / (np.sinh(b) - np.sin(b))
    def psi(u):
        return np.cosh(b * u) + np.cos(b * u) - s * (np.sinh(b * u) + np.sin(b * u))
    u = np.linspace(0.0, 1.0, 4001)
    rms = np.sqrt(np.trapezoid(psi(u) ** 2, u))
    return psi(xi) / rms


def beam_points(racket: Racket, *, step_mm: float = 20.0, grip_y_mm: float = 0.0) -> dict:
    """G at the grip axis, P01... along the centreline, F01... across the face and on its rim.

    Parameters
    ----------
    racket : Racket
        The racket whose grip axis, length and face ellipse place the points.
    step_mm : float, optional
        Spacing of the centreline points, mm (from 10 mm to 5 mm short of the tip, leaving out
        those within 5 mm of the grip axis).
    grip_y_mm : float, optional
        G's distance across the long axis, mm (default 0, on the axis).

    Returns
    -------
    dict
        Point id -> ``{"x_mm": float, "y_mm": float, "label": str}``, mm from the butt along
        the long axis and across it; the labels are ``"grip"``, ``"centreline"``,
        ``"face rim"`` (24 points, every 15 degrees) and ``"face"``.
    """
    points = {"G": {"x_mm": racket.grip_axis_from_butt_mm, "y_mm": grip_y_mm, "label": "grip"}}
    xs = np.arange(10.0, racket.length_mm - 5.0, step_mm)
    xs = xs[np.abs(xs - racket.grip_axis_from_butt_mm) > 5.0]
    for i, x in enumerate(xs, 1):
        points[f"P{i:02d}"] = {"x_mm": float(x), "y_mm": 0.0, "label": "centreline"}
    a, b = (v * 1e3 for v in racket.face_semi_axes_m)
    c = racket.face_centre_mm
    j = 0
    for theta in np.deg2rad(np.arange(0.0, 360.0, 15.0)):
        j += 1
        points[f"F{j:02d}"] = {"x_mm": float(c + a * np.cos(theta)),
                               "y_mm": float(b * np.sin(theta)), "label": "face rim"}
    for x in np.arange(c - 0.75 * a, c + 0.76 * a, 0.25 * a):
        half = b * np.sqrt(max(0.0, 1.0 - ((x - c) / a) ** 2))
        for y in (-0.5 * half, 0.5 * half):
            j += 1
            points[f"F{j:02d}"] = {"x_mm": float(x), "y_mm": float(y), "label": "face"}
    return points


def beam_model(racket: Racket, f_hz=None, zeta=None, kinds=None, *, grip_y_mm: float = 0.0,
               step_mm: float = 20.0) -> ModalModel:
    """A ModalModel of a uniform free-free beam with the racket's mass, length and I_GX.

    Defaults: the four modes of Tables 2 and 3 for a catalogue racket, kinds bending,
    torsion, bending, torsion.

    Parameters
    ----------
    racket : Racket
        Its mass, length, I_GX and face place and scale the shapes.
    f_hz : array_like (n_modes,), optional
        The modes' natural frequencies, Hz; None: Table 2's for the racket's id (a
        ``KeyError`` for a racket not in the catalogue).
    zeta : array_like (n_modes,), optional
        The modes' damping ratios (fractions of critical); None: Table 3's when ``f_hz`` is
        None too, else 0.01 for every mode.
    kinds : sequence of str, optional
        ``"bending"`` or ``"torsion"`` for each mode; None: alternating, starting with bending.
    grip_y_mm : float, optional
        The grip point G's distance across the long axis, mm.
    step_mm : float, optional
        Spacing of the centreline points, mm (:func:`beam_points`).

    Returns
    -------
    ident.ModalModel
        The points of :func:`beam_points`, the one response row ``G`` with modal constants
        ``A_per_kg`` (1/kg) at every point, and the modes' ``f_hz``, ``zeta`` and ``kind``.

    Raises
    ------
    ValueError
        A kind is neither ``"bending"`` nor ``"torsion"``.
    """
    if f_hz is None:
        f_hz = TABLE2_F_HZ[racket.racket_id]
        zeta = TABLE3_ZETA[racket.racket_id] if zeta is None else zeta
    f_hz = np.asarray(f_hz, float)
    zeta = np.full(len(f_hz), 0.01) if zeta is None else np.asarray(zeta, float)
    if kinds is None:
        kinds = [("bending", "torsion")[k % 2] for k in range(len(f_hz))]
    points = beam_points(racket, step_mm=step_mm, grip_y_mm=grip_y_mm)
    ids = list(points)
    x = np.array([points[p]["x_mm"] for p in ids]) * 1e-3
    y = np.array([points[p]["y_mm"] for p in ids]) * 1e-3
    length = racket.length_mm * 1e-3
    shapes = np.empty((len(ids), len(f_hz)))
    n_bend = n_tors = 0
    for k, kind in enumerate(kinds):
        if kind == "bending":
            n_bend += 1
            shapes[:, k] = _bending_shape(n_bend, x / length) / np.sqrt(racket.mass_kg)
        elif kind == "torsion":
            n_tors += 1
            shapes[:, k] = (y * np.sqrt(2.0) * np.cos(n_tors * np.pi * x / length)
                            / np.sqrt(racket.I_GX_kg_m2))
        else:
            raise ValueError(f"kinds must be 'bending' or 'torsion', got {kind!r}")
    g = ids.index("G")
    rows = [("G", p, k, float(shapes[g, k] * shapes[i, k]))
            for i, p in enumerate(ids) for k in range(len(f_hz))]
    constants = pd.DataFrame(rows, columns=["response", "point", "mode", "A_per_kg"])
    modes = pd.DataFrame({"f_hz": f_hz, "zeta": zeta, "kind": list(kinds)})
    return ModalModel(racket.racket_id, points, ["G"], modes, constants,
                      provenance={"source": "predict.beam.beam_model (uniform free-free beam "
                                            "stand-in, not a measurement)"})
