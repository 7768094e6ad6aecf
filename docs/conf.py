"""Sphinx configuration of the wristshock documentation (``make docs``)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the packages of this checkout, whatever an installed copy says
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent / "_ext"))
# the notebooks' kernels inherit it: their figures come out inline, as in Jupyter (the
# library's plot modules choose Agg themselves)
os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"

project = "wristshock"
author = "the wristshock developers"
copyright = "the wristshock developers"
try:
    from importlib.metadata import version as _version

    release = _version("wristshock")
except Exception:  # a source tree never installed
    release = "0+unknown"
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
    "wristshock_docs",
]

templates_path = ["_templates"]
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints"]
# a CSV example is shown as it is (Pygments has no CSV lexer)
suppress_warnings = ["misc.highlighting_failure"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
root_doc = "index"

# --- API reference -------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
autosummary_ignore_module_all = True
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"          # the docstrings say the types; signatures stay readable
autodoc_preserve_defaults = True
numpydoc_show_class_members = False  # autodoc lists the members
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks = set()


import wristshock_docs  # noqa: E402  (docs/_ext, on the path above)

#: module -> [(directive kind, name)] of the public names it defines: the module pages'
#: content (docs/_templates/autosummary/module.rst)
autosummary_context = {"api_names": wristshock_docs.api_names()}

# --- notebooks -------------------------------------------------------------------------------
# executed at every build, so that a reader sees the figures of the code as it is (they reuse
# the demo's outputs, WRISTSHOCK_OUT, which ``make docs`` provides)
nb_execution_mode = "force"
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_merge_streams = True

# --- HTML ------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = "wristshock"
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2}
html_static_path: list[str] = []
