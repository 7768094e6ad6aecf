"""Which public names the API reference documents, and on which module's page: from the code
alone (no Sphinx here, so that the test suite can check the reference's coverage without the
docs' dependencies).

A module's page documents the public names the module defines, not those it imports; a
package's ``__all__`` names are linked to the module that defines them (:func:`home_of`).
"""

from __future__ import annotations

import ast
import importlib
import inspect
from functools import lru_cache

PACKAGES = ("recordings", "ident", "predict", "lab", "wristshock")


@lru_cache(maxsize=None)
def assigned_names(modname: str) -> frozenset:
    """The names a module binds at its top level by assignment, def or class (from its
    source): its own names, as against those it imports."""
    module = importlib.import_module(modname)
    try:
        source = inspect.getsource(module)
    except (OSError, TypeError):
        return frozenset()
    names = set()
    for node in ast.parse(source).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Assign):
            for target in node.targets:
                for leaf in ast.walk(target):
                    if isinstance(leaf, ast.Name):
                        names.add(leaf.id)
        elif isinstance(node, (ast.AnnAssign, ast.AugAssign)) and isinstance(node.target,
                                                                           ast.Name):
            names.add(node.target.id)
    return frozenset(names)


def is_own_public(modname: str, name: str, obj) -> bool:
    """A public name that ``modname`` itself defines (a function or class whose home is that
    module, or a value it assigns)."""
    if name.startswith("_"):
        return False
    if inspect.ismodule(obj):
        return False
    home = getattr(obj, "__module__", None) if (inspect.isclass(obj) or callable(obj)) else None
    if home is not None and (inspect.isclass(obj) or inspect.isfunction(obj)):
        return home == modname and name in assigned_names(modname)
    return name in assigned_names(modname)


def public_names(modname: str) -> list[str]:
    """The public names a module defines, in source order of ``dir``."""
    module = importlib.import_module(modname)
    return sorted(n for n, obj in vars(module).items() if is_own_public(modname, n, obj))


def home_of(package: str, name: str) -> str:
    """The module that defines ``package.name`` (the package's own ``__all__``)."""
    pkg = importlib.import_module(package)
    homes = getattr(pkg, "_HOME", None)
    if homes and name in homes:  # predict's lazy names
        return f"{package}.{homes[name]}"
    obj = getattr(pkg, name)
    home = getattr(obj, "__module__", None)
    if (inspect.isclass(obj) or inspect.isfunction(obj)) and home:
        return home
    if name in assigned_names(package):
        return package
    import pkgutil

    for info in pkgutil.walk_packages(pkg.__path__, package + "."):
        if info.name.rsplit(".", 1)[-1].startswith("_"):
            continue
        if name in assigned_names(info.name):
            return info.name
    raise ValueError(f"{package}.{name}: no module of the package defines it")


def modules_of(package: str) -> list[str]:
    """The package and its public modules (none whose name starts with ``_``)."""
    import pkgutil

    pkg = importlib.import_module(package)
    found = [package]
    for info in pkgutil.walk_packages(pkg.__path__, package + "."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        found.append(info.name)
    return found


def kind_of(obj) -> str:
    """The autodoc directive for a module-level object."""
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if inspect.isroutine(obj) or (callable(obj) and hasattr(obj, "__wrapped__")):
        return "function"
    text = repr(obj)
    return "data" if len(text) <= 80 and "\n" not in text else "data-novalue"


def api_names() -> dict:
    """Module -> [(kind, name)] of every public module of the five packages."""
    out = {}
    for package in PACKAGES:
        for modname in modules_of(package):
            module = importlib.import_module(modname)
            out[modname] = [(kind_of(getattr(module, n)), n) for n in public_names(modname)]
    return out
