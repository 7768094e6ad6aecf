"""Subcommands of ``wristshock recordings``: ``info``, ``check``, ``salvage`` here;
``import`` (:mod:`wristshock.commands_import`) and ``synth`` (:mod:`wristshock.commands_synth`)
in their own modules, registered in the same group.
"""

from __future__ import annotations

from wristshock import commands_import, commands_synth, options


def register(subparsers) -> None:
    """Add the ``recordings`` group and its subcommands to the ``wristshock`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands; ``recordings`` is added, with ``info``,
        ``check``, ``salvage``, ``import`` and ``synth``.
    """
    group = subparsers.add_parser(
        "recordings", help="read, check, salvage, import and simulate recordings",
        description="Recordings of the format wristshock-daq/1 (MCAP files).")
    sub = group.add_subparsers(dest="recordings_command", metavar="SUBCOMMAND")
    sub.required = True

    info = sub.add_parser("info", help="what is in a recording",
                          description="Kind, racket, channels with units, sample rate, "
                          "duration, full scale, points, events, whether synthetic.")
    info.add_argument("file", metavar="FILE", type=options.input_file(),
                      help="the recording (.mcap)")
    info.set_defaults(func=run_info)

    check = sub.add_parser("check", help="check a recording against wristshock-daq/1",
                           description="Exit 0 if the file conforms, 1 listing each broken "
                           "rule.")
    check.add_argument("file", metavar="FILE", type=options.input_file(),
                       help="the recording (.mcap)")
    check.set_defaults(func=run_check)

    salvage = sub.add_parser(
        "salvage", help="rewrite the readable part of a damaged recording",
        description="Recover every intact chunk (and what decodes of a cut last chunk) of "
        "a truncated, unfinished or damaged recording into a new valid file, and say what "
        "was lost. The input is only read.")
    salvage.add_argument("file", metavar="FILE", type=options.input_file(),
                         help="the damaged recording")
    salvage.add_argument("-o", "--output", required=True, metavar="OUT",
                         type=options.output_file(),
                         help="the recovered recording to write")
    salvage.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd",
                         help="chunk compression of OUT (default zstd)")
    salvage.set_defaults(func=run_salvage)

    commands_import.register(sub)
    commands_synth.register(sub)


def _fmt(value: float) -> str:
    return f"{value:g}"


def run_info(args) -> int:
    """``wristshock recordings info FILE``.

    Prints the recording's session, its channels (units, full scale, point, samples), its
    points (mm), its racket record and the number of events of each topic.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status (0).
    """
    import recordings

    rec = recordings.read(args.file)
    s = rec.session
    lines = [f"{rec.path}",
             f"  profile     {s['profile']}",
             f"  kind        {rec.kind}",
             f"  racket      {rec.racket_id}",
             f"  synthetic   {'yes' if rec.synthetic else 'no'}"
             + (f" (generator: {s['generator']})" if s.get("generator") else ""),
             f"  created     {s['created']}",
             f"  start       {rec.start_time_ns} ns"]
    for key in ("operator", "daq", "description", "player", "stroke"):
        if key in s:
            lines.append(f"  {key:<11} {s[key]}")
    lines.append(f"  duration    {rec.duration_s:.6g} s at {_fmt(rec.fs_hz)} Hz")
    lines.append(f"  channels    {len(rec.sensor_topics)}")
    for topic, meta in rec.channels.items():
        extra = "".join(f", {k} {meta[k]}" for k in ("sensor", "sensitivity") if k in meta)
        lines.append(f"    {topic:<16} {meta['quantity']} in {meta['unit']}, full scale "
                     f"{meta['full_scale']} {meta['unit']}, point {meta['point']}, "
                     f"direction {meta.get('direction', '+z')}, "
                     f"{rec.n_samples(topic)} samples{extra}")
    lines.append(f"  points      {len(rec.points)}")
    for pid, p in rec.points.items():
        label = f"  {p['label']}" if p["label"] else ""
        lines.append(f"    {pid:<6} x {_fmt(p['x_mm'])} mm, y {_fmt(p['y_mm'])} mm{label}")
    if rec.racket_properties:
        lines.append("  racket      " + ", ".join(f"{k} {_fmt(v)}"
                                                  for k, v in rec.racket_properties.items()))
    lines.append("  events")
    for topic in ("/events/point", "/events/stroke"):
        lines.append(f"    {topic:<16} {len(rec.events(topic))}")
    print("\n".join(lines))
    return 0


def run_check(args) -> int:
    """``wristshock recordings check FILE``: 0 if it conforms, 1 with the broken rules.

    The broken rules are printed, one a line.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status: 0 when the file conforms, 1 when it breaks a rule.
    """
    import recordings

    problems = recordings.check(args.file)
    if not problems:
        print(f"{args.file}: conforms to {recordings.PROFILE}")
        return 0
    print(f"{args.file}: {len(problems)} broken rule{'s' if len(problems) > 1 else ''} of "
          f"{recordings.PROFILE}:")
    for line in problems:
        print(f"  {line}")
    return 1


def run_salvage(args) -> int:
    """``wristshock recordings salvage FILE -o OUT``.

    Writes what can be read of FILE to OUT and prints what was recovered and what was lost.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status (0).
    """
    import recordings
    from recordings.salvage import write_recording

    rec = recordings.read(args.file, salvage=True)
    write_recording(rec, args.output, compression=args.compression)
    for line in rec.salvage_report.describe():
        print(line)
    print(f"wrote {args.output}")
    return 0
