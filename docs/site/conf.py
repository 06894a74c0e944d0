"""Sphinx configuration of the kinestat documentation site (built by ``scripts/test.sh`` with warnings as errors).

The API reference is generated from the docstrings of the installed package; the tutorials are Markdown (MyST)
whose ``>>>`` examples pytest runs as doctests, and whose figures are drawn at build time by matplotlib's plot
directive from the same code.
"""

import kinestat

project = "kinestat"
author = "kinestat developers"
copyright = "2026, kinestat developers"
release = kinestat.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.napoleon",
    "matplotlib.sphinxext.plot_directive",
]
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build"]
# The math page lives in docs/, beside the Rust-facing docs: include it rather than copy it.
root_doc = "index"

autosummary_generate = True
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "description"
# The native classes come from a compiled module; signatures come from the text_signature pyo3 provides.
autodoc_mock_imports: list = []

plot_include_source = True
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 100)]
plot_rcparams = {"figure.figsize": (7.0, 4.0)}

html_theme = "furo"
html_title = f"kinestat {release}"
suppress_warnings = ["myst.header"]
