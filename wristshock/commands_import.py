"""``wristshock recordings import``: LabVIEW ``.lvm``, UFF 58, CSV or WAV files into a recording.

``commands_recordings.register`` calls :func:`register` with the ``recordings`` group's
subparsers. The work is :func:`recordings.importers.import_files`; this module only turns the
options into its arguments and prints what was written.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

from wristshock import options

DESCRIPTION = """\
Import data written by another tool (a LabVIEW .lvm file, the time records of a UFF
dataset 58 file, ASCII or binary, a CSV file with a header row, or a WAV file of a sound-card
DAQ) as a wristshock-daq/1 recording. The format is recognized from the file's content.

Several files (a triggered roving-hammer test writes one a tap: give the shell's glob) make
one recording: they must agree in format, rate, columns and units (a file that does not is
refused with both names), and are laid end to end on one clock in the order given, --gap
apart (no samples in between). Each tap's point comes from the file's name
(--point-from-name, a Python regular expression with a group named 'point') or from a map
(--file-points MAP.csv, columns file and point); each file's name and SHA-256 are kept.

You say which column is which sensor, in which unit and at which point; the importer does
not guess. A column's unit must be a unit of its quantity (force: N, kN, mN, lbf, kgf;
acceleration: m/s^2, mm/s^2, g): a force column labelled 'g' in the file is refused until
--unit (or the UNIT field of --channel) states what the numbers really are. Whatever the
importer decides that you did not state (a sample rate rounded from a written period, a full
scale estimated from the data, a header that disagrees with the data) is printed as a note
and kept in the recording (session keys import_notes, import_channels, import_source and its
SHA-256). Use --list first to see the columns, their unit labels and the rate.

--events-file adds the session's events from a CSV file (strokes: when each ball hit, how
fast and where; a hammer test: which point the hammer strikes from when), every row checked
before anything is written; --racket-file stores a racket's properties (a TOML file, checked
as by `wristshock racket check`) as the recording's racket record, so that ident, fit-damping
and report need no catalogue entry."""

EPILOG = """\
columns:
  .lvm    the channel names of the header (F, m_1, ...)
  WAV     ch0, ch1, ... (0-based, in the file's order), no unit label: give each column's
          unit (--unit or the UNIT of --channel) and its calibration, the unit per full
          scale, with --scale (integer PCM is read as fractions of full scale, as audio
          tools read it; float WAV as written)
  UFF 58  the records, numbered 1, 2, ... in file order (also the response name, 'Mic 01')
  CSV     the header's names; 'hammer [N]' or 'hammer (N)' is column 'hammer' with unit
          label N. The time column (t_s, t, time, time_s, seconds; or --time-column) gives
          the clock, else --rate.

--channel COLUMN=SENSOR:QUANTITY:UNIT:POINT[:DIRECTION]
  SENSOR     sensor name, the topic /daq/SENSOR (hammer, G, grip, wrist, ...);
             default: the column name
  QUANTITY   force | acceleration; default: what the file says (UFF ordinate type) or
             what the unit says (N is force, m/s^2 acceleration; g is ambiguous)
  UNIT       the unit of the numbers in the column (overrides the file's label; same as
             --unit); default: the file's label
  POINT      the point id where the sensor sits; default: roving for a force (the hammer),
             the sensor name for an accelerometer
  DIRECTION  +z (default), -z, +x, -x, +y, -y
  Fields may be left empty ('F=hammer:force::roving'); trailing ones may be left out.
  With --channel, only the columns named are imported; without, all of them.

events file (--events-file EVENTS.csv; a header row, one row an event):
  strokes      t_s, relative_speed_m_s, impact_x_mm, impact_y_mm; optional label,
               ball_speed_m_s, racket_speed_m_s, notes (written as /events/stroke)
  hammer_test  t_s, point (written as /events/point: from t_s on the hammer strikes point)
  t_s is on the data file's clock (its time column; else sample n is at n / rate) and must
  fall inside the data. A missing column, a text in a number or a time outside the recording
  is an error naming the file, the row and the column.

full scale:
  --full-scale COLUMN=VALUE gives the DAQ range in the column's unit. Without it the full
  scale is --full-scale-margin (1.5) x the largest magnitude in the data, and a note says
  so: overloads cannot be detected on such a channel.

examples:
  wristshock recordings import hammer.lvm --list
  wristshock recordings import hammer.lvm -o hammer.mcap --kind hammer_test --racket IS-10 \\
      --channel F=hammer:force:N:roving --channel m_1=G:acceleration:m/s^2:G \\
      --channel m_2=T:acceleration:m/s^2:T --point G=70,0,grip --point T=640,40,tip \\
      --hit-point T --full-scale F=2200 --full-scale m_1=4900 --full-scale m_2=4900
  wristshock recordings import grip.uff -o grip.mcap --kind strokes --racket TSL \\
      --channel '1=grip:acceleration::G' --point G=70,0 --full-scale 1=4900
  wristshock recordings import strokes.csv -o strokes.mcap --kind strokes --racket TSL \\
      --channel 'grip=grip:acceleration::G' --point G=70,0 --full-scale grip=4900
  wristshock recordings import strokes.csv -o strokes.mcap --kind strokes \\
      --racket-file my_frame.toml --events-file strokes_events.csv \\
      --channel 'grip=grip:acceleration::G' --point G=70,0 --full-scale grip=4900
  wristshock recordings import taps/*.wav -o roving.mcap --kind hammer_test --racket R1 \\
      --point-from-name '(?P<point>P\\d+)_tap' --points points.json \\
      --channel ch0=hammer:force:N:roving --channel ch1=G:acceleration:m/s^2:P01 \\
      --scale ch0=256 --scale ch1=4096
"""


def register(recordings_subparsers) -> argparse.ArgumentParser:
    """Add ``import`` to the ``wristshock recordings`` subcommands; returns its parser.

    Parameters
    ----------
    recordings_subparsers : argparse._SubParsersAction
        The subcommands of the ``wristshock recordings`` parser.

    Returns
    -------
    argparse.ArgumentParser
        The ``import`` parser; its ``func`` is :func:`run`.
    """
    from recordings.importers import DEFAULT_GAP_S, FORMATS

    p = recordings_subparsers.add_parser(
        "import", help="import LabVIEW .lvm, UFF 58, CSV or WAV files as a recording",
        description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", metavar="FILE", nargs="+", type=options.input_file(),
                   help="the file(s) to import (.lvm, .uff/.unv, .csv, .wav); several files "
                        "are one recording, in the order given")
    p.add_argument("-o", "--output", metavar="OUT.mcap", type=options.output_file(),
                   help="the recording to write (required unless --list)")
    p.add_argument("--list", action="store_true",
                   help="only show the file's columns, unit labels, rate and length")
    g = p.add_argument_group("the session")
    g.add_argument("--kind", choices=("hammer_test", "strokes"),
                   help="default: hammer_test when a force channel is imported, else strokes")
    g.add_argument("--racket", metavar="ID", default=None,
                   help="racket id (default: the id of --racket-file, else unknown)")
    g.add_argument("--racket-file", metavar="R.toml", type=options.input_file(), default=None,
                   help="the racket's properties (TOML, the catalogue's fields; see "
                        "`wristshock racket check`), stored as the recording's racket record")
    g.add_argument("--events-file", metavar="EVENTS.csv", type=options.input_file(),
                   default=None,
                   help="the session's events: strokes (t_s, relative_speed_m_s, impact_x_mm, "
                        "impact_y_mm, ...) or hammer points (t_s, point); see below")
    g.add_argument("--start-time", metavar="ISO",
                   help="ISO 8601 date-time of time zero of the file's clock (its first "
                        "sample, unless X0 or the time column starts later), UTC unless it "
                        "carries an offset (default: the file's date-time, taken as UTC)")
    g.add_argument("--operator", metavar="TEXT", help="who ran the test")
    g.add_argument("--description", metavar="TEXT", help="free text about the session")
    g = p.add_argument_group("channels (COLUMN: see below)")
    g.add_argument("--channel", action="append", default=[],
                   metavar="COLUMN=SENSOR:QUANTITY:UNIT:POINT",
                   help="map a column to a sensor (repeatable; see below)")
    g.add_argument("--unit", action="append", default=[], metavar="COLUMN=UNIT",
                   help="the unit of the column's numbers, overriding the file's label, "
                        "e.g. --unit F=N (repeatable)")
    g.add_argument("--scale", action="append", default=[], metavar="COLUMN=FACTOR",
                   help="multiply the column's numbers by FACTOR (a raw voltage times its "
                        "sensitivity, -1 to flip a sign); the product is in its unit")
    g.add_argument("--full-scale", action="append", default=[], metavar="COLUMN=VALUE",
                   help="the channel's full scale (DAQ range) in the column's unit")
    g.add_argument("--full-scale-margin", type=options.Number(low=1.0, low_open=True),
                   default=1.5, metavar="FACTOR",
                   help="without --full-scale: full scale = FACTOR x the data's largest "
                        "magnitude, with a note (default: %(default)s)")
    g = p.add_argument_group("points")
    g.add_argument("--points", metavar="FILE.json", type=options.input_file(),
                   help='a JSON object: point id -> {"x_mm": .., "y_mm": .., "label": ..}')
    g.add_argument("--point", action="append", default=[], metavar="ID=X_MM,Y_MM[,LABEL]",
                   help="one measurement point (repeatable); a hammer test needs the "
                        "accelerometers' points")
    g.add_argument("--hit-point", action="append", default=[], metavar="ID[@T_S]",
                   help="the roving hammer hits point ID from T_S seconds on (default 0); "
                        "repeatable; writes /events/point")
    which = g.add_mutually_exclusive_group()
    which.add_argument("--point-from-name", metavar="REGEX", default=None,
                       help="each file's point: the group named 'point' of this Python "
                            "regular expression, searched in the file's name, e.g. "
                            "'(?P<point>P\\d+)_tap'")
    which.add_argument("--file-points", metavar="MAP.csv", type=options.input_file(),
                       default=None,
                       help="each file's point from a CSV file with the columns file (the "
                            "file's name) and point")
    g = p.add_argument_group("the file")
    g.add_argument("--gap", type=options.Number(low=0.0, unit="s"), default=DEFAULT_GAP_S,
                   metavar="S",
                   help="several files: the time between one file's last sample and the "
                        "next one's first, s (default: %(default)s)")
    g.add_argument("--format", choices=FORMATS,
                   help="the file's format (default: recognized from its content)")
    g.add_argument("--rate", type=options.Number(low=0.0, low_open=True, unit="Hz"),
                   metavar="HZ",
                   help="the sample rate, replacing the file's; needed for a CSV file "
                        "without a time column")
    g.add_argument("--time-column", metavar="NAME",
                   help="CSV: the time column ('none': there is none, use --rate)")
    g.add_argument("--delimiter", metavar="CHAR",
                   help="CSV: the column separator (default: sniffed; 'tab' for a tab)")
    g.add_argument("--segment", type=options.Number(int, low=1), metavar="N",
                   help=".lvm: which data segment, 1 for the first (needed when there are "
                        "several)")
    g.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd",
                   help="chunk compression of the recording (default: %(default)s)")
    g.add_argument("--no-progress", action="store_true",
                   help="no progress bar on stderr (several files)")
    p.set_defaults(func=run)
    return p


def load_points(args, racket_properties: dict | None = None) -> dict | None:
    """Points from ``--points FILE.json`` and ``--point`` options (a point given twice is an
    error), each on the racket (``recordings.rules.off_racket``: within the length of
    ``racket_properties``, the ``--racket-file``'s, when given).

    A point may also lie behind the butt, on the player (a wrist or an elbow sensor's point,
    within reach).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (``points``, ``point``).
    racket_properties : dict, optional
        The racket record of ``--racket-file``; None (or no ``length_mm`` in it): the points
        lie within the ITF's longest racket, 29 in.

    Returns
    -------
    dict or None
        Point id -> ``{"x_mm": .., "y_mm": .., "label": ..}`` (millimetres from the butt
        along the axis, and across it); None when no point is given.

    Raises
    ------
    ValueError
        ``--points`` is not a JSON object of objects, a point is given twice, or a point is
        off the racket.
    """
    from recordings.importers import parse_point
    from recordings.rules import off_racket

    points = {}
    if args.points is not None:
        try:
            with open(args.points, encoding="utf-8") as fh:
                loaded = json.load(fh)
        except json.JSONDecodeError as exc:
            raise ValueError(f"--points {args.points}: not JSON ({exc})") from None
        if not isinstance(loaded, dict) or not all(isinstance(v, dict) for v in loaded.values()):
            raise ValueError(f"--points {args.points}: must be a JSON object of point id -> "
                             '{"x_mm": .., "y_mm": .., "label": ..}')
        for pid, point in loaded.items():
            x_mm, y_mm = point.get("x_mm"), point.get("y_mm")
            numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool)
                          for v in (x_mm, y_mm))  # else the importer names what is wrong
            off = off_racket(x_mm, y_mm, racket_properties, player=True) if numbers else None
            if off is not None:
                raise ValueError(f"--points {args.points}: point {pid!r}, key {off[0]!r}: "
                                 f"{off[1]}")
        points.update(loaded)
    for text in args.point:
        pid, point = parse_point(text)
        if pid in points:
            raise ValueError(f"--point {text!r}: point {pid!r} is given twice")
        off = off_racket(point["x_mm"], point["y_mm"], racket_properties, player=True)
        if off is not None:
            raise ValueError(f"--point {text!r}: {off[1]}")
        points[pid] = point
    return points or None


def _list_source(args) -> int:
    for path in args.file:
        _list_one(args, path)
    return 0


def _list_one(args, path) -> None:
    from recordings.importers import read_source

    source = read_source(path, format=args.format, rate_hz=args.rate,
                         time_column=_time_column(args), delimiter=_delimiter(args),
                         segment=args.segment)
    print(f"{path}: {source.format_detail}")
    print(f"  {source.n_samples} samples a column at {source.fs_hz:g} Hz "
          f"({source.n_samples / source.fs_hz:g} s)")
    if source.rate_note:
        print(f"  note: {source.rate_note}")
    for note in source.notes:
        print(f"  note: {note}")
    if source.start_time:
        print(f"  date-time in the file: {source.start_time[0]}")
    print("  columns:")
    for col in source.columns:
        alias = f" (or {', '.join(repr(a) for a in col.aliases)})" if col.aliases else ""
        unit = col.unit_label or "no unit label"
        what = f", the file says {col.quantity_hint}" if col.quantity_hint else ""
        peak = float(abs(col.values).max()) if col.values.size else 0.0
        print(f"    {col.name!r}{alias}: [{unit}]{what}, largest magnitude {peak:.6g}")


def _time_column(args):
    if args.time_column is None:
        return None
    return "" if args.time_column.lower() == "none" else args.time_column


def _delimiter(args):
    if args.delimiter is None:
        return None
    return "\t" if args.delimiter.lower() in ("tab", "\\t") else args.delimiter


def run(args) -> int:
    """Carry out ``wristshock recordings import``; returns the exit status (0).

    With ``--list``, only prints each file's columns; else writes the recording and prints
    what it holds, the importer's notes on stderr.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status (0).

    Raises
    ------
    ValueError
        No ``-o`` without ``--list``, a ``--racket`` that differs from the ``--racket-file``'s
        id, or files the importer refuses.
    """
    from recordings.importers import ImportNoteWarning, import_files

    if args.list:
        return _list_source(args)
    if args.output is None:
        raise ValueError("-o OUT.mcap is required (or --list to see the file's columns)")
    extra = {k: v for k, v in (("operator", args.operator),
                               ("description", args.description)) if v}
    racket_id, racket_properties = _racket(args, extra)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ImportNoteWarning)
        result = import_files(
            args.file, args.output, kind=args.kind, racket=racket_id,
            channels=args.channel or None, units=args.unit, scales=args.scale,
            full_scales=args.full_scale, full_scale_margin=args.full_scale_margin,
            points=load_points(args, racket_properties), hit_points=args.hit_point,
            rate_hz=args.rate,
            start_time=args.start_time, format=args.format, time_column=_time_column(args),
            delimiter=_delimiter(args), segment=args.segment, compression=args.compression,
            extra_session=extra, events_file=args.events_file,
            racket_properties=racket_properties, point_from_name=args.point_from_name,
            file_points=args.file_points, gap_s=args.gap, progress=not args.no_progress)
    for w in caught:
        if issubclass(w.category, ImportNoteWarning):
            print(f"wristshock recordings import: note: {w.message}", file=sys.stderr)
        else:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    print(f"wrote {result.path}: {result.kind}, racket {result.racket}, "
          f"{len(result.channels)} channel(s) at {result.fs_hz:g} Hz, {result.n_samples} "
          f"samples ({result.duration_s:g} s)")
    for row in result.channels.itertuples():
        label = row.unit_label_in_file or "none"
        print(f"  {row.column!r} -> {row.topic}: {row.quantity} in {row.unit} "
              f"(numbers in {row.unit_of_numbers}, from {row.unit_from}; label in file: "
              f"{label}), point {row.point}, full scale {row.full_scale:g} "
              f"({row.full_scale_from}), peak {row.peak:.4g}")
    if len(result.files) > 1:
        per_point = result.files.groupby("point", sort=False).size()
        print(f"  {len(result.files)} files end to end, {args.gap:g} s apart: "
              + ", ".join(f"{p} {n}" for p, n in per_point.items()) + " (point: files)")
    for topic, count in result.events.items():
        print(f"  {topic}: {count} event(s)")
    if result.racket_properties:
        print(f"  racket record: {len(result.racket_properties)} properties from "
              f"{args.racket_file}")
    return 0


def _racket(args, extra: dict) -> tuple[str, dict | None]:
    """The racket id and the ``racket`` record: ``--racket-file`` checked as everywhere
    (``predict.Racket.from_toml``), its id unless ``--racket`` names the same one."""
    if args.racket_file is None:
        return args.racket or "unknown", None
    import predict
    from recordings.files import sha256_file

    racket = predict.Racket.from_toml(args.racket_file)
    if args.racket is not None and args.racket.upper() != racket.racket_id.upper():
        raise ValueError(f"--racket {args.racket!r} differs from the racket_id "
                         f"{racket.racket_id!r} of --racket-file {args.racket_file}; give one "
                         "of them, or the same id")
    extra["import_racket_source"] = Path(args.racket_file).name
    extra["import_racket_sha256"] = sha256_file(args.racket_file)
    return args.racket or racket.racket_id, racket.recording_properties()
