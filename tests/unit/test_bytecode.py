"""The package's bytecode, written once by the Snakemake process: a job compiles none of its modules, and a
source edited afterwards is what the job runs."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from ecomotion.jobs.bytecode import write_bytecode

ROOT = Path(__file__).resolve().parents[2]
# In a fresh process: the package's modules that the import system compiled from source.
COMPILED = """import importlib._bootstrap_external as b, json, sys
compiled = []
_source_to_code = b.SourceLoader.source_to_code
def source_to_code(self, data, path, **kw):
    compiled.append(str(path))
    return _source_to_code(self, data, path, **kw)
b.SourceLoader.source_to_code = source_to_code
{code}
print(json.dumps([p for p in compiled if "ecomotion" in p]))
"""


def compiled_by(code: str, tree: Path) -> list[str]:
    env = {**os.environ, "PYTHONPATH": str(tree), "PYTHONDONTWRITEBYTECODE": "1"}
    r = subprocess.run([sys.executable, "-c", COMPILED.format(code=code)], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.splitlines()[-1])


def test_a_job_compiles_no_module_once_the_bytecode_is_written(tmp_path):
    shutil.copytree(ROOT / "workflow" / "ecomotion", tmp_path / "ecomotion",
                    ignore=shutil.ignore_patterns("__pycache__"))
    imports = "from ecomotion.steps.tune import tune_step\nfrom ecomotion.station.build import load_cell"
    assert compiled_by(imports, tmp_path)  # without it, every job compiles (PYTHONDONTWRITEBYTECODE)
    assert write_bytecode(tmp_path / "ecomotion")
    assert compiled_by(imports, tmp_path) == []


def test_a_source_edited_after_the_bytecode_is_the_one_that_runs(tmp_path):
    shutil.copytree(ROOT / "workflow" / "ecomotion", tmp_path / "ecomotion",
                    ignore=shutil.ignore_patterns("__pycache__"))
    assert write_bytecode(tmp_path / "ecomotion")
    f = tmp_path / "ecomotion" / "errors.py"
    f.write_text(f.read_text() + "\nEDITED = 1\n")
    assert compiled_by("from ecomotion.errors import EDITED", tmp_path) == [str(f)]
