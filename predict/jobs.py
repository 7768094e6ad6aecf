"""Independent jobs in worker processes, their warnings brought back to the caller.

A worker's warnings would otherwise print in the worker, or, under a filter that makes them
errors (the test suite's), kill the job; :class:`JobCall` keeps them with the result and
:func:`reissue` warns each distinct one once in the caller's process.
"""

from __future__ import annotations

import concurrent.futures
import os
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from threadpoolctl import threadpool_limits


@dataclass(frozen=True)
class JobCall:
    """``function(job)`` returning ``(result, warnings, seconds)``: the warnings it raised
    as ``(category, message)`` pairs, and its wall-clock time."""

    function: Callable

    def __call__(self, job):
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = self.function(job)
        return result, [(w.category, str(w.message)) for w in caught], time.perf_counter() - t0


def one_blas_thread() -> None:
    """A worker process's initializer: one BLAS thread in it. The workers already take one
    core each; BLAS's own threads on top of them (OpenBLAS starts one a core in every
    process) fight over the same cores: a player fit took 67 s of CPU for 43 s of wall
    time with them, 39 s of both without."""
    threadpool_limits(1)


def reissue(caught, seen: set | None = None) -> None:
    """Warnings kept by a job (``(category, message)`` pairs), each distinct one warned once
    here, in the caller's process.

    Parameters
    ----------
    caught : iterable of tuple
        ``(category, message)`` pairs, as :class:`JobCall` returns them.
    seen : set, optional
        Pairs already warned, updated in place, so that several jobs' warnings are warned once
        between them; None: a new set (only this call's repeats are dropped).
    """
    seen = set() if seen is None else seen
    for category, message in caught:
        if (category, message) not in seen:
            seen.add((category, message))
            warnings.warn(message, category, stacklevel=3)


def run_jobs(function: Callable, jobs: Sequence, *, workers: int | None = None,
             done: Callable | None = None) -> list:
    """``function(job)`` for each job, in ``workers`` processes (None: one a job, at most one a
    core; 1: in this process); results in the order of ``jobs``; ``done(i, result)`` is
    called as each ends. The jobs' warnings are warned here, each distinct one once.

    Parameters
    ----------
    function : callable
        Called with one job; with several workers it and the jobs must be picklable.
    jobs : sequence
        The jobs' arguments.
    workers : int, optional
        The number of worker processes (each with one BLAS thread); None (or 0): one a job, at
        most one a core; 1, or a single job: in this process.
    done : callable, optional
        ``done(i, result)``, called in this process as job ``i`` ends (in the order they end).

    Returns
    -------
    list
        ``function(job)`` for each job, in the order of ``jobs``.
    """
    n = workers or min(len(jobs), os.cpu_count() or 1)
    call, seen = JobCall(function), set()
    if n <= 1 or len(jobs) <= 1:
        out = []
        for i, job in enumerate(jobs):
            result, caught, _ = call(job)
            reissue(caught, seen)
            out.append(result)
            if done:
                done(i, result)
        return out
    results = {}
    with concurrent.futures.ProcessPoolExecutor(max_workers=n, initializer=one_blas_thread) as pool:
        futures = {pool.submit(call, job): i for i, job in enumerate(jobs)}
        for future in concurrent.futures.as_completed(futures):
            result, caught, _ = future.result()
            reissue(caught, seen)
            results[futures[future]] = result
            if done:
                done(futures[future], result)
    return [results[i] for i in range(len(jobs))]
