"""The virtual lab must not import ident or predict (it stands in for a real racket)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]
SOURCES = sorted((ROOT / "recordings" / "synth").glob("*.py")) + [
    ROOT / "wristshock" / "commands_synth.py"]
FORBIDDEN = {"ident", "predict"}


def test_sources_import_neither_ident_nor_predict():
    assert len(SOURCES) >= 6, SOURCES
    for path in SOURCES:
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            bad = [n for n in names if n.split(".")[0] in FORBIDDEN]
            assert not bad, f"{path.name}:{node.lineno} imports {bad}"


def test_running_the_lab_loads_neither_ident_nor_predict():
    code = (
        "import sys\n"
        "import recordings.synth.session, recordings.synth.strokes, recordings.synth.hammer\n"
        "import wristshock.commands_synth\n"
        "from recordings.synth import contact, daq, fe_model, modal_response\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('ident', 'predict'))\n"
        "print(bad)\n"
        "sys.exit(1 if bad else 0)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
