"""Date-times of foreign files and of ``--start-time``, to ISO text and epoch nanoseconds."""

from __future__ import annotations

import calendar
import datetime as dt
import re

_ISO_FRACTION = re.compile(r"^(?P<head>[^.,]*?\d{2}:\d{2}:\d{2})(?:[.,](?P<frac>\d+))?"
                           r"(?P<tz>Z|[+-]\d{2}:?\d{2})?$")


def epoch_ns(moment: dt.datetime, fraction_ns: int | None = None) -> int:
    """Nanoseconds since 1970-01-01T00:00Z; a naive ``moment`` is taken as UTC.

    ``fraction_ns`` replaces the microseconds of ``moment`` when the source had more digits.
    """
    if moment.tzinfo is not None:
        moment = moment.astimezone(dt.UTC).replace(tzinfo=None)
    seconds = calendar.timegm(moment.timetuple())
    frac = moment.microsecond * 1000 if fraction_ns is None else fraction_ns
    return seconds * 1_000_000_000 + frac


def _fraction_ns(digits: str | None) -> int:
    if not digits:
        return 0
    return int((digits + "000000000")[:9])


def parse_iso(text: str) -> tuple[str, int, bool]:
    """``--start-time`` text -> (ISO text, epoch ns, had_offset).

    Accepts ISO 8601 date-times (``2013-08-30T09:18:17.725441``, with or without an offset
    ``+02:00`` / ``Z``, a space for ``T``, up to nanosecond digits, a decimal comma). Without
    an offset the time is taken as UTC, and ``had_offset`` is False so the caller can say so.
    """
    raw = text.strip()
    match = _ISO_FRACTION.match(raw.replace(" ", "T", 1) if "T" not in raw else raw)
    if not match:
        try:  # a date alone
            day = dt.date.fromisoformat(raw)
        except ValueError:
            raise ValueError(f"--start-time must be an ISO 8601 date-time such as "
                             f"2013-08-30T09:18:17.7+02:00, got {text!r}") from None
        moment = dt.datetime(day.year, day.month, day.day)
        return moment.isoformat(), epoch_ns(moment), False
    head, frac, tz = match["head"], match["frac"], match["tz"]
    try:
        moment = dt.datetime.fromisoformat(head + (tz or ""))
    except ValueError:
        raise ValueError(f"--start-time must be an ISO 8601 date-time such as "
                         f"2013-08-30T09:18:17.7+02:00, got {text!r}") from None
    iso = head + (f".{frac}" if frac else "") + (tz or "")
    return iso, epoch_ns(moment, _fraction_ns(frac)), tz is not None


def parse_date_time(date_text: str, time_text: str) -> tuple[str, int]:
    """A DAQ's separate date and time fields (``2013/08/30``, ``09:18:17,725441``) ->
    (ISO text without an offset, epoch ns taking the time as UTC).

    Raises ValueError if they do not parse.
    """
    date_text, time_text = date_text.strip(), time_text.strip()
    m = re.match(r"^(\d{4})[/.-](\d{1,2})[/.-](\d{1,2})$", date_text)
    t = re.match(r"^(\d{1,2}):(\d{2}):(\d{2})(?:[.,](\d+))?$", time_text)
    if not (m and t):
        raise ValueError(f"date {date_text!r} / time {time_text!r} not understood")
    moment = dt.datetime(int(m[1]), int(m[2]), int(m[3]), int(t[1]), int(t[2]), int(t[3]))
    frac = t[4] or ""
    iso = moment.isoformat() + (f".{frac}" if frac else "")
    return iso, epoch_ns(moment, _fraction_ns(frac))
