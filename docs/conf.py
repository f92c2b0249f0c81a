"""Sphinx configuration for the fullcar documentation.

Build with ``sphinx-build -W -b html docs <out>`` after ``pip install -e '.[docs]'``.
The API pages are built by autodoc from the installed package, so the docs always
describe the code that is installed, never a copy.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

try:
    import fullcar
except ImportError as error:  # one clear message instead of a wall of autodoc warnings
    raise RuntimeError("the docs document the installed package: run `pip install -e '.[docs]'` first") from error

project = "fullcar"
author = "fullcar contributors"
copyright = "fullcar contributors, MIT licence"
release = fullcar.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "plaintext_pipes",   # docs/_ext: |x| in docstrings is an absolute value, not a substitution
]
sys.path.insert(0, str(Path(__file__).parent / "_ext"))

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]

# -- MyST: the Markdown pages (docs/*.md) as they are --------------------------
# dollarmath: docs/paper-errata.md writes its corrected equations as $$ ... $$.
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
# Headings get anchors so that pages can link to sections ([x](road.md#section)).
myst_heading_anchors = 3

# -- autodoc + numpydoc --------------------------------------------------------
autodoc_default_options = {
    "members": True,           # respects each module's __all__
    "undoc-members": True,     # list every public name, documented or not
    "show-inheritance": True,
}
autodoc_member_order = "bysource"
autodoc_typehints = "none"     # numpydoc's Parameters sections carry the types and units
# numpydoc lists class members itself; autodoc already does (members: True), and
# doing both documents every method twice (duplicate object warnings under -W).
numpydoc_show_class_members = False
# Docstring style is checked by review, not by the build: -W should fail on broken
# markup and references, not on a missing "Returns" section.
numpydoc_validation_checks: set[str] = set()
numpydoc_xref_param_type = False

# -- optional modules ----------------------------------------------------------
# fullcar.analysis is newer than the rest of the runtime; document it when this
# checkout has it. api/index.rst lists its pages by glob, so excluding the page
# also drops it from the toctree.
HAS_ANALYSIS = importlib.util.find_spec("fullcar.analysis") is not None
if not HAS_ANALYSIS:
    exclude_patterns.append("api/analysis.rst")

# -- HTML ----------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"fullcar {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
}
html_static_path: list[str] = []
