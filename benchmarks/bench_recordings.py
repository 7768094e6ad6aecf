"""Benchmark: decoding sample blocks with recordings.read versus the protobuf library.

Writes a 60 s, 4-channel, 51.2 kHz recording (float32 noise, zstd) to a temporary
directory, then reads every channel

1. with ``recordings.read(path).samples(topic)`` (hand decoding with numpy), and
2. with the mcap library's reader and the protobuf library's generated ``SampleBlock``
   class (``FromString`` per block, then ``np.array(msg.samples)``), the way a generic
   consumer would,

and prints both rates in MB/s of float32 sample data and their ratio (the last line,
``speedup_vs_protobuf``). Both paths decompress the same chunks and check their CRCs;
``recordings.read`` also checks the data section CRC and the format's block rules (clock,
overlap, NaN). Times are the process's CPU time (``time.process_time``: one core, and
steadier than wall time on a shared machine); the best of a few runs is reported.

With protobuf's default ``upb`` backend, ``np.array(msg.samples)`` goes through the
buffer protocol and does not materialize Python floats, so both paths are bound by zstd
decompression and CRC; the pure-Python backend (one Python float per sample, the cost the
hand decoder avoids) is measured too, in a subprocess, on the first 5 s.

Run: ``.venv/bin/python benchmarks/bench_recordings.py [--seconds 60] [--repeat 3]``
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


def read_protobuf(path: Path) -> tuple[int, float]:
    cls = sample_block_class()
    t0 = time.process_time()
    n = 0
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        topics = [f"/daq/{s}" for s in SENSORS]
        for topic in topics:
            blocks = []
            for _, _, message in reader.iter_messages(topics=[topic]):
                msg = cls.FromString(message.data)
                blocks.append(np.array(msg.samples, dtype=np.float32))
            n += np.concatenate(blocks).nbytes
    return n, time.process_time() - t0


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
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd")
    args = parser.parse_args(argv)
    from google.protobuf.internal import api_implementation

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.mcap"
        t0 = time.process_time()
        n_bytes = write(path, args.seconds, args.compression)
        t_write = time.process_time() - t0
        print(f"recording: {args.seconds:g} s, {len(SENSORS)} channels, {FS_HZ:g} Hz, "
              f"{n_bytes / 1e6:.1f} MB of float32 samples, file {path.stat().st_size / 1e6:.1f} "
              f"MB ({args.compression})")
        print(f"write_MB_s: {n_bytes / t_write / 1e6:.0f}")
        ours = min(read_ours(path)[1] for _ in range(args.repeat))
        ours_t = min(read_ours_with_time(path)[1] for _ in range(args.repeat))
        theirs = min(read_protobuf(path)[1] for _ in range(max(1, args.repeat - 1)))
        assert read_ours(path)[0] == read_protobuf(path)[0] == n_bytes, "not all samples read"
        short = Path(tmp) / "short.mcap"
        write(short, min(args.seconds, 5.0), args.compression)
        python_backend = _python_backend_rate(short)
        print(f"recordings_read_MB_s: {n_bytes / ours / 1e6:.0f} (iter_blocks, values)")
        print(f"recordings_samples_MB_s: {n_bytes / ours_t / 1e6:.0f} (samples(), values "
              "and float64 t_s)")
        print(f"protobuf_class_MB_s: {n_bytes / theirs / 1e6:.0f} "
              f"(backend {api_implementation.Type()}, np.array(msg.samples))")
        print(f"protobuf_python_backend_MB_s: {python_backend:.1f} (first "
              f"{min(args.seconds, 5.0):g} s)")
        print(f"speedup_vs_protobuf_python_backend: {n_bytes / ours / 1e6 / python_backend:.0f}")
        print(f"speedup_vs_protobuf: {theirs / ours:.2f}")


if __name__ == "__main__":
    main()
