"""The predictor's methods are one type: every name compared through ``predict.methods.Method``,
none as a bare string outside that module (an AST walk over the library), and the plain names
still what files and the command line carry."""

from __future__ import annotations

import ast
import json
import subprocess
from pathlib import Path

import pytest

from predict import defaults
from predict.methods import ARM_MODEL, MODAL, Method

ROOT = Path(__file__).resolve().parents[2]
NAMES = {m.value for m in Method}


def _literal(node) -> bool:
    if isinstance(node, ast.Constant):
        return node.value in NAMES
    if isinstance(node, (ast.Tuple, ast.Set, ast.List)) and node.elts:
        return all(isinstance(e, ast.Constant) and e.value in NAMES for e in node.elts)
    return False


def method_strings_compared(source: str) -> list[str]:
    """Each comparison of ``source`` with a method's name written as a string."""
    return [f"{node.lineno}: {ast.unparse(node)}" for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.Compare)
            and any(_literal(x) for x in [node.left, *node.comparators])]


def test_no_method_string_is_compared_outside_the_enum():
    out = subprocess.run(["git", "ls-files", "*.py"], cwd=ROOT, capture_output=True, text=True,
                         check=False)
    if out.returncode != 0:
        pytest.skip(f"not a git checkout ({out.stderr.strip()})")
    library = [f for f in out.stdout.split()
               if f.split("/")[0] in ("recordings", "ident", "predict", "lab", "wristshock")
               and f != "predict/methods.py"]
    found = {f: hits for f in library
             if (hits := method_strings_compared((ROOT / f).read_text(encoding="utf-8")))}
    assert found == {}, found


def test_the_check_sees_a_string_compared():
    assert method_strings_compared('if method == "handarm" or m in ("kawazoe", "player"):\n'
                                   "    pass\n") == [
        "1: method == 'handarm'", "1: m in ('kawazoe', 'player')"]
    assert method_strings_compared("if method == Method.HANDARM:\n    pass\n") == []


def test_members_are_the_plain_names():
    assert Method("handarm") is Method.HANDARM and Method.HANDARM == "handarm"
    assert json.dumps({"method": Method.PLAYER}) == '{"method": "player"}'
    assert f"{Method.KAWAZOE}" == "kawazoe"
    assert [m.is_modal for m in Method] == [True, True, False, False]
    assert [m.has_arm_model for m in Method] == [False, False, True, True]
    assert set(MODAL) | set(ARM_MODEL) == set(Method)
    # the defaults are the enum's names, as plain strings
    assert defaults.METHODS == tuple(m.value for m in Method)
    assert all(type(m) is str for m in defaults.METHODS), defaults.METHODS
    with pytest.raises(ValueError, match="'nope' is not a valid Method"):
        Method("nope")


def test_no_function_returns_a_bare_tuple_of_more_than_three():
    """Four values or more go back as a named type (a NamedTuple or a dataclass), whose
    fields say what each is, not as positions to remember."""
    out = subprocess.run(["git", "ls-files", "*.py"], cwd=ROOT, capture_output=True, text=True,
                         check=False)
    if out.returncode != 0:
        pytest.skip(f"not a git checkout ({out.stderr.strip()})")
    found = []
    for f in out.stdout.split():
        if f.split("/")[0] not in ("recordings", "ident", "predict", "lab", "wristshock"):
            continue
        for node in ast.walk(ast.parse((ROOT / f).read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                found += [f"{f}:{sub.lineno} {node.name}" for sub in ast.walk(node)
                          if isinstance(sub, ast.Return) and isinstance(sub.value, ast.Tuple)
                          and len(sub.value.elts) > 3]
    assert found == [], found
