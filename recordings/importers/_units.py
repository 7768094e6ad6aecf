"""The units an imported column may be in, and their factors to the recording's SI units.

wristshock-daq/1 records two quantities: force in N and acceleration in m/s^2. A column's
unit must be one of the units of its quantity below; anything else is refused, never guessed.
In particular ``g`` is an acceleration unit (standard gravity, 9.80665 m/s^2) and never a
force: a force channel labelled ``g`` (LabVIEW's default for some channel types) is refused
until the user states the real unit.

No units library is used: pint would do the arithmetic, but the job here is the opposite of
a general units library, a short closed list of what each quantity may be, so that a
plausible-but-wrong label is an error and not a conversion.
"""

from __future__ import annotations

STANDARD_GRAVITY_M_S2 = 9.80665
LBF_N = 4.4482216152605

#: the unit each quantity is recorded in
RECORDED_UNIT = {"force": "N", "acceleration": "m/s^2"}

#: accepted units per quantity: canonical spelling -> factor to the recorded unit
UNITS = {
    "force": {"N": 1.0, "kN": 1e3, "mN": 1e-3, "lbf": LBF_N, "kgf": STANDARD_GRAVITY_M_S2},
    "acceleration": {"m/s^2": 1.0, "mm/s^2": 1e-3, "g": STANDARD_GRAVITY_M_S2},
}

# Other spellings seen in DAQ files (matched exactly, after removing spaces: case matters,
# ``mN`` is not ``MN``), mapped to the canonical spelling above.
_ALIASES = {
    "newton": "N", "newtons": "N", "Newton": "N", "lb": "lbf", "LBF": "lbf", "Lbf": "lbf",
    "kp": "kgf",
    "m/s2": "m/s^2", "m/s**2": "m/s^2", "m/s\u00b2": "m/s^2", "m/s/s": "m/s^2", "ms^-2": "m/s^2",
    "m*s^-2": "m/s^2", "ms-2": "m/s^2", "M/S^2": "m/s^2", "M/S2": "m/s^2",
    "mm/s2": "mm/s^2", "mm/s**2": "mm/s^2", "mm/s\u00b2": "mm/s^2",
    "gn": "g", "g0": "g", "g_n": "g",
}

QUANTITIES = tuple(RECORDED_UNIT)
_QUANTITY_ALIASES = {"force": "force", "acceleration": "acceleration", "accel": "acceleration",
                     "acc": "acceleration"}


def canonical_unit(text: str) -> str:
    """The canonical spelling of a unit, or the text (spaces removed) when it is unknown."""
    key = "".join(text.split())
    for units in UNITS.values():
        if key in units:
            return key
    return _ALIASES.get(key, key)


def canonical_quantity(text: str) -> str | None:
    """``force`` / ``acceleration`` for the accepted spellings, else None."""
    return _QUANTITY_ALIASES.get(text.strip().lower())


def quantity_of_unit(unit: str) -> str | None:
    """The quantity a unit names without doubt, or None.

    ``N`` names force and ``m/s^2`` names acceleration. ``g`` names none: in a DAQ file it
    is as likely a mislabelled force (or grams) as an acceleration, so the user must say.
    """
    unit = canonical_unit(unit)
    if unit == "g":
        return None
    for quantity, units in UNITS.items():
        if unit in units:
            return quantity
    return None


def factor_to_recorded(quantity: str, unit: str) -> float | None:
    """Factor from ``unit`` to the quantity's recorded unit, or None if ``unit`` is not a
    unit of ``quantity``."""
    return UNITS[quantity].get(canonical_unit(unit))


def accepted_units(quantity: str) -> str:
    return ", ".join(UNITS[quantity])
