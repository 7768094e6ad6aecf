"""recordings: the MCAP profile ``wristshock-daq/1``, its reader, writer, importers and the
virtual lab.

Modules of the format I/O: ``schema`` (the SampleBlock protobuf schema, built in code, its
hand encoder/decoder and the JSON event schemas), ``writer`` (:class:`Writer`), ``reader``
(:func:`read`, :class:`Recording`, :func:`check`), ``rules`` (every rule of the format, as
functions that return violations), ``salvage`` (the salvage scan, :class:`SalvageReport`
and ``write_recording``), ``errors`` (:class:`RecordingError`), ``testing`` (small example
recordings with known content) and ``_container`` (MCAP record parsing).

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
from recordings.salvage import SalvageReport
from recordings.schema import PROFILE, SCHEMA_NAME
from recordings.writer import Writer

__all__ = ["PROFILE", "SCHEMA_NAME", "Recording", "RecordingError", "SalvageReport", "Writer",
           "check", "read"]
