"""The rules of ``wristshock-daq/1``, as functions that return the violations they find.

Each check returns a list of :class:`~recordings.errors.Violation` (empty when the rule
holds) instead of raising, so that :func:`recordings.check` can list every broken rule while
:func:`recordings.read` raises the first one. The writer runs the same checks on what it is
asked to write, so that it cannot produce a file the reader refuses.

Notes
-----
Where the format leaves a choice, these rules decide:

- ``session.synthetic`` is ``true`` or ``false`` (lower case); ``generator`` is required
  when it is ``true``.
- ``created`` is parsed by :meth:`datetime.datetime.fromisoformat` (ISO 8601).
- a point's ``label`` may be omitted (read as ``""``); ``x_mm`` and ``y_mm`` are numbers.
- the racket record's values are decimal numbers.
- a sensor channel's ``unit`` must match its ``quantity`` (``N`` for force, ``m/s^2`` for
  acceleration).
- channels other than ``/daq/<sensor>``, ``/events/point`` and ``/events/stroke`` are
  refused (the profile defines the channels a recording has).
- a point event names a point of the ``points`` record when there is one.
- the MCAP header's profile is empty or ``wristshock-daq/1``; a metadata record name
  appears once.
- a message's ``log_time`` may differ from the shared clock by at most
  :data:`LOG_TIME_TOLERANCE_NS` (1 ns), which absorbs the rounding convention of the writer
  (half to even or half away from zero) and float64 evaluation of ``n * 1e9 / fs``.
"""

from __future__ import annotations

import json
import math
from datetime import datetime
from fractions import Fraction
from functools import lru_cache

import numpy as np

from recordings.errors import Violation
from recordings.schema import (
    EVENT_SCHEMAS,
    EVENT_TOPICS,
    KINDS,
    PROFILE,
    QUANTITY_UNITS,
    SENSOR_TOPIC_PREFIX,
)

SESSION_REQUIRED = ("profile", "kind", "racket", "start_time_ns", "created", "synthetic")
CHANNEL_REQUIRED = ("quantity", "unit", "sample_rate_hz", "full_scale", "point")
ROVING = "roving"
LOG_TIME_TOLERANCE_NS = 1


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(
        value
    )


def parse_decimal(text: str) -> float | None:
    """A finite decimal number from metadata text, or None if ``text`` is not one.

    Parameters
    ----------
    text : str
        The text, as :class:`float` reads it (surrounding blanks allowed).

    Returns
    -------
    float or None
        The number; None when ``text`` is not a number, is NaN or infinite, or is not a
        string or number at all.
    """
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


# -- places on the racket and strokes that can be (the annotations) -------------------------

#: the largest racket the ITF's Rules of Tennis (Appendix II) allow: 29.0 in long, 12.5 in
#: wide; a place beyond it is a typing error, not a place on a racket
MAX_RACKET_LENGTH_MM = 29.0 * 25.4
MAX_RACKET_WIDTH_MM = 12.5 * 25.4
#: how far behind the butt a measurement point on the player may lie (a wrist, an elbow: a
#: forearm and a hand are about 0.45 m, an arm about 0.75 m)
MAX_REACH_MM = 1000.0


def racket_length_mm(racket: dict | None) -> tuple[float, str]:
    """The length that a place on the racket lies within, and whose it is.

    Parameters
    ----------
    racket : dict or None
        The parsed ``racket`` record (None or empty when there is none).

    Returns
    -------
    length_mm : float
        The racket record's ``length_mm`` when it holds a positive one, else the ITF's
        largest racket's (:data:`MAX_RACKET_LENGTH_MM`, 736.6 mm).
    whose : str
        Whose length it is, in words, for messages.
    """
    length = (racket or {}).get("length_mm")
    if _is_number(length) and length > 0:
        return float(length), f"the racket's length_mm = {length:g}"
    return MAX_RACKET_LENGTH_MM, "the ITF's longest racket, 29 in: no length_mm is stated"


def off_racket(x_mm: float, y_mm: float, racket: dict | None = None,
               keys: tuple[str, str] = ("x_mm", "y_mm"), *,
               player: bool = False) -> tuple[str, str] | None:
    """``(key, rule)`` when the place ``(x_mm, y_mm)`` cannot be on the racket, None when it can.

    A place on the racket lies 0 to its length from the butt, and at most 158.75 mm across
    the axis (half the ITF's widest racket, :data:`MAX_RACKET_WIDTH_MM`).

    Parameters
    ----------
    x_mm, y_mm : float
        The place, in mm: from the butt along the axis, and across it.
    racket : dict, optional
        The racket record (its ``length_mm``, see :func:`racket_length_mm`); None: the
        ITF's longest racket.
    keys : (str, str), optional
        The names of the two values, as the rule names them; ``("x_mm", "y_mm")`` by
        default.
    player : bool, optional
        The place may also be on the player holding the racket, behind the butt
        (``x_mm < 0``: a wrist or an elbow sensor's point), within :data:`MAX_REACH_MM` of
        it. False by default.

    Returns
    -------
    (str, str) or None
        The key of the value that is off (one of ``keys``) and the rule, in words; None
        when the place can be on the racket (or, with ``player``, on the player).
    """
    length, whose = racket_length_mm(racket)
    half_width = MAX_RACKET_WIDTH_MM / 2
    if player and x_mm < 0.0:
        if math.hypot(x_mm, y_mm) <= MAX_REACH_MM:
            return None
        return keys[0], (f"({keys[0]}, {keys[1]}) = ({x_mm:g}, {y_mm:g}) is behind the butt "
                         f"and beyond the player's arm: a point there is on the player (a "
                         f"wrist, an elbow), within {MAX_REACH_MM:g} mm of the butt")
    if not 0.0 <= x_mm <= length:
        return keys[0], (f"{keys[0]} = {x_mm:g} is off the racket: a place on it lies 0 to "
                         f"{length:g} mm from the butt ({whose})")
    if not abs(y_mm) <= half_width:
        return keys[1], (f"{keys[1]} = {y_mm:g} is off the racket: a place on it lies at most "
                         f"{half_width:g} mm across the axis (half the ITF's widest racket, "
                         "12.5 in)")
    return None


def stroke_problems(obj: dict, racket: dict | None = None) -> list[tuple[str, str]]:
    """``(key, rule)`` of each value of a stroke event that no stroke can have.

    Those are a relative speed that is not positive (the ball approaches the racket, or there
    is no impact) and an impact off the racket (:func:`off_racket`).

    Parameters
    ----------
    obj : dict
        The stroke event's payload, one its schema accepts (``relative_speed_m_s`` in m/s,
        ``impact_x_mm`` and ``impact_y_mm`` in mm).
    racket : dict, optional
        The racket record (its ``length_mm``); None: the ITF's longest racket.

    Returns
    -------
    list of (str, str)
        The key and the rule, in words, of each impossible value; empty when the stroke
        can be.
    """
    out = []
    speed = obj["relative_speed_m_s"]
    if not speed > 0:
        out.append(("relative_speed_m_s", f"relative_speed_m_s = {speed:g} m/s is impossible: "
                    "the ball approaches the racket before the impact, so the speed of the "
                    "ball relative to the racket is > 0"))
    off = off_racket(obj["impact_x_mm"], obj["impact_y_mm"], racket,
                     keys=("impact_x_mm", "impact_y_mm"))
    if off is not None:
        out.append(off)
    return out


def check_point_places(points: dict | None, racket: dict | None) -> list[Violation]:
    """Every measurement point of the ``points`` record lies on the racket or on the player.

    On the player means behind the butt (a wrist or an elbow sensor's point;
    :func:`off_racket` with ``player``). Reported by :func:`recordings.check` and refused by
    the writer; the reader reads such a file (its samples are good) and the steps that use a
    point decide what it means.

    Parameters
    ----------
    points : dict or None
        The parsed ``points`` record, point id -> ``{"x_mm", "y_mm", "label"}`` (mm); None
        when there is none.
    racket : dict or None
        The parsed ``racket`` record (its ``length_mm``); None: the ITF's longest racket.

    Returns
    -------
    list of Violation
        One for each point that is off the racket and the player.
    """
    out = []
    for pid, p in (points or {}).items():
        off = off_racket(p["x_mm"], p["y_mm"], racket, player=True)
        if off is not None:
            out.append(Violation(f"metadata 'points', point {pid!r}", off[1]))
    return out


def check_stroke_annotations(events, racket: dict | None) -> list[Violation]:
    """Every stroke event has a possible speed and impact (:func:`stroke_problems`).

    Reported by :func:`recordings.check` and refused by the writer; the reader reads them,
    and the stroke extraction rejects such a stroke.

    Parameters
    ----------
    events : iterable of (int, dict)
        ``(log_time in ns, payload)`` of each stroke event, payloads that the schema
        accepts.
    racket : dict or None
        The parsed ``racket`` record (its ``length_mm``); None: the ITF's longest racket.

    Returns
    -------
    list of Violation
        One for each impossible value of each event, the record naming its log time (and
        its label, if it has one).
    """
    out = []
    for log_time, obj in events:
        for _, rule in stroke_problems(obj, racket):
            out.append(Violation(f"message on /events/stroke at log_time {log_time}"
                                 + (f" (label {obj['label']!r})" if obj.get("label") else ""),
                                 rule))
    return out


def check_header_profile(profile: str) -> list[Violation]:
    """The MCAP header's profile is empty or ``wristshock-daq/1``.

    Parameters
    ----------
    profile : str
        The profile of the file's Header record.

    Returns
    -------
    list of Violation
        One violation, or none.
    """
    if profile not in ("", PROFILE):
        return [Violation("MCAP header", f"profile must be {PROFILE!r} or empty", profile)]
    return []


def check_session(session: dict | None) -> list[Violation]:
    """Rules of the ``session`` metadata record.

    Parameters
    ----------
    session : dict of str or None
        The record as stored (every value a string); None when the file has none.

    Returns
    -------
    list of Violation
        One for the missing record, or one for the missing required keys and one for each
        other broken rule.
    """
    rec = "metadata 'session'"
    if session is None:
        return [Violation(rec, "the required metadata record 'session' is missing")]
    out = []
    missing = [k for k in SESSION_REQUIRED if k not in session]
    if missing:
        out.append(Violation(rec, "missing required session keys", missing))
    if "profile" in session and session["profile"] != PROFILE:
        out.append(Violation(rec, f"profile must be {PROFILE!r}", session["profile"]))
    if "kind" in session and session["kind"] not in KINDS:
        out.append(Violation(rec, f"kind must be one of {list(KINDS)}", session["kind"]))
    if "racket" in session and not session["racket"].strip():
        out.append(Violation(rec, "racket must be a non-empty id", session["racket"]))
    if "start_time_ns" in session:
        text = session["start_time_ns"]
        if not (text.isascii() and text.isdigit()):
            out.append(Violation(rec, "start_time_ns must be a non-negative integer", text))
    if "created" in session:
        try:
            datetime.fromisoformat(session["created"])
        except ValueError:
            out.append(Violation(rec, "created must be an ISO 8601 date-time",
                                 session["created"]))
    if "synthetic" in session:
        if session["synthetic"] not in ("true", "false"):
            out.append(Violation(rec, "synthetic must be 'true' or 'false'",
                                 session["synthetic"]))
        elif session["synthetic"] == "true" and not session.get("generator", "").strip():
            out.append(Violation(rec, "synthetic data must name its generator"))
    return out


def parse_points(meta: dict) -> tuple[dict, list[Violation]]:
    """Parse the ``points`` metadata record into id -> {"x_mm", "y_mm", "label"}.

    Parameters
    ----------
    meta : dict of str
        The record as stored: point id -> compact JSON object text.

    Returns
    -------
    points : dict
        Point id -> ``{"x_mm": float, "y_mm": float, "label": str}`` (mm; ``label`` ``""``
        when omitted), for each point that follows the rules.
    violations : list of Violation
        One for each point that does not; it is left out of ``points``.
    """
    points, out = {}, []
    for pid, text in meta.items():
        rec = f"metadata 'points', point {pid!r}"
        if not pid.strip():
            out.append(Violation("metadata 'points'", "point ids must be non-empty", pid))
            continue
        try:
            obj = json.loads(text)
        except ValueError:
            out.append(Violation(rec, "value must be a JSON object", text))
            continue
        if not isinstance(obj, dict):
            out.append(Violation(rec, "value must be a JSON object", text))
            continue
        bad = [k for k in ("x_mm", "y_mm") if not _is_number(obj.get(k))]
        if bad:
            out.append(Violation(rec, "x_mm and y_mm must be numbers", text))
            continue
        label = obj.get("label", "")
        if not isinstance(label, str):
            out.append(Violation(rec, "label must be a string", text))
            continue
        points[pid] = {"x_mm": float(obj["x_mm"]), "y_mm": float(obj["y_mm"]), "label": label}
    return points, out


def parse_racket(meta: dict) -> tuple[dict, list[Violation]]:
    """Parse the optional ``racket`` metadata record into a dict of floats.

    Parameters
    ----------
    meta : dict of str
        The record as stored: key (unit in its name, ``length_mm``, ``mass_g`` ...) ->
        decimal text.

    Returns
    -------
    props : dict of float
        Key -> value, in the unit its key names, for each value that is a finite decimal
        number.
    violations : list of Violation
        One for each value that is not; it is left out of ``props``.
    """
    props, out = {}, []
    for key, text in meta.items():
        value = parse_decimal(text)
        if value is None:
            out.append(Violation(f"metadata 'racket', key {key!r}",
                                 "racket properties must be decimal numbers", text))
        else:
            props[key] = value
    return props, out


def check_sensor_channel(topic: str, metadata: dict) -> list[Violation]:
    """Rules of one sensor channel's metadata (``/daq/<sensor>``).

    A sensor's ``point`` need not be in the ``points`` record (the format does not ask it);
    a hammer test needs one accelerometer that is (:func:`check_hammer_points`).

    Parameters
    ----------
    topic : str
        The channel's topic.
    metadata : dict of str
        The channel's metadata as stored.

    Returns
    -------
    list of Violation
        One for each broken rule: the topic's form, each missing required key, the
        quantity and its unit (``N`` for force, ``m/s^2`` for acceleration), and
        ``sample_rate_hz`` (Hz) and ``full_scale`` that are not positive decimal numbers.
    """
    rec = f"channel {topic}"
    out = []
    if len(topic) <= len(SENSOR_TOPIC_PREFIX):
        out.append(Violation(rec, "sensor topics are /daq/<sensor> with a non-empty name"))
    for key in CHANNEL_REQUIRED:
        if not metadata.get(key, "").strip():
            out.append(Violation(rec, f"channel metadata must have {key!r}"))
    quantity, unit = metadata.get("quantity"), metadata.get("unit")
    if quantity and quantity not in QUANTITY_UNITS:
        out.append(Violation(rec, f"quantity must be one of {list(QUANTITY_UNITS)}", quantity))
    elif quantity and unit and QUANTITY_UNITS[quantity] != unit:
        out.append(Violation(rec, f"unit of {quantity} must be {QUANTITY_UNITS[quantity]!r}",
                             unit))
    for key in ("sample_rate_hz", "full_scale"):
        text = metadata.get(key)
        if text:
            value = parse_decimal(text)
            if value is None or value <= 0:
                out.append(Violation(rec, f"{key} must be a positive decimal number", text))
    return out


def check_common_rate(channels: dict) -> list[Violation]:
    """All sensor channels share one sample rate.

    Parameters
    ----------
    channels : dict
        Topic -> metadata (dict of str) of the sensor channels; those without a valid
        ``sample_rate_hz`` are not compared (their own check reports them).

    Returns
    -------
    list of Violation
        One violation, giving every channel's ``sample_rate_hz`` (Hz) as written, or none.
    """
    rates = {}
    for topic, meta in channels.items():
        value = parse_decimal(meta.get("sample_rate_hz", ""))
        if value is not None and value > 0:
            rates[topic] = value
    if len(set(rates.values())) > 1:
        return [Violation("sensor channels", "all sensor channels must have the same "
                          "sample_rate_hz", {t: channels[t]["sample_rate_hz"] for t in rates})]
    return []


def check_hammer_points(kind: str | None, points: dict | None, channels: dict) -> list[Violation]:
    """A hammer test has a ``points`` record and a driving point.

    The driving point is the point of an acceleration sensor that is also in ``points``
    (the reference accelerometer's point is also hit).

    Parameters
    ----------
    kind : str or None
        The session's ``kind``; anything but ``hammer_test`` passes.
    points : dict or None
        The parsed ``points`` record (point id -> place); None when there is none.
    channels : dict
        Sensor topic -> channel metadata (dict of str).

    Returns
    -------
    list of Violation
        One violation, or none.
    """
    if kind != "hammer_test":
        return []
    if points is None:
        return [Violation("metadata 'points'", "a hammer_test must have a 'points' record")]
    accel_points = [m.get("point") for m in channels.values()
                    if m.get("quantity") == "acceleration"]
    if not any(p in points for p in accel_points):
        return [Violation("metadata 'points'", "a hammer_test must include a driving point: "
                          "the point of an accelerometer must also be in 'points'",
                          sorted(p for p in accel_points if p))]
    return []


def check_topics(topics_encodings: dict) -> list[Violation]:
    """Every channel is a sensor (``/daq/...``) or an event channel of the format.

    Sensor channels use message and schema encodings ``protobuf`` and ``protobuf``, event
    channels ``json`` and ``jsonschema``.

    Parameters
    ----------
    topics_encodings : dict
        Topic -> (message_encoding, schema_name, schema_encoding).

    Returns
    -------
    list of Violation
        One for each channel of an unknown topic or with the wrong encodings.
    """
    out = []
    for topic, (msg_enc, schema_name, schema_enc) in topics_encodings.items():
        rec = f"channel {topic}"
        if topic.startswith(SENSOR_TOPIC_PREFIX):
            if (msg_enc, schema_enc) != ("protobuf", "protobuf"):
                out.append(Violation(rec, "sensor channels use message encoding 'protobuf' "
                                     "and schema encoding 'protobuf'", (msg_enc, schema_enc)))
        elif topic in EVENT_TOPICS:
            if (msg_enc, schema_enc) != ("json", "jsonschema"):
                out.append(Violation(rec, "event channels use message encoding 'json' and "
                                     "schema encoding 'jsonschema'", (msg_enc, schema_enc)))
        else:
            out.append(Violation(rec, "unknown topic: channels are /daq/<sensor>, "
                                 f"{EVENT_TOPICS[0]} or {EVENT_TOPICS[1]}"))
    return out


def parse_event(topic: str, data, points: dict | None) -> tuple[dict | None, list[Violation]]:
    """Decode one JSON event message of ``topic`` and check it against the event's rules.

    The rules are the event's JSON schema (:data:`recordings.schema.EVENT_SCHEMAS`, the
    schema the toolkit stores in the file) and, for a point event, the ``points`` record.

    Parameters
    ----------
    topic : str
        ``/events/point`` or ``/events/stroke``.
    data : bytes-like
        The message payload (UTF-8 JSON).
    points : dict or None
        The parsed ``points`` record; a point event must name one of its points. None:
        there is no record, and any point is accepted.

    Returns
    -------
    payload : dict or None
        The decoded JSON object; None when it breaks a rule.
    violations : list of Violation
        What it breaks; empty when it conforms.

    Notes
    -----
    ``NaN`` and ``Infinity`` are not JSON: they are read as the strings they are spelled
    with, which a schema type ``number`` refuses. Violations of one schema keyword are
    reported together (``missing required stroke keys``, ``stroke keys must be numbers``).
    """
    rec = f"message on {topic}"
    try:
        obj = json.loads(bytes(data), parse_constant=str)
    except (ValueError, UnicodeDecodeError):
        return None, [Violation(rec, "event messages must be JSON", bytes(data)[:80])]
    if not isinstance(obj, dict):
        return None, [Violation(rec, "an event message must be a JSON object", obj)]
    out = _schema_violations(topic, obj)
    if not out and topic == "/events/point" and points is not None \
            and obj["point"] not in points:
        out.append(Violation(rec, "a point event must name a point of 'points'", obj["point"]))
    return (obj if not out else None), out


_JSON_TYPE_WORDS = {"number": "numbers", "string": "strings", "integer": "integers",
                    "boolean": "booleans", "object": "objects", "array": "arrays"}


def _schema_violations(topic: str, obj: dict) -> list[Violation]:
    """The violations of ``topic``'s JSON schema by ``obj``: one for the missing required
    keys, one a JSON type for keys of the wrong type, one for each other broken keyword."""
    rec = f"message on {topic}"
    noun = topic.rsplit("/", 1)[1]
    missing: list[str] = []
    wrong_type: dict[str, dict] = {}
    other: list[Violation] = []
    for error in _event_validator(topic).iter_errors(obj):
        key = error.path[0] if error.path else None
        if error.validator == "required":
            missing += [k for k in error.validator_value if k not in obj and k not in missing]
        elif error.validator == "type" and key is not None:
            wrong_type.setdefault(error.validator_value, {})[key] = error.instance
        else:
            where = f"key {key!r}" if key is not None else "the object"
            other.append(Violation(rec, f"{noun} event breaks its schema: {where} must "
                                   f"satisfy {error.validator} {error.validator_value!r}",
                                   error.instance))
    out = [Violation(rec, f"missing required {noun} keys", missing)] if missing else []
    for kind, found in wrong_type.items():
        out.append(Violation(rec, f"{noun} keys must be {_JSON_TYPE_WORDS.get(kind, kind)}",
                             found))
    return out + other


@lru_cache(maxsize=None)
def _event_validator(topic: str):
    # imported on the first event: jsonschema costs about 0.1 s to import, and most reads
    # decode no event
    import jsonschema

    schema = EVENT_SCHEMAS[topic][1]
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema)


def clock_ns(start_time_ns: int, first_sample: int, fs_text: str) -> int:
    """The shared clock: log time of sample ``first_sample``, in integer nanoseconds.

    Parameters
    ----------
    start_time_ns : int
        The session's ``start_time_ns``: log time of sample 0, in ns.
    first_sample : int
        The sample-clock index ``n``.
    fs_text : str
        The channel's ``sample_rate_hz`` as written (decimal text, Hz).

    Returns
    -------
    int
        The log time, in ns.

    Notes
    -----
    ``start_time_ns + round(n * 1e9 / fs)`` evaluated exactly in integers (``fs_text`` is
    the decimal text of the channel's ``sample_rate_hz``, read as a fraction p/q), halves
    rounded to even like Python's ``round``.
    """
    p, q = _rate_fraction(fs_text)
    quotient, remainder = divmod(int(first_sample) * 1_000_000_000 * q, p)
    if 2 * remainder > p or (2 * remainder == p and quotient % 2):
        quotient += 1
    return start_time_ns + quotient


@lru_cache(maxsize=64)
def _rate_fraction(fs_text: str) -> tuple[int, int]:
    fs = Fraction(fs_text)
    return fs.numerator, fs.denominator


def check_blocks(topic: str, log_times, first_samples, lengths, start_time_ns: int,
                 fs_text: str, previous_end: int | None, nan_blocks=()) -> list[Violation]:
    """Rules of consecutive sensor blocks of one channel, in their order.

    Each block's log_time is its first sample's time on the shared clock (:func:`clock_ns`),
    to within :data:`LOG_TIME_TOLERANCE_NS`; no block starts before the end of any earlier
    one (``previous_end``: the end of the blocks before these); no NaN.

    Parameters
    ----------
    topic : str
        The channel's topic, for the violations' records.
    log_times, first_samples, lengths : sequences of int
        One entry a block: its log time in ns, the sample-clock index of its first sample,
        and its number of samples.
    start_time_ns : int
        The session's ``start_time_ns``, in ns.
    fs_text : str
        The channel's ``sample_rate_hz`` as written (decimal text, Hz).
    previous_end : int or None
        The sample-clock index just past the blocks checked before these; None when there
        are none.
    nan_blocks : iterable of (int, int)
        ``(block position, NaN count)`` of the blocks that hold NaN (the caller finds them
        with one pass over the samples, see :func:`nan_blocks`).

    Returns
    -------
    list of Violation
        In block order (clock, overlap, NaN within a block).
    """
    p, q = _rate_fraction(fs_text)
    scale = 1_000_000_000 * q
    nan_count = dict(nan_blocks)
    out = []
    for i, (log_time, first, n) in enumerate(zip(log_times, first_samples, lengths)):
        # clock_ns inline (this runs once a block)
        quotient, remainder = divmod(first * scale, p)
        if 2 * remainder > p or (2 * remainder == p and quotient % 2):
            quotient += 1
        expected = start_time_ns + quotient
        overlap = previous_end is not None and first < previous_end
        if abs(log_time - expected) > LOG_TIME_TOLERANCE_NS or overlap or i in nan_count:
            out += _block_violations(topic, log_time, first, n, expected, previous_end,
                                     nan_count.get(i))
        end = first + n
        previous_end = end if previous_end is None or end > previous_end else previous_end
    return out


def _block_violations(topic, log_time, first, n, expected, previous_end, n_nan):
    out = []
    rec = f"message on {topic} at log_time {log_time}"
    if abs(log_time - expected) > LOG_TIME_TOLERANCE_NS:
        out.append(Violation(rec, "log_time must be the time of first_sample on the shared "
                             "clock", f"log_time {log_time} for sample {first}, "
                             f"whose time is {expected}"))
    if previous_end is not None and first < previous_end:
        out.append(Violation(rec, "blocks of a channel must not overlap",
                             f"first_sample {first} before the end of the previous "
                             f"block, {previous_end}"))
    if n_nan:
        out.append(Violation(rec, "samples must not be NaN", f"{n_nan} NaN of {n}"))
    return out


def nan_blocks(values: np.ndarray, lengths) -> list[tuple[int, int]]:
    """``(block position, NaN count)`` of the blocks of ``values`` that hold NaN.

    One pass over ``values`` when there is none.

    Parameters
    ----------
    values : numpy.ndarray, shape (n,)
        The samples of consecutive blocks, end to end.
    lengths : array_like of int
        The number of samples of each block, in order (they add up to ``n``; a block may be
        empty).

    Returns
    -------
    list of (int, int)
        The position of each block that holds NaN among the blocks (0 for the first) and
        its number of NaN, in block order; empty when ``values`` holds no NaN.
    """
    # min() propagates NaN and, unlike sum(), cannot turn inf - inf into a false NaN; one
    # pass, no temporary boolean array (the ndarray method: np.min's wrapper costs more)
    if not len(values):
        return []
    low = values.min()
    if low == low:
        return []
    lengths = np.asarray(lengths, dtype=np.intp)
    filled = np.flatnonzero(lengths > 0)
    starts = (np.cumsum(lengths) - lengths)[filled]
    counts = np.add.reduceat(np.isnan(values), starts)
    return [(int(filled[j]), int(c)) for j, c in enumerate(counts.tolist()) if c]
