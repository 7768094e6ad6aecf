"""Checking a file against ``wristshock-daq/1``: :func:`check` lists every broken rule.

Unlike :func:`recordings.read`, which raises at the first broken rule, this decodes every
block and event, through the same index, layout, chunk loader and message checks as the
reader, and reports what each of them finds.
"""

from __future__ import annotations

from recordings.chunks import ChunkCache, ChunkReader
from recordings.errors import RecordingError, Violation
from recordings.index import Container, open_container
from recordings.layout import Layout, read_layout
from recordings.messages import channel_events, sensor_pieces
from recordings.rules import check_point_places, check_stroke_annotations, parse_decimal


def check(path, *, limit: int = 100) -> list[str]:
    """Check a file against ``wristshock-daq/1`` and list every broken rule.

    Parameters
    ----------
    path : str or os.PathLike
        The recording (MCAP file); it is only read.
    limit : int, optional
        Stop looking for sample-block violations after this many, 100 by default (they are
        listed once per channel and rule, with a count); the events are then not checked
        either.

    Returns
    -------
    list of str
        One line per broken rule (``record: rule (got value)``); empty if the file conforms.

    Notes
    -----
    A file that cannot be opened at all (truncated, damaged) gives one line. The messages
    are checked only when the session names its kind, racket and whether it is synthetic.
    What no racket or stroke can be is listed too, though :func:`recordings.read` reads it
    (the samples are good): a point off the racket, a stroke whose relative speed is not
    positive or whose impact is off the racket (``rules.check_point_places``,
    ``rules.check_stroke_annotations``; the writer refuses them, the stroke extraction rejects
    such a stroke with its reason).
    """
    try:
        con = open_container(path)
    except RecordingError as exc:
        return [Violation(exc.record, exc.rule if not exc.hint else f"{exc.rule}; {exc.hint}",
                          exc.value).describe()]
    layout, problems = read_layout(con)
    problems += check_point_places(layout.points, layout.racket)
    lines = [p.describe() for p in problems]
    if layout.complete:
        # One line per channel and rule: the first message that breaks it, and a count.
        grouped: dict[tuple, list] = {}
        for v in message_violations(con, layout, limit):
            key = (v.record.split(" at log_time")[0], v.rule)
            grouped.setdefault(key, []).append(v)
        for found in grouped.values():
            line = found[0].describe()
            if len(found) > 1:
                line += f" (and {len(found) - 1} more messages)"
            lines.append(line)
    return lines


def message_violations(con: Container, layout: Layout, limit: int) -> list[Violation]:
    """The violations of the block rules (up to about ``limit``) and of the event rules.

    A damaged chunk or message index ends the check of the channel it holds (one
    violation); the other channels are still checked.

    Parameters
    ----------
    con : Container
        The opened file.
    layout : Layout
        Its layout, from :func:`~recordings.layout.read_layout`; sensor channels without a
        valid ``sample_rate_hz`` are skipped (that violation is the layout's).
    limit : int
        The check stops as soon as this many violations of the block rules are found
        (those of one chunk's blocks are all kept, so there may be a few more); the
        remaining sensor channels and the event channels are then not checked.

    Returns
    -------
    list of Violation
        Every violation found, one per block or event and rule, in the order found.
    """
    out: list[Violation] = []
    cache = ChunkCache(2)
    for topic in layout.sensors:
        if not (parse_decimal(layout.sensor_meta[topic].get("sample_rate_hz", "")) or 0) > 0:
            continue    # already reported; without a rate there is no clock to check
        try:
            with ChunkReader(con, cache) as chunks:
                for _ in sensor_pieces(chunks, layout, [topic], on_violation=out.append):
                    if len(out) >= limit:
                        return out
        except RecordingError as exc:
            out.append(Violation(exc.record, exc.rule, exc.value))
    for topic in layout.events:
        try:
            with ChunkReader(con, cache) as chunks:
                events = channel_events(chunks, layout, topic, on_violation=out.append)
            if topic == "/events/stroke":
                # what no stroke can be: the reader reads it, the stroke extraction rejects it
                out += check_stroke_annotations(events, layout.racket)
        except RecordingError as exc:
            out.append(Violation(exc.record, exc.rule, exc.value))
    return out
