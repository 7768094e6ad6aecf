"""A one-dimensional finite-element model of a racket: out-of-plane bending, torsion, string bed.

The racket is a free-free beam along ``x`` (butt at 0, tip at L) meshed with 2-node elements.
Each node carries three degrees of freedom: the out-of-plane deflection ``w`` (along ``z``), its
slope ``theta = dw/dx`` and the roll angle ``phi`` about ``x``. One more degree of freedom ``s``
is the string bed's fundamental membrane deflection relative to the frame (its value at the
face centre). Bending uses Euler-Bernoulli Hermite elements (rotary inertia neglected: the
frame's sections are thin compared with the element length), torsion St Venant linear
elements. Mass and stiffness vary along handle, throat and head:

- the handle (0 .. 190 mm) is a tube with the grip wrap and butt cap;
- the throat (190 mm .. the bridge) is two arms whose offset across the face grows towards the
  head, so they carry polar inertia;
- the head is an elliptical hoop sampled along its arc length, so its mass and its polar
  inertia (mass times the squared distance ``y`` from the axis) are where the frame is; a
  bumper/tip mass sits on the axis at the tip;
- the string bed (16 g, uniform over the inner ellipse whose area is the catalogue face area)
  moves with the frame (``w + y phi``) plus ``psi(x, y) s``, with ``psi = J0(2.405 rho)`` the
  membrane's fundamental shape (``rho`` the elliptical radius, 1 on the frame). Its membrane
  stiffness is a spring ``k_sb`` on ``s``; the mass coupling between ``s`` and the frame comes
  out of the kinetic energy of the strings.

Displacement of a point (x, y) of the racket, normal to the face (+z):
``u(x, y) = w(x) + y phi(x) + psi(x, y) s`` (``psi = 0`` on the frame and the handle).

Tuning (see :func:`build_racket_model`): the four mass parameters (handle, throat and hoop line
densities and the tip mass) solve a linear system so that mass, centre of gravity, I_GY and
I_GX equal Table 1 (to rounding); the stiffnesses are fitted so that the FE modes land on
Table 2: the torsion stiffness scales T1 exactly; the bending stiffness (overall scale and
head-to-handle ratio) and the string-bed stiffness are fitted by least squares
(``scipy.optimize.least_squares``, B1 weighted most). Which Table-2 mode is which is argued
in :data:`TABLE2_MODE_MAP`.

What the beam cannot do by itself: the strings' mass couples the 2nd bending and the
string-bed modes, which then repel each other; the table's pairs (493/532 Hz for IS-10,
557/581 Hz for TSL) are closer than the coupled beam allows, and EOS120A's 2nd bending ratio
is a little out of reach. So the FE gives B1 within 1 % and T1 exactly, and the others within
3 to 11 %. The modal model (:func:`modal_basis`) then sets the four tabulated frequencies
exactly and keeps the FE mode shapes: M stays the FE mass matrix and the stiffness becomes
K' = M Phi diag(w'^2) Phi^T M, still symmetric, positive and M-orthogonal in the same shapes,
that is a physically consistent structure whose mode shapes (what a roving-hammer test
measures) are those of the beam. The FE frequency of each mode is kept as ``fe_f_hz`` in the
truth.

A racket that is not in the catalogue (a file's, :func:`lab.catalogue.racket_from_toml`) is
tuned the same way to its own [modes]: :func:`mode_map_of` takes the kinds the file gives (or
Table 2's), a frame given one bending mode keeps the head-to-handle stiffness ratio at
:data:`DEFAULT_EI_HEAD_RATIO`, and one given no string-bed mode has its string bed fixed
(:func:`extra_string_bed_hz`). Every function that takes a racket takes a catalogue id or such
a racket.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import NamedTuple

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.special
from threadpoolctl import threadpool_limits

from lab.catalogue import CatalogueRacket
from lab.catalogue import get as get_racket

#: Which FE mode each row of Table 2 is. A family ("BS": bending and string bed, which couple
#: through the strings' mass; "T": torsion, which couples with neither) and the index of the
#: mode within that family, in order of frequency.
#:
#: The argument. Row 1 is the first out-of-plane bending mode (two nodes) for all three. Row 2
#: is the first torsion mode (the head twisting about the axis): the ratios row2/row1 = 1.95
#: (IS-10), 2.37 (TSL), 2.35 (EOS120A) are too low for a 2nd bending mode of a racket-like
#: free-free beam (2.4 to 3.0; 2.76 if uniform) and graphite frames show torsion between 300
#: and 480 Hz. Row 3 is then the 2nd bending mode (ratios 2.40, 2.79, 2.85, inside the beam
#: range). Row 4: for IS-10 and TSL (532 and 581 Hz, only 8 % and 4 % above row 3) it is the
#: string-bed ("drum") mode, strings moving against the frame, which racket tests find between
#: 500 and 600 Hz (docs/physics.rst); the strings' mass couples it to the 2nd bending mode, so
#: rows 3 and 4 are the two modes of that coupled pair (the truth's ``kind`` says which one carries
#: more string energy). For EOS120A, 605/322 = 1.88 is just the ratio of the second to the
#: first torsion mode of this frame (1.88 to 1.90 whatever the torsion stiffness profile), so
#: row 4 is the 2nd torsion mode; its string bed, strung at 79 lb against 55 lb, sits higher,
#: at sqrt(79/55) times the 55-lb string-bed modes, about 690 Hz (:data:`EXTRA_STRING_BED_HZ`).
TABLE2_MODE_MAP: dict[str, tuple[tuple[str, int], ...]] = {
    "IS-10": (("BS", 0), ("T", 0), ("BS", 1), ("BS", 2)),
    "TSL": (("BS", 0), ("T", 0), ("BS", 1), ("BS", 2)),
    "EOS120A": (("BS", 0), ("T", 0), ("BS", 1), ("T", 1)),
}
#: String-bed frequency targets for rackets whose string-bed mode is not in Table 2.
EXTRA_STRING_BED_HZ = {"EOS120A": 690.0}
#: The string bed of a racket of a file whose [modes] do not hold it: the uncoupled membrane
#: at the catalogue's 55-lb string beds' frequency (EOS120A's 690 Hz at 79 lb is this times
#: sqrt(79/55)), scaled by sqrt(tension / 55 lb) (55 lb when the file gives no tension).
STRING_BED_HZ_AT_55_LB = 575.0
#: The head-to-handle bending stiffness ratio of a frame tuned to one bending mode only (the
#: fit's starting point, :func:`build_racket_model`).
DEFAULT_EI_HEAD_RATIO = 3.0

KIND_NAMES = {"B": "bending", "T": "torsion", "S": "string_bed"}

# Geometry and fixed material choices (assumptions of the model, stated once).
HANDLE_END_M = 0.190  # end of the handle (grip plus butt cap)
FRAME_DEPTH_M = 0.012  # hoop section width in the face plane
HANDLE_R2_M2 = 1.2e-4  # squared radius of gyration of the handle section about x
STRING_MASS_KG = 0.016  # a set of strings
ELEMENT_M = 0.010  # target element length
HEAD_GJ_RATIO = 3.0  # the closed hoop is torsionally stiffer than the open throat
PSI_ZERO = 2.404825557695773  # first zero of J0: psi = J0(PSI_ZERO * rho)

#: Free-free damping ratios given to the modes that Table 3 does not list (graphite frames: 0.2
#: to 2 %, docs/physics.rst). Out-of-band modes keep them so an identification meets realistic
#: poles.
OUT_OF_BAND_ZETA = {"bending": 0.006, "torsion": 0.008, "string_bed": 0.004}


@dataclass(frozen=True)
class Geometry:
    """Plan-form geometry of a racket (metres)."""

    length_m: float
    face_centre_m: float
    face_a_m: float  # inner-ellipse semi-axis along x
    face_b_m: float  # inner-ellipse semi-axis along y

    @property
    def bridge_m(self) -> float:
        """x of the hoop's lowest point (where the throat arms join), outer edge of the frame."""
        return self.face_centre_m - self.face_a_m - FRAME_DEPTH_M

    def inner_half_width_m(self, x_m: np.ndarray) -> np.ndarray:
        """Half-width of the string bed at ``x_m`` (0 outside the face).

        Parameters
        ----------
        x_m : array_like
            Positions along the racket's axis, in metres from the butt.

        Returns
        -------
        ndarray
            The inner ellipse's half-width in metres, of the shape of ``x_m``.
        """
        u = (np.asarray(x_m, float) - self.face_centre_m) / self.face_a_m
        return self.face_b_m * np.sqrt(np.clip(1.0 - u * u, 0.0, None))

    def psi(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """String-bed membrane shape: J0(2.405 rho) inside the inner ellipse, 0 on and outside.

        Parameters
        ----------
        x_m, y_m : array_like
            Points of the face plane, in metres: ``x_m`` from the butt along the axis,
            ``y_m`` across it from the axis; broadcast against each other.

        Returns
        -------
        ndarray
            The shape (dimensionless, 1 at the face centre), of the broadcast shape.
        """
        rho = np.hypot((np.asarray(x_m, float) - self.face_centre_m) / self.face_a_m,
                       np.asarray(y_m, float) / self.face_b_m)
        return np.where(rho < 1.0, scipy.special.j0(PSI_ZERO * np.minimum(rho, 1.0)), 0.0)

    def on_face(self, x_m: float, y_m: float) -> bool:
        """True when (x, y) lies on the string bed.

        Parameters
        ----------
        x_m, y_m : float
            The point, in metres: from the butt along the axis and across it.

        Returns
        -------
        bool
            True strictly inside the inner ellipse (where :meth:`psi` > 0).
        """
        return bool(self.psi(x_m, y_m) > 0.0)

    def frame_half_width_m(self, x_m: float) -> float:
        """Half-width of the frame's centre line (hoop) at ``x_m``, for sensors on the frame.

        Parameters
        ----------
        x_m : float
            Position along the axis, in metres from the butt.

        Returns
        -------
        float
            The hoop centre line's distance from the axis, in metres (0 where the hoop does
            not reach ``x_m``).
        """
        a = self.face_a_m + FRAME_DEPTH_M / 2
        b = self.face_b_m + FRAME_DEPTH_M / 2
        u = (x_m - self.face_centre_m) / a
        return float(b * np.sqrt(max(1.0 - u * u, 0.0)))


def geometry_of(racket: CatalogueRacket) -> Geometry:
    """Face ellipse from the face centre, the length and the tabulated face area.

    The inner ellipse runs along the axis from the face centre to the frame at the tip
    (semi-axis ``face_a_m``); its other semi-axis ``face_b_m`` gives it the face area.

    Parameters
    ----------
    racket : CatalogueRacket
        The racket (SI units).

    Returns
    -------
    Geometry
        Its plan form, in metres.

    Raises
    ------
    ValueError
        (naming the racket's file, if it has one) when the face leaves no throat: the
        bridge, where the hoop meets the throat, must lie beyond the handle (HANDLE_END_M).
    """
    a = racket.length_m - FRAME_DEPTH_M - racket.face_centre_from_butt_m
    where = f"{racket.source}: " if racket.source else ""
    if a > 0:
        b = racket.face_area_m2 / (np.pi * a)
        geom = Geometry(racket.length_m, racket.face_centre_from_butt_m, a, b)
        if geom.bridge_m > HANDLE_END_M + 2 * ELEMENT_M:
            return geom
    raise ValueError(
        f"{where}racket {racket.racket_id}: the face (centre "
        f"{racket.face_centre_from_butt_m * 1e3:.1f} mm from the butt, running to the frame at "
        f"the tip of a {racket.length_m * 1e3:.0f} mm racket) leaves no throat between it and "
        f"the handle (which ends at {HANDLE_END_M * 1e3:.0f} mm); rule: the bridge lies beyond "
        "the handle")


def racket_of(racket: str | CatalogueRacket) -> CatalogueRacket:
    """The catalogue's racket of an id, or the racket given (a racket of a file).

    Parameters
    ----------
    racket : str or CatalogueRacket
        A catalogue id (``IS-10``, ``TSL``, ``EOS120A``) or a racket.

    Returns
    -------
    CatalogueRacket
        The catalogue's entry for an id; ``racket`` itself otherwise.

    Raises
    ------
    ValueError
        For an id that is not in the catalogue (:func:`lab.catalogue.get`).
    """
    return racket if isinstance(racket, CatalogueRacket) else get_racket(racket)


def mode_map_of(racket: CatalogueRacket) -> tuple[tuple[str, int], ...]:
    """Which FE mode each of the racket's tabulated modes is, as :data:`TABLE2_MODE_MAP`.

    The catalogue's from the table; a racket of a file from its ``mode_kinds``: "torsion" in
    family "T", "bending" and "string_bed" in family "BS" (they couple through the strings'
    mass), each numbered in order of frequency within its family.

    Parameters
    ----------
    racket : CatalogueRacket
        A catalogue racket or a racket of a file.

    Returns
    -------
    tuple of (str, int)
        One ``(family, index)`` pair for each of the racket's modes, in the order of its
        ``f_hz``: the family ``"BS"`` or ``"T"`` and the index of the FE mode in that family
        (0 for the lowest).
    """
    if racket.mode_kinds is None:
        return TABLE2_MODE_MAP[racket.racket_id]
    families = ["T" if kind == "torsion" else "BS" for kind in racket.mode_kinds]
    order = np.argsort(racket.f_hz, kind="stable")
    index = {}
    count = {"T": 0, "BS": 0}
    for row in order:
        index[row] = count[families[row]]
        count[families[row]] += 1
    return tuple((families[row], index[row]) for row in range(len(families)))


def extra_string_bed_hz(racket: CatalogueRacket) -> float | None:
    """The string bed's fixed frequency when the racket's tabulated modes do not hold it.

    From :data:`EXTRA_STRING_BED_HZ` for a catalogue racket, from
    :data:`STRING_BED_HZ_AT_55_LB` for a racket of a file.

    Parameters
    ----------
    racket : CatalogueRacket
        A catalogue racket or a racket of a file.

    Returns
    -------
    float or None
        The uncoupled string-bed frequency in Hz; None when the tabulated modes hold the
        string-bed mode (then it is fitted), and for a catalogue racket that is not in
        :data:`EXTRA_STRING_BED_HZ`.
    """
    if racket.mode_kinds is None:
        return EXTRA_STRING_BED_HZ.get(racket.racket_id)
    if "string_bed" in racket.mode_kinds:
        return None
    tension = racket.string_tension_lb if racket.string_tension_lb is not None else 55.0
    return STRING_BED_HZ_AT_55_LB * float(np.sqrt(tension / 55.0))


# --------------------------------------------------------------------------- element matrices
def _hermite(xi: np.ndarray, le: float) -> np.ndarray:
    """Hermite cubic shape functions (w1, theta1, w2, theta2) at xi in [0, 1]; shape (n, 4)."""
    xi = np.asarray(xi, float)
    return np.stack([1 - 3 * xi**2 + 2 * xi**3, le * (xi - 2 * xi**2 + xi**3),
                     3 * xi**2 - 2 * xi**3, le * (-xi**2 + xi**3)], axis=-1)


def _beam_k(ei: float, le: float) -> np.ndarray:
    return ei / le**3 * np.array([[12, 6 * le, -12, 6 * le],
                                  [6 * le, 4 * le**2, -6 * le, 2 * le**2],
                                  [-12, -6 * le, 12, -6 * le],
                                  [6 * le, 2 * le**2, -6 * le, 4 * le**2]])


def _beam_m(mu: float, le: float) -> np.ndarray:
    return mu * le / 420 * np.array([[156, 22 * le, 54, -13 * le],
                                     [22 * le, 4 * le**2, 13 * le, -3 * le**2],
                                     [54, 13 * le, 156, -22 * le],
                                     [-13 * le, -3 * le**2, -22 * le, 4 * le**2]])


# --------------------------------------------------------------------------- mesh and masses
@dataclass(frozen=True)
class Mesh:
    """Node positions and the degree-of-freedom numbering.

    DOF order: node n has w at 3n, theta at 3n+1, phi at 3n+2; the string bed ``s`` is last.
    """

    x_nodes_m: np.ndarray

    @property
    def n_nodes(self) -> int:
        return len(self.x_nodes_m)

    @property
    def n_dof(self) -> int:
        return 3 * self.n_nodes + 1

    @property
    def s_dof(self) -> int:
        return 3 * self.n_nodes

    def element_of(self, x_m: float) -> int:
        """The element that holds ``x_m``.

        Parameters
        ----------
        x_m : float
            Position along the axis, in metres from the butt.

        Returns
        -------
        int
            The index e of the element from node e to node e + 1 (``x_nodes_m[e] <= x_m <
            x_nodes_m[e + 1]``), clamped to the first and the last element outside the mesh
            (the tip itself is in the last).
        """
        e = int(np.searchsorted(self.x_nodes_m, x_m, side="right") - 1)
        return min(max(e, 0), self.n_nodes - 2)


def make_mesh(geom: Geometry) -> Mesh:
    """Nodes about ``ELEMENT_M`` apart, with nodes at the handle end and the bridge.

    Parameters
    ----------
    geom : Geometry
        The racket's plan form.

    Returns
    -------
    Mesh
        Nodes from the butt (0) to the tip (``geom.length_m``), evenly spaced within the
        handle, the throat and the head.
    """
    breaks = [0.0, HANDLE_END_M, geom.bridge_m, geom.length_m]
    xs = [0.0]
    for lo, hi in zip(breaks[:-1], breaks[1:]):
        n = max(1, int(round((hi - lo) / ELEMENT_M)))
        xs.extend(np.linspace(lo, hi, n + 1)[1:])
    return Mesh(np.asarray(xs))


def _hoop_samples(geom: Geometry, n: int = 20000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points evenly spaced in arc length along the hoop's centre line: x, y, weight (sum 1)."""
    a = geom.face_a_m + FRAME_DEPTH_M / 2
    b = geom.face_b_m + FRAME_DEPTH_M / 2
    t = np.linspace(0.0, 2 * np.pi, 8 * n, endpoint=False)
    ds = np.hypot(a * np.sin(t), b * np.cos(t))
    s = np.concatenate([[0.0], np.cumsum(ds)])[:-1]
    s_even = np.linspace(0.0, s[-1] + ds[-1], n, endpoint=False)
    t_even = np.interp(s_even, s, t)
    x = geom.face_centre_m + a * np.cos(t_even)
    y = b * np.sin(t_even)
    return x, y, np.full(n, 1.0 / n)


@dataclass(frozen=True)
class MassBasis:
    """Per-element line mass (kg/m) and polar inertia (kg m^2/m) of each mass parameter."""

    mu: np.ndarray  # (n_el, 3): handle, throat, hoop per unit parameter
    j: np.ndarray  # (n_el, 3)
    mu_strings: np.ndarray  # (n_el,) string bed's frame-following part
    j_strings: np.ndarray


def _mass_basis(geom: Geometry, mesh: Mesh) -> MassBasis:
    xn = mesh.x_nodes_m
    n_el = len(xn) - 1
    le = np.diff(xn)
    mu = np.zeros((n_el, 3))
    j = np.zeros((n_el, 3))
    # Fine sampling inside each element gives element-average densities.
    xi = (np.arange(40) + 0.5) / 40
    for e in range(n_el):
        xs = xn[e] + xi * le[e]
        handle = xs < HANDLE_END_M
        throat = (xs >= HANDLE_END_M) & (xs < geom.bridge_m)
        mu[e, 0] = handle.mean()
        j[e, 0] = handle.mean() * HANDLE_R2_M2
        # throat arms: offset across the face grows from 12 mm to 45 mm at the bridge
        frac = np.clip((xs - HANDLE_END_M) / (geom.bridge_m - HANDLE_END_M), 0, 1)
        y_arm = 0.012 + 0.033 * frac
        mu[e, 1] = throat.mean()
        j[e, 1] = np.mean(throat * y_arm**2)
    # hoop: unit total mass distributed by arc length (parameter = hoop mass in kg)
    hx, hy, hw = _hoop_samples(geom)
    idx = np.clip(np.searchsorted(xn, hx, side="right") - 1, 0, n_el - 1)
    mu[:, 2] = np.bincount(idx, weights=hw, minlength=n_el) / le
    j[:, 2] = np.bincount(idx, weights=hw * hy**2, minlength=n_el) / le
    # strings: uniform areal density over the inner ellipse
    rho_s = STRING_MASS_KG / (np.pi * geom.face_a_m * geom.face_b_m)
    mu_s = np.zeros(n_el)
    j_s = np.zeros(n_el)
    for e in range(n_el):
        xs = xn[e] + xi * le[e]
        hw_in = geom.inner_half_width_m(xs)
        mu_s[e] = rho_s * np.mean(2 * hw_in)
        j_s[e] = rho_s * np.mean((2 * hw_in) ** 3 / 12)
    return MassBasis(mu, j, mu_s, j_s)


# --------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class BeamParameters:
    """Mass and stiffness parameters of the beam (SI)."""

    mu_handle_kg_m: float
    mu_throat_kg_m: float
    hoop_mass_kg: float
    tip_mass_kg: float
    ei_handle_n_m2: float
    ei_head_ratio: float  # head EI / handle EI (the throat tapers between them)
    gj_handle_n_m2: float
    k_string_bed_n_m: float


def _gj_profile(x_m: np.ndarray, geom: Geometry, gj0: float) -> np.ndarray:
    return np.where(x_m < geom.bridge_m, gj0, gj0 * HEAD_GJ_RATIO)


@dataclass(frozen=True)
class AssembledModel:
    """Free-free K and M of the racket (n_dof x n_dof) with what made them."""

    racket: CatalogueRacket
    geom: Geometry
    mesh: Mesh
    params: BeamParameters
    K: np.ndarray
    M: np.ndarray

    def interpolation(self, x_m: float, y_m: float) -> np.ndarray:
        """Row vector N with u(x, y) = N @ q (normal displacement, +z).

        Parameters
        ----------
        x_m, y_m : float
            The point, in metres: from the butt along the axis and across it from the axis.
            Beyond the butt or the tip, the end element's value at its end is used.

        Returns
        -------
        ndarray, shape (n_dof,)
            The interpolation row: Hermite bending terms, linear roll terms times ``y_m``
            and the string bed's ``psi(x, y)``; u in metres for q in metres and radians.
        """
        mesh = self.mesh
        e = mesh.element_of(x_m)
        x0, x1 = mesh.x_nodes_m[e], mesh.x_nodes_m[e + 1]
        le = x1 - x0
        xi = np.clip((x_m - x0) / le, 0.0, 1.0)
        n = np.zeros(mesh.n_dof)
        h = _hermite(np.array([xi]), le)[0]
        n[[3 * e, 3 * e + 1, 3 * e + 3, 3 * e + 4]] = h
        n[3 * e + 2] = y_m * (1 - xi)
        n[3 * e + 5] = y_m * xi
        n[mesh.s_dof] = float(self.geom.psi(x_m, y_m))
        return n

    def frame_interpolation(self, x_m: float, y_m: float) -> np.ndarray:
        """As :meth:`interpolation` without the string-bed term: the frame's motion at (x, y).

        Parameters
        ----------
        x_m, y_m : float
            The point, in metres (as :meth:`interpolation`).

        Returns
        -------
        ndarray, shape (n_dof,)
            The interpolation row with 0 for the string-bed DOF.
        """
        n = self.interpolation(x_m, y_m)
        n[self.mesh.s_dof] = 0.0
        return n

    def rigid_vectors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """DOF vectors of unit translation (+z), unit pitch about the butt and unit roll.

        Returns
        -------
        translation, pitch, roll : ndarray, shape (n_dof,)
            The DOF values of the rigid motions: 1 m along z; 1 rad of pitch about the butt
            (w = x, theta = 1); 1 rad of roll about the axis.
        """
        n = self.mesh.n_nodes
        tr = np.zeros(self.mesh.n_dof)
        pitch = np.zeros(self.mesh.n_dof)
        roll = np.zeros(self.mesh.n_dof)
        tr[0:3 * n:3] = 1.0
        pitch[0:3 * n:3] = self.mesh.x_nodes_m
        pitch[1:3 * n:3] = 1.0
        roll[2:3 * n:3] = 1.0
        return tr, pitch, roll

    def rigid_body(self) -> dict[str, float]:
        """Mass, CG from the butt, I_GY, I_GX and I_GR (70 mm) of the assembled mass matrix.

        Returns
        -------
        dict of str to float
            ``mass_kg`` (kg), ``cg_from_butt_m`` (m), ``I_GY_kg_m2``, ``I_GX_kg_m2`` and
            ``I_GR_kg_m2`` (kg m^2).
        """
        tr, pitch, roll = self.rigid_vectors()
        m = tr @ self.M @ tr
        s1 = tr @ self.M @ pitch
        s2 = pitch @ self.M @ pitch
        xg = s1 / m
        i_gy = s2 - m * xg**2
        return {"mass_kg": m, "cg_from_butt_m": xg, "I_GY_kg_m2": i_gy,
                "I_GX_kg_m2": roll @ self.M @ roll,
                "I_GR_kg_m2": i_gy + m * (xg - 0.070) ** 2}


def _coupling_row(geom: Geometry, mesh: Mesh) -> np.ndarray:
    """Mass coupling of the string bed with the frame's w/theta DOFs.

    From the strings' kinetic energy rho_s int (w + y phi + psi s)^2 dA: the cross term is
    rho_s int w(x) c(x) dx with c(x) = int psi dy (psi is even in y, so phi does not couple).
    """
    xn = mesh.x_nodes_m
    rho_s = STRING_MASS_KG / (np.pi * geom.face_a_m * geom.face_b_m)
    gx, gw = np.polynomial.legendre.leggauss(8)
    gx = 0.5 * (gx + 1)
    gw = 0.5 * gw
    yq, yw = np.polynomial.legendre.leggauss(40)
    row = np.zeros(mesh.n_dof)
    for e in range(len(xn) - 1):
        le = xn[e + 1] - xn[e]
        xs = xn[e] + gx * le
        hw = geom.inner_half_width_m(xs)
        if not np.any(hw > 0):
            continue
        psi = geom.psi(xs[:, None], hw[:, None] * yq[None, :])
        c = rho_s * hw * (psi @ yw)
        row[[3 * e, 3 * e + 1, 3 * e + 3, 3 * e + 4]] += _hermite(gx, le).T @ (gw * le * c)
    return row


class _StiffnessBases(NamedTuple):
    """The four basis matrices of the stiffness (:func:`_stiffness_bases`)."""

    bending: np.ndarray        # K_a: unit EI along the frame
    bending_taper: np.ndarray  # K_b: EI rising through the throat (frac)
    torsion: np.ndarray        # K_t: the GJ profile
    string_bed: np.ndarray     # K_s: the string bed's spring


def _stiffness_bases(geom: Geometry, mesh: Mesh) -> _StiffnessBases:
    """K = ei0 K_a + ei0 (ratio - 1) K_b + gj0 K_t + k_sb K_s: the four basis matrices.

    The EI profile is ei0 (1 + (ratio - 1) frac(x)) with frac 0 on the handle, rising linearly
    through the throat to 1 on the head; GJ is gj0 up to the bridge and HEAD_GJ_RATIO gj0 on it.
    """
    xn = mesh.x_nodes_m
    nd = mesh.n_dof
    Ka, Kb, Kt, Ks = (np.zeros((nd, nd)) for _ in range(4))
    xm = 0.5 * (xn[:-1] + xn[1:])
    frac = np.clip((xm - HANDLE_END_M) / (geom.bridge_m - HANDLE_END_M), 0, 1)
    gj = _gj_profile(xm, geom, 1.0)
    for e in range(len(xn) - 1):
        le = xn[e + 1] - xn[e]
        bd = [3 * e, 3 * e + 1, 3 * e + 3, 3 * e + 4]
        ke = _beam_k(1.0, le)
        Ka[np.ix_(bd, bd)] += ke
        Kb[np.ix_(bd, bd)] += frac[e] * ke
        td = [3 * e + 2, 3 * e + 5]
        Kt[np.ix_(td, td)] += gj[e] / le * np.array([[1, -1], [-1, 1]])
    Ks[mesh.s_dof, mesh.s_dof] = 1.0
    return _StiffnessBases(Ka, Kb, Kt, Ks)


def _assemble_mass(geom: Geometry, mesh: Mesh, basis: MassBasis, mu_handle: float,
                   mu_throat: float, hoop: float, tip: float,
                   coupling: np.ndarray) -> np.ndarray:
    xn = mesh.x_nodes_m
    nd = mesh.n_dof
    M = np.zeros((nd, nd))
    mu_e = basis.mu @ np.array([mu_handle, mu_throat, hoop]) + basis.mu_strings
    j_e = basis.j @ np.array([mu_handle, mu_throat, hoop]) + basis.j_strings
    for e in range(len(xn) - 1):
        le = xn[e + 1] - xn[e]
        bd = [3 * e, 3 * e + 1, 3 * e + 3, 3 * e + 4]
        M[np.ix_(bd, bd)] += _beam_m(mu_e[e], le)
        td = [3 * e + 2, 3 * e + 5]
        M[np.ix_(td, td)] += j_e[e] * le / 6 * np.array([[2, 1], [1, 2]])
    s = mesh.s_dof
    M[s, :s] = coupling[:s]
    M[:s, s] = coupling[:s]
    # self term: rho_s int psi^2 dA = m_strings J1(2.405)^2 (J0 mode over the ellipse)
    M[s, s] = STRING_MASS_KG * scipy.special.j1(PSI_ZERO) ** 2
    # tip mass (bumper guard) on the axis at the last node
    M[3 * (mesh.n_nodes - 1), 3 * (mesh.n_nodes - 1)] += tip
    return M


def _stiffness(bases: _StiffnessBases, p: BeamParameters) -> np.ndarray:
    Ka, Kb, Kt, Ks = bases
    return (p.ei_handle_n_m2 * (Ka + (p.ei_head_ratio - 1.0) * Kb)
            + p.gj_handle_n_m2 * Kt + p.k_string_bed_n_m * Ks)


def solve_masses(racket: CatalogueRacket, geom: Geometry, mesh: Mesh,
                 basis: MassBasis) -> tuple[float, float, float, float]:
    """Handle/throat line masses, hoop mass and tip mass that reproduce M, CG, I_GY, I_GX.

    The four rigid-body properties are linear in the four parameters (the consistent Hermite
    mass matrix integrates 1, x, x^2 exactly for piecewise-constant densities), so this is one
    4 x 4 linear solve. ValueError if a parameter comes out negative.

    Parameters
    ----------
    racket : CatalogueRacket
        The racket whose mass (kg), CG (m from the butt), I_GY and I_GX (kg m^2) are met.
    geom : Geometry
        Its plan form.
    mesh : Mesh
        The mesh of ``geom``.
    basis : MassBasis
        The line masses and polar inertias of each mass parameter on ``mesh``, with the
        strings'.

    Returns
    -------
    tuple of float
        ``(mu_handle_kg_m, mu_throat_kg_m, hoop_mass_kg, tip_mass_kg)``: the handle's and
        the throat's line masses in kg/m, the hoop's and the tip's masses in kg.

    Raises
    ------
    ValueError
        Naming the racket (and its file, if it has one) when a parameter comes out zero or
        negative.
    """
    xn = mesh.x_nodes_m
    x0, x1 = xn[:-1], xn[1:]
    m0 = x1 - x0
    m1 = (x1**2 - x0**2) / 2
    m2 = (x1**3 - x0**3) / 3
    le = m0
    L = xn[-1]
    # columns: the 3 distributed parameters and the tip mass
    A = np.zeros((4, 4))
    A[0, :3] = m0 @ basis.mu
    A[1, :3] = m1 @ basis.mu
    A[2, :3] = m2 @ basis.mu
    A[3, :3] = le @ basis.j
    A[:, 3] = [1.0, L, L * L, 0.0]
    strings = np.array([m0 @ basis.mu_strings, m1 @ basis.mu_strings, m2 @ basis.mu_strings,
                        le @ basis.j_strings])
    xg = racket.cg_from_butt_m
    target = np.array([racket.mass_kg, racket.mass_kg * xg,
                       racket.I_GY_kg_m2 + racket.mass_kg * xg * xg, racket.I_GX_kg_m2])
    sol = np.linalg.solve(A, target - strings)
    if np.any(sol <= 0):
        where = f"{racket.source}: " if racket.source else ""
        raise ValueError(f"{where}racket {racket.racket_id}: mass distribution needs a negative "
                         f"parameter (handle, throat, hoop, tip) = {sol.tolist()}; rule: the "
                         "lab's frame carries mass, CG, I_GY and I_GX with positive line "
                         "masses")
    return tuple(float(v) for v in sol)  # type: ignore[return-value]


# --------------------------------------------------------------------------- modes
@dataclass(frozen=True)
class FEModes:
    """Eigen-solution of (K, M): frequencies and M-orthonormal mode shapes (columns)."""

    f_hz: np.ndarray
    phi: np.ndarray
    labels: tuple[str, ...]  # "R" for rigid, B1, T1, S1, B2 ...


def _classify(model: AssembledModel, phi: np.ndarray, f_hz: np.ndarray,
              rigid_below_hz: float) -> tuple[str, ...]:
    """Label each mode: R (rigid / suspension), Bn, Tn or Sn by where its kinetic energy is.

    T: more than half of the modal mass (phi^T M phi = 1) in the roll DOFs; S: more than half in
    the string-bed DOF; B otherwise. Numbered in order of frequency within each kind.
    """
    M = model.M
    n = model.mesh.n_nodes
    tdofs = np.arange(2, 3 * n, 3)
    s = model.mesh.s_dof
    vt = phi[tdofs]
    e_t = np.einsum("ik,ij,jk->k", vt, M[np.ix_(tdofs, tdofs)], vt)
    e_s = phi[s] ** 2 * M[s, s]
    counts = {"B": 0, "T": 0, "S": 0}
    labels = []
    for k in range(phi.shape[1]):
        if f_hz[k] < rigid_below_hz:
            labels.append("R")
            continue
        kind = "T" if e_t[k] > 0.5 else ("S" if e_s[k] > 0.5 else "B")
        counts[kind] += 1
        labels.append(f"{kind}{counts[kind]}")
    return tuple(labels)


def eigen(model: AssembledModel, K_extra: np.ndarray | None = None,
          rigid_below_hz: float = 20.0) -> FEModes:
    """Modes of K (+ K_extra, e.g. the suspension cords) and M with scipy.linalg.eigh.

    Bending (w, theta, s) and torsion (phi) do not couple in this symmetric model (no term of
    K or M joins them), so the two blocks are solved apart: the same modes, several times
    faster. The modes are then merged in order of frequency.

    Parameters
    ----------
    model : AssembledModel
        The racket's K and M.
    K_extra : ndarray, shape (n_dof, n_dof), optional
        A stiffness added to K (N/m on the deflections, N m/rad on the roll angles), such as
        :func:`suspension_stiffness`; None (the default) adds none: the free-free racket.
    rigid_below_hz : float, optional
        Modes below this frequency (Hz, default 20) are labelled ``"R"``.

    Returns
    -------
    FEModes
        All ``n_dof`` modes in order of frequency: ``f_hz`` (Hz, 0 for negative round-off
        eigenvalues), M-orthonormal shapes ``phi`` (n_dof, n_dof) whose largest component
        is positive, and their labels (:class:`FEModes`).
    """
    K = model.K if K_extra is None else model.K + K_extra
    M = model.M
    nd = model.mesh.n_dof
    n = model.mesh.n_nodes
    t_idx = np.arange(2, 3 * n, 3)
    b_idx = np.setdiff1d(np.arange(nd), t_idx)
    lams, vecs = [], []
    for idx in (b_idx, t_idx):
        lam, v = scipy.linalg.eigh(K[np.ix_(idx, idx)], M[np.ix_(idx, idx)])
        full = np.zeros((nd, len(lam)))
        full[idx] = v
        lams.append(lam)
        vecs.append(full)
    lam = np.concatenate(lams)
    phi = np.concatenate(vecs, axis=1)
    order = np.argsort(lam)
    lam, phi = lam[order], phi[:, order]
    f = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
    # fix the sign so that the mode's largest displacement component is positive (reproducible)
    big = np.argmax(np.abs(phi), axis=0)
    phi = phi * np.sign(phi[big, np.arange(phi.shape[1])])
    return FEModes(f, phi, _classify(model, phi, f, rigid_below_hz))


def _freq_of(modes: FEModes, label: str) -> float:
    return float(modes.f_hz[modes.labels.index(label)])


def build_racket_model(racket: str | CatalogueRacket) -> AssembledModel:
    """Tuned FE model of a catalogue racket (its id) or of a racket of a file (cached).

    Mass parameters from :func:`solve_masses`; stiffness parameters fitted so that the modes
    of :func:`mode_map_of` land on the tabulated frequencies (Table 2, or the file's [modes];
    log-frequency residuals, least squares; B1 weighted most, since the first mode drives the
    shock and its node). A frame given a single bending mode keeps the head-to-handle ratio
    at :data:`DEFAULT_EI_HEAD_RATIO`; one given no string-bed mode has its string bed fixed
    (:func:`extra_string_bed_hz`).

    Parameters
    ----------
    racket : str or CatalogueRacket
        A catalogue id or a racket of a file (:func:`lab.catalogue.racket_from_toml`).

    Returns
    -------
    AssembledModel
        The free-free K and M (SI units) with the geometry, mesh and parameters that made
        them; the same object for the same racket while it stays in the cache (8 rackets).

    Raises
    ------
    ValueError
        When the racket's geometry or mass distribution cannot be built
        (:func:`geometry_of`, :func:`solve_masses`), or for an unknown id.
    """
    return _cached_model(racket_of(racket))


@lru_cache(maxsize=8)
def _cached_model(racket: CatalogueRacket) -> AssembledModel:
    with threadpool_limits(1):  # small dense problems: BLAS threads only add overhead
        return _build_racket_model(racket)


def _build_racket_model(racket: CatalogueRacket) -> AssembledModel:
    geom = geometry_of(racket)
    mesh = make_mesh(geom)
    basis = _mass_basis(geom, mesh)
    mh, mt, hoop, tip = solve_masses(racket, geom, mesh, basis)
    M = _assemble_mass(geom, mesh, basis, mh, mt, hoop, tip, _coupling_row(geom, mesh))
    bases = _stiffness_bases(geom, mesh)
    mode_map = mode_map_of(racket)
    t_targets = [f for (fam, _), f in zip(mode_map, racket.f_hz) if fam == "T"]
    bs_targets = [f for (fam, _), f in zip(mode_map, racket.f_hz) if fam == "BS"]
    n_bending = (len(bs_targets) if racket.mode_kinds is None
                 else racket.mode_kinds.count("bending"))
    # A string bed that Table 2 does not list gets its uncoupled membrane frequency fixed
    # (k_sb = m_ss w^2) instead of a fitted one.
    ksb_fixed = None
    string_bed_hz = extra_string_bed_hz(racket)
    if string_bed_hz is not None:
        ksb_fixed = M[mesh.s_dof, mesh.s_dof] * (2 * np.pi * string_bed_hz) ** 2

    def make(ei0: float, ratio: float, gj0: float, ksb: float) -> AssembledModel:
        p = BeamParameters(mh, mt, hoop, tip, float(ei0), float(ratio), float(gj0), float(ksb))
        return AssembledModel(racket, geom, mesh, p, _stiffness(bases, p), M)

    # Torsion: K_t enters linearly and alone, so f_T1 scales exactly with sqrt(gj0).
    gj_start = 300.0
    f_t1 = _freq_of(eigen(make(150.0, 1.0, gj_start, 5e4)), "T1")
    gj0 = gj_start * (t_targets[0] / f_t1) ** 2
    # Bending and string bed couple (through the strings' mass), and B2 and S1 may cross while
    # the fit moves, so the residual compares the three lowest non-torsion flexible modes in
    # order of frequency with the sorted targets; kinds are assigned afterwards by energy.
    bend_targets = np.sort(bs_targets)
    n_fit = len(bend_targets)
    w = np.array([10.0] + [1.0] * (n_fit - 1))
    # the free parameters of (log EI0, log ratio, log k_sb): the ratio needs a second bending
    # mode, k_sb a string-bed mode
    free = [0] + ([1] if n_bending >= 2 else []) + ([2] if ksb_fixed is None else [])

    def unpack(z: np.ndarray) -> tuple[float, float, float]:
        full = np.log([150.0, DEFAULT_EI_HEAD_RATIO, 5.0e4])
        full[free] = z
        ksb = np.exp(full[2]) if ksb_fixed is None else ksb_fixed
        return float(np.exp(full[0])), float(np.exp(full[1])), float(ksb)

    def residual(z: np.ndarray) -> np.ndarray:
        ei0, ratio, ksb = unpack(z)
        modes = eigen(make(ei0, ratio, gj0, ksb))
        f = np.array([fk for fk, lab in zip(modes.f_hz, modes.labels)
                      if lab[0] in "BS"][:n_fit])
        return w * np.log(f / bend_targets)

    lo, hi = np.log([5.0, 0.5, 5e3])[free], np.log([2000.0, 6.0, 5e5])[free]
    # one start: a head three times as stiff in bending as the handle (tried from 1.0 too:
    # the same or a worse optimum for all three rackets, and up to ten times slower)
    z0 = np.log([150.0, DEFAULT_EI_HEAD_RATIO, 5.0e4])[free]
    best = scipy.optimize.least_squares(residual, z0, bounds=(lo, hi), xtol=1e-10,
                                        ftol=1e-12, max_nfev=200)
    ei0, ratio, ksb = unpack(best.x)
    return make(ei0, ratio, gj0, ksb)


# --------------------------------------------------------------------------- the modal model
@dataclass(frozen=True)
class ModalBasis:
    """The modal model used by the virtual lab: FE shapes, imposed Table-2 frequencies.

    ``phi`` (n_dof x n_modes) are M-orthonormal FE mode shapes (1/sqrt(kg) at unit M). The
    first ``n_rigid`` columns are rigid-body (free-free) or suspension modes; the rest are
    flexible. ``f_hz`` equals the FE frequency except for the four Table-2 modes, set to the
    table (``fe_f_hz`` keeps the FE value). ``zeta`` are free-free damping ratios: Table 3 for
    the tabulated modes, :data:`OUT_OF_BAND_ZETA` for the others, ``suspension_zeta`` for the
    suspension modes.
    """

    model: AssembledModel
    f_hz: np.ndarray
    fe_f_hz: np.ndarray
    zeta: np.ndarray
    phi: np.ndarray
    labels: tuple[str, ...]
    n_rigid: int
    tabulated: dict[str, int] = field(default_factory=dict)  # "row1".."row4" -> column

    def kind(self, k: int) -> str:
        """The kind of mode ``k``.

        Parameters
        ----------
        k : int
            A column of ``phi``.

        Returns
        -------
        str
            ``"rigid"`` (rigid-body or suspension mode), ``"bending"``, ``"torsion"`` or
            ``"string_bed"``.
        """
        lab = self.labels[k]
        return "rigid" if lab == "R" else KIND_NAMES[lab[0]]

    def shapes_at(self, x_m: float, y_m: float, *, frame_only: bool = False) -> np.ndarray:
        """Mode-shape values (n_modes,) of the normal displacement at (x, y).

        Parameters
        ----------
        x_m, y_m : float
            The point, in metres: from the butt along the axis and across it from the axis.
        frame_only : bool, optional
            Leave out the string bed's own motion: the frame's displacement at (x, y), as a
            contact on the frame sees it (default False).

        Returns
        -------
        ndarray, shape (n_modes,)
            The displacement along +z per unit modal coordinate, in 1/sqrt(kg).
        """
        n = (self.model.frame_interpolation(x_m, y_m) if frame_only
             else self.model.interpolation(x_m, y_m))
        return n @ self.phi

    @property
    def flexible(self) -> slice:
        return slice(self.n_rigid, None)


def modal_basis(racket: str | CatalogueRacket, *, f_max_hz: float = 8000.0,
                suspension: bool = False, suspension_zeta: float = 0.03) -> ModalBasis:
    """The racket's modal model: FE shapes up to ``f_max_hz`` with Table-2/3 values imposed.

    For a racket of a file, its [modes] are imposed.

    ``racket`` is a catalogue id or a racket of a file (:func:`lab.catalogue.racket_from_toml`).
    With ``suspension`` the racket hangs on elastic cords (:func:`suspension_stiffness`): the
    three rigid-body modes become pendulum/bounce modes of a few hertz.

    Solved with one BLAS thread whoever calls it, as a session does (``session.make_session``):
    the eigen-solution's last bits depend on the threads' summation order, and a basis that a
    cache keeps must not depend on who asked first.

    Parameters
    ----------
    racket : str or CatalogueRacket
        A catalogue id or a racket of a file.
    f_max_hz : float, optional
        The highest FE frequency kept, in Hz (default 8000).
    suspension : bool, optional
        Hang the racket on elastic cords (default False: free-free, the rigid-body modes at
        0 Hz).
    suspension_zeta : float, optional
        The damping ratio of the suspension modes (default 0.03); free-free rigid-body modes
        get 0.

    Returns
    -------
    ModalBasis
        The modes in order of FE frequency, the rigid-body or suspension modes first.

    Raises
    ------
    ValueError
        When the FE model does not have exactly three modes below 20 Hz, or when the racket
        cannot be built (:func:`build_racket_model`).
    """
    with threadpool_limits(1):
        return _modal_basis(racket, f_max_hz, suspension, suspension_zeta)


def _modal_basis(racket: str | CatalogueRacket, f_max_hz: float, suspension: bool,
                 suspension_zeta: float) -> ModalBasis:
    model = build_racket_model(racket)
    racket = model.racket
    racket_id = racket.racket_id
    K_extra = suspension_stiffness(model) if suspension else None
    modes = eigen(model, K_extra)
    keep = modes.f_hz <= f_max_hz
    f = modes.f_hz[keep].copy()
    phi = modes.phi[:, keep]
    labels = tuple(lab for lab, k in zip(modes.labels, keep) if k)
    n_rigid = sum(lab == "R" for lab in labels)
    if n_rigid != 3:
        raise ValueError(f"racket {racket_id}: expected 3 rigid-body modes, found {n_rigid}")
    if not suspension:
        f[:n_rigid] = 0.0
    fe_f = f.copy()
    zeta = np.empty_like(f)
    tab: dict[str, int] = {}
    for k, lab in enumerate(labels):
        if lab == "R":
            zeta[k] = suspension_zeta if suspension else 0.0
        else:
            zeta[k] = OUT_OF_BAND_ZETA[KIND_NAMES[lab[0]]]
    families = {"BS": [k for k, lab in enumerate(labels) if lab[0] in "BS"],
                "T": [k for k, lab in enumerate(labels) if lab[0] == "T"]}
    for row, (fam, idx) in enumerate(mode_map_of(racket)):
        k = families[fam][idx]
        f[k] = racket.f_hz[row]
        zeta[k] = racket.zeta[row]
        tab[f"row{row + 1}"] = k
    return ModalBasis(model, f, fe_f, zeta, phi, labels, n_rigid, tab)


def suspension_stiffness(model: AssembledModel) -> np.ndarray:
    """Elastic cords: two soft springs in w (at the tip and at the throat) and one in roll.

    Stiffnesses chosen so that the three rigid-body modes fall at roughly 2 to 5 Hz, as for a
    racket hung on bungee cords; they shift the flexible modes by far less than 0.1 %.

    Parameters
    ----------
    model : AssembledModel
        The racket (its mass, length and I_GX size the springs).

    Returns
    -------
    ndarray, shape (n_dof, n_dof)
        The cords' stiffness, to add to K: N/m on the deflections of the nodes nearest to
        10 mm short of the tip and to 20 mm beyond the handle's end, N m/rad on the tip's
        roll angle.
    """
    mesh = model.mesh
    Ke = np.zeros((mesh.n_dof, mesh.n_dof))
    m = model.rigid_body()["mass_kg"]
    for x_m in (model.racket.length_m - 0.01, HANDLE_END_M + 0.02):
        e = mesh.element_of(x_m)
        node = e if abs(mesh.x_nodes_m[e] - x_m) < abs(mesh.x_nodes_m[e + 1] - x_m) else e + 1
        Ke[3 * node, 3 * node] += 0.5 * m * (2 * np.pi * 3.0) ** 2
    tip = mesh.n_nodes - 1
    Ke[3 * tip + 2, 3 * tip + 2] += model.racket.I_GX_kg_m2 * (2 * np.pi * 4.0) ** 2
    return Ke


def first_bending_node_m(basis: ModalBasis) -> float:
    """x of the first-bending node on the handle side (linear interpolation of w).

    Parameters
    ----------
    basis : ModalBasis
        A modal model with a mode labelled ``"B1"``.

    Returns
    -------
    float
        The node nearest the butt (the first sign change of the mode's deflection from the
        butt), in metres from the butt.
    """
    k = basis.labels.index("B1")
    mesh = basis.model.mesh
    w = basis.phi[0:3 * mesh.n_nodes:3, k]
    x = mesh.x_nodes_m
    idx = np.nonzero(np.sign(w[:-1]) != np.sign(w[1:]))[0]
    i = idx[0]
    return float(x[i] - w[i] * (x[i + 1] - x[i]) / (w[i + 1] - w[i]))
