"""Fixtures shared across test folders: the demo, run once per session.

The demo (sample recordings -> ident -> fit -> predict -> report) is the slowest thing the
suite does, so it runs once and the report, browser, demo and notebook tests read its outputs.
"""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory):
    """The result of ``wristshock.demo.run_demo`` into a temporary ``out`` directory, with the
    roots the command line takes (``wristshock demo`` writes the regression fixture; the
    methods differ by round-off, see ``ident.roots``)."""
    from ident.roots import method_for_this_run
    from wristshock import demo

    out = tmp_path_factory.mktemp("demo") / "out"
    with method_for_this_run("lapack"):
        return demo.run_demo(out, progress=False)


@pytest.fixture(scope="session")
def demo_outputs(demo_run):
    """The demo's output directory (``report.html``, ``<racket>/model.json`` ...)."""
    return demo_run.report.parent


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist (``make test`` runs two workers), every test that reads the demo
    runs on one worker (``--dist loadgroup``), so that the demo, the suite's longest fixture,
    runs once and not once a worker."""
    for item in items:
        if "demo_run" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.xdist_group("demo"))
