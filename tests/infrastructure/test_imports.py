"""Every module imports first, on its own: a Dask or process worker that unpickles a task
imports the task's module before anything else, and an import circle there hangs the campaign
(the moves of the house once did exactly that through ``search/__init__``)."""

from __future__ import annotations

import subprocess
import sys

import pytest

CODE = """
import importlib, pkgutil, sys
import fovca_verify
names = [m.name for m in pkgutil.walk_packages(fovca_verify.__path__, "fovca_verify.")
         if not m.name.endswith("__main__")]
failed = []
for name in names:
    for loaded in [k for k in sys.modules if k.startswith("fovca_verify.")]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception as exc:
        failed.append(f"{name}: {type(exc).__name__}: {exc}")
print(len(names))
print("\\n".join(failed))
"""


@pytest.mark.slow
def test_every_module_imports_first_in_a_fresh_package():
    run = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True)
    count, *failed = run.stdout.strip().splitlines()
    assert int(count) > 50 and not failed, failed
