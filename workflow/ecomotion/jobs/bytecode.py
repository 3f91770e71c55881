"""The package's bytecode, written by the Snakemake process so that no job compiles the package's modules.

Python writes the compiled form of a module it imports (``__pycache__/*.pyc``) unless
``PYTHONDONTWRITEBYTECODE`` is set or the folder is read-only; where it is set (as on the machines these
numbers come from), every job compiled each of the 40 to 60 modules it imports from source again, 0.1 s
of CPU per job (docs/performance.md, "Overhead"). Python still reads a ``.pyc`` whose recorded source mtime and size
match, so the Snakemake process writes the missing and stale ones when it reads the workflow, before any
job starts (:func:`write_bytecode`: a few ms when none is missing). A source file changed later is
compiled by the job that imports it, as Python always does: the bytecode never stands in for another source.
"""

from __future__ import annotations

import compileall
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]  # the ecomotion package


def write_bytecode(package: str | Path = PACKAGE) -> bool:
    """Write the bytecode of the package's modules that have none or a stale one, as ``import`` would
    (same interpreter, same optimisation level, ``__pycache__`` next to the source); False where some
    could not be written (a read-only tree: the jobs then compile, as before)."""
    return bool(compileall.compile_dir(str(package), quiet=2))
