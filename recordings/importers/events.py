"""Events from a CSV file: the strokes of a session, or the points a roving hammer strikes.

One header row, then one row an event; lines starting with ``#`` and blank lines are skipped;
the delimiter is sniffed (``,``, ``;``, tab) unless given.

===============  ============================================================================
kind             columns
===============  ============================================================================
``strokes``      ``t_s``, ``relative_speed_m_s``, ``impact_x_mm``, ``impact_y_mm`` (required);
                 ``label``, ``ball_speed_m_s``, ``racket_speed_m_s``, ``notes`` (optional, a
                 cell may be empty) -> ``/events/stroke``, ``log_time`` the annotated impact
``hammer_test``  ``t_s``, ``point`` -> ``/events/point``: from ``t_s`` on the hammer strikes
                 ``point`` (one of the recording's points)
===============  ============================================================================

Notes
-----
``t_s`` is on the data file's clock: the time of its time column (a CSV's ``t_s``, an
``.lvm``'s X values), or ``n / fs`` for sample ``n`` of a file without one. The recording's
clock starts at the file's first sample (``t0_s``), so an event at file time ``t_s`` is at
``t_s - t0_s`` in the recording, and it must fall inside the data: ``t0_s <= t_s <= t0_s +
n / fs``.

The columns, their types and the required ones are those of the format's JSON schemas
(:data:`recordings.schema.EVENT_SCHEMAS`, which the writer and the reader check every event
against); each row's payload is validated against its schema with ``jsonschema`` before
anything is written, so that an error names the row and the column.

The file is read with the standard library's ``csv`` reader rather than pandas: it keeps the
line number of every row (comments and blank lines included), which the errors give.
"""

from __future__ import annotations

import csv as _stdlib_csv
import dataclasses
import math
from pathlib import Path

import jsonschema

from recordings.importers._source import ImportFileError, check_readable
from recordings.rules import stroke_problems
from recordings.schema import EVENT_SCHEMAS

_TOPIC = {"strokes": "stroke", "hammer_test": "point"}
_OTHER_KIND = {"strokes": "hammer_test", "hammer_test": "strokes"}


def _columns(kind: str) -> tuple[tuple[str, ...], tuple[str, ...], dict[str, str]]:
    """``(required, optional, type of each)`` of ``kind``'s events file, from the schema."""
    schema = EVENT_SCHEMAS[f"/events/{_TOPIC[kind]}"][1]
    types = {"t_s": "number"} | {k: v["type"] for k, v in schema["properties"].items()}
    required = ("t_s", *schema["required"])
    optional = tuple(k for k in schema["properties"] if k not in required)
    return required, optional, types


class EventsFileError(ImportFileError):
    """An events file that cannot be imported.

    It names the file, the row (with its line in the file) and the column, what was found
    and the rule.

    Parameters
    ----------
    path : str or os.PathLike
        The events file.
    message : str
        What is wrong, in words.
    row : int, optional
        The data row, 1 for the first after the header.
    line : int, optional
        The row's line in the file, 1 for the first (comments and blank lines counted).
    column : str, optional
        The column at fault.
    found : str, optional
        The offending cell, as written.
    hint : str, optional
        How to go on.
    """

    def __init__(self, path, message: str, *, row: int | None = None, line: int | None = None,
                 column: str | None = None, found: str | None = None, hint: str | None = None):
        self.row, self.line = row, line
        where = ""
        if row is not None:
            where = f"row {row} (line {line})" if line is not None else f"row {row}"
        if column is not None:
            where += (", " if where else "") + f"column {column!r}"
        super().__init__(path, f"{where}: {message}" if where else message, found=found,
                         hint=hint)
        self.column = column
        self.message = message

    def __reduce__(self):
        return (_rebuild, (type(self), self.path, self.message, self.row, self.line,
                           self.column, self.found, self.hint))


def _rebuild(cls, path, message, row, line, column, found, hint):
    return cls(path, message, row=row, line=line, column=column, found=found, hint=hint)


@dataclasses.dataclass(frozen=True)
class FileEvent:
    """One event of an events file, ready for :meth:`recordings.Writer.write_event`.

    ``topic_name`` is ``stroke`` or ``point``; ``t_s`` is on the recording's clock (seconds
    from its first sample); ``row`` and ``line`` locate it in the file.
    """

    topic_name: str
    t_s: float
    payload: dict
    row: int
    line: int


def _sniff(path: Path, text: str) -> str:
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise EventsFileError(path, "the file is empty (no header row)")
    try:
        return _stdlib_csv.Sniffer().sniff("\n".join(lines[:50]), delimiters=",;\t").delimiter
    except _stdlib_csv.Error:
        return ","


def _rows(path: Path, delimiter: str | None) -> tuple[list[str], list[tuple[int, list[str]]], str]:
    """The header and the data rows with their line numbers (comments and blanks skipped)."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise EventsFileError(path, "not a text file (not UTF-8); an events file is CSV "
                                    "text with a header row such as t_s,relative_speed_m_s,..."
                              ) from None
    delimiter = delimiter or _sniff(path, text)
    header, rows = None, []
    for line_no, cells in enumerate(_stdlib_csv.reader(text.splitlines(), delimiter=delimiter),
                                    start=1):
        if not cells or not "".join(cells).strip() or cells[0].lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in cells]
        if header is None:
            header = cells
        else:
            rows.append((line_no, cells))
    if header is None:
        raise EventsFileError(path, "the file is empty (no header row)")
    return header, rows, delimiter


def _check_header(path: Path, header: list[str], kind: str, delimiter: str) -> None:
    required, optional, _ = _columns(kind)
    known = required + optional
    if len(header) == 1 and len(required) > 1:
        raise EventsFileError(path, f"the header {header[0]!r} is one column with delimiter "
                                    f"{delimiter!r}", hint=f"the columns of a {kind} events "
                                                           f"file are {list(known)}")
    other_required, other_optional, _ = _columns(_OTHER_KIND[kind])
    for name in header:
        if header.count(name) > 1:
            raise EventsFileError(path, "the column is given twice", column=name)
        if name in known:
            continue
        if name in other_required + other_optional:
            raise EventsFileError(path, f"is a column of a {_OTHER_KIND[kind]} events file; "
                                        f"this recording is {kind}", column=name,
                                  hint=f"a {kind} events file has the columns {list(known)}")
        raise EventsFileError(path, "unknown column", column=name,
                              hint=f"a {kind} events file has the columns {list(required)} and "
                                   f"optionally {list(optional)}")
    missing = [name for name in required if name not in header]
    if missing:
        raise EventsFileError(path, f"required column(s) {missing} missing (the header is "
                                    f"{header})", hint=f"a {kind} events file has the columns "
                                                       f"{list(required)} and optionally "
                                                       f"{list(optional)}")


def _number(path: Path, text: str, where: dict, decimal_comma: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        value = None
        if decimal_comma:
            try:
                value = float(text.replace(",", "."))
            except ValueError:
                pass
    if value is None:
        raise EventsFileError(path, f"{text!r} is not a number", found=text, **where)
    if not math.isfinite(value):
        raise EventsFileError(path, f"{text!r} is not a finite number", found=text, **where)
    return value


def read_events_file(path, kind: str, *, duration_s: float, t0_s: float = 0.0,
                     points=None, delimiter: str | None = None,
                     racket: dict | None = None) -> tuple[FileEvent, ...]:
    """The events of ``path`` for a recording of ``kind``, checked row by row.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file (see the module's notes for its columns).
    kind : {"strokes", "hammer_test"}
        Which columns the file must have.
    duration_s : float
        The recording's length, ``n / fs``, in seconds. Every ``t_s`` must lie in
        ``[t0_s, t0_s + duration_s]``.
    t0_s : float, optional
        The file time of its first sample, in seconds (0.0 by default).
    points : collection of str, optional
        The recording's point ids; a hammer test's ``point`` must be one of them. None:
        any point is accepted.
    delimiter : str, optional
        The column separator (sniffed when None).
    racket : dict, optional
        The recording's racket record (its ``length_mm``): a stroke's impact must lie on
        the racket (``recordings.rules.off_racket``: 0 to ``length_mm`` from the butt, else
        to the ITF's longest racket, 29 in) and its relative speed be positive.

    Returns
    -------
    tuple of FileEvent
        In the file's order, their ``t_s`` on the recording's clock (``t_s - t0_s``, in
        seconds).

    Raises
    ------
    EventsFileError
        (An ImportFileError, a ValueError.) Naming the file, the row and its line, the
        column, the value and the rule: a missing or unknown column, a text in a number, an
        empty required cell, a time outside the recording, an unknown point, a payload its
        schema refuses, a stroke that cannot be (a relative speed that is not positive, an
        impact off the racket).
    FileNotFoundError
        For a missing file.
    ValueError
        For an unknown ``kind``.
    """
    path = check_readable(path)
    if kind not in _TOPIC:
        raise ValueError(f"kind must be 'strokes' or 'hammer_test', got {kind!r}")
    header, rows, delimiter = _rows(path, delimiter)
    _check_header(path, header, kind, delimiter)
    if not rows:
        raise EventsFileError(path, "the file has a header but no events")
    _, optional, types = _columns(kind)
    topic = f"/events/{_TOPIC[kind]}"
    validator = jsonschema.Draft202012Validator(EVENT_SCHEMAS[topic][1])
    end_s = t0_s + duration_s
    out = []
    for row, (line, cells) in enumerate(rows, start=1):
        if len(cells) != len(header):
            raise EventsFileError(path, f"{len(cells)} cell(s), the header has {len(header)}",
                                  row=row, line=line)
        values = {}
        for name, text in zip(header, cells):
            where = {"row": row, "line": line, "column": name}
            if text == "":
                if name in optional:
                    continue
                raise EventsFileError(path, "empty, and the column is required", **where)
            values[name] = (_number(path, text, where, delimiter != ",")
                            if types[name] == "number" else text)
        t_file = values.pop("t_s")
        if not t0_s <= t_file <= end_s:
            raise EventsFileError(
                path, f"{t_file:g} s is outside the recording: its data run from {t0_s:g} to "
                      f"{end_s:g} s on the file's clock", row=row, line=line, column="t_s",
                found=str(t_file), hint="the times are on the data file's clock (its time "
                                        "column, or sample n at n / fs)")
        problem = next(iter(sorted(validator.iter_errors(values), key=lambda e: list(e.path))),
                       None)
        if problem is not None:  # the columns' types come from the schema: a bug or a limit
            column = str(problem.path[0]) if problem.path else None
            raise EventsFileError(path, f"the {topic} schema refuses it: {problem.message}",
                                  row=row, line=line, column=column)
        impossible = stroke_problems(values, racket) if kind == "strokes" else []
        if impossible:
            column, rule = impossible[0]
            raise EventsFileError(path, rule, row=row, line=line, column=column,
                                  found=str(values[column]))
        if kind == "hammer_test" and points is not None and values["point"] not in points:
            raise EventsFileError(path, f"point {values['point']!r} is not one of the "
                                        f"recording's points {sorted(points)}", row=row,
                                  line=line, column="point", found=values["point"])
        out.append(FileEvent(_TOPIC[kind], t_file - t0_s, values, row, line))
    return tuple(out)
