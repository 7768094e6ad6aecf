"""Fixtures shared across test folders: the demo, run once per session, and a racket of a
lab's own.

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


#: a racket of a lab's own (Table 1's fields) that is possible and consistent: its moment of
#: inertia about the grip's axis, 70 mm from the butt, is I_GR = I_GY + m (x_G - 70 mm)^2
#: = 15 + 300 g x (250 mm)^2 = 33.75 g m^2
OWN_RACKET_TOML = """\
racket_id = "MY-FRAME"
length_mm = 685.0
face_area_cm2 = 645.0
mass_g = 300.0
cg_from_butt_mm = 320.0
I_GY_g_m2 = 15.0
I_GX_g_m2 = 1.6
I_GR_g_m2 = 33.8
face_centre_from_butt_mm = 500.0
"""


@pytest.fixture
def own_racket_toml() -> str:
    """The text of a racket file (``--racket-file R.toml``) of a frame of a lab's own,
    ``MY-FRAME``: possible and consistent, so each test edits the one field it is about."""
    return OWN_RACKET_TOML
