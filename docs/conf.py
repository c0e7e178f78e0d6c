"""Sphinx configuration of the fovca-verify documentation (``sphinx-build -W -b html docs docs/_build``)."""

import fovca_verify

project = "fovca-verify"
author = "fovca-verify contributors"
release = fovca_verify.__version__
extensions = [
    "myst_parser",  # the narrative pages are Markdown, as the README is
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",  # the docstrings are numpydoc
    "sphinx.ext.mathjax",
    "sphinxarg.ext",  # the CLI reference, generated from fovca_verify.cli's parser
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "description"
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
html_theme = "alabaster"
