"""Importers: data written by other tools into ``wristshock-daq/1`` recordings.

>>> from recordings.importers import import_file
>>> result = import_file(  # doctest: +SKIP
...     "hammer.lvm", "hammer.mcap", kind="hammer_test", racket="IS-10",
...     channels={"F": "hammer:force:N:roving", "m_1": "G:acceleration:m/s^2:G"},
...     points={"G": {"x_mm": 70.0, "y_mm": 0.0, "label": "grip"}},
...     full_scales={"F": 2200, "m_1": 4900})
>>> result.fs_hz, result.n_samples  # doctest: +SKIP
(1024.0, 16384)

One entry point, :func:`import_file`, reads any of the formats (:func:`read_source`
dispatches on the file's content), maps its columns to sensors (:mod:`._mapping`: the user
says which column is which sensor, in which unit, at which point; nothing is guessed
silently), writes the recording with :class:`recordings.Writer` and checks it with
:func:`recordings.check`.

Formats
-------
- LabVIEW Measurement ``.lvm`` (:mod:`.lvm`, via ``lvm_read``);
- UFF dataset 58 time records, ASCII and binary (:mod:`.uff58`, via ``pyuff``);
- delimited text with a header row, a time column or a given rate (:mod:`.csv`);
- WAV, integer and float, the files of sound-card DAQs (:mod:`.wav`, via ``scipy.io.wavfile``).

Everything the importer decided that the user did not state (a sample rate rounded from a
written period, a full scale estimated from the data, a header that disagrees with its
data) is warned with :class:`ImportNoteWarning` and kept in the recording's session
metadata (``import_notes``, a JSON list), together with the source file's name and SHA-256
and how each column was mapped (``import_channels``, JSON).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from recordings import rules
from recordings.conformance import check
from recordings.files import sha256_file
from recordings.importers._files import (
    DEFAULT_GAP_S,
    FilePiece,
    check_agreement,
    join,
    points_from_map,
    points_from_names,
)
from recordings.importers._mapping import (
    ROVING,
    ChannelPlan,
    ChannelSpec,
    Note,
    parse_assignment,
    plan_channels,
)
from recordings.importers._source import (
    ImportFileError,
    ImportNoteWarning,
    SourceColumn,
    SourceData,
    check_readable,
)
from recordings.importers._time import parse_iso
from recordings.importers.csv import read_csv
from recordings.importers.events import EventsFileError, FileEvent, read_events_file
from recordings.importers.lvm import read_lvm
from recordings.importers.uff58 import read_uff58
from recordings.importers.wav import is_wav, read_wav
from recordings.writer import Writer

__all__ = ["DEFAULT_GAP_S", "FORMATS", "ChannelSpec", "EventsFileError", "FileEvent",
           "ImportFileError", "ImportNoteWarning", "ImportResult", "SourceColumn", "SourceData",
           "detect_format", "import_file", "import_files", "parse_assignment", "parse_hit_point",
           "parse_point", "read_events_file", "read_source"]

FORMATS = ("lvm", "uff58", "csv", "wav")
_MCAP_MAGIC = b"\x89MCAP"


def detect_format(path) -> str:
    """``lvm``, ``uff58``, ``wav`` or ``csv`` from the file's first bytes (not its name).

    A LabVIEW file starts with ``LabVIEW Measurement``; a UFF file's first line is ``-1``
    (the dataset delimiter, ASCII in the binary form too); a WAV file with ``RIFF``, its form
    type ``WAVE`` at byte 8; any other text is read as CSV. An MCAP file is refused: it is a
    recording already.

    Parameters
    ----------
    path : str or os.PathLike
        The file; its first 256 bytes are read.

    Returns
    -------
    str
        ``"lvm"``, ``"uff58"``, ``"wav"`` or ``"csv"``.

    Raises
    ------
    ImportFileError
        For an MCAP file, or a binary file (a NUL byte in its first 256) of none of these
        formats.
    OSError
        ``FileNotFoundError``, ``IsADirectoryError`` or ``PermissionError`` when ``path``
        is missing, a directory or not readable.
    """
    path = check_readable(path)
    with open(path, "rb") as fh:
        head = fh.read(256)
    if head.startswith(_MCAP_MAGIC):
        raise ImportFileError(path, "is an MCAP file, a recording already",
                              hint="`wristshock recordings check` tells whether it conforms")
    if is_wav(head):
        return "wav"
    text = head.lstrip(b"\xef\xbb\xbf")
    if text.startswith(b"LabVIEW Measurement"):
        return "lvm"
    first_line = text.lstrip(b"\r\n").split(b"\n", 1)[0].strip()
    if first_line == b"-1":
        return "uff58"
    if b"\x00" in head:
        raise ImportFileError(path, "is a binary file of an unknown kind",
                              hint=f"the formats understood are {', '.join(FORMATS)}")
    return "csv"


def read_source(path, *, format: str | None = None, rate_hz: float | None = None,
                time_column: str | None = None, delimiter: str | None = None,
                segment: int | None = None) -> SourceData:
    """Read a foreign file into :class:`SourceData` (columns on one clock), not yet mapped.

    Parameters
    ----------
    path : str or os.PathLike
        The file (opened read-only).
    format : {"lvm", "uff58", "csv", "wav"}, optional
        Overrides :func:`detect_format`.
    rate_hz : float, optional
        Replaces the file's rate, in Hz (and is needed for a CSV without a time column); a
        note says so when it differs.
    time_column, delimiter : str, optional
        For CSV (see :func:`recordings.importers.csv.read_csv`).
    segment : int, optional
        For a multi-segment ``.lvm``: which one, 1 for the first.

    Returns
    -------
    SourceData
        The file's columns as it has them, its rate in Hz and what its reader noted.

    Raises
    ------
    ValueError
        For an unknown ``format``.
    ImportFileError
        When the file cannot be read as its format, an option is for another format, or
        ``rate_hz`` is not a positive number.
    """
    fmt = format or detect_format(path)
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {list(FORMATS)}, got {format!r}")
    for option, value, owner in (("time_column", time_column, "csv"),
                                 ("delimiter", delimiter, "csv"), ("segment", segment, "lvm")):
        if value is not None and fmt != owner:
            raise ImportFileError(path, f"{option} applies to {owner} files; this one is {fmt}")
    if fmt == "csv":
        return read_csv(path, time_column=time_column, rate_hz=rate_hz, delimiter=delimiter)
    readers = {"lvm": lambda: read_lvm(path, segment=segment), "uff58": lambda: read_uff58(path),
               "wav": lambda: read_wav(path)}
    source = readers[fmt]()
    if rate_hz is not None:
        rate_hz = float(rate_hz)
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ImportFileError(path, f"--rate must be a positive number of Hz, got "
                                        f"{rate_hz!r}")
        note = f"rate {rate_hz:g} Hz as given (the file gives {source.fs_hz:.9g} Hz)" \
            if rate_hz != source.fs_hz else None
        source = dataclasses.replace(source, fs_hz=rate_hz, rate_note=note)
    return source


# -- parsing the small option values (shared with the command line) ------------------------

#: the largest racket the ITF's Rules of Tennis (Appendix II) allow (``recordings.rules``)
MAX_RACKET_LENGTH_MM = rules.MAX_RACKET_LENGTH_MM
MAX_RACKET_WIDTH_MM = rules.MAX_RACKET_WIDTH_MM


def parse_point(text: str) -> tuple[str, dict]:
    """``P01=120,0`` or ``G=70,0,grip`` -> (id, {"x_mm", "y_mm", "label"}).

    Parameters
    ----------
    text : str
        ``ID=X_MM,Y_MM[,LABEL]``, the place in mm from the butt along the axis and across
        it (the command line's ``--point``).

    Returns
    -------
    point_id : str
        The id, stripped of blanks.
    point : dict
        ``{"x_mm": float, "y_mm": float, "label": str}`` (``label`` ``""`` when omitted).

    Raises
    ------
    ValueError
        When ``text`` has not that form, a coordinate is not a finite number, or the place
        is neither on the ITF's longest racket nor, behind the butt, on the player
        (:func:`recordings.rules.off_racket`).
    """
    pid, sep, rest = str(text).partition("=")
    fields = [f.strip() for f in rest.split(",")]
    if not sep or not pid.strip() or len(fields) not in (2, 3):
        raise ValueError(f"--point takes ID=X_MM,Y_MM[,LABEL], got {text!r}")
    try:
        x_mm, y_mm = float(fields[0]), float(fields[1])
    except ValueError:
        raise ValueError(f"--point {text!r}: X_MM and Y_MM must be numbers") from None
    if not (math.isfinite(x_mm) and math.isfinite(y_mm)):
        raise ValueError(f"--point {text!r}: X_MM and Y_MM must be finite")
    off = rules.off_racket(x_mm, y_mm, player=True)
    if off is not None:
        raise ValueError(f"--point {text!r}: {off[1]}")
    return pid.strip(), {"x_mm": x_mm, "y_mm": y_mm,
                         "label": fields[2] if len(fields) == 3 else ""}


def parse_hit_point(text: str) -> tuple[str, float]:
    """``P07`` (from t = 0) or ``P07@2.5`` (from 2.5 s) -> (point id, t_s).

    Parameters
    ----------
    text : str
        ``ID`` or ``ID@T_S`` (the command line's ``--hit-point``).

    Returns
    -------
    point_id : str
        The id, stripped of blanks.
    t_s : float
        From when on the hammer hits that point, in seconds (>= 0; 0.0 without ``@``).

    Raises
    ------
    ValueError
        When the id is empty or ``T_S`` is not a finite number >= 0.
    """
    pid, sep, t_text = str(text).partition("@")
    if not pid.strip():
        raise ValueError(f"--hit-point takes ID or ID@T_S, got {text!r}")
    if not sep:
        return pid.strip(), 0.0
    try:
        t_s = float(t_text)
    except ValueError:
        raise ValueError(f"--hit-point {text!r}: T_S must be a number of seconds") from None
    if not (math.isfinite(t_s) and t_s >= 0):
        raise ValueError(f"--hit-point {text!r}: T_S must be >= 0")
    return pid.strip(), t_s


def _normalize_points(points) -> dict | None:
    if points is None:
        return None
    out = {}
    for pid, p in dict(points).items():
        if isinstance(p, Mapping):
            x, y, label = p.get("x_mm"), p.get("y_mm"), p.get("label", "")
        else:
            seq = list(p)
            if len(seq) not in (2, 3):
                raise ValueError(f"points[{pid!r}] must be {{'x_mm', 'y_mm', 'label'}} or "
                                 f"(x_mm, y_mm[, label]), got {p!r}")
            x, y, label = (seq + [""])[:3]
        try:
            x, y = float(x), float(y)
        except (TypeError, ValueError):
            raise ValueError(f"points[{pid!r}]: x_mm and y_mm must be numbers, got {p!r}"
                             ) from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"points[{pid!r}]: x_mm and y_mm must be finite, got {p!r}")
        out[str(pid)] = {"x_mm": x, "y_mm": y, "label": str(label or "")}
    return out


# -- the result ---------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class ImportResult:
    """What :func:`import_file` wrote.

    Attributes
    ----------
    path : pathlib.Path
        The recording written.
    source : pathlib.Path
        The file imported (the first, with several).
    format : str
        Its format (``lvm``, ``uff58``, ``csv``, ``wav``).
    kind, racket : str
        As in the recording's session.
    fs_hz : float
        The sample rate, in Hz.
    n_samples : int
        Samples per channel (the files' together, without the gaps between them);
        ``duration_s`` = n_samples / fs_hz, in seconds.
    channels : pandas.DataFrame
        One row a sensor: ``column``, ``sensor``, ``topic``, ``quantity``, ``unit``
        (recorded), ``unit_label_in_file``, ``unit_of_numbers`` (what the numbers were
        taken to be in), ``unit_from``, ``scale``, ``point``, ``direction``,
        ``full_scale``, ``full_scale_from`` (``given``, ``format`` or ``estimated``),
        ``n_overload``, ``peak`` (largest magnitude, in ``unit``).
    notes : tuple of str
        Every note of the import (also in the recording's ``import_notes``).
    warnings : tuple of str
        The notes that were also warned (the importer decided them).
    events : dict
        Event topic -> number of events written (``/events/point``, ``/events/stroke``).
    racket_properties : dict
        The ``racket`` record written (empty when none).
    files : pandas.DataFrame
        One row an imported file: ``file`` (name), ``sha256``, ``first_sample`` and
        ``n_samples`` (its place on the recording's clock), ``t_start_s``, ``point``.
    """

    path: Path
    source: Path
    format: str
    kind: str
    racket: str
    fs_hz: float
    n_samples: int
    channels: pd.DataFrame
    notes: tuple[str, ...]
    warnings: tuple[str, ...]
    events: dict = dataclasses.field(default_factory=dict)
    racket_properties: dict = dataclasses.field(default_factory=dict)
    files: pd.DataFrame | None = None

    @property
    def duration_s(self) -> float:
        """The samples' length in seconds, ``n_samples / fs_hz`` (the gaps not counted)."""
        return self.n_samples / self.fs_hz



def _mapping_arg(value, option: str) -> dict | None:
    """A dict, or an iterable of ``COLUMN=VALUE`` strings (as the command line gives)."""
    if value is None:
        return None
    if isinstance(value, Mapping):
        return dict(value)
    out = {}
    for text in value:
        column, v = parse_assignment(text, option)
        if column in out:
            raise ValueError(f"{option} is given twice for column {column!r}")
        out[column] = v
    return out


def import_file(path, out_path, **options) -> ImportResult:
    """Import one file (a LabVIEW ``.lvm``, UFF 58, CSV or WAV file) as a recording.

    The recording follows ``wristshock-daq/1``: this is :func:`import_files` of ``[path]``,
    which documents ``options``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to import (opened read-only).
    out_path : str or os.PathLike
        The recording to write (``.mcap``).
    **options
        The keyword arguments of :func:`import_files` (``kind``, ``racket``, ``channels``
        ...).

    Returns
    -------
    ImportResult
        What was written.
    """
    return import_files([path], out_path, **options)


def import_files(paths, out_path, *, kind: str | None = None, racket: str = "unknown",
                 channels=None, units=None, scales=None, full_scales=None,
                 full_scale_margin: float = 1.5, points=None,
                 hit_points: Iterable | None = None, rate_hz: float | None = None,
                 start_time: str | None = None, format: str | None = None,
                 time_column: str | None = None, delimiter: str | None = None,
                 segment: int | None = None, compression: str = "zstd",
                 extra_session: dict | None = None, events_file=None,
                 events_delimiter: str | None = None,
                 racket_properties: Mapping | None = None,
                 point_from_name: str | None = None, file_points=None,
                 gap_s: float = DEFAULT_GAP_S, progress: bool = False) -> ImportResult:
    """Import LabVIEW ``.lvm``, UFF 58, CSV or WAV files as one ``wristshock-daq/1`` recording.

    Several files (a triggered roving-hammer test writes one a tap) must agree in format,
    rate, columns and unit labels; they are laid end to end on one clock in the order given,
    ``gap_s`` apart, and each tap's point comes from its file's name (``point_from_name``) or
    from a map (``file_points``); see :mod:`recordings.importers._files`.

    Parameters
    ----------
    paths : str, os.PathLike or iterable of them
        The files to import (opened read-only), or one file.
    out_path : str or os.PathLike
        The recording to write (``.mcap``); written to ``OUT.partial`` and renamed. Its
        folder must exist, and it must not be an input.
    kind : {"hammer_test", "strokes"}, optional
        By default ``hammer_test`` when a force channel is imported, else ``strokes``.
    racket : str, optional
        The racket id, ``"unknown"`` by default.
    channels : dict or iterable of str, optional
        Column -> ``"SENSOR:QUANTITY:UNIT:POINT[:DIRECTION]"`` (or a :class:`ChannelSpec`),
        or an iterable of ``"COLUMN=SENSOR:..."`` strings. When given, only these columns
        are imported. Empty fields take the defaults of :class:`ChannelSpec`.
    units : dict or iterable of str, optional
        Column -> unit of its numbers (after ``scales``), overriding the file's label:
        ``{"F": "N"}``. Also accepted as ``["F=N"]``.
    scales : dict or iterable of str, optional
        Column -> factor the raw numbers are multiplied by (also as ``"COLUMN=FACTOR"``
        strings).
    full_scales : dict or iterable of str, optional
        Column -> full scale in the column's unit (after ``scales``); without one,
        ``full_scale_margin`` x the data's largest magnitude, with a warning (also as
        ``"COLUMN=VALUE"`` strings).
    full_scale_margin : float, optional
        The factor (> 1) of that estimate, 1.5 by default.
    points : dict, optional
        Point id -> ``{"x_mm", "y_mm", "label"}`` or ``(x_mm, y_mm[, label])``, in mm;
        required for a hammer test, and it must hold the accelerometers' points. Each
        must lie on the racket or, behind the butt, on the player.
    hit_points : iterable, optional
        ``(point, t_s)`` pairs or ``"P07"`` / ``"P07@2.5"`` strings: from ``t_s`` on, the
        roving hammer hits that point (``/events/point``). ``t_s`` is in seconds from the
        first sample (the recording's clock, not the file's).
    rate_hz : float, optional
        The sample rate in Hz, replacing the file's (needed for a CSV without time column).
    start_time : str, optional
        ISO 8601 date-time of time zero of the file's clock (UTC unless it has an offset);
        by default the file's own date-time (taken as UTC), else 0 and the import time as
        ``created``. A file whose clock starts later (``X0``, a time column that does not
        start at 0) has its first sample, and so ``start_time_ns``, that much later.
    format : {"lvm", "uff58", "csv", "wav"}, optional
        Overrides the detection from the content.
    time_column, delimiter : str, optional
        CSV only (see :func:`recordings.importers.csv.read_csv`).
    segment : int, optional
        For an ``.lvm`` file with several segments, which one (1 = the first).
    compression : {"zstd", "lz4", "none"}, optional
        The chunks' compression, ``zstd`` by default.
    extra_session : dict, optional
        Further session keys (``operator``, ``description``, ``player`` ...).
    events_file : str or os.PathLike, optional
        A CSV file of events (:mod:`recordings.importers.events`): for strokes ``t_s``,
        ``relative_speed_m_s``, ``impact_x_mm``, ``impact_y_mm`` [, ``label``,
        ``ball_speed_m_s``, ``racket_speed_m_s``, ``notes``] (``/events/stroke``); for a
        hammer test ``t_s``, ``point`` (``/events/point``, with ``hit_points`` if both are
        given). Times on the data file's clock; every row is checked before anything is
        written.
    events_delimiter : str, optional
        ``events_file``'s delimiter (sniffed by default).
    racket_properties : mapping, optional
        The racket's physical properties (the catalogue's fields in their units, numbers
        only: ``length_mm``, ``mass_g`` ...), written as the ``racket`` metadata record.
        The toolkit's command line takes them from ``--racket-file R.toml`` after checking
        them (``predict.Racket``; this package does not import it).
    point_from_name : str, optional
        A Python regular expression with a group named ``point``, searched in each file's
        name: the point that file's tap struck (a hammer test).
    file_points : str or os.PathLike, optional
        A CSV file with the columns ``file`` (a file's name) and ``point``, instead of
        ``point_from_name``.
    gap_s : float, optional
        With several files, the time in seconds from one file's last sample to the next
        one's first (> 0, 1.0 by default; the recording has no samples there).
    progress : bool, optional
        A progress bar over the files on stderr (False by default).

    Returns
    -------
    ImportResult
        What was written.

    Raises
    ------
    ImportFileError
        (A ValueError.) For a file or mapping that cannot be imported as stated: it names
        the file, the column, what was found and the option that resolves it. With several
        files: a file that disagrees with the first (format, rate, columns, units) is
        refused naming both; ``point_from_name`` without a group ``point``, or a file it
        does not match or the map does not name, are refused naming the file.
    EventsFileError
        (One of them.) For an events file, naming its row and column too.
    FileNotFoundError
        For a missing input, or a missing folder of ``out_path``.
    ValueError
        For an option that is refused as given (``kind``, ``racket``, ``gap_s``, an output
        that is an input, a point off the racket, options that exclude each other).
    RuntimeError
        When the written recording fails :func:`recordings.check` (a bug of the importer);
        it is kept as ``OUT.rejected``.

    Warns
    -----
    ImportNoteWarning
        For each decision the user did not state.
    """
    paths = [check_readable(p) for p in ([paths] if isinstance(paths, (str, os.PathLike))
                                         else list(paths))]
    if not paths:
        raise ValueError("no file to import")
    out_path = Path(out_path)
    for path in paths:
        _check_arguments(path, out_path, kind, racket)
    several = len(paths) > 1
    channels = _mapping_arg(channels, "--channel")
    units = _mapping_arg(units, "--unit")
    scales = _mapping_arg(scales, "--scale")
    full_scales = _mapping_arg(full_scales, "--full-scale")
    points = _normalize_points(points)
    hits = []
    for h in hit_points or ():
        hits.append(parse_hit_point(h) if isinstance(h, str) else (str(h[0]), float(h[1])))
    file_point_notes: list[str] = []
    file_point_list = _file_points(paths, point_from_name, file_points, file_point_notes)
    if several:
        for option, value in (("--hit-point", hits), ("--events-file", events_file)):
            if value:
                raise ValueError(f"{option} takes times on one file's clock; with {len(paths)} "
                                 "files give each tap's point with --point-from-name REGEX or "
                                 "--file-points MAP.csv")
        if file_point_list is None and (kind or "hammer_test") == "hammer_test":
            raise ValueError(f"{len(paths)} files: say which point each tap struck with "
                             "--point-from-name REGEX (a group named 'point' in the file "
                             "names) or --file-points MAP.csv (columns file, point)")
        if not (math.isfinite(gap_s) and gap_s > 0):
            raise ValueError(f"--gap must be a number of seconds > 0, got {gap_s!r}")

    from tqdm import tqdm

    sources = []
    for path in tqdm(paths, desc="import", unit="file", disable=not (progress and several),
                     leave=False):
        source = read_source(path, format=format, rate_hz=rate_hz, time_column=time_column,
                             delimiter=delimiter, segment=segment)
        if source.fs_hz is None:  # only a reader bug could get here
            raise ImportFileError(path, "no sample rate", hint="give it with --rate HZ")
        if sources:
            check_agreement(sources[0], source)
        sources.append(source)
    source, pieces = join(sources, gap_s)
    if file_point_list is not None:
        pieces = [dataclasses.replace(p, point=pt) for p, pt in zip(pieces, file_point_list)]
    path = paths[0]
    notes: list[Note] = []
    if source.rate_note:
        # said on the command line too: a rate that replaces the file's changes every time
        notes.append(Note(source.rate_note, warn=True))
    notes += [Note(text, warn=True) for text in source.notes]
    notes += [Note(text) for text in file_point_notes]
    plans, mapping_notes = plan_channels(source, channels=channels, units=units,
                                         scales=scales, full_scales=full_scales,
                                         full_scale_margin=full_scale_margin)
    notes += mapping_notes

    if kind is None:
        kind = "hammer_test" if any(p.quantity == "force" for p in plans) else "strokes"
        notes.append(Note(f"kind {kind} (default: {'a' if kind == 'hammer_test' else 'no'} "
                          f"force channel)"))
    _check_points(path, kind, plans, points)
    duration_s = (pieces[-1].first_sample + pieces[-1].n_samples) / source.fs_hz
    _check_hits(path, kind, hits, points, duration_s)
    events = [FileEvent("point", t_s, {"point": pid}, 0, 0) for pid, t_s in hits]
    events += _file_point_events(pieces, kind, points, source.fs_hz,
                                 "--point-from-name" if point_from_name else "--file-points")
    session_extra = dict(extra_session or {})
    if events_file is not None:
        events += read_events_file(events_file, kind, duration_s=duration_s,
                                   t0_s=source.t0_s or 0.0, points=points,
                                   delimiter=events_delimiter,
                                   racket=_racket_record(racket_properties))
        session_extra.setdefault("import_events_source", Path(events_file).name)
        session_extra.setdefault("import_events_sha256", sha256_file(events_file))
        notes.append(Note(f"{len(events) - len(hits)} event(s) from {Path(events_file).name}"
                          + (f", their times less the file's first sample at "
                             f"{source.t0_s:g} s" if source.t0_s else "")))
    if file_points is not None:
        session_extra.setdefault("import_file_points_source", Path(file_points).name)
        session_extra.setdefault("import_file_points_sha256", sha256_file(file_points))
    if point_from_name is not None:
        session_extra.setdefault("import_point_from_name", str(point_from_name))
    racket_record = _racket_record(racket_properties)
    for pid, p in (points or {}).items():
        off = rules.off_racket(p["x_mm"], p["y_mm"], racket_record, player=True)
        if off is not None:
            raise ValueError(f"points[{pid!r}][{off[0]!r}]: {off[1]}; nothing was written")
    created, start_ns = _start_time(source, start_time, notes)
    session = _session_record(path, source, plans, notes, session_extra, pieces)

    _write(out_path, plans, source, pieces, kind=kind, racket=str(racket), start_ns=start_ns,
           created=created, session=session, points=points, events=events,
           racket_properties=racket_record, compression=compression)

    warned = []
    for note in notes:
        if note.warn:
            where = path.name if not several else f"{len(paths)} files"
            warnings.warn(f"{where}: {note.text}", ImportNoteWarning, stacklevel=2)
            warned.append(note.text)
    return ImportResult(path=out_path, source=path, format=source.format, kind=kind,
                        racket=str(racket), fs_hz=float(source.fs_hz),
                        n_samples=sum(p.n_samples for p in pieces),
                        channels=_channel_table(plans),
                        notes=tuple(n.text for n in notes), warnings=tuple(warned),
                        events=_event_counts(events), racket_properties=racket_record or {},
                        files=_file_table(pieces, source.fs_hz))


def _file_points(paths: list[Path], point_from_name, file_points, notes: list) -> list | None:
    """Each file's point from ``point_from_name`` or ``file_points`` (None: neither given)."""
    if point_from_name is not None and file_points is not None:
        raise ValueError("give either --point-from-name or --file-points, not both")
    if point_from_name is not None:
        return points_from_names(paths, point_from_name)
    if file_points is not None:
        found, map_notes = points_from_map(paths, check_readable(file_points))
        notes += map_notes
        return found
    return None


def _file_point_events(pieces: list[FilePiece], kind: str, points: dict | None, fs_hz: float,
                       option: str) -> list[FileEvent]:
    """``/events/point`` at the first sample of each file whose point differs from the
    previous file's; every point must be one of the recording's points."""
    if all(p.point is None for p in pieces):
        return []
    if kind != "hammer_test":
        raise ImportFileError(pieces[0].path, f"{option} gives the points of a hammer test's "
                                              "taps (--kind hammer_test)")
    events, last = [], None
    for piece in pieces:
        if points is None or piece.point not in points:
            raise ImportFileError(piece.path, f"its point {piece.point!r} (from {option}) is "
                                              f"not one of the points {sorted(points or {})}",
                                  hint="give it with --points FILE.json or --point "
                                       "ID=X_MM,Y_MM")
        if piece.point != last:
            events.append(FileEvent("point", piece.first_sample / fs_hz,
                                    {"point": piece.point}, 0, 0))
            last = piece.point
    return events


def _file_table(pieces: list[FilePiece], fs_hz: float) -> pd.DataFrame:
    """One row an imported file: its name, SHA-256, place on the clock and point."""
    return pd.DataFrame([{"file": p.path.name, "sha256": p.sha256,
                          "first_sample": p.first_sample, "n_samples": p.n_samples,
                          "t_start_s": p.first_sample / fs_hz, "point": p.point}
                         for p in pieces])


def _event_counts(events) -> dict:
    counts: dict[str, int] = {}
    for event in events:
        topic = f"/events/{event.topic_name}"
        counts[topic] = counts.get(topic, 0) + 1
    return counts


def _racket_record(racket_properties) -> dict | None:
    """The ``racket`` record: finite numbers only (the format's rule), refused by key."""
    if racket_properties is None:
        return None
    record = {}
    for key, value in dict(racket_properties).items():
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                             np.floating)) \
                or not math.isfinite(float(value)):
            raise ValueError(f"racket_properties[{key!r}] must be a finite number (the racket "
                             f"record holds decimal numbers only), got {value!r}")
        record[str(key)] = float(value)
    return record


def _check_arguments(path: Path, out_path: Path, kind, racket) -> None:
    """The arguments that can be refused before reading anything."""
    if out_path.resolve() == path.resolve():
        raise ValueError(f"-o {out_path}: the output must not be the input file")
    if not out_path.parent.is_dir():
        raise FileNotFoundError(f"-o {out_path}: directory {out_path.parent} does not exist")
    if kind is not None and kind not in ("hammer_test", "strokes"):
        raise ValueError(f"--kind must be 'hammer_test' or 'strokes', got {kind!r}")
    if not str(racket).strip():
        raise ValueError(f"--racket must be a non-empty id, got {racket!r}")


def _check_hits(path, kind: str, hits: list, points: dict | None, duration_s: float) -> None:
    """Each ``--hit-point`` names a known point, falls inside the recording, in a hammer test."""
    for pid, t_s in hits:
        if points is None or pid not in points:
            raise ImportFileError(path, f"--hit-point {pid!r} is not one of the points "
                                        f"{sorted(points or {})}")
        if t_s > duration_s:
            raise ImportFileError(path, f"--hit-point {pid}@{t_s:g}: the recording is only "
                                        f"{duration_s:g} s long")
    if hits and kind != "hammer_test":
        raise ImportFileError(path, "--hit-point is for hammer tests (--kind hammer_test)")


def _start_time(source: SourceData, start_time, notes: list) -> tuple[str | None, int]:
    """``created`` and ``start_time_ns``: the user's, else the file's, else none (a note
    says which), shifted by the file's time of its first sample."""
    if start_time is not None:
        created, start_ns, had_offset = parse_iso(start_time)
        if not had_offset:
            notes.append(Note(f"--start-time {start_time} has no offset: taken as UTC"))
    elif source.start_time is not None:
        created, start_ns = source.start_time
        notes.append(Note(f"start time {created} from the file (it states no time zone: "
                          f"taken as UTC for start_time_ns)"))
    else:
        created, start_ns = None, 0
        notes.append(Note("the file states no date-time: start_time_ns 0, created = the time "
                          "of the import (give --start-time ISO)"))
    if source.t0_s:
        shifted = start_ns + round(source.t0_s * 1e9)
        if shifted < 0:
            notes.append(Note(f"the first sample is at {source.t0_s:g} s; without a start "
                              f"time that would be before 0, so it is taken as 0", warn=True))
        else:
            notes.append(Note(f"the first sample is at {source.t0_s:g} s of the file's clock"))
            start_ns = shifted
    if created is not None and "." in created:
        created = _trim_fraction(created)
    return created, start_ns


def _session_record(path: Path, source: SourceData, plans: list[ChannelPlan], notes: list,
                    extra_session, pieces: list[FilePiece]) -> dict:
    """The session keys an import adds: where the data came from and every decision made
    (with several files, ``import_files``: each file's name, SHA-256, first sample, number of
    samples and point, JSON)."""
    channel_summary = {p.column: p.summary() for p in plans}
    if len(pieces) == 1:
        what = path.name
        origin = {"import_source": path.name, "import_source_sha256": pieces[0].sha256}
    else:
        what = f"{len(pieces)} files, {pieces[0].path.name} to {pieces[-1].path.name}"
        origin = {"import_source": what, "import_files": json.dumps(
            [{"file": p.path.name, "sha256": p.sha256, "first_sample": p.first_sample,
              "n_samples": p.n_samples, "point": p.point} for p in pieces],
            separators=(",", ":"))}
    session = {
        "description": source.metadata.get("description")
        or f"imported from {what} ({source.format_detail})",
        **origin,
        "import_format": source.format_detail,
        "import_channels": json.dumps(channel_summary, separators=(",", ":")),
        "import_notes": json.dumps([n.text for n in notes]),
    }
    if "operator" in source.metadata:
        session["operator"] = source.metadata["operator"]
    for key, value in (extra_session or {}).items():
        session[str(key)] = str(value)
    return session


def _channel_table(plans: list[ChannelPlan]) -> pd.DataFrame:
    """One row a channel: where it came from and how it was mapped."""
    return pd.DataFrame([{
        "column": p.column, "sensor": p.sensor, "topic": f"/daq/{p.sensor}",
        "quantity": p.quantity, "unit": p.unit, "unit_label_in_file": p.unit_label,
        "unit_of_numbers": p.source_unit,
        "unit_from": p.unit_origin, "scale": p.scale, "point": p.point,
        "direction": p.direction, "full_scale": p.full_scale,
        "full_scale_from": p.full_scale_origin, "n_overload": p.n_overload,
        "peak": float(np.max(np.abs(p.values))) if p.values.size else 0.0} for p in plans])


def _trim_fraction(iso: str) -> str:
    """Cut a fraction of seconds to microseconds (``datetime.fromisoformat``'s limit)."""
    head, _, rest = iso.partition(".")
    digits = "".join(ch for ch in rest if ch.isdigit())
    tail = rest[len(digits):]
    return f"{head}.{digits[:6]}{tail}" if digits else head + tail


def _check_points(path, kind: str, plans: list[ChannelPlan], points: dict | None) -> None:
    """The format's point rules, checked before writing so the message can name options."""
    how = "give them with --points FILE.json or --point ID=X_MM,Y_MM (repeatable)"
    accel_points = [p.point for p in plans if p.quantity == "acceleration"]
    if kind == "hammer_test":
        if not points:
            raise ImportFileError(path, "a hammer_test recording needs its measurement "
                                        f"points, among them the accelerometers' "
                                        f"{sorted(set(accel_points))}", hint=how)
        if not any(p in points for p in accel_points):
            raise ImportFileError(path, "a hammer_test needs a driving point: the point of an "
                                        f"accelerometer ({sorted(set(accel_points))}) must be "
                                        f"among the points {sorted(points)}", hint=how)
    if points is not None:
        for p in plans:
            if p.point != ROVING and p.point not in points:
                raise ImportFileError(path, f"sensor {p.sensor!r} sits at point {p.point!r}, "
                                            f"which is not among the points {sorted(points)}",
                                      column=p.column,
                                      hint=f"add it ({how}) or set the POINT of --channel")


def _write(out_path: Path, plans: list[ChannelPlan], source: SourceData,
           pieces: list[FilePiece], *, kind, racket, start_ns, created, session, points, events,
           racket_properties, compression) -> None:
    """Write the recording and check it; a failed check removes it (that would be a bug).

    Each file's samples go to its place on the clock (``pieces``); between files, no samples.
    """
    fs_hz = float(source.fs_hz)
    # Blocks of about a second (1024 to 8192 samples), all channels in turn, so that each
    # chunk holds the same span of every channel and readers seek by time; each event goes
    # in before the block in which it falls, so events are in time order among the data.
    block = int(min(8192, max(1024, round(fs_hz))))
    pending = sorted(events, key=lambda e: e.t_s)
    with Writer(out_path, kind=kind, racket=racket, start_time_ns=start_ns, created=created,
                synthetic=False, extra_session=session, points=points,
                racket_properties=racket_properties, compression=compression) as writer:
        for p in plans:
            writer.add_sensor(p.sensor, quantity=p.quantity, unit=p.unit, sample_rate_hz=fs_hz,
                              full_scale=p.full_scale, point=p.point, direction=p.direction)
        for piece in pieces:
            for first in range(0, piece.n_samples, block):
                clock = piece.first_sample + first
                while pending and pending[0].t_s < (clock + block) / fs_hz:
                    event = pending.pop(0)
                    writer.write_event(event.topic_name, event.t_s, event.payload)
                at = piece.offset + first
                stop = piece.offset + min(first + block, piece.n_samples)
                for p in plans:
                    writer.write_samples(p.sensor, clock, p.values[at:stop])
        for event in pending:  # at the very end of the data
            writer.write_event(event.topic_name, event.t_s, event.payload)
    problems = check(out_path)
    if problems:
        os.replace(out_path, out_path.with_name(out_path.name + ".rejected"))
        raise RuntimeError(f"{out_path}: the imported recording breaks wristshock-daq/1 "
                           f"(a bug of the importer; kept as {out_path.name}.rejected): "
                           + "; ".join(problems))
