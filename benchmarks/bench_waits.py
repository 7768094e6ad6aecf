"""Benchmark: what a person waits for, each command timed in one run beside its target.

Each row is a command of the README run as a user runs it (``wristshock ...`` in a child
process, progress off), timed by its wall clock and its CPU (user + system of the child and
its workers, from ``getrusage``):

- ``demo``: ``wristshock demo`` into a temporary folder (set-up done), the held-out
  validation and the leave-one-racket-out included;
- ``validate``: ``wristshock validate`` of IS-10's sample strokes with the demo's model, on
  every core (the default) and in one process (``--jobs 1``);
- ``report``: ``wristshock report`` of IS-10's sample hammer test and strokes (identification,
  fit, validation and the page);
- ``ident_real``: ``wristshock ident`` of the real beam's 50 kHz, 1 s LabVIEW record
  (``tests/data/lvm_beam``, imported first) over 300 to 4000 Hz.

The reading rows are ``bench_recordings.py``'s (``foreign_<compression>_samples_speedup``), the
identification's ratio to its peer ``bench_ident.py``'s, and the suite's time ``make test``'s
own last line. The machine's load is printed first: on a shared machine the CPU times are the
steadier figures, and "idle" targets hold only when the load is near 0.

Run: ``.venv/bin/python benchmarks/bench_waits.py [--only demo validate report ident_real]``
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "recordings" / "samples"
BEAM_LVM = ROOT / "tests" / "data" / "lvm_beam" / "acceleration.lvm"
#: issue 22's targets on an idle machine (wall seconds)
TARGETS_S = {"demo": 60.0, "validate": 12.0, "report": 30.0, "ident_real": 5.0}
ROWS = ("demo", "validate", "report", "ident_real")


def wristshock(*args) -> tuple[float, float]:
    """Wall and CPU seconds of ``wristshock ARGS`` (CPU: user + system of the child and of
    the processes it waited for)."""
    cmd = [str(Path(sys.executable).parent / "wristshock"), *map(str, args)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def _line(name: str, wall: float, cpu: float, note: str = "") -> None:
    target = TARGETS_S.get(name)
    verdict = "" if target is None else (f"  target <= {target:g} s idle: "
                                         + ("met" if wall <= target else "missed"))
    print(f"{name}_s: {wall:.1f} wall, {cpu:.1f} CPU{verdict}{note}", flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=ROWS, default=list(ROWS))
    args = parser.parse_args(argv)
    load = os.getloadavg()
    print(f"load average (1, 5, 15 min): {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; "
          f"{os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        demo_out = tmp / "demo"
        if "demo" in args.only or "validate" in args.only:
            wall, cpu = wristshock("demo", "-o", demo_out, "--no-progress")
            if "demo" in args.only:
                _line("demo", wall, cpu)
        if "validate" in args.only:
            model = demo_out / "IS-10" / "model.json"
            strokes = SAMPLES / "IS-10_strokes.mcap"
            wall, cpu = wristshock("validate", strokes, "--model", model, "-o",
                                   tmp / "v.json", "--no-progress")
            _line("validate", wall, cpu, f" ({os.cpu_count()} processes)")
            wall, cpu = wristshock("validate", strokes, "--model", model, "-o",
                                   tmp / "v1.json", "--no-progress", "--jobs", "1")
            _line("validate_jobs_1", wall, cpu)
        if "report" in args.only:
            wall, cpu = wristshock("report", "--hammer", SAMPLES / "IS-10_hammer.mcap",
                                   "--strokes", SAMPLES / "IS-10_strokes.mcap",
                                   "-o", tmp / "report.html", "--no-progress")
            _line("report", wall, cpu)
        if "ident_real" in args.only:
            beam = tmp / "beam.mcap"
            wristshock("recordings", "import", BEAM_LVM, "-o", beam, "--kind", "hammer_test",
                       "--racket", "BEAM", "--channel", "Force (Trigger)=hammer:force:N:roving",
                       "--channel", "Acceleration (Trigger)=P1:acceleration:g:P1",
                       "--point", "P1=100,0,beam", "--hit-point", "P1")
            wall, cpu = wristshock("ident", beam, "-o", tmp / "beam.json", "--band", 300,
                                   4000, "--no-progress")
            _line("ident_real", wall, cpu, " (50 kHz, 1 s, 300 to 4000 Hz)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
