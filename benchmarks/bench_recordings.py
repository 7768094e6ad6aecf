"""Benchmark: reading every sample of a recording with recordings.read versus a generic decode.

Two layouts of a 60 s, 4-channel, 51.2 kHz recording of float32 noise, written to a
temporary directory:

- this toolkit's own (``recordings.Writer``: one channel a chunk, 8192-sample blocks, zstd),
  read with ``read_channels()`` (and channel by channel with ``iter_blocks`` and
  ``samples()``);
- another MCAP writer's (the plain mcap library and the protobuf library's class: every
  channel's 4096-sample blocks interleaved in 1 MiB chunks), in lz4, zstd and uncompressed,
  read with ``read_channels()`` (one pass) and channel by channel with ``samples()`` (values
  and their float64 time axis), each on a newly opened recording.

The peer is the generic decode: the mcap library's reader with ``validate_crcs=True`` and
the protobuf library's generated ``SampleBlock`` class (``FromString`` per block, then
``np.array(msg.samples)``), in one pass over the file, joined per channel. Both decompress
the same chunks and check their CRCs; ``recordings.read`` also checks the data section CRC
(where the file has one) and the format's block rules (clock, overlap, NaN). Times are the
process's CPU time (``time.process_time``; steadier than wall time on a shared machine), the
best of ``--repeat`` runs; every figure comes from the same run, side by side. The ratios are
the last lines (``foreign_<compression>_read_channels_speedup`` and
``foreign_<compression>_samples_speedup`` for lz4, zstd and none, ``own_iter_blocks_speedup``
and, last, ``speedup_vs_protobuf`` for the own layout read with ``read_channels``); a ratio
above 1 is faster than the generic decode.

With protobuf's default ``upb`` backend, ``np.array(msg.samples)`` goes through the buffer
protocol and does not materialize Python floats; the pure-Python backend (one Python float
per sample, the cost the hand decoder avoids) is measured too, in a subprocess, on 5 s.

Run: ``.venv/bin/python benchmarks/bench_recordings.py [--seconds 60] [--repeat 5]``
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from mcap.reader import make_reader

import recordings
from recordings.schema import sample_block_class
from recordings.testing import write_interleaved

FS_HZ = 51200.0
SENSORS = ("hammer", "G", "T", "W")


def write(path: Path, seconds: float, compression: str = "zstd") -> int:
    rng = np.random.default_rng(0)
    n_total = int(seconds * FS_HZ)
    step = 8192
    with recordings.Writer(path, kind="hammer_test", racket="BENCH",
                           points={"G": {"x_mm": 70, "y_mm": 0}, "T": {"x_mm": 600, "y_mm": 0},
                                   "W": {"x_mm": 10, "y_mm": 0}},
                           compression=compression) as w:
        w.add_sensor("hammer", quantity="force", unit="N", sample_rate_hz=FS_HZ,
                     full_scale=2000, point="roving")
        for name in SENSORS[1:]:
            w.add_sensor(name, quantity="acceleration", unit="m/s^2", sample_rate_hz=FS_HZ,
                         full_scale=5000, point=name)
        for first in range(0, n_total, step):
            n = min(step, n_total - first)
            for name in SENSORS:
                w.write_samples(name, first, rng.standard_normal(n).astype(np.float32))
    return n_total * len(SENSORS) * 4


def read_ours(path: Path) -> tuple[int, float]:
    """Every channel's values with ``iter_blocks`` (the same work as :func:`read_protobuf`)."""
    t0 = time.process_time()
    rec = recordings.read(path)
    n = 0
    for topic in rec.sensor_topics:
        values = np.concatenate([block for _, block in rec.iter_blocks(topic)])
        n += values.nbytes
    return n, time.process_time() - t0


def read_ours_with_time(path: Path) -> tuple[int, float]:
    """Every channel with ``samples()``: values and their float64 time axis."""
    t0 = time.process_time()
    rec = recordings.read(path)
    n = 0
    for topic in rec.sensor_topics:
        _, values = rec.samples(topic)
        n += values.nbytes
    return n, time.process_time() - t0


def read_channels(path: Path) -> tuple[int, float]:
    """Every channel's values with ``read_channels`` (one pass; time axes not asked for)."""
    t0 = time.process_time()
    rec = recordings.read(path)
    n = sum(c.values.nbytes for c in rec.read_channels().values())
    return n, time.process_time() - t0


def read_protobuf(path: Path) -> tuple[int, float]:
    """The generic decode: mcap's reader (CRCs validated) and the protobuf library's class,
    one pass over the file, blocks joined per channel."""
    cls = sample_block_class()
    t0 = time.process_time()
    blocks: dict[str, list] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        for _, channel, message in reader.iter_messages():
            if channel.topic.startswith("/daq/"):
                msg = cls.FromString(message.data)
                blocks.setdefault(channel.topic, []).append(
                    np.array(msg.samples, dtype=np.float32))
    n = sum(np.concatenate(b).nbytes for b in blocks.values())
    return n, time.process_time() - t0


def _best(fn, path: Path, repeat: int) -> tuple[int, float]:
    runs = [fn(path) for _ in range(repeat)]
    return runs[0][0], min(t for _, t in runs)


def _python_backend_rate(path: Path) -> float:
    """MB/s of the protobuf library's pure-Python backend (one Python float per sample),
    measured in a subprocess because the backend is chosen when protobuf is imported."""
    import os
    import subprocess
    import sys

    code = ("import sys, bench_recordings as b; from pathlib import Path; "
            "n, t = b.read_protobuf(Path(sys.argv[1])); print(n / t / 1e6)")
    env = {**os.environ, "PROTOCOL_BUFFERS_PYTHON_IMPLEMENTATION": "python",
           "PYTHONPATH": str(Path(__file__).parent)}
    out = subprocess.run([sys.executable, "-c", code, str(path)], env=env, check=True,
                         capture_output=True, text=True)
    return float(out.stdout.strip())


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd",
                        help="of the own-layout file")
    args = parser.parse_args(argv)
    from google.protobuf.internal import api_implementation

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.mcap"
        t0 = time.process_time()
        n_bytes = write(path, args.seconds, args.compression)
        t_write = time.process_time() - t0
        print(f"recording: {args.seconds:g} s, {len(SENSORS)} channels, {FS_HZ:g} Hz, "
              f"{n_bytes / 1e6:.1f} MB of float32 samples, file {path.stat().st_size / 1e6:.1f} "
              f"MB ({args.compression}); CPU times, best of {args.repeat}")
        print(f"write_MB_s: {n_bytes / t_write / 1e6:.0f}")
        foreign = {}
        for compression in ("lz4", "zstd", "none"):
            fpath = Path(tmp) / f"foreign_{compression}.mcap"
            write_interleaved(fpath, duration_s=args.seconds, fs_hz=FS_HZ,
                              compression=compression)
            foreign[compression] = fpath
        # one run, side by side: every reader on every file, interleaved repeat by repeat
        times: dict[tuple, float] = {}
        sizes: dict[tuple, int] = {}
        jobs = [("own", path, "iter_blocks", read_ours), ("own", path, "samples",
                                                          read_ours_with_time),
                ("own", path, "read_channels", read_channels),
                ("own", path, "generic", read_protobuf)]
        for compression, fpath in foreign.items():
            jobs += [(compression, fpath, "read_channels", read_channels),
                     (compression, fpath, "samples", read_ours_with_time),
                     (compression, fpath, "generic", read_protobuf)]
        for _ in range(args.repeat):
            for layout, file, name, fn in jobs:
                n, t = fn(file)
                key = (layout, name)
                times[key] = min(times.get(key, np.inf), t)
                sizes[key] = n
        expected = {k: n_bytes if k[0] == "own" else int(round(args.seconds * FS_HZ)) * 16
                    for k in sizes}
        assert sizes == expected, ("not all samples read", sizes, expected)
        short = Path(tmp) / "short.mcap"
        write(short, min(args.seconds, 5.0), args.compression)
        python_backend = _python_backend_rate(short)

        def rate(key):
            return sizes[key] / times[key] / 1e6

        print(f"recordings_read_MB_s: {rate(('own', 'iter_blocks')):.0f} (own layout, "
              "iter_blocks, values)")
        print(f"recordings_samples_MB_s: {rate(('own', 'samples')):.0f} (samples(), values "
              "and float64 t_s)")
        print(f"recordings_read_channels_MB_s: {rate(('own', 'read_channels')):.0f}")
        print(f"protobuf_class_MB_s: {rate(('own', 'generic')):.0f} "
              f"(backend {api_implementation.Type()}, np.array(msg.samples))")
        for compression in foreign:
            print(f"foreign_{compression}: read_channels {rate((compression, 'read_channels')):.0f}"
                  f" MB/s, samples() per channel {rate((compression, 'samples')):.0f} MB/s, "
                  f"generic {rate((compression, 'generic')):.0f} MB/s (file "
                  f"{foreign[compression].stat().st_size / 1e6:.1f} MB)")
        print(f"protobuf_python_backend_MB_s: {python_backend:.1f} (first "
              f"{min(args.seconds, 5.0):g} s)")
        own_rate = rate(("own", "iter_blocks"))
        print(f"speedup_vs_protobuf_python_backend: {own_rate / python_backend:.0f}")
        for compression in foreign:
            for name, how in (("read_channels", "read_channels(), one pass"),
                              ("samples", "samples() channel by channel, with t_s")):
                speedup = times[(compression, "generic")] / times[(compression, name)]
                print(f"foreign_{compression}_{name}_speedup: {speedup:.2f} ({how}, vs the "
                      "generic decode)")
        own_stream = times[("own", "generic")] / times[("own", "iter_blocks")]
        print(f"own_iter_blocks_speedup: {own_stream:.2f} (channel by channel, streaming)")
        own = times[("own", "generic")] / times[("own", "read_channels")]
        print(f"speedup_vs_protobuf: {own:.2f} (own layout, read_channels vs the generic "
              "decode)")


if __name__ == "__main__":
    main()
