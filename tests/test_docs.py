"""The documentation's promises that hold without building it: no docstring, comment or page
cites a document that is not in the repository, and every public name of the five packages
has a place in the API reference (``docs/_ext/api_names.py`` decides which module
page documents it). ``make docs`` builds the pages themselves, warnings as errors."""

from __future__ import annotations

import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: a cited document: a path or a name ending in .md or .rst
CITED = re.compile(r"[\w./-]*[A-Za-z_]\w*\.(?:md|rst)\b")


def _tracked(*patterns: str) -> list[str]:
    out = subprocess.run(["git", "ls-files", *patterns], cwd=ROOT, capture_output=True,
                         text=True, check=False)
    if out.returncode != 0:
        pytest.skip(f"not a git checkout ({out.stderr.strip()})")
    return out.stdout.split()


def test_every_cited_document_is_in_the_repository():
    everything = set(_tracked())
    names = {Path(f).name for f in everything}
    missing = []
    for name in _tracked("*.py", "*.md", "*.rst", "*.ipynb", "*.toml"):
        path = ROOT / name
        if path.is_symlink() or name == "tests/test_docs.py":  # this file cites examples
            continue
        for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            for cited in CITED.findall(line):
                if "/" not in cited and cited.count(".") > 1:  # a module: docutils.parsers.rst
                    continue
                here = (path.parent / cited).resolve()
                known = (cited in everything or cited in names
                         or (here.is_relative_to(ROOT) and str(here.relative_to(ROOT)) in everything))
                if not known:
                    missing.append(f"{name}:{lineno}: {cited}")
    assert missing == [], "documents cited but not in the repository:\n" + "\n".join(missing)


def test_the_citation_check_can_fail(tmp_path):
    assert CITED.findall("the defaults of PHYSICS.md, section 2") == ["PHYSICS.md"]
    assert CITED.findall("see docs/physics.rst section 2") == ["docs/physics.rst"]


def test_every_public_name_has_a_page_in_the_api_reference():
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        docs = importlib.import_module("api_names")
    finally:
        sys.path.remove(str(ROOT / "docs" / "_ext"))
    documented = {(module, name) for module, entries in docs.api_names().items()
                  for _, name in entries}
    undocumented = []
    for package in docs.PACKAGES:
        for name in getattr(importlib.import_module(package), "__all__", []):
            home = docs.home_of(package, name)
            if (home, name) not in documented:
                undocumented.append(f"{package}.{name} (defined in {home})")
    assert undocumented == [], undocumented


def functions_without_parameters(source: str, where: str) -> list[str]:
    """Each public function or method of ``source`` that takes arguments and whose docstring
    has no numpydoc ``Parameters`` section (a class's methods count, nested functions not)."""
    import ast

    missing = []

    def visit(body, prefix=""):
        for node in body:
            if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                visit(node.body, f"{node.name}.")
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                    and not node.name.startswith("_"):
                a = node.args
                names = [x.arg for x in (*a.posonlyargs, *a.args, *a.kwonlyargs)
                         if x.arg not in ("self", "cls")]
                names += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
                if names and "Parameters\n" not in (ast.get_docstring(node) or ""):
                    missing.append(f"{where}:{node.lineno} {prefix}{node.name}")

    visit(ast.parse(source).body)
    return missing


def test_every_public_function_states_its_parameters():
    """numpydoc's Parameters section (names, types, units) on every public function and
    method of the five packages that takes arguments."""
    missing = []
    for name in _tracked("*.py"):
        parts = Path(name).parts
        if parts[0] not in ("recordings", "ident", "predict", "lab", "wristshock") or any(
                p.startswith("_") and p != "__init__.py" for p in parts):
            continue
        missing += functions_without_parameters((ROOT / name).read_text(encoding="utf-8"), name)
    assert missing == [], f"{len(missing)} without a Parameters section:\n" + "\n".join(missing)


def test_the_parameters_check_can_fail():
    source = '''
def documented(x):
    """One.

    Parameters
    ----------
    x : float
        A length (m).
    """


def bare(x):
    """Two."""


def no_arguments():
    """Three."""


class Thing:
    def method(self, y):
        """Four."""
'''
    assert functions_without_parameters(source, "m.py") == ["m.py:12 bare", "m.py:21 Thing.method"]
