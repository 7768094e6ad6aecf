"""The notebooks in notebooks/ run from top to bottom without an error.

Each runs in a fresh kernel (nbclient, kernel spec ``python3``). jupyter_client replaces the
spec's ``python`` with the running interpreter (``sys.executable``), so the kernel is this
venv's Python whatever ``python`` on PATH is; ``test_kernel_is_this_interpreter`` checks it.
The notebooks reuse the demo's models and fits (``WRISTSHOCK_OUT``), so they run in seconds
once the session's demo fixture has run.
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
NAMES = sorted(p.name for p in NOTEBOOKS.glob("*.ipynb"))


def _execute(book, cwd: Path, timeout_s: int = 300):
    client = NotebookClient(book, timeout=timeout_s, kernel_name="python3",
                            resources={"metadata": {"path": str(cwd)}})
    return client.execute()


def test_there_are_four_notebooks():
    assert len(NAMES) == 4, NAMES


def test_kernel_is_this_interpreter(tmp_path):
    book = nbformat.v4.new_notebook()
    book.cells = [nbformat.v4.new_code_cell("import sys; print(sys.prefix)")]
    done = _execute(book, tmp_path, timeout_s=120)
    printed = done.cells[0].outputs[0]["text"].strip()
    assert printed == sys.prefix, (printed, sys.prefix)


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_notebook_runs(name, demo_outputs, monkeypatch, tmp_path):
    monkeypatch.setenv("WRISTSHOCK_OUT", str(demo_outputs))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    book = nbformat.read(NOTEBOOKS / name, as_version=4)
    done = _execute(book, NOTEBOOKS)
    nbformat.write(done, tmp_path / name)  # kept for a look when a test fails
    code = [c for c in done.cells if c.cell_type == "code"]
    assert all(c.execution_count for c in code), [c.source[:40] for c in code if not c.execution_count]
    errors = [o for c in code for o in c.outputs if o.get("output_type") == "error"]
    assert errors == [], errors
    # every figure made it out
    images = [o for c in code for o in c.outputs if "image/png" in o.get("data", {})]
    assert images, f"{name} showed no figure"
