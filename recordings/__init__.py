"""recordings: the MCAP profile ``wristshock-daq/1``, its reader, writer, importers and the
virtual lab.

>>> import recordings
>>> with recordings.Writer("x.mcap", kind="strokes", racket="TSL") as w:  # doctest: +SKIP
...     w.add_sensor("grip", quantity="acceleration", unit="m/s^2", sample_rate_hz=51200,
...                  full_scale=5000, point="G")
...     w.write_samples("grip", 0, samples)
>>> rec = recordings.read("x.mcap")  # doctest: +SKIP
>>> t_s, accel_m_s2 = rec.samples("grip")  # doctest: +SKIP
"""

from recordings.errors import RecordingError
from recordings.reader import Recording, check, read
from recordings.schema import PROFILE, SCHEMA_NAME
from recordings.writer import Writer

__all__ = ["PROFILE", "SCHEMA_NAME", "Recording", "RecordingError", "Writer", "check", "read"]
