"""The import contract of the layers, read from the source with ``ast``.

Every module of ``recordings``, ``ident``, ``predict``, ``wristshock`` and ``lab`` is parsed;
every ``import`` and ``from ... import`` counts, at module level and inside functions alike
(an import inside a function still runs, only later), relative imports resolved against the
importing module's package. ``from a import b`` is an import of the module ``a.b`` when
``a/b.py`` (or ``a/b/__init__.py``) exists, else of ``a`` itself. The importing of a parent
package that Python does on the way (``a`` before ``a.b``) is not counted: a package's
``__init__`` that gathers its submodules would otherwise close a cycle with every one of them.
What is counted is that a facade package, one whose ``__init__`` gathers its submodules
(``predict``, ``recordings``), stands for all of its modules (a link from ``a`` to each
``a.b``): a module that imports a facade enclosing it (``from recordings import check`` inside
``recordings.importers``) depends on its own package's front door, a cycle. A package
whose ``__init__`` imports none of its own modules (``wristshock``: only ``__version__``) is a
plain module here.

The contract (docs/design.rst, "Layers and data flow"):

- layering: ``recordings`` imports no other layer; ``ident`` only ``recordings``; ``predict``
  only ``recordings`` and ``ident``; ``wristshock`` anything, and nothing imports it; ``lab``
  (the virtual lab, the independent stand-in for a real racket and player) only
  ``recordings``;
- no cycles: no two modules import each other, and no longer loop either.

A failure names each offending module and its import line (file, line, statement); a cycle
is reported as a shortest loop of such lines. The cycles found when this test was written
(``recordings.reader`` <-> ``recordings.salvage``, ``recordings.importers`` and
``predict.validation.compare`` importing their own facades) were marked as expected failures
until their owners broke them; all are gone, and so are the marks.
"""

from __future__ import annotations

import ast
import functools
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
LAYERS = ("recordings", "ident", "predict", "wristshock", "lab")
#: layer -> the other layers it may import (itself always)
ALLOWED = {
    "recordings": set(),
    "ident": {"recordings"},
    "predict": {"recordings", "ident"},
    "wristshock": {"recordings", "ident", "predict", "lab"},
    "lab": {"recordings"},
}

@dataclass(frozen=True)
class Edge:
    """One import statement's link from a module of the layers to another."""

    source: str  # importing module
    target: str  # imported module
    path: Path
    lineno: int
    text: str  # the import statement as written ("" for a package holding its module)

    def __str__(self) -> str:
        if not self.text:
            return (f"{self.source} -> {self.target}  (the facade package {self.source} "
                    f"stands for its module {self.target})")
        return (f"{self.source} -> {self.target}  "
                f"({self.path.relative_to(ROOT)}:{self.lineno}: {self.text})")


def module_files() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the layers."""
    out = {}
    for layer in LAYERS:
        for path in sorted((ROOT / layer).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The longest prefix of ``name`` that is one of our modules (None: outside the layers)."""
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        candidate = ".".join(parts[:k])
        if candidate in modules:
            return candidate
    return None


def imports_of(module: str, path: Path, modules: dict[str, Path]) -> list[Edge]:
    """Every import of ``module`` that lands in the layers, at any depth of the syntax tree."""
    source = path.read_text()
    tree = ast.parse(source, filename=str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    edges = []
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module
            # ``from a import b``: the module a.b if it exists, else a
            targets = [f"{stem}.{a.name}" if f"{stem}.{a.name}" in modules else stem
                       for a in node.names]
        else:
            continue
        text = " ".join((ast.get_source_segment(source, node) or "").split())
        for target in dict.fromkeys(targets):
            resolved = _resolve(target, modules)
            if resolved is not None and resolved != module:
                edges.append(Edge(module, resolved, path, node.lineno, text))
    return edges


@functools.cache  # the sources do not change during a run: parsed once, not once a test
def import_graph() -> tuple[Edge, ...]:
    """Every import between modules of the layers, plus each facade's hold on its modules."""
    modules = module_files()
    edges = [e for m, p in modules.items() for e in imports_of(m, p, modules)]
    facades = {e.source for e in edges
               if modules[e.source].name == "__init__.py" and e.target.startswith(e.source + ".")}
    holds = [Edge(m.rpartition(".")[0], m, p, 0, "") for m, p in modules.items()
             if m.rpartition(".")[0] in facades]
    return tuple(edges + holds)


def layer_of(module: str) -> str:
    return module.split(".")[0]


def strongly_connected(edges: list[Edge]) -> list[set[str]]:
    """The import graph's strongly connected components of more than one module (Tarjan)."""
    succ: dict[str, set[str]] = {}
    for e in edges:
        succ.setdefault(e.source, set()).add(e.target)
        succ.setdefault(e.target, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[set[str]] = []

    def visit(v: str) -> None:  # recursion depth is bounded by the ~100 modules
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(succ[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)

    for v in sorted(succ):
        if v not in index:
            visit(v)
    return out


def one_cycle(component: set[str], edges: list[Edge]) -> list[Edge]:
    """A shortest loop through the component's first module, as the import lines that make
    it."""
    inside = [e for e in edges if e.source in component and e.target in component]
    start = min(component)
    # breadth-first from start back to start, so the reported loop is a shortest one
    frontier = [(start, [])]
    seen = {start}
    while frontier:
        nxt = []
        for node, path in frontier:
            for e in inside:
                if e.source != node:
                    continue
                if e.target == start:
                    return path + [e]
                if e.target not in seen:
                    seen.add(e.target)
                    nxt.append((e.target, path + [e]))
        frontier = nxt
    raise AssertionError(f"no loop through {start} in {sorted(component)}")


def _describe(component: set[str], edges: list[Edge]) -> str:
    loop = one_cycle(component, edges)
    return (f"cycle of {len(loop)} module(s) "
            f"{' -> '.join([loop[0].source] + [e.target for e in loop])}:\n    "
            + "\n    ".join(str(e) for e in loop))


# --------------------------------------------------------------------------- the tests
def test_every_layer_is_parsed():
    modules = module_files()
    counts = {layer: sum(layer_of(m) == layer for m in modules) for layer in LAYERS}
    assert all(n >= 3 for n in counts.values()), f"modules found per layer: {counts}"
    edges = import_graph()
    # the parser sees function-level and relative imports: the lab's session imports the
    # recordings' writer, the command line imports the lab
    pairs = {(e.source, e.target) for e in edges}
    for pair in (("lab.session", "recordings"), ("wristshock.commands_synth", "lab.session")):
        assert pair in pairs, f"{pair} not found among {len(pairs)} import pairs"


def test_relative_and_function_level_imports_are_resolved(tmp_path):
    """The resolver on a made-up package: ``from . import``, ``from ..x import`` and a
    function's ``import`` all land on the right module."""
    pkg = tmp_path / "ident" / "sub"
    pkg.mkdir(parents=True)
    (tmp_path / "ident" / "__init__.py").write_text("")
    (tmp_path / "ident" / "other.py").write_text("")
    (pkg / "__init__.py").write_text("from . import leaf\n")
    (pkg / "leaf.py").write_text("from ..other import x\n\ndef f():\n    import recordings.files\n")
    (tmp_path / "recordings").mkdir()
    (tmp_path / "recordings" / "__init__.py").write_text("")
    (tmp_path / "recordings" / "files.py").write_text("")
    modules = {"ident": 0, "ident.other": 0, "ident.sub": 0, "ident.sub.leaf": 0,
               "recordings": 0, "recordings.files": 0}
    init = [(e.target, e.lineno) for e in imports_of("ident.sub", pkg / "__init__.py", modules)]
    leaf = [(e.target, e.lineno) for e in imports_of("ident.sub.leaf", pkg / "leaf.py", modules)]
    assert init == [("ident.sub.leaf", 1)], init
    assert leaf == [("ident.other", 1), ("recordings.files", 4)], leaf


@pytest.mark.parametrize("layer", LAYERS)
def test_layering(layer):
    """Each layer imports only the layers above it; nothing imports ``wristshock``."""
    bad = [e for e in import_graph() if e.text and layer_of(e.source) == layer
           and layer_of(e.target) != layer and layer_of(e.target) not in ALLOWED[layer]]
    allowed = sorted(ALLOWED[layer]) or "no other layer"
    assert not bad, (f"{layer} may import {allowed}; {len(bad)} import(s) break it:\n  "
                     + "\n  ".join(str(e) for e in bad))


def test_no_import_cycles():
    """No two modules import each other, and no longer loop."""
    edges = import_graph()
    cycles = strongly_connected(edges)
    assert not cycles, (f"{len(cycles)} import cycle(s):\n  "
                        + "\n  ".join(_describe(c, edges) for c in cycles))


def test_cycles_are_found_and_reported_by_their_lines():
    """The detector on made-up edges: a pair, a loop of three and a facade's hold are found,
    a chain is not, and the report names the import lines."""
    def edge(a, b, line=1):
        return Edge(a, b, ROOT / "lab" / "x.py", line, f"import {b}" if line else "")

    edges = [edge("p.a", "p.b", 3), edge("p.b", "p.a", 7),  # a pair
             edge("q.a", "q.b"), edge("q.b", "q.c"), edge("q.c", "q.a", 9),  # a loop of three
             edge("r", "r.m", 0), edge("r.m", "r", 5),  # a module importing its facade
             edge("s.a", "s.b"), edge("s.b", "s.c")]  # a chain
    found = sorted(sorted(c) for c in strongly_connected(edges))
    assert found == [["p.a", "p.b"], ["q.a", "q.b", "q.c"], ["r", "r.m"]], found
    text = _describe({"q.a", "q.b", "q.c"}, edges)
    assert "cycle of 3 module(s) q.a -> q.b -> q.c -> q.a" in text, text
    assert "lab/x.py:9: import q.a" in text, text
