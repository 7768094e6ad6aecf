"""Benchmark: the first ``wristshock ident`` of a fresh installation against the runs after it.

As a new user gets it: a clean clone of this checkout's commit (``git clone``; uncommitted
changes are not in it), a new virtual environment, ``pip install -e .`` (wheels from pip's
cache), then ``wristshock ident`` on a sample hammer test three times. The first run finds
no bytecode of the project and no compiled kernel; the command line never needs numba
(``ident.roots``: it takes LAPACK's polished roots), so nothing is compiled in it. Printed:
each run's wall and CPU time (user + system of the command, from ``getrusage``), whether the
command imported numba, the machine's load, and the ratios ``first_over_second_wall`` and
``first_over_second_cpu`` (the last line; "second" is the faster of runs 2 and 3). On a
shared machine the CPU times are the steadier figures.

Run: ``.venv/bin/python benchmarks/bench_first_run.py [--venv PATH] [--sample NAME]``
(``--venv``: an environment with the project installed already, e.g. to time a second clone).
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
# the command line's own entry point, in a process that then says whether numba was loaded
_IDENT = ("import sys; from wristshock.cli import main; status = main(sys.argv[1:]); "
          "print('numba imported:', 'numba' in sys.modules, file=sys.stderr); "
          "sys.exit(status)")


def _run(cmd, env=None) -> tuple[float, float, str]:
    """Wall and CPU seconds of a command (CPU: user + system of the child) and its stderr."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stderr


def _fresh_install(where: Path) -> Path:
    """A clean clone of HEAD in ``where/clone`` installed (editable) into ``where/venv``."""
    clone, venv = where / "clone", where / "venv"
    subprocess.run(["git", "clone", "-q", "--no-hardlinks", str(ROOT), str(clone)], check=True)
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", "-e",
                    str(clone)], check=True, stderr=subprocess.DEVNULL)
    return venv


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--venv", type=Path, help="an installed virtual environment to use")
    parser.add_argument("--sample", default="TSL_hammer.mcap")
    args = parser.parse_args(argv)
    sample = ROOT / "recordings" / "samples" / args.sample
    with tempfile.TemporaryDirectory() as tmp:
        venv = args.venv or _fresh_install(Path(tmp))
        python = venv / "bin" / "python"
        env = {k: v for k, v in os.environ.items() if k != "WRISTSHOCK_ROOTS"}
        runs = []
        for i in range(3):
            cmd = [str(python), "-P", "-c", _IDENT, "ident", str(sample), "-o",
                   str(Path(tmp) / f"m{i}.json"), "--no-progress"]
            wall, cpu, err = _run(cmd, env=env)
            runs.append((wall, cpu))
            numba = next((ln for ln in err.splitlines() if ln.startswith("numba imported")), "?")
            print(f"run {i + 1}: {wall:.2f} s wall, {cpu:.2f} s CPU ({numba})")
        print(f"load: {os.getloadavg()[0]:.1f} (1 min average), {os.cpu_count()} cores")
        second_wall = min(r[0] for r in runs[1:])
        second_cpu = min(r[1] for r in runs[1:])
        print(f"first_over_second_wall: {runs[0][0] / second_wall:.2f}")
        print(f"first_over_second_cpu: {runs[0][1] / second_cpu:.2f}")


if __name__ == "__main__":
    main()
