"""Sphinx configuration of the fovca-verify documentation (``sphinx-build -W -b html docs docs/_build``)."""

import os
from pathlib import Path

import fovca_verify

ROOT = Path(__file__).resolve().parents[1]
# The gallery's notebooks import the worked examples (``examples.NAME``) from the repository's
# root; their kernels inherit this environment.
os.environ["PYTHONPATH"] = os.pathsep.join(
    [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]
)

project = "fovca-verify"
author = "fovca-verify contributors"
release = fovca_verify.__version__
extensions = [
    "myst_nb",  # the narrative pages are Markdown, as the README is; the gallery executes
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",  # the docstrings are numpydoc
    "sphinx.ext.mathjax",
    "sphinxarg.ext",  # the CLI reference, generated from fovca_verify.cli's parser
]
exclude_patterns = ["_build", "jupyter_execute"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "description"
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
html_theme = "alabaster"
# The gallery (docs/gallery) runs in the build, every time, and a failing cell fails it.
nb_execution_mode = "force"
nb_execution_timeout = 180
nb_execution_raise_on_error = True
nb_execution_show_tb = True
