"""LabVIEW Measurement files (``.lvm``, text, "Write to Measurement File").

Parsing is done by the ``lvm_read`` package (ladisk/lvm_read, MIT), which handles the real
files' mess: a ``Separator`` other than tab, ``Decimal_Separator`` ``,``, ``X_Columns``
``No``/``One``/``Multi``, several segments, and a trailing ``Comment`` column. It is called
with ``read_from_pickle=False, dump_file=False``: its defaults would write a ``.pkl`` beside
the input (inputs are read-only here) and could read a stale one instead of the file.

What this module adds on top, because ``lvm_read`` leaves it to the caller:

- the sample clock from ``Delta_X`` (the same for all channels, rounded as
  :mod:`._rate` explains, e.g. 0.000977 s -> 1024 Hz, with a note);
- the data, not the header, decides how many samples there are (the header's ``Samples``
  may be wrong; a note says so);
- empty or non-numeric fields, which ``lvm_read`` turns into NaN silently, are refused with
  the data row;
- the segment's ``Date``/``Time`` as the start time (either decimal separator in the time);
- the unit labels are passed on as the file has them (``Y_Unit_Label``): whether they are
  right is decided by the mapping, not here.
"""

from __future__ import annotations

import math
from pathlib import Path

import lvm_read
import numpy as np

from recordings.importers._rate import half_ulp_of_float, rate_from_period
from recordings.importers._source import (
    ImportFileError,
    SourceColumn,
    SourceData,
    check_finite,
    check_readable,
)
from recordings.importers._time import parse_date_time

_NOT_CHANNELS = ("X_Value", "Comment")


def _per_channel(segment: dict, key: str, n: int) -> list:
    """The first ``n`` entries of a per-channel header row (``lvm_read`` pads with '' / nan)."""
    values = list(segment.get(key, []))
    return (values + [None] * n)[:n]


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def read_lvm(path, *, segment: int | None = None) -> SourceData:
    """Read a LabVIEW ``.lvm`` file into :class:`SourceData`.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    segment : int, optional
        Which data segment to read, 1 for the first; needed only when the file has more
        than one (each segment is a separate block with its own clock start).

    Returns
    -------
    SourceData
        The segment's channels (float64, with their ``Y_Unit_Label``), the rate in Hz from
        ``Delta_X``, ``t0_s`` from ``X0`` (seconds) and the start time from the segment's
        (or the file's) ``Date`` and ``Time``.

    Raises
    ------
    ImportFileError
        (A ValueError.) When the file is no LabVIEW measurement, has no data, its channels
        disagree on ``Delta_X`` or ``X0``, a field is not a number, or ``segment`` is
        missing or out of range.
    """
    path = check_readable(path)
    with open(path, "rb") as fh:
        start = fh.read(64)
    if not start.lstrip(b"\xef\xbb\xbf").startswith(b"LabVIEW Measurement"):
        raise ImportFileError(path, "not a LabVIEW measurement file (it does not start with "
                                    "'LabVIEW Measurement')")
    try:
        lvm = lvm_read.read(str(path), read_from_pickle=False, dump_file=False)
    except (ValueError, IndexError, SyntaxError, KeyError) as exc:
        raise ImportFileError(path, f"LabVIEW measurement file not understood ({exc})") from None
    n_segments = int(lvm.get("Segments", 0))
    if n_segments < 1:
        raise ImportFileError(path, "no data segment")
    if segment is None:
        if n_segments > 1:
            raise ImportFileError(path, f"the file has {n_segments} data segments",
                                  hint=f"choose one with --segment N (1 to {n_segments})")
        segment = 1
    if not 1 <= segment <= n_segments:
        raise ImportFileError(path, f"segment {segment} does not exist",
                              hint=f"the file has segments 1 to {n_segments}")
    seg = lvm[segment - 1]
    names = list(seg.get("Channel names", []))
    data = np.asarray(seg.get("data", np.empty((0, 0))), dtype=np.float64)
    if data.ndim != 2 or data.shape[0] == 0:
        raise ImportFileError(path, f"segment {segment} holds no samples")
    notes = []

    # Data columns are aligned with ``names``; the header rows (units, Delta_X ...) have one
    # entry per channel, X columns and the comment excluded.
    channel_cols = [(i, name) for i, name in enumerate(names[:data.shape[1]])
                    if name not in _NOT_CHANNELS]
    n_channels = len(channel_cols)
    if n_channels == 0:
        raise ImportFileError(path, f"segment {segment} has no data channels "
                                    f"(column headings {names})")
    declared = seg.get("Channels")
    if isinstance(declared, int) and declared != n_channels:
        notes.append(f"header says {declared} channels, the data has {n_channels}; "
                     f"the data is imported")
    units = _per_channel(seg, "Y_Unit_Label", n_channels)
    deltas = [d for d in _per_channel(seg, "Delta_X", n_channels) if _finite(d)]
    x0s = [x for x in _per_channel(seg, "X0", n_channels) if _finite(x)]
    if not deltas:
        raise ImportFileError(path, f"segment {segment} states no Delta_X (sampling period)",
                              hint="give the rate with --rate HZ")
    if max(deltas) - min(deltas) > 1e-12 * max(deltas):
        raise ImportFileError(path, f"channels have different Delta_X {deltas}; a recording "
                                    "needs one sample clock for all channels")
    if x0s and max(x0s) - min(x0s) > 1e-12:
        raise ImportFileError(path, f"channels start at different X0 {x0s} s; a recording "
                                    "needs one sample clock for all channels")
    period_s = float(deltas[0])
    fs_hz, rate_note = rate_from_period(period_s, half_ulp_of_float(period_s))
    if rate_note:
        rate_note = f"Delta_X: {rate_note}"

    n = data.shape[0]
    declared_samples = [s for s in _per_channel(seg, "Samples", n_channels) if _finite(s)]
    if declared_samples and any(int(s) != n for s in declared_samples):
        said = "/".join(str(v) for v in sorted({int(s) for s in declared_samples}))
        notes.append(f"the header says {said} samples a channel, the data block holds {n}; "
                     f"all {n} are imported")
    comments = [c for c in seg.get("comments", []) if str(c).strip()]
    if comments:
        notes.append(f"{len(comments)} data row(s) carry a comment, which is not imported "
                     f"(the first: {comments[0]!r})")
    if lvm.get("X_Columns", "No") != "No":
        notes.append(f"X_Columns {lvm.get('X_Columns')}: the time columns are not imported; "
                     f"the clock is Delta_X")

    columns = []
    seen = {}
    for k, (i, name) in enumerate(channel_cols):
        values = data[:, i]
        # lvm_read gives no line numbers: rows are counted from 1 in the data block
        check_finite(path, name, values, row_offset=1, row_word="data row")
        label = units[k]
        label = str(label).strip() if label not in (None, "") else None
        if name in seen:  # LabVIEW repeats names such as 'Untitled'
            seen[name] += 1
            new = f"{name}.{seen[name]}"
            notes.append(f"channel name {name!r} repeats; the repeat is called {new!r}")
            name = new
        else:
            seen[name] = 1
        columns.append(SourceColumn(name=name, values=values, unit_label=label,
                                    unit_origin="the file's Y_Unit_Label",
                                    description=f"LabVIEW channel {name!r}"))

    start_time = None
    dates, times = _per_channel(seg, "Date", 1), _per_channel(seg, "Time", 1)
    for date_text, time_text in ((dates[0], times[0]), (lvm.get("Date"), lvm.get("Time"))):
        if date_text and time_text:
            try:
                start_time = parse_date_time(str(date_text), str(time_text))
                break
            except ValueError:
                notes.append(f"date/time {date_text!r} {time_text!r} not understood; ignored")
    metadata = {}
    if lvm.get("Operator"):
        metadata["operator"] = str(lvm["Operator"])
    detail = "LabVIEW Measurement"
    if lvm.get("Writer_Version"):
        detail += f", Writer_Version {lvm['Writer_Version']}"
    if n_segments > 1:
        detail += f", segment {segment} of {n_segments}"
    return SourceData(path=Path(path), format="lvm", format_detail=detail,
                      columns=tuple(columns), fs_hz=fs_hz, rate_note=rate_note,
                      t0_s=float(x0s[0]) if x0s else 0.0, start_time=start_time,
                      metadata=metadata, notes=tuple(notes))
