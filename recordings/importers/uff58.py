"""Universal File Format dataset 58 time records (ASCII ``58`` and binary ``58b``).

Parsing is done by ``pyuff`` (ladisk/pyuff), which reads both forms to the same fields. This
module keeps the time records (function type 1), checks that they share one clock, and
passes on what the header says about each record's quantity and unit:

- the quantity hint comes from the ordinate's specific data type (12 acceleration,
  13 excitation force, 9 reaction force; anything else, such as 21 sound pressure, is passed
  on by name so that the mapping can refuse it unless the user says otherwise);
- the unit label is the ordinate's axis units label (``NONE`` counts as no label);
- the rate is 1/abscissa increment, rounded as :mod:`._rate` explains (the header writes
  the increment with six significant digits: 1.52588E-05 s -> 65,536 Hz).

Records are the columns; record ``k`` (1-based, in file order among the dataset 58 records)
is called ``"k"``, and also by its response entity name when that is unique (``Mic 01``).
"""

from __future__ import annotations

import datetime as dt
import math
from pathlib import Path

import numpy as np
import pyuff

from recordings.importers._rate import half_ulp_of_float, rate_from_period
from recordings.importers._source import (
    ImportFileError,
    SourceColumn,
    SourceData,
    check_finite,
    check_readable,
)
from recordings.importers._time import epoch_ns

#: UFF "specific data type" codes (dataset 58, record 8-11, field 1) -> quantity name
SPECIFIC_DATA_TYPES = {
    0: "unknown", 1: "general", 2: "stress", 3: "strain", 5: "temperature", 6: "heat flux",
    8: "displacement", 9: "force", 11: "velocity", 12: "acceleration", 13: "force",
    15: "pressure", 16: "mass", 17: "time", 18: "frequency", 19: "rpm", 20: "order",
    21: "sound pressure", 22: "sound intensity", 23: "sound power",
}
_FUNCTION_TYPES = {0: "general or unknown", 1: "time response", 2: "auto spectrum",
                   3: "cross spectrum", 4: "frequency response function", 5: "transmissibility",
                   6: "coherence", 7: "auto correlation", 8: "cross correlation",
                   9: "power spectral density", 10: "energy spectral density",
                   11: "probability density function", 12: "spectrum",
                   13: "cumulative frequency distribution", 14: "peaks valley",
                   15: "stress/cycles", 16: "strain/cycles", 17: "orbit", 18: "mode indicator",
                   19: "force pattern", 20: "partial power", 21: "partial coherence",
                   22: "eigenvalue", 23: "eigenvector", 24: "shock response spectrum",
                   25: "finite impulse response filter", 26: "multiple coherence",
                   27: "order function", 28: "phase compensation"}
_DIRECTIONS = {0: "scalar", 1: "+X", 2: "+Y", 3: "+Z", -1: "-X", -2: "-Y", -3: "-Z",
               4: "+RX", 5: "+RY", 6: "+RZ", -4: "-RX", -5: "-RY", -6: "-RZ"}


def _label(text) -> str | None:
    text = "" if text is None else str(text).strip()
    return None if text.upper() in ("", "NONE") else text


def _read_sets(path: Path) -> tuple[list[dict], list[int]]:
    """The dataset 58 records of the file, and the types of the other datasets."""
    try:
        uff = pyuff.UFF(str(path))
        types = list(uff.get_set_types())
    except Exception as exc:  # noqa: BLE001 - pyuff raises bare Exceptions when it cannot parse
        raise ImportFileError(path, f"not a readable UFF file ({type(exc).__name__}: {exc})"
                              ) from None
    wanted = [i for i, t in enumerate(types) if int(t) == 58]
    if not wanted:
        raise ImportFileError(path, f"holds no dataset 58 (it has datasets "
                                    f"{sorted({int(t) for t in types})})")
    sets = []
    for i in wanted:
        try:
            sets.append(uff.read_sets(i))
        except Exception as exc:  # noqa: BLE001 - as above, pyuff's parse errors are bare
            raise ImportFileError(path, f"dataset 58 number {len(sets) + 1} not readable "
                                        f"({type(exc).__name__}: {exc})") from None
    return sets, [int(t) for t in types if int(t) != 58]


def _parse_id_date(text: str) -> tuple[str, int] | None:
    """UFF id line 3 commonly holds ``DD-Mon-YY HH:MM:SS``; anything else -> None."""
    for fmt in ("%d-%b-%y %H:%M:%S", "%d-%b-%Y %H:%M:%S", "%Y-%m-%d %H:%M:%S"):
        try:
            moment = dt.datetime.strptime(text.strip(), fmt)
        except ValueError:
            continue
        return moment.isoformat(), epoch_ns(moment)
    return None


def read_uff58(path) -> SourceData:
    """Read the dataset 58 time records of a UFF file (ASCII or binary) into SourceData.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    SourceData
        One column a record (named ``"1"``, ``"2"`` ...; float64, with the ordinate's units
        label and quantity hint), the rate in Hz from the abscissa increment, ``t0_s`` the
        abscissa's start in seconds, and the start time from id line 3 when it holds a date.

    Raises
    ------
    ImportFileError
        (A ValueError.) When the file is no UFF, has no dataset 58, a record is not a time
        record (function type 1: FRFs and spectra are not recordings), is complex, has an
        uneven or non-time abscissa, or the records do not share one clock.
    """
    path = check_readable(path)
    sets, others = _read_sets(path)
    notes = []
    if others:
        notes.append(f"datasets other than 58 are not imported: {sorted(set(others))}")
    columns = []
    clock = None
    names = [_label(s.get("rsp_ent_name")) for s in sets]
    for k, rec in enumerate(sets, start=1):
        where = f"UFF record {k}"
        func = int(rec.get("func_type", -1))
        if func != 1:
            raise ImportFileError(
                path, f"{where} is a {_FUNCTION_TYPES.get(func, 'function type ' + str(func))} "
                      f"(function type {func}), not a time record (function type 1)",
                hint="only time records become recordings; FRFs go to `wristshock ident`")
        if int(rec.get("ord_data_type", 2)) not in (2, 4):
            raise ImportFileError(path, f"{where} is complex (ordinate data type "
                                        f"{rec.get('ord_data_type')}); a time record is real")
        abscissa = int(rec.get("abscissa_spec_data_type", 17))
        if abscissa not in (0, 17):
            raise ImportFileError(path, f"{where}: the abscissa is "
                                        f"{SPECIFIC_DATA_TYPES.get(abscissa, abscissa)}, not time")
        values = np.asarray(rec["data"])
        if np.iscomplexobj(values):
            raise ImportFileError(path, f"{where} is complex; a time record is real")
        values = values.astype(np.float64)
        n = values.size
        inc = float(rec.get("abscissa_inc", 0.0))
        x0 = float(rec.get("abscissa_min", 0.0))
        if int(rec.get("abscissa_spacing", 1)) != 1:
            x = np.asarray(rec.get("x", []), dtype=np.float64)
            steps = np.diff(x)
            if x.size != n or n < 2 or np.ptp(steps) > 1e-6 * abs(np.mean(steps)):
                raise ImportFileError(path, f"{where} has an uneven abscissa; a recording "
                                            "needs a uniform sample clock")
            inc, x0 = float(np.mean(steps)), float(x[0])
        if not (math.isfinite(inc) and inc > 0):
            raise ImportFileError(path, f"{where}: abscissa increment {inc!r} s is not positive")
        this_clock = (n, inc, x0)
        if clock is None:
            clock = this_clock
        elif this_clock != clock:
            raise ImportFileError(path, f"{where} has {n} samples, increment {inc!r} s, start "
                                        f"{x0!r} s, record 1 has {clock[0]}, {clock[1]!r} s, "
                                        f"{clock[2]!r} s; a recording needs one sample clock")
        name = str(k)
        check_finite(path, name, values)
        ent = names[k - 1]
        aliases = (ent,) if ent and names.count(ent) == 1 and ent != name else ()
        ordinate = int(rec.get("ordinate_spec_data_type", 0))
        hint = SPECIFIC_DATA_TYPES.get(ordinate, f"specific data type {ordinate}")
        if hint in ("unknown", "general"):
            hint = None
        direction = _DIRECTIONS.get(int(rec.get("rsp_dir", 0)), str(rec.get("rsp_dir")))
        desc = (f"UFF record {k} {ent or ''!r}, node {rec.get('rsp_node')} {direction}, "
                f"ordinate {_label(rec.get('ordinate_axis_lab')) or '?'} (data type {ordinate})")
        columns.append(SourceColumn(
            name=name, values=values, unit_label=_label(rec.get("ordinate_axis_units_lab")),
            unit_origin="the UFF ordinate units label", quantity_hint=hint, aliases=aliases,
            description=desc))

    n, inc, x0 = clock
    fs_hz, rate_note = rate_from_period(inc, half_ulp_of_float(inc))
    if rate_note:
        rate_note = f"abscissa increment: {rate_note}"
    start_time = _parse_id_date(str(sets[0].get("id3", "")))
    form = "binary 58b" if int(sets[0].get("binary", 0)) else "ASCII 58"
    detail = f"UFF dataset 58 ({form}), {len(sets)} time record(s)"
    id1 = _label(sets[0].get("id1"))
    metadata = {"description": id1} if id1 else {}
    return SourceData(path=Path(path), format="uff58", format_detail=detail,
                      columns=tuple(columns), fs_hz=fs_hz, rate_note=rate_note, t0_s=x0,
                      start_time=start_time, metadata=metadata, notes=tuple(notes))
