"""Execute the proof notebooks and write the paired ``.ipynb`` next to each ``.py``.

Usage: ``python proofs/execute.py [NAME ...]`` (default: every ``proofs/*.py`` notebook).
Uses jupytext (percent format) and nbclient (installed with nbmake); no nbconvert needed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import jupytext
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
NOTEBOOKS = ("prop1", "prop2", "errata")


def execute(name: str, write: bool = True, timeout: int = 300) -> object:
    source = HERE / f"{name}.py"
    notebook = jupytext.read(source)
    NotebookClient(notebook, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(HERE)}}).execute()  # fmt: skip
    if write:
        jupytext.write(notebook, HERE / f"{name}.ipynb")
    return notebook


if __name__ == "__main__":
    for item in sys.argv[1:] or NOTEBOOKS:
        execute(item)
        print(f"executed proofs/{item}.ipynb")
