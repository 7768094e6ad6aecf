"""predict.jobs: jobs in worker processes come back in order, their warnings with them."""

import os
import warnings

import pytest

from predict.jobs import run_jobs


def _square_and_warn(job):
    n, message = job
    if message:
        warnings.warn(message, UserWarning, stacklevel=1)
    return n * n, os.getpid()


@pytest.mark.parametrize("workers", [1, 2])
def test_results_come_back_in_the_order_of_the_jobs_with_each_warning_once(workers):
    jobs = [(n, "a note" if n % 2 else None) for n in range(7)]
    done = []
    with pytest.warns(UserWarning, match="a note") as caught:
        out = run_jobs(_square_and_warn, jobs, workers=workers,
                       done=lambda i, result: done.append(i))
    assert [r for r, _ in out] == [n * n for n in range(7)]
    assert sorted(done) == list(range(7))
    assert len([w for w in caught if str(w.message) == "a note"]) == 1, [str(w.message) for w in caught]
    pids = {pid for _, pid in out}
    if workers == 1:
        assert pids == {os.getpid()}
    else:
        assert os.getpid() not in pids
