"""The layout of a recording: what its metadata, channel and schema records declare.

:func:`read_layout` checks every rule that can be checked without decoding a chunk
(session, points, racket, channel metadata and encodings, schemas, one common rate) and
returns the parsed :class:`Layout` with the violations found: :func:`recordings.read`
raises the first, :func:`recordings.check` lists them all.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from recordings import rules
from recordings.errors import Violation
from recordings.index import Container
from recordings.schema import (
    EVENT_TOPICS,
    SCHEMA_NAME,
    SENSOR_TOPIC_PREFIX,
    schema_defines_sample_block,
)


@dataclass(frozen=True)
class Layout:
    """What a recording declares.

    Attributes
    ----------
    session, points, racket : dict or None
        The parsed metadata records (None when absent).
    sensors, events : dict
        Topic -> channel id of the sensor and event channels that follow the format.
    sensor_meta : dict
        Sensor topic -> channel metadata (dict of str).
    fs_text : str or None
        The common ``sample_rate_hz`` as written (None without a valid one).
    start_time_ns : int
        The session's clock origin (0 when the session does not give a valid one).
    """

    session: dict | None
    points: dict | None
    racket: dict | None
    sensors: dict
    events: dict
    sensor_meta: dict
    fs_text: str | None
    start_time_ns: int

    @property
    def complete(self) -> bool:
        """The session names what a :class:`~recordings.Recording` needs to be opened."""
        return self.session is not None and {"kind", "racket", "synthetic"} <= set(self.session)


def read_layout(con: Container) -> tuple[Layout, list[Violation]]:
    """Check the metadata, channel and schema rules of ``con``.

    Parameters
    ----------
    con : Container
        The opened file (or one a salvage scan built).

    Returns
    -------
    layout : Layout
        What the file declares; channels that break a channel rule on their topic or schema
        are left out of it.
    violations : list of Violation
        Every violation found, in the order checked; empty if the layout conforms.
    """
    out = rules.check_header_profile(con.header_profile)
    if con.unchunked_messages:
        out.append(Violation("data section", "messages must be in chunks (this reader does "
                             "not read messages outside chunks)", con.unchunked_messages))
    for name in con.duplicate_metadata:
        out.append(Violation(f"metadata {name!r}", "metadata records must not be repeated"))
    session = con.metadata.get("session")
    out += rules.check_session(session)
    points = None
    if "points" in con.metadata:
        points, problems = rules.parse_points(con.metadata["points"])
        out += problems
    racket = None
    if "racket" in con.metadata:
        racket, problems = rules.parse_racket(con.metadata["racket"])
        out += problems
    sensors, events, sensor_meta, problems = _channels(con)
    out += problems
    kind = session.get("kind") if session else None
    out += rules.check_hammer_points(kind, points, sensor_meta)
    rates = [m.get("sample_rate_hz", "") for m in sensor_meta.values()]
    fs_text = next((r for r in rates if (rules.parse_decimal(r) or 0) > 0), None)
    start = session.get("start_time_ns", "0") if session else "0"
    start_time_ns = int(start) if start.isascii() and start.isdigit() else 0
    layout = Layout(session, points, racket, sensors, events, sensor_meta, fs_text,
                    start_time_ns)
    return layout, out


class _Channels(NamedTuple):
    """The channels of a container, by kind, and the violations of the channel rules."""

    sensors: dict       # topic -> channel id
    events: dict        # topic -> channel id
    sensor_meta: dict   # topic -> the channel's metadata
    problems: list      # Violation


def _channels(con: Container) -> _Channels:
    """The sensor and event channels, and the violations of the channel rules."""
    sensors, events, sensor_meta, encodings = {}, {}, {}, {}
    out = []
    topics_seen = set()
    for cid, (topic, msg_enc, sid, meta) in sorted(con.channels.items()):
        if topic in topics_seen:
            out.append(Violation(f"channel {topic}", "topics must be unique"))
            continue
        topics_seen.add(topic)
        schema = con.schemas.get(sid)
        if schema is None:
            out.append(Violation(f"channel {topic}", "unknown schema: no schema record with "
                                 "the channel's schema id", sid))
            continue
        encodings[topic] = (msg_enc, schema[0], schema[1])
        if topic.startswith(SENSOR_TOPIC_PREFIX):
            if schema[0] != SCHEMA_NAME:
                out.append(Violation(f"channel {topic}", f"unknown schema: sensor channels "
                                     f"use {SCHEMA_NAME}", schema[0]))
                continue
            if schema[1] == "protobuf":
                problem = schema_defines_sample_block(schema[2])
                if problem:
                    out.append(Violation(f"schema {schema[0]}", f"unknown schema: {problem}"))
                    continue
            sensors[topic] = cid
            sensor_meta[topic] = dict(meta)
            out += rules.check_sensor_channel(topic, meta)
        elif topic in EVENT_TOPICS:
            events[topic] = cid
    out += rules.check_topics(encodings)
    out += rules.check_common_rate(sensor_meta)
    return _Channels(sensors, events, sensor_meta, out)
