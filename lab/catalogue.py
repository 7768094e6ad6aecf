"""Table 1-3 data of the three catalogue rackets, copied into the virtual lab.

Source: Kawazoe, "Performance prediction and estimation system for tennis racket in terms of
player's wrist joint shock vibrations" (the project's reference paper), Table 1 (specification
and physical properties), Table 2 (frequencies of the vibration modes) and Table 3 (damping
ratios). The face centres are not in the paper; they are the values the project's docs/physics.rst
derives from the tabulated reduced mass at the centre (1/M_r = 1/M_R + b^2/I_GY).

The virtual lab keeps its own copy on purpose: it must not import ``predict`` (whose catalogue
holds the same numbers), so that the simulator stays independent of the predictor.

Units: SI inside (kg, m, kg m^2); the table's units in the field names where they differ.

A racket that is not in the catalogue comes from a TOML file (:func:`racket_from_toml`, the
synth command's ``--racket-file``): the catalogue's fields with the unit in each key (those that
``wristshock racket check`` reads) and a ``[modes]`` table of the frame's modes in the manner
of Tables 2 and 3, to which the lab's FE frame is tuned (:mod:`lab.fe_model`).
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

GRIP_AXIS_M = 0.070  # Table 1: I_GR is about the grip axis 70 mm from the grip end


@dataclass(frozen=True)
class CatalogueRacket:
    """One column of Tables 1-3 (SI units)."""

    racket_id: str
    length_m: float
    face_area_m2: float
    mass_kg: float
    cg_from_butt_m: float
    I_GY_kg_m2: float
    I_GR_kg_m2: float  # as tabulated; may break the parallel-axis rule (IS-10 does)
    I_GX_kg_m2: float
    string_tension_lb: float | None
    reduced_mass_centre_kg: float | None
    face_centre_from_butt_m: float  # docs/physics.rst, derived from the reduced mass
    f_hz: tuple[float, ...]  # Table 2 (the catalogue's four modes), in order of frequency
    zeta: tuple[float, ...]  # Table 3
    #: the kind of each mode of f_hz ("bending", "torsion", "string_bed") for a racket of a
    #: file; None for the catalogue's, whose modes fe_model.TABLE2_MODE_MAP assigns
    mode_kinds: tuple[str, ...] | None = None
    #: where the racket came from: "" for the catalogue, the file's path otherwise
    source: str = ""

    @property
    def I_GR_parallel_axis_kg_m2(self) -> float:
        """I_GR that the parallel-axis rule gives from I_GY, M and the CG: I_GY + M d^2."""
        d = self.cg_from_butt_m - GRIP_AXIS_M
        return self.I_GY_kg_m2 + self.mass_kg * d * d

    @property
    def I_GR_consistent(self) -> bool:
        """True when the tabulated I_GR agrees with the parallel-axis rule within 2 %."""
        return abs(self.I_GR_kg_m2 / self.I_GR_parallel_axis_kg_m2 - 1.0) < 0.02

    def properties_for_recording(self) -> dict[str, float]:
        """The ``racket`` metadata record of docs/recording_format.rst.

        Catalogue values, in the table's units.

        Returns
        -------
        dict of str to float
            Field (its unit in the key: mm, g, g m^2, cm^2, lb) -> value; without
            ``string_tension_lb`` when it is unknown; a racket of a file adds
            ``face_centre_from_butt_mm`` and, when known, ``reduced_mass_centre_g``.
        """
        out = {
            "length_mm": self.length_m * 1e3,
            "mass_g": self.mass_kg * 1e3,
            "cg_from_butt_mm": self.cg_from_butt_m * 1e3,
            "I_GY_g_m2": self.I_GY_kg_m2 * 1e3,
            "I_GR_g_m2": self.I_GR_kg_m2 * 1e3,
            "grip_axis_from_butt_mm": GRIP_AXIS_M * 1e3,
            "I_GX_g_m2": self.I_GX_kg_m2 * 1e3,
            "face_area_cm2": self.face_area_m2 * 1e4,
            "string_tension_lb": self.string_tension_lb,
        } | self._face_centre_record()
        return {k: v for k, v in out.items() if v is not None}

    def _face_centre_record(self) -> dict[str, float]:
        """For a racket of a file, where its face centre is (a reader that does not know the
        racket needs it; the catalogue's rackets are known by their id)."""
        if not self.source:
            return {}
        out = {"face_centre_from_butt_mm": self.face_centre_from_butt_m * 1e3}
        if self.reduced_mass_centre_kg is not None:
            out["reduced_mass_centre_g"] = self.reduced_mass_centre_kg * 1e3
        return out


RACKETS: dict[str, CatalogueRacket] = {
    "IS-10": CatalogueRacket(
        "IS-10", 0.700, 740e-4, 0.241, 0.382, 11.2e-3, 36.7e-3, 1.51e-3, 55.0, 0.179, 0.509,
        (205.0, 400.0, 493.0, 532.0), (0.014, 0.012, 0.003, 0.013),
    ),
    "TSL": CatalogueRacket(
        "TSL", 0.710, 742e-4, 0.224, 0.379, 11.0e-3, 32.4e-3, 1.21e-3, 55.0, 0.152, 0.532,
        (200.0, 474.0, 557.0, 581.0), (0.011, 0.011, 0.005, 0.004),
    ),
    "EOS120A": CatalogueRacket(
        "EOS120A", 0.690, 760e-4, 0.292, 0.363, 14.0e-3, 39.0e-3, 1.78e-3, 79.0, 0.206, 0.504,
        (137.0, 322.0, 391.0, 605.0), (0.008, 0.013, 0.006, 0.002),
    ),
}


def get(racket_id: str) -> CatalogueRacket:
    """The catalogue entry of ``racket_id``.

    Parameters
    ----------
    racket_id : str
        A catalogue racket's id: ``IS-10``, ``TSL`` or ``EOS120A``.

    Returns
    -------
    CatalogueRacket
        Its column of Tables 1-3, in SI units.

    Raises
    ------
    ValueError
        When ``racket_id`` is not in the catalogue; the message names the known ids.
    """
    try:
        return RACKETS[racket_id]
    except KeyError:
        raise ValueError(
            f"racket must be one of {sorted(RACKETS)}, got {racket_id!r}"
        ) from None


# --------------------------------------------------------------------------- racket files
class RacketFileError(ValueError):
    """A racket file that the virtual lab cannot build: the message names the file, the field
    and the rule."""


MODE_KINDS = ("bending", "torsion", "string_bed")
#: the kinds of the rows of Tables 2 and 3 (IS-10's and TSL's), for a [modes] table without
#: ``kind``
TABLE2_KINDS = ("bending", "torsion", "bending", "string_bed")
#: fields in the unit of each key: (the SI factor, low, high) of the plausible range; the same
#: names and ranges as the predictor's racket files (``wristshock racket check``)
_FILE_FIELDS = {
    "length_mm": (1e-3, 300.0, 1000.0), "face_area_cm2": (1e-4, 100.0, 2000.0),
    "mass_g": (1e-3, 50.0, 1000.0), "cg_from_butt_mm": (1e-3, 100.0, 800.0),
    "I_GY_g_m2": (1e-3, 1.0, 100.0), "I_GX_g_m2": (1e-3, 0.1, 20.0),
    "I_GR_g_m2": (1e-3, 1.0, 300.0), "grip_axis_from_butt_mm": (1e-3, 0.0, 300.0),
    "first_frequency_hz": (1.0, 20.0, 2000.0), "string_tension_lb": (1.0, 20.0, 120.0),
    "reduced_mass_centre_g": (1e-3, 20.0, 1000.0),
    "face_centre_from_butt_mm": (1e-3, 200.0, 1000.0), "face_aspect_ratio": (1.0, 0.5, 3.0),
}
_FILE_REQUIRED = ("racket_id", "length_mm", "face_area_cm2", "mass_g", "cg_from_butt_mm",
                  "I_GY_g_m2", "I_GX_g_m2")
_FILE_TEXT = ("racket_id", "name", "source")
#: the modes a file's frame is tuned to lie in this band (Hz): below it is no racket's first
#: bending mode, above it the lab's strokes keep no mode (lab.strokes.F_MAX_HZ)
MODE_BAND_HZ = (20.0, 6000.0)


def racket_from_toml(path: str | os.PathLike) -> CatalogueRacket:
    """A racket of the virtual lab from a TOML file: the catalogue's fields and ``[modes]``.

    The fields are those of the predictor's racket files (``wristshock racket check``), with the
    unit in each key: ``racket_id``, ``length_mm``, ``face_area_cm2``, ``mass_g``,
    ``cg_from_butt_mm``, ``I_GY_g_m2``, ``I_GX_g_m2`` and either ``face_centre_from_butt_mm``
    or ``reduced_mass_centre_g`` (the face centre then follows from 1/M_r = 1/M + b^2/I_GY);
    optionally ``I_GR_g_m2`` (checked by the parallel-axis rule only, as Table 1's),
    ``string_tension_lb``, ``first_frequency_hz`` (must be the first bending mode's
    frequency), ``grip_axis_from_butt_mm`` (must be 70: the lab holds every racket there),
    ``face_aspect_ratio`` (read and not used: the lab's face ellipse runs from the face centre
    to the frame at the tip, as the catalogue's), ``name`` and ``source``. The fields may sit
    at the top level or in a ``[racket]`` table.

    ``[modes]`` is required: the rigid-body properties fix the frame's mass distribution, not
    its stiffness, which the lab tunes to the modes (:func:`lab.fe_model.build_racket_model`).
    It holds ``f_hz = [...]`` (free-free frequencies in order, Table 2) and ``zeta = [...]``
    (their damping ratios, Table 3), of one length, and optionally ``kind = [...]`` (each
    "bending", "torsion" or "string_bed"; without it the rows are Table 2's: the first
    bending, the first torsion, the second bending and the string-bed mode, as many as are
    given). At least the first bending mode (the lowest) and the first torsion mode; the
    bending and string-bed modes given are that family's lowest, without gaps, and so are the
    torsion modes.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file.

    Returns
    -------
    CatalogueRacket
        The racket in SI units, with ``mode_kinds`` set (the file's ``kind``, or Table 2's
        rows) and ``source`` the file's path. ``I_GR_kg_m2`` is the parallel-axis value
        I_GY + M d^2 (d from the grip axis at 70 mm to the CG) when the file gives no
        ``I_GR_g_m2``, and ``reduced_mass_centre_kg`` is None when it gives no
        ``reduced_mass_centre_g``.

    Raises
    ------
    RacketFileError
        A ValueError naming the file, the field and the rule.
    """
    path = Path(path)
    where = str(path)
    try:
        with open(path, "rb") as handle:
            data = tomllib.load(handle)
    except tomllib.TOMLDecodeError as exc:
        raise RacketFileError(f"{where}: not a TOML file ({exc})") from None
    except UnicodeDecodeError:
        raise RacketFileError(f"{where}: not a TOML file (it is not UTF-8 text)") from None
    data = dict(data)
    modes = data.pop("modes", None)
    if isinstance(data.get("racket"), dict):
        fields_ = dict(data.pop("racket"))
        if data:
            raise RacketFileError(f"{where}: unknown table or field(s) {sorted(data)} beside "
                                  "[racket] and [modes]")
    else:
        fields_ = data
    known = set(_FILE_FIELDS) | set(_FILE_TEXT)
    for key in fields_:
        if key not in known:
            raise RacketFileError(f"{where}: unknown field {key!r}; known fields are "
                                  f"{sorted(known)} and the table [modes]")
    missing = [key for key in _FILE_REQUIRED if key not in fields_]
    if missing:
        raise RacketFileError(f"{where}: required field(s) {missing} missing")
    for key in _FILE_TEXT:
        if key in fields_ and (not isinstance(fields_[key], str) or not fields_[key].strip()):
            raise RacketFileError(f"{where}: field {key!r} must be a non-empty string, got "
                                  f"{fields_[key]!r}")
    values = {}
    for key, (_, lo, hi) in _FILE_FIELDS.items():
        if key not in fields_:
            continue
        value = fields_[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise RacketFileError(f"{where}: field {key!r} must be a finite number (the unit "
                                  f"is in the key), got {value!r}")
        if not lo <= value <= hi:
            raise RacketFileError(f"{where}: field {key!r} = {value!r} is outside the plausible "
                                  f"range {lo:g} to {hi:g}; is it in another unit?")
        values[key] = float(value)
    rid = fields_["racket_id"].strip()
    if rid in RACKETS:
        raise RacketFileError(f"{where}: field 'racket_id' = {rid!r} is a catalogue racket's id; "
                              "a racket of a file needs its own (a reader would take the "
                              "catalogue's)")
    if "grip_axis_from_butt_mm" in values and values["grip_axis_from_butt_mm"] != 70.0:
        raise RacketFileError(f"{where}: field 'grip_axis_from_butt_mm' = "
                              f"{values['grip_axis_from_butt_mm']!r}: the virtual lab holds "
                              "every racket with its grip axis at 70 mm (Table 1's); give 70 "
                              "or leave it out")
    if "face_centre_from_butt_mm" not in values and "reduced_mass_centre_g" not in values:
        raise RacketFileError(f"{where}: give face_centre_from_butt_mm or reduced_mass_centre_g "
                              "(the face centre follows from the reduced mass at the centre)")
    mass = values["mass_g"] * 1e-3
    cg = values["cg_from_butt_mm"] * 1e-3
    i_gy = values["I_GY_g_m2"] * 1e-3
    m_r = values.get("reduced_mass_centre_g")
    if m_r is not None and not m_r < values["mass_g"]:
        raise RacketFileError(f"{where}: field 'reduced_mass_centre_g' = {m_r!r} must be below "
                              f"mass_g = {values['mass_g']!r}")
    if "face_centre_from_butt_mm" in values:
        centre = values["face_centre_from_butt_mm"] * 1e-3
    else:
        centre = cg + math.sqrt(i_gy * (1.0 / (m_r * 1e-3) - 1.0 / mass))
    if not GRIP_AXIS_M < cg < centre < values["length_mm"] * 1e-3:
        raise RacketFileError(f"{where}: the grip axis (70 mm), cg_from_butt_mm = "
                              f"{values['cg_from_butt_mm']!r}, the face centre "
                              f"({centre * 1e3:.1f} mm) and length_mm = {values['length_mm']!r} "
                              "must follow one another from the butt")
    f_hz, zeta, kinds = _modes_of(where, modes)
    bending = [f for f, k in zip(f_hz, kinds) if k == "bending"]
    if "first_frequency_hz" in values \
            and abs(values["first_frequency_hz"] / bending[0] - 1.0) > 0.005:
        raise RacketFileError(f"{where}: field 'first_frequency_hz' = "
                              f"{values['first_frequency_hz']!r} is not the first bending "
                              f"mode's [modes] f_hz = {bending[0]!r} (within 0.5 %)")
    i_gr_pa = i_gy + mass * (cg - GRIP_AXIS_M) ** 2
    i_gr = values["I_GR_g_m2"] * 1e-3 if "I_GR_g_m2" in values else i_gr_pa
    return CatalogueRacket(
        rid, values["length_mm"] * 1e-3, values["face_area_cm2"] * 1e-4, mass, cg, i_gy, i_gr,
        values["I_GX_g_m2"] * 1e-3, values.get("string_tension_lb"),
        None if m_r is None else m_r * 1e-3, centre, f_hz, zeta, kinds, where)


def _modes_of(where: str, modes) -> tuple[tuple[float, ...], tuple[float, ...], tuple[str, ...]]:
    """The ``[modes]`` table's frequencies, damping ratios and kinds, checked."""
    if modes is None:
        raise RacketFileError(
            f"{where}: the table [modes] is missing: the virtual lab tunes the racket's frame "
            "to its modes (f_hz = [...] and zeta = [...], as Tables 2 and 3); the rigid-body "
            "fields fix its mass, not its stiffness")
    if not isinstance(modes, dict):
        raise RacketFileError(f"{where}: [modes] must be a table (f_hz = [...], zeta = [...]), "
                              f"got {modes!r}")
    unknown = sorted(set(modes) - {"f_hz", "zeta", "kind"})
    if unknown:
        raise RacketFileError(f"{where}: unknown field(s) {unknown} in [modes]; known: f_hz, "
                              "zeta, kind")
    for key in ("f_hz", "zeta"):
        if key not in modes:
            raise RacketFileError(f"{where}: [modes] {key} is missing (f_hz = [...] and "
                                  "zeta = [...], one entry a mode)")
    arrays = {}
    for key in ("f_hz", "zeta"):
        value = modes[key]
        if not isinstance(value, list) or not value or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in value):
            raise RacketFileError(f"{where}: [modes] {key} must be a non-empty list of finite "
                                  f"numbers, got {value!r}")
        arrays[key] = tuple(float(v) for v in value)
    f_hz, zeta = arrays["f_hz"], arrays["zeta"]
    if len(f_hz) != len(zeta):
        raise RacketFileError(f"{where}: [modes] f_hz and zeta must have one entry a mode, got "
                              f"{len(f_hz)} and {len(zeta)}")
    lo, hi = MODE_BAND_HZ
    if not all(lo <= f <= hi for f in f_hz) or any(b <= a for a, b in zip(f_hz, f_hz[1:])):
        raise RacketFileError(f"{where}: [modes] f_hz must rise strictly, each within {lo:g} to "
                              f"{hi:g} Hz, got {list(f_hz)}")
    if not all(0.0 < z < 1.0 for z in zeta):
        raise RacketFileError(f"{where}: [modes] zeta must satisfy 0 < zeta < 1 for each mode "
                              f"(a ratio, not a percentage), got {list(zeta)}")
    if "kind" in modes:
        kinds = modes["kind"]
        if not isinstance(kinds, list) or len(kinds) != len(f_hz) \
                or not all(k in MODE_KINDS for k in kinds):
            raise RacketFileError(f"{where}: [modes] kind must list one of {list(MODE_KINDS)} for "
                                  f"each of the {len(f_hz)} modes, got {kinds!r}")
        kinds = tuple(kinds)
    else:
        if len(f_hz) > len(TABLE2_KINDS):
            raise RacketFileError(f"{where}: [modes] has {len(f_hz)} modes; beyond Table 2's "
                                  f"four ({', '.join(TABLE2_KINDS)}) give kind = [...]")
        kinds = TABLE2_KINDS[:len(f_hz)]
    if kinds[0] != "bending" or "torsion" not in kinds:
        raise RacketFileError(f"{where}: [modes] must hold the first bending mode, as the lowest "
                              f"mode, and the first torsion mode; got kinds {list(kinds)}")
    if kinds.count("string_bed") > 1:
        raise RacketFileError(f"{where}: [modes] kind holds one string_bed mode at most (the "
                              f"lab's string bed has one), got {list(kinds)}")
    return f_hz, zeta, kinds
