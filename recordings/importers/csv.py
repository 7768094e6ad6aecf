"""Delimited text with a header row (``.csv``, ``.tsv``, ``.txt``).

The file has one header row of column names, then one row a sample. A column name may carry
its unit in brackets or parentheses, ``hammer [N]`` or ``G (m/s^2)``; the column is then
called ``hammer`` and ``N`` is its unit label. The clock is either

- a time column, by default the first column called ``t_s``, ``t``, ``time``, ``time_s``
  or ``seconds`` (any case; a unit ``s``/``ms``/``us`` in brackets or a ``_ms`` suffix is
  honoured), or the one named by ``time_column``; it must be uniform (to half a unit of its
  last written digit plus 1 % of a period) and its rate is rounded as :mod:`._rate` says; or
- ``rate_hz``, given by the user, when there is no time column.

The delimiter is sniffed (``,``, ``;``, tab, space) unless given; lines starting with ``#``
are comments. A column written with a decimal comma (``;``-separated European files) is
read as such, with a note. Empty or non-numeric cells are refused with their row. Parsing is
pandas' ``read_csv`` (C engine, all cells as text so that the error can quote the cell).
"""

from __future__ import annotations

import csv as _stdlib_csv
import math
import re
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from recordings.importers._rate import half_ulp_of_text, rate_from_period
from recordings.importers._source import ImportFileError, SourceColumn, SourceData, check_readable

TIME_COLUMN_NAMES = ("t_s", "t", "time", "time_s", "seconds", "t_ms", "time_ms")
_TIME_UNITS = {"s": 1.0, "sec": 1.0, "seconds": 1.0, "ms": 1e-3, "us": 1e-6, "\u00b5s": 1e-6}
_HEADER_UNIT = re.compile(r"^(?P<name>.*?)\s*[\[(]\s*(?P<unit>[^\])]*?)\s*[\])]\s*$")
_SNIFF_BYTES = 64 * 1024


def split_header(text: str) -> tuple[str, str | None]:
    """``'hammer [N]'`` -> ``('hammer', 'N')``; ``'F'`` -> ``('F', None)``.

    Parameters
    ----------
    text : str
        A column heading; the unit may be in brackets or parentheses at its end.

    Returns
    -------
    name : str
        The heading without the unit, stripped of blanks (the whole heading when there is
        no unit, or nothing before it).
    unit : str or None
        The unit label; None when the heading gives none (or empty brackets).
    """
    text = str(text).strip()
    match = _HEADER_UNIT.match(text)
    if match and match["name"]:
        return match["name"].strip(), (match["unit"].strip() or None)
    return text, None


def _sniff_delimiter(path: Path) -> str:
    with open(path, encoding="utf-8-sig", errors="replace", newline="") as fh:
        sample = fh.read(_SNIFF_BYTES)
    lines = [ln for ln in sample.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ImportFileError(path, "the file is empty (no header row)")
    try:
        return _stdlib_csv.Sniffer().sniff("\n".join(lines[:50]), delimiters=",;\t ").delimiter
    except _stdlib_csv.Error:
        return ","


def _check_one_column(path: Path, delimiter: str, header: str) -> None:
    """A given delimiter that leaves the header one column, where the file's own separator
    (sniffed) gives several: the delimiter is wrong, say so (a one-column file is fine)."""
    sniffed = _sniff_delimiter(path)
    if sniffed != delimiter and len(header.split(sniffed)) > 1:
        raise ImportFileError(path, f"--delimiter {delimiter!r} gives one column, the whole "
                                    f"header {header!r}",
                              hint=f"the rows look separated by {sniffed!r}: give --delimiter "
                                   f"{sniffed!r}, or leave it out to have it recognized")


def _to_numbers(path, name: str, cells: pd.Series, delimiter: str
                ) -> tuple[np.ndarray, bool]:
    """The column as float64, and whether it was read with a decimal comma."""
    values = pd.to_numeric(cells.str.strip(), errors="coerce").to_numpy(dtype=np.float64)
    comma = False
    if np.isnan(values).any() and delimiter != ",":
        alt = pd.to_numeric(cells.str.strip().str.replace(",", ".", regex=False),
                            errors="coerce").to_numpy(dtype=np.float64)
        if np.isnan(alt).sum() < np.isnan(values).sum():
            values, comma = alt, True
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        row = int(bad[0])
        raise ImportFileError(path, f"{bad.size} cell(s) are empty or not numbers, the first "
                                    f"in data row {row + 1}: {cells.iloc[row]!r}", column=name,
                              hint="a recording may not hold NaN; fix or cut the file")
    return values, comma


def _time_factor(path, header: str, name: str, unit: str | None) -> float:
    if unit is None:
        lower = name.lower()
        unit = "ms" if lower.endswith("_ms") else "us" if lower.endswith("_us") else "s"
    factor = _TIME_UNITS.get(unit.strip().lower())
    if factor is None:
        raise ImportFileError(path, f"the time column's unit {unit!r} is not one of "
                                    f"{list(_TIME_UNITS)}", column=header)
    return factor


def read_csv(path, *, time_column: str | None = None, rate_hz: float | None = None,
             delimiter: str | None = None) -> SourceData:
    """Read a delimited text file with a header row into :class:`SourceData`.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    time_column : str, optional
        The name of the time column (its heading, or the name before its unit); by default
        the first column with one of the names of :data:`TIME_COLUMN_NAMES`. ``""`` means:
        there is none (use ``rate_hz``).
    rate_hz : float, optional
        The sample rate in Hz, for a file without a time column. With a time column it must
        agree with it to 0.1 % and then replaces the rate derived from it.
    delimiter : str, optional
        The column separator; sniffed when None.

    Returns
    -------
    SourceData
        The data columns (float64, in file order, the time column left out), the rate in
        Hz and ``t0_s``, the time column's first time in seconds (0 without one).

    Raises
    ------
    ImportFileError
        (A ValueError.) When there is no header or no data, a cell is not a number, the time
        column is missing, not increasing or not uniform, or ``rate_hz`` disagrees.
    """
    path = check_readable(path)
    if rate_hz is not None and not (math.isfinite(float(rate_hz)) and float(rate_hz) > 0):
        raise ImportFileError(path, f"--rate must be a positive number of Hz, got {rate_hz!r}")
    given = delimiter
    delimiter = delimiter or _sniff_delimiter(path)
    table, headers = _read_table(path, delimiter)
    if given is not None and len(headers) == 1:
        _check_one_column(path, given, headers[0])
    split = {h: split_header(h) for h in headers}
    notes = []
    time_header = _time_header(path, headers, split, time_column)
    fs_hz, rate_note, t0_s = None, None, 0.0
    if time_header is not None:
        fs_hz, rate_note, t0_s, comma = _clock(path, table[time_header], time_header,
                                               split[time_header], delimiter, rate_hz)
        if comma:
            notes.append(f"column {time_header!r} read with a decimal comma")
    elif rate_hz is not None:
        fs_hz = float(rate_hz)
    else:
        raise ImportFileError(path, "no time column and no sample rate",
                              hint=f"name the time column ({', '.join(TIME_COLUMN_NAMES)}), "
                                   f"or give it with --time-column NAME, or give --rate HZ")

    columns = []
    names_seen = set()
    for h in headers:
        if h == time_header:
            continue
        name, unit = split[h]
        if name in names_seen:
            name = h  # two columns share the name before the unit: keep the full header
        names_seen.add(name)
        values, comma = _to_numbers(path, h, table[h], delimiter)
        if comma:
            notes.append(f"column {h!r} read with a decimal comma")
        aliases = (h,) if h != name else ()
        columns.append(SourceColumn(name=name, values=values, unit_label=unit,
                                    unit_origin="the unit in the CSV header", aliases=aliases,
                                    description=f"CSV column {h!r}"))
    if not columns:
        raise ImportFileError(path, "no data columns besides the time column")
    detail = f"delimited text (delimiter {delimiter!r}), {len(columns)} column(s)"
    return SourceData(path=Path(path), format="csv", format_detail=detail,
                      columns=tuple(columns), fs_hz=fs_hz, rate_note=rate_note, t0_s=t0_s,
                      notes=tuple(notes))


def _read_table(path: Path, delimiter: str) -> tuple[pd.DataFrame, list[str]]:
    """The cells as text and the header row (a trailing empty column dropped)."""
    try:
        table = pd.read_csv(path, sep=delimiter, dtype=str, keep_default_na=False,
                            comment="#", skipinitialspace=True, encoding="utf-8-sig",
                            skip_blank_lines=True)
    except pd.errors.EmptyDataError:
        raise ImportFileError(path, "the file is empty (no header row)") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ImportFileError(path, f"not a delimited table with delimiter {delimiter!r} "
                                    f"({str(exc).strip()})") from None
    headers = [str(h) for h in table.columns]
    # a trailing delimiter makes an empty last column; drop it if it is empty throughout
    if headers and headers[-1].startswith("Unnamed") and (table[headers[-1]] == "").all():
        table = table.drop(columns=headers[-1])
        headers = headers[:-1]
    if not headers:
        raise ImportFileError(path, "no columns")
    numeric_headers = [h for h in headers if _is_number(h)]
    if len(numeric_headers) == len(headers):
        raise ImportFileError(path, f"the first row {headers} is numbers, not a header",
                              hint="add a header row naming the columns, e.g. "
                                   "t_s,hammer [N],G [m/s^2]")
    if len(table) == 0:
        raise ImportFileError(path, "the file has a header but no data rows")
    return table, headers


def _time_header(path: Path, headers: list[str], split: dict, time_column) -> str | None:
    """The time column: the one asked for, else the first with a time name ("" : none)."""
    if time_column is None:
        for h in headers:
            if split[h][0].lower() in TIME_COLUMN_NAMES:
                return h
        return None
    if time_column == "":
        return None
    matches = [h for h in headers if time_column in (h, split[h][0])]
    if not matches:
        raise ImportFileError(path, f"no time column {time_column!r}",
                              hint=f"the columns are {headers}")
    return matches[0]


class _Clock(NamedTuple):
    """The sample clock a time column states."""

    fs_hz: float
    rate_note: str | None    # what was said about the rate (None: nothing to say)
    t0_s: float              # the column's first time
    decimal_comma: bool      # the column is written with a decimal comma


def _clock(path: Path, cells: pd.Series, time_header: str, name_unit, delimiter: str,
           rate_hz) -> _Clock:
    """The sample clock a time column states (:class:`_Clock`).

    The column must increase, in uniform steps (to the resolution it is written with) and
    without drift; ``rate_hz``, when given, must agree with it to 0.1 % and replaces it.
    """
    name, unit = name_unit
    factor = _time_factor(path, time_header, name, unit)
    t, comma = _to_numbers(path, time_header, cells, delimiter)
    t = t * factor
    if t.size < 2:
        raise ImportFileError(path, "one row only: a time column cannot give a rate",
                              column=time_header, hint="give the rate with --rate HZ")
    steps = np.diff(t)
    if not (steps > 0).all():
        row = int(np.flatnonzero(steps <= 0)[0]) + 2
        raise ImportFileError(path, f"time does not increase at data row {row} "
                                    f"({cells.iloc[row - 2]!r} then {cells.iloc[row - 1]!r})",
                              column=time_header)
    # the resolution the time is written with: the finest of the first and last rows
    # (a number printed with trailing zeros dropped shows fewer digits than it has)
    rows = sorted(set(range(min(100, t.size))) | set(range(max(t.size - 100, 0), t.size)))
    half_ulp = min(half_ulp_of_text(cells.iloc[i].strip().replace(",", "."))
                   for i in rows if t[i] != 0) * factor
    # each step against the typical one first (names the row where the clock breaks),
    # then the whole column against the rate derived from its ends
    typical = float(np.median(steps))
    step_tol = 2.02 * half_ulp + 0.01 * typical
    bad = np.flatnonzero(np.abs(steps - typical) > step_tol)
    if bad.size:
        row = int(bad[0]) + 2
        raise ImportFileError(
            path, f"time is not uniformly sampled: data row {row} is at "
                  f"{cells.iloc[row - 1].strip()}, {steps[row - 2]:.6g} s after the row "
                  f"before, the typical step is {typical:.6g} s", column=time_header,
            hint="a recording needs one uniform sample clock: resample the data first")
    period = (t[-1] - t[0]) / (t.size - 1)
    fs_from_time, rate_note = rate_from_period(period, 2 * half_ulp / (t.size - 1))
    if rate_note:
        rate_note = f"time column {time_header!r}: {rate_note}"
    expected = t[0] + np.arange(t.size) / fs_from_time
    tolerance = 1.01 * half_ulp + 0.01 / fs_from_time
    off = np.abs(t - expected)
    if off.max() > tolerance:
        row = int(np.argmax(off > tolerance))
        raise ImportFileError(
            path, f"time drifts from a uniform clock: data row {row + 1} is at "
                  f"{t[row]:.9g} s, the clock of {fs_from_time:.9g} Hz puts it at "
                  f"{expected[row]:.9g} s", column=time_header,
            hint="a recording needs one uniform sample clock: resample the data first")
    fs_hz = fs_from_time
    if rate_hz is not None:
        if abs(float(rate_hz) - fs_from_time) > 1e-3 * fs_from_time:
            raise ImportFileError(path, f"--rate {rate_hz:g} Hz disagrees with the time "
                                        f"column, which gives {fs_from_time:.9g} Hz",
                                  column=time_header)
        if float(rate_hz) != fs_from_time:
            rate_note = (f"rate {float(rate_hz):g} Hz as given (the time column "
                         f"{time_header!r} gives {fs_from_time:.9g} Hz)")
        fs_hz = float(rate_hz)
    return _Clock(fs_hz, rate_note, float(t[0]), comma)


def _is_number(text: str) -> bool:
    try:
        float(str(text).replace(",", "."))
    except ValueError:
        return False
    return True
