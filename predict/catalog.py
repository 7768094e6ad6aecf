"""The racket catalogue: rigid-body properties from Table 1 of the paper, and user rackets.

A :class:`Racket` holds what Kawazoe's Table 1 gives (mass, centre of gravity, the three
moments of inertia, length, face area, ...) plus two derived values the predictor needs: the
face centre and the face outline.

Notes
-----
Units are the table's units at the edge (mm, g, g m^2, cm^2), with SI properties
(``mass_kg``, ``cg_m``, ``I_GY_kg_m2`` ...) for the numerics.

*Face centre.* Table 1 does not give it; it follows from the tabulated reduced mass at the
centre (no arm): ``1/M_r = 1/M_R + b^2/I_GY`` with ``b`` the distance beyond the centre of
gravity (docs/physics.rst section 2). This gives IS-10 509 mm, TSL 532 mm, EOS120A 504 mm.

*Face outline.* An ellipse centred on the face centre on the long axis, whose area is the
tabulated face area, with a length/width ratio ``face_aspect_ratio`` (default 1.25, typical
of oversize string beds, e.g. about 345 mm x 275 mm for 740 cm^2). The ratio is an
assumption: the paper gives only the area.
"""

from __future__ import annotations

import math
import os
import tomllib
import warnings
from dataclasses import asdict, dataclass, fields
from collections.abc import Sequence
from pathlib import Path

import numpy as np

SOURCE_TABLE1 = (
    "Kawazoe, 'Performance prediction and estimation system for tennis racket in terms of "
    "player's wrist joint shock vibrations', Table 1"
)
DEFAULT_FACE_ASPECT_RATIO = 1.25
DEFAULT_GRIP_AXIS_MM = 70.0
#: how far a stated reduced mass at the face centre may lie from the one the stated face
#: centre gives (g): Table 1 prints it to 1 g, and a measured one (an impact or a pendulum
#: test) is good to a few grams; 5 g is about 7 mm of the face centre (IS-10: dM_r/db =
#: -2 b M_r^2 / I_GY = -0.73 g/mm)
REDUCED_MASS_TOLERANCE_G = 5.0


class RacketError(ValueError):
    """A racket description that is incomplete, in the wrong units, implausible or physically
    impossible."""


class RacketWarning(UserWarning):
    """A racket description that is possible but inconsistent (a stated I_GR that breaks the
    parallel-axis rule, as IS-10's row of Table 1 does)."""


# Plausible ranges of each field, in the field's own unit: a value outside says the unit is
# wrong (kg given as g, m as mm) far more often than that the racket is unusual.
_RANGES: dict[str, tuple[float, float, str]] = {
    "length_mm": (300.0, 1000.0, "mm"),
    "face_area_cm2": (100.0, 2000.0, "cm^2"),
    "mass_g": (50.0, 1000.0, "g"),
    "cg_from_butt_mm": (100.0, 800.0, "mm"),
    "I_GY_g_m2": (1.0, 100.0, "g m^2"),
    "I_GR_g_m2": (1.0, 300.0, "g m^2"),
    "I_GX_g_m2": (0.1, 20.0, "g m^2"),
    "grip_axis_from_butt_mm": (0.0, 300.0, "mm"),
    "first_frequency_hz": (20.0, 2000.0, "Hz"),
    "string_tension_lb": (20.0, 120.0, "lb"),
    "reduced_mass_centre_g": (20.0, 1000.0, "g"),
    "face_centre_from_butt_mm": (200.0, 1000.0, "mm"),
    "face_aspect_ratio": (0.5, 3.0, ""),
}
_REQUIRED = ("length_mm", "face_area_cm2", "mass_g", "cg_from_butt_mm", "I_GY_g_m2", "I_GX_g_m2")
_OPTIONAL = ("I_GR_g_m2", "grip_axis_from_butt_mm", "first_frequency_hz", "string_tension_lb",
             "reduced_mass_centre_g", "face_centre_from_butt_mm", "face_aspect_ratio")
_TEXT = ("racket_id", "name", "source")
# Masses, lengths and inertias: zero or less is not a unit slip but an impossibility, said so
# before the plausible ranges are checked.
_POSITIVE = ("length_mm", "face_area_cm2", "mass_g", "I_GY_g_m2", "I_GR_g_m2", "I_GX_g_m2",
             "reduced_mass_centre_g")
# A quantity stem -> the field that carries it, to name the right key when a file uses
# another unit (mass_kg, length_m, I_GY_kg_m2 ...).
_STEMS = {
    "length": "length_mm", "face_area": "face_area_cm2", "mass": "mass_g",
    "cg_from_butt": "cg_from_butt_mm", "i_gy": "I_GY_g_m2", "i_gr": "I_GR_g_m2",
    "i_gx": "I_GX_g_m2", "grip_axis_from_butt": "grip_axis_from_butt_mm",
    "first_frequency": "first_frequency_hz", "string_tension": "string_tension_lb",
    "reduced_mass_centre": "reduced_mass_centre_g", "reduced_mass_center": "reduced_mass_centre_g",
    "face_centre_from_butt": "face_centre_from_butt_mm",
    "face_center_from_butt": "face_centre_from_butt_mm",
}
_UNIT_SUFFIXES = ("_mm", "_cm", "_m", "_in", "_cm2", "_mm2", "_m2", "_in2", "_g", "_kg", "_oz",
                  "_lb", "_lbs", "_hz", "_n", "_g_m2", "_kg_m2", "_g_cm2", "_kg_cm2", "_kg_mm2",
                  "_g_mm2", "_oz_in2")


@dataclass(frozen=True)
class ConsistencyFinding:
    """One rule of rigid-body consistency that a racket's values break."""

    rule: str
    expected: float
    found: float
    unit: str
    note: str = ""   # by how much, against which tolerance, and which value the predictor uses

    @property
    def relative_error(self) -> float:
        return (self.found - self.expected) / self.expected

    def __str__(self) -> str:
        return (f"{self.rule}: expected {self.expected:.4g} {self.unit}, found {self.found:.4g} "
                f"{self.unit} ({100 * self.relative_error:+.1f} %)"
                + (f"; {self.note}" if self.note else ""))


@dataclass(frozen=True)
class Racket:
    """Rigid-body properties of one racket, in the units of Table 1.

    Either ``face_centre_from_butt_mm`` or ``reduced_mass_centre_g`` must be given; the face
    centre is derived from the reduced mass when only that is known.
    """

    racket_id: str
    length_mm: float
    face_area_cm2: float
    mass_g: float
    cg_from_butt_mm: float
    I_GY_g_m2: float
    I_GX_g_m2: float
    I_GR_g_m2: float | None = None
    grip_axis_from_butt_mm: float = DEFAULT_GRIP_AXIS_MM
    first_frequency_hz: float | None = None
    string_tension_lb: float | None = None
    reduced_mass_centre_g: float | None = None
    face_centre_from_butt_mm: float | None = None
    face_aspect_ratio: float = DEFAULT_FACE_ASPECT_RATIO
    name: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        where = f"racket {self.racket_id!r}"
        for key in _REQUIRED + _OPTIONAL:
            value = getattr(self, key)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
                raise RacketError(f"{where}: {key} must be a number, got {value!r}")
            if not math.isfinite(float(value)):
                raise RacketError(f"{where}: {key} must be finite, got {value!r}")
            if key in _POSITIVE and not float(value) > 0:
                raise RacketError(f"{where}: {key} = {value!r} is impossible: a mass, a length, "
                                  "an area or a moment of inertia must be positive")
            lo, hi, unit = _RANGES[key]
            if not lo <= float(value) <= hi:
                raise RacketError(
                    f"{where}: {key} = {value!r} is outside the plausible range {lo:g} to {hi:g} "
                    f"{unit}; is it in another unit?"
                )
        if self.face_centre_from_butt_mm is None and self.reduced_mass_centre_g is None:
            raise RacketError(
                f"{where}: give face_centre_from_butt_mm or reduced_mass_centre_g "
                "(the face centre is derived from the reduced mass at the centre)"
            )
        if self.reduced_mass_centre_g is not None and self.reduced_mass_centre_g >= self.mass_g:
            raise RacketError(
                f"{where}: reduced_mass_centre_g = {self.reduced_mass_centre_g!r} must be below "
                f"mass_g = {self.mass_g!r}"
            )
        impossible = self.impossibilities()
        if impossible:
            raise RacketError(f"{where} is physically impossible: " + "; ".join(impossible))
        tip = self.face_centre_m + self.face_semi_axes_m[0]
        if tip * 1e3 > self.length_mm:
            raise RacketError(
                f"{where}: the face ellipse reaches {tip * 1e3:.1f} mm from the butt, beyond "
                f"length_mm = {self.length_mm!r} (face_area_cm2 = {self.face_area_cm2!r}, "
                f"face_aspect_ratio = {self.face_aspect_ratio!r})"
            )

    def impossibilities(self) -> tuple[str, ...]:
        """What the rigid-body values make impossible, each with the keys, values and rule.

        - the centre of mass lies on the racket: ``cg_from_butt_mm < length_mm``;
        - it lies between the grip axis and the face centre (a racket is held behind its
          centre of mass, and its head is not so heavy that the centre of mass passes the
          middle of the strings);
        - the centre of percussion for the grip axis, with the default arm
          (:meth:`centre_of_percussion_mm`), lies on the racket, before the tip.

        Called by ``__post_init__``: a :class:`Racket` that exists passes them all.
        """
        out = []
        if not self.cg_from_butt_mm < self.length_mm:
            return (f"cg_from_butt_mm = {self.cg_from_butt_mm!r} is not below length_mm = "
                    f"{self.length_mm!r} (rule: the centre of mass lies on the racket)",)
        if not self.cg_from_butt_mm > self.grip_axis_from_butt_mm:
            return (f"cg_from_butt_mm = {self.cg_from_butt_mm!r} is not beyond "
                    f"grip_axis_from_butt_mm = {self.grip_axis_from_butt_mm!r} (rule: the hand "
                    "holds the racket behind its centre of mass)",)
        if self.face_centre_from_butt_mm is not None \
                and not self.cg_from_butt_mm < self.face_centre_from_butt_mm:
            out.append(f"cg_from_butt_mm = {self.cg_from_butt_mm!r} is not below "
                       f"face_centre_from_butt_mm = {self.face_centre_from_butt_mm!r} (rule: the "
                       "centre of mass lies between the grip and the face centre)")
        cop_mm = self.centre_of_percussion_mm()
        if cop_mm > self.length_mm:
            from predict.defaults import ARM_MASS_KG

            out.append(f"the centre of percussion for the grip axis, x_G + I_GY / (M (x_G - "
                       f"x_grip)), with the default arm ({ARM_MASS_KG:g} kg at "
                       f"{self.grip_axis_from_butt_mm:g} mm) as without it, is {cop_mm:.0f} mm "
                       "from the butt, "
                       f"beyond the tip: length_mm = {self.length_mm!r} (from cg_from_butt_mm = "
                       f"{self.cg_from_butt_mm!r}, I_GY_g_m2 = {self.I_GY_g_m2!r}, mass_g = "
                       f"{self.mass_g!r}; rule: the centre of percussion lies on the racket)")
        return tuple(out)

    # ------------------------------------------------------------------ SI values
    @property
    def mass_kg(self) -> float:
        return self.mass_g * 1e-3

    @property
    def cg_m(self) -> float:
        return self.cg_from_butt_mm * 1e-3

    @property
    def I_GY_kg_m2(self) -> float:  # noqa: N802 (the paper's symbol)
        return self.I_GY_g_m2 * 1e-3

    @property
    def I_GX_kg_m2(self) -> float:  # noqa: N802
        return self.I_GX_g_m2 * 1e-3

    @property
    def grip_axis_m(self) -> float:
        return self.grip_axis_from_butt_mm * 1e-3

    @property
    def face_centre_m(self) -> float:
        """Distance of the face centre from the butt (m): ``face_centre_from_butt_mm`` when it
        is given (a stated ``reduced_mass_centre_g`` then only checks it, :meth:`consistency`),
        else derived from the reduced mass."""
        if self.face_centre_from_butt_mm is not None:
            return self.face_centre_from_butt_mm * 1e-3
        m_r = self.reduced_mass_centre_g * 1e-3
        b = math.sqrt(self.I_GY_kg_m2 * (1.0 / m_r - 1.0 / self.mass_kg))
        return self.cg_m + b

    @property
    def reduced_mass_at_face_centre_g(self) -> float:
        """The free racket's reduced mass at the face centre it uses, g: ``1/M_r = 1/M +
        b^2/I_GY``, ``b`` the face centre's distance beyond the centre of mass (docs/physics.rst
        section 2); the stated ``reduced_mass_centre_g`` when only that is given."""
        b_m = self.face_centre_m - self.cg_m
        return 1e3 / (1.0 / self.mass_kg + b_m ** 2 / self.I_GY_kg_m2)

    @property
    def face_centre_mm(self) -> float:
        return self.face_centre_m * 1e3

    @property
    def face_semi_axes_m(self) -> tuple[float, float]:
        """Semi-axes (along x, across y) of the face ellipse, in m."""
        area_m2 = self.face_area_cm2 * 1e-4
        b = math.sqrt(area_m2 / (math.pi * self.face_aspect_ratio))
        return self.face_aspect_ratio * b, b

    def on_face(self, x_mm, y_mm, *, tol_mm: float = 1e-6) -> np.ndarray:
        """True where (x_mm, y_mm) lies on the face ellipse (edge included).

        Parameters
        ----------
        x_mm, y_mm : float or array_like
            Points, mm from the butt along the long axis and across it; they broadcast together.
        tol_mm : float, optional
            A margin added to both semi-axes, mm, so that points computed on the rim count as on
            it.

        Returns
        -------
        numpy.ndarray of bool
            Of the broadcast shape of ``x_mm`` and ``y_mm``.
        """
        a, b = self.face_semi_axes_m
        u = (np.asarray(x_mm, float) * 1e-3 - self.face_centre_m) / (a + tol_mm * 1e-3)
        v = np.asarray(y_mm, float) * 1e-3 / (b + tol_mm * 1e-3)
        return u * u + v * v <= 1.0

    def face_outline_mm(self, n: int = 181) -> tuple[np.ndarray, np.ndarray]:
        """Points (x_mm, y_mm) around the face ellipse.

        Parameters
        ----------
        n : int, optional
            The number of points, evenly spaced in the ellipse's angle, the first and the last the
            same (default 181).

        Returns
        -------
        x_mm : numpy.ndarray, shape (n,)
            The points' distance from the butt along the long axis, mm.
        y_mm : numpy.ndarray, shape (n,)
            Their distance across it, mm.
        """
        a, b = self.face_semi_axes_m
        theta = np.linspace(0.0, 2 * np.pi, n)
        return (self.face_centre_m + a * np.cos(theta)) * 1e3, b * np.sin(theta) * 1e3

    # ------------------------------------------------------------------ checks
    @property
    def I_GR_parallel_axis_g_m2(self) -> float:  # noqa: N802 (the paper's symbol)
        """I_GR by the parallel-axis rule: ``I_GY + M (x_G - x_grip)^2``, g m^2."""
        d_m = self.cg_m - self.grip_axis_m
        return self.I_GY_g_m2 + self.mass_g * d_m**2

    def centre_of_percussion_mm(self) -> float:
        """The impact point on the long axis where the rigid-body acceleration at the grip axis
        vanishes, mm from the butt: ``x_G + I_GY / (M_R (x_G - x_grip))``.

        With the arm's equivalent mass at the grip axis (Kawazoe's arm, :mod:`predict.arm`)
        the general ``x_c + I_c / (M (x_c - x_grip))`` gives the same point whatever the arm's
        mass: a mass at the pivot moves neither the pivot nor its centre of percussion. So this
        is the centre of percussion with the default arm too (``predict.arm`` cannot be
        imported here: it imports this module).
        """
        d_m = self.cg_m - self.grip_axis_m
        return (self.cg_m + self.I_GY_kg_m2 / (self.mass_kg * d_m)) * 1e3

    def consistency(self, *, rtol: float = 0.02) -> tuple[ConsistencyFinding, ...]:
        """The rigid-body rules that the values break by more than ``rtol`` while staying
        possible (the impossible ones are refused on construction, :meth:`impossibilities`).

        - parallel axes: ``I_GR = I_GY + M (x_G - x_grip)^2`` (IS-10 of Table 1 breaks it:
          11.2 + 0.241 * 0.312^2 * 1e3 = 34.7 g m^2, tabulated 36.7). The predictor uses
          I_GY; a stated I_GR only checks it.
        - the face centre and the reduced mass there, when both are given: ``1/M_r = 1/M +
          b^2/I_GY`` (:attr:`reduced_mass_at_face_centre_g`) within
          :data:`REDUCED_MASS_TOLERANCE_G` of the stated ``reduced_mass_centre_g`` (an
          absolute tolerance, not ``rtol``). The predictor uses the face centre; the stated
          reduced mass only checks it.

        Parameters
        ----------
        rtol : float, optional
            The relative tolerance of the parallel-axis rule (default 0.02, 2 %).

        Returns
        -------
        tuple of ConsistencyFinding
            One a rule broken, with the expected and the found value and their unit; empty when
            the values are consistent.
        """
        findings = []
        if self.I_GR_g_m2 is not None:
            d_m = self.cg_m - self.grip_axis_m
            expected = self.I_GR_parallel_axis_g_m2
            if abs(self.I_GR_g_m2 - expected) > rtol * expected:
                findings.append(ConsistencyFinding(
                    f"parallel-axis rule I_GR = I_GY + M d^2 (d = {d_m * 1e3:.0f} mm)",
                    expected, self.I_GR_g_m2, "g m^2",
                    "the predictor uses I_GY_g_m2 (a stated I_GR_g_m2 only checks it)"))
        if self.face_centre_from_butt_mm is not None and self.reduced_mass_centre_g is not None:
            expected = self.reduced_mass_at_face_centre_g
            off_g = self.reduced_mass_centre_g - expected
            if abs(off_g) > REDUCED_MASS_TOLERANCE_G:
                b_mm = self.face_centre_from_butt_mm - self.cg_from_butt_mm
                findings.append(ConsistencyFinding(
                    f"face_centre_from_butt_mm = {self.face_centre_from_butt_mm:g} and "
                    f"reduced_mass_centre_g = {self.reduced_mass_centre_g:g} disagree: the "
                    f"reduced mass at that face centre, 1/M_r = 1/M + b^2/I_GY with b = "
                    f"{b_mm:g} mm", expected, self.reduced_mass_centre_g, "g",
                    f"the stated reduced mass is {abs(off_g):.1f} g "
                    f"{'above' if off_g > 0 else 'below'} it, beyond the "
                    f"{REDUCED_MASS_TOLERANCE_G:g} g tolerance; the predictor uses "
                    "face_centre_from_butt_mm (a stated reduced_mass_centre_g only checks "
                    "it)"))
        return tuple(findings)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_catalog(cls, racket_id: str) -> "Racket":
        """A racket of the catalogue (Kawazoe's Table 1).

        Parameters
        ----------
        racket_id : str
            ``IS-10``, ``TSL`` or ``EOS120A`` (case-insensitive).

        Returns
        -------
        Racket
            Its properties in the table's units (g, mm, g m^2), the face centre derived from
            the tabulated reduced mass (docs/physics.rst section 2).

        Raises
        ------
        RacketError
            Not a racket of the catalogue (the message lists the ones there are).
        """
        key = str(racket_id).strip().upper()
        for known, racket in CATALOG.items():
            if known.upper() == key:
                return racket
        raise RacketError(
            f"racket {racket_id!r} is not in the catalogue {sorted(CATALOG)}; "
            "describe it in a TOML file (--racket-file)"
        )

    @classmethod
    def from_properties(cls, values: dict, *, racket_id: str | None = None,
                        source: str = "<dict>") -> "Racket":
        """A racket from a flat mapping of Table 1 fields (a TOML table, a recording's
        ``racket`` metadata). Unknown keys, and known quantities in another unit, are errors.

        Parameters
        ----------
        values : dict
            Field name -> plain number in the unit of the name (``mass_g``, ``length_mm``,
            ``I_GY_g_m2`` ...), and ``name`` and ``source`` as text; the id as ``racket_id`` (or
            ``id``) unless given apart.
        racket_id : str, optional
            The racket's id; None: the one in ``values``.
        source : str, optional
            Where the values come from (a file's name), in messages and as the racket's
            ``source`` when ``values`` has none.

        Returns
        -------
        Racket
            The racket, warned about (:class:`RacketWarning`) for each rule of
            :meth:`consistency` it breaks.

        Raises
        ------
        RacketError
            No id, an unknown field, a quantity in another unit, a required field missing, a
            value given as text, or a racket that is implausible or impossible; the message starts
            with ``source``.
        """
        values = dict(values)
        rid = racket_id if racket_id is not None else values.pop("racket_id", values.pop("id", None))
        values.pop("racket_id", None)
        values.pop("id", None)
        if rid is None or not str(rid).strip():
            raise RacketError(f"{source}: the racket needs an id (key 'racket_id')")
        allowed = set(_REQUIRED) | set(_OPTIONAL) | {"name", "source"}
        for key in values:
            if key in allowed:
                continue
            stem = key.lower()
            for suffix in sorted(_UNIT_SUFFIXES, key=len, reverse=True):
                if stem.endswith(suffix):
                    stem = stem[: -len(suffix)]
                    break
            if stem in _STEMS:
                expected = _STEMS[stem]
                raise RacketError(
                    f"{source}: field {key!r} = {values[key]!r} is in the wrong unit; give it as "
                    f"{expected!r} ({_RANGES[expected][2]})"
                )
            raise RacketError(f"{source}: unknown field {key!r}; known fields are {sorted(allowed)}")
        missing = [key for key in _REQUIRED if key not in values]
        if missing:
            raise RacketError(f"{source}: required field(s) {missing} missing")
        for key, value in values.items():
            if key in ("name", "source"):
                continue
            if isinstance(value, str):
                raise RacketError(
                    f"{source}: field {key!r} must be a plain number in {_RANGES[key][2]} "
                    f"(the unit is in the key), got the string {value!r}"
                )
        values.setdefault("source", source)
        try:
            racket = cls(racket_id=str(rid), **values)
        except RacketError as exc:
            raise RacketError(f"{source}: {exc}") from None
        except TypeError as exc:  # a value of a type the dataclass refuses
            raise RacketError(f"{source}: {exc}") from None
        for finding in racket.consistency():
            warnings.warn(f"{source}: racket {racket.racket_id!r} is inconsistent: {finding}",
                          RacketWarning, stacklevel=2)
        return racket

    @classmethod
    def from_toml(cls, path: str | os.PathLike) -> "Racket":
        """A user's racket from a TOML file with the fields of Table 1 (units in the keys).

        Example::

            racket_id = "MY-FRAME"
            length_mm = 685.0
            face_area_cm2 = 645.0
            mass_g = 300.0
            cg_from_butt_mm = 320.0
            I_GY_g_m2 = 15.0
            I_GX_g_m2 = 1.6
            I_GR_g_m2 = 34.4           # optional, checked by the parallel-axis rule
            reduced_mass_centre_g = 220.0   # or face_centre_from_butt_mm

        A ``[modes]`` table (the virtual lab's target modes) is allowed and left to the lab.

        Parameters
        ----------
        path : str or os.PathLike
            The TOML file: the fields at its top level, or in a ``[racket]`` table that is its
            only table.

        Returns
        -------
        Racket
            As :meth:`from_properties`, with the file's path as the source.

        Raises
        ------
        RacketError
            The file is not TOML (or not UTF-8 text), or its fields make no racket.
        """
        path = Path(path)
        try:
            with open(path, "rb") as handle:
                data = tomllib.load(handle)
        except tomllib.TOMLDecodeError as exc:
            raise RacketError(f"{path}: not a TOML file ({exc})") from None
        except UnicodeDecodeError:  # a binary file (a recording given by mistake)
            raise RacketError(f"{path}: not a TOML file (it is not UTF-8 text; a racket file "
                              "is TOML text such as length_mm = 685.0)") from None
        if "racket" in data and isinstance(data["racket"], dict) and len(data) == 1:
            data = data["racket"]
        # a [modes] table (target frequencies and damping ratios, Tables 2 and 3) is the
        # virtual lab's, for ``recordings synth --racket-file``: the predictor takes its modes
        # from the hammer test's MODEL.json, so the same file serves both
        if isinstance(data.get("modes"), dict):
            data = {k: v for k, v in data.items() if k != "modes"}
        return cls.from_properties(data, source=str(path))

    def to_properties(self) -> dict:
        """The fields as a flat dict (the inverse of :meth:`from_properties`), Nones left out."""
        return {k: v for k, v in asdict(self).items() if v is not None}

    def recording_properties(self) -> dict[str, float]:
        """The ``racket`` metadata record of a recording (docs/recording_format.rst): the numeric
        fields, Nones left out. The id is the session's ``racket`` key; the name and the source
        are text, which the record (decimal numbers only) does not hold."""
        return {k: float(v) for k, v in self.to_properties().items() if k not in _TEXT}


def _table1(racket_id, length, area, mass, cg, i_gy, i_gr, i_gx, f1, tension, m_r, name):
    return Racket(racket_id=racket_id, length_mm=length, face_area_cm2=area, mass_g=mass,
                  cg_from_butt_mm=cg, I_GY_g_m2=i_gy, I_GR_g_m2=i_gr, I_GX_g_m2=i_gx,
                  grip_axis_from_butt_mm=70.0, first_frequency_hz=f1, string_tension_lb=tension,
                  reduced_mass_centre_g=m_r, name=name, source=SOURCE_TABLE1)


# Table 1 of the paper, as printed (IS-10's I_GR breaks the parallel-axis rule; kept as printed).
CATALOG: dict[str, Racket] = {
    "IS-10": _table1("IS-10", 700.0, 740.0, 241.0, 382.0, 11.2, 36.7, 1.51, 205.0, 55.0, 179.0,
                     "Intelligent fiber IS-10 (active piezoelectric fibres)"),
    "TSL": _table1("TSL", 710.0, 742.0, 224.0, 379.0, 11.0, 32.4, 1.21, 200.0, 55.0, 152.0,
                   "Lightest racket TSL"),
    "EOS120A": _table1("EOS120A", 690.0, 760.0, 292.0, 363.0, 14.0, 39.0, 1.78, 137.0, 79.0, 206.0,
                       "Highest power racket EOS120A"),
}

FIELDS = tuple(f.name for f in fields(Racket))


def racket_of_recordings(racket_id: str, recordings: Sequence) -> Racket:
    """The racket ``racket_id`` of a session's recordings (a hammer test and its strokes).

    The catalogue's racket of that id, else the properties of the first recording in
    ``recordings`` (objects with ``path``, ``racket_id`` and ``racket_properties``, as
    ``recordings.read`` returns; None entries are skipped) of that racket that has a
    ``racket`` record; the same checks as a TOML file's (:meth:`Racket.from_properties`).

    Parameters
    ----------
    racket_id : str
        The session's racket id (case-insensitive).
    recordings : sequence
        The session's recordings, None entries allowed; a recording without a ``racket_id``
        counts as of this racket.

    Returns
    -------
    Racket
        The racket.

    Raises
    ------
    RacketError
        The id is not in the catalogue and no recording has the record; it names every file
        looked in.
    """
    try:
        return Racket.from_catalog(racket_id)
    except RacketError:
        pass
    looked = [rec for rec in recordings if rec is not None]
    for rec in looked:
        props = getattr(rec, "racket_properties", None)
        rec_id = getattr(rec, "racket_id", None)
        if rec_id and str(rec_id).upper() != str(racket_id).upper():
            continue  # another racket's properties (a recording named with --racket X)
        if props:
            return Racket.from_properties(props, racket_id=racket_id,
                                          source=f"{rec.path}, metadata 'racket'")
    files = [str(rec.path) for rec in looked]
    if not files:
        where = ""
    elif len(files) == 1:
        where = f", and {files[0]} does not have its properties (a 'racket' metadata record)"
    else:
        where = (f", and neither {' nor '.join(files)} has its properties (a 'racket' "
                 "metadata record)")
    raise RacketError(
        f"racket {racket_id!r} is not in the catalogue {sorted(CATALOG)}{where}; give them "
        "with --racket-file R.toml" + (", or import the recordings with --racket-file R.toml"
                                       if files else ""))

