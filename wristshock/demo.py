"""The end-to-end demo: the sample recordings -> ident -> fit -> predict -> the report.

``wristshock demo [-o out]`` (and ``make demo``) calls :func:`run_demo`, which writes::

    out/report.html                 the validation report of the three sample rackets
    out/<racket>/model.json         the modal model identified from the hammer test
    out/<racket>/fit.json           the damping multipliers fitted to the strokes
    out/<racket>/validation.json    every method validated on held-out strokes (5-fold)
    out/<racket>/sweep.csv          the face swept at 30 m/s by the validated method: the
                                    player fitted on the other rackets' strokes
    out/validation_racket_out.json  each racket scored by the player fitted on the others
                                    (VALIDATION.json version 2)
    out/player.json                 the player fitted on every racket's strokes (PLAYER.json)

Progress goes to stderr; the caller prints where the report is.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from wristshock import pipeline, report


@dataclass(frozen=True)
class DemoResult:
    """Where the demo wrote its files, and how long each part took (seconds)."""

    report: Path
    outputs: dict            # racket -> {"model", "fit", "validation", "sweep"}: Path
    timings_s: dict = field(default_factory=dict)
    analyses: tuple = ()     # the pipeline.Analysis of each racket, for scripts and notebooks
    run_outputs: dict = field(default_factory=dict)  # "validation_racket_out", "player": Path


def run_demo(out_dir: str | os.PathLike = "out", *, samples_dir: str | os.PathLike | None = None,
             rackets: Sequence[str] = pipeline.RACKETS,
             settings: pipeline.Settings | None = None, progress: bool = True,
             command: str | None = "wristshock demo") -> DemoResult:
    """Run the whole pipeline on the sample recordings and write the outputs under ``out_dir``.

    Parameters
    ----------
    out_dir : str or os.PathLike, optional
        The output folder (made when missing), ``out`` by default; the files listed in the
        module notes are written there.
    samples_dir : str, os.PathLike or None, optional
        The folder of the sample recordings (``<racket>_hammer.mcap``,
        ``<racket>_strokes.mcap``); None: the ``recordings`` package's.
    rackets : sequence of str, optional
        The rackets run, by default the three samples (``wristshock.pipeline.RACKETS``).
    settings : wristshock.pipeline.Settings, optional
        None: ``Settings()``.
    progress : bool, optional
        Bars and messages on stderr (on by default).
    command : str or None, optional
        The command line shown in the report's provenance (None: none).

    Returns
    -------
    DemoResult
        The report's path; per racket the files written (``wristshock.pipeline.write_outputs``)
        and the run's (``write_run_outputs``); the seconds of the analysis, of the players'
        jobs in the workers, of the report and in total (``timings_s``, key ``total``); and
        the ``Analysis`` of each racket.

    Raises
    ------
    wristshock.pipeline.PipelineError
        ``out_dir`` exists and is not a folder, or a sample recording is missing.
    """
    settings = settings or pipeline.Settings()
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise pipeline.PipelineError(f"demo output {out_dir} exists and is not a directory")
    t_start = time.perf_counter()
    jobs = pipeline.sample_recordings(samples_dir, rackets)
    analyses = pipeline.analyse_many(jobs, settings, progress=progress)
    t_analysed = time.perf_counter()
    outputs = {a.racket: pipeline.write_outputs(a, out_dir / a.racket) for a in analyses}
    run_outputs = pipeline.write_run_outputs(analyses, out_dir)
    if progress:
        print("demo: writing the report", file=sys.stderr, flush=True)
    timings = {"analysis (all rackets and players)": t_analysed - t_start}
    players = next((a.players for a in analyses if a.players is not None), None)
    if players is not None:
        timings.update({f"{name} (in a worker)": seconds
                        for name, seconds in players.timings_s.items()})
    doc = pipeline.build_report(analyses, settings, command=command, timings_s=timings)
    path = report.write_html(doc, out_dir / "report.html")
    timings["report"] = time.perf_counter() - t_analysed
    timings["total"] = time.perf_counter() - t_start
    return DemoResult(report=path, outputs=outputs, timings_s=timings, analyses=tuple(analyses),
                      run_outputs=run_outputs)


__all__ = ["DemoResult", "run_demo"]
