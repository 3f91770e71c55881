"""One run of the tiny station for the whole session: the workflow tests that only read a finished run
(outputs, reports, caching decisions, SLURM against local) share it instead of running it again each."""

import fcntl
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from runs import CELL_CONFIG, SEQUENCE_CONFIG, TEST_CONFIG, clone_run, copy_project


def shared_run(tmp_path_factory, name: str, build) -> Path:
    """A folder in which build(folder) ran, once for the session: under pytest-xdist once for all its workers
    (the first to ask builds it while holding a file lock, the others wait for it and read the same folder;
    a failed build fails theirs with its message), else the session's own temporary folder."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        d = tmp_path_factory.mktemp(name)
        build(d)
        return d
    root = tmp_path_factory.getbasetemp().parent  # this run's folder, shared by its workers
    d, done, failed = root / name, root / f"{name}.done", root / f"{name}.failed"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if failed.exists():
            raise AssertionError(f"{name}, built by another worker, failed:\n{failed.read_text()}")
        if not done.exists():
            shutil.rmtree(d, ignore_errors=True)
            d.mkdir()
            try:
                build(d)
            except BaseException as e:
                failed.write_text(str(e))
                raise
            done.touch()
    return d


def run_snakemake(d: Path, config: str) -> None:
    r = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", config], cwd=d,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """A temporary project copy in which `snakemake --cores 2 --configfile config/test/config.yaml` ran to
    the end (the command of docs/workflow.md on the tiny station). Read it; a test that changes files works on
    :func:`tiny_copy`."""
    return shared_run(tmp_path_factory, "tiny_run", lambda d: run_snakemake(copy_project(d), TEST_CONFIG))


@pytest.fixture(scope="module")
def tiny_copy(tiny_run, tmp_path_factory):
    """A module's own copy of :func:`tiny_run` (results, Snakemake's records, mtimes kept)."""
    return clone_run(tiny_run, tmp_path_factory.mktemp("tiny_copy") / "p")


@pytest.fixture(scope="session")
def sequence_run(tmp_path_factory):
    """A project copy in which the weld-sequencing station ran to the end (`snakemake --cores 2
    --configfile config/sequence_test/config.yaml`): its 12 pair jobs, the order, steps (i)-(iii) on it."""
    return shared_run(tmp_path_factory, "sequence_run",
                      lambda d: run_snakemake(copy_project(d, stations=("tiny_sequence",)), SEQUENCE_CONFIG))


@pytest.fixture(scope="session")
def cell_run(tmp_path_factory):
    """A project copy in which the two-robot station ran to the end (`snakemake --cores 2 --configfile
    config/cell_test/config.yaml`): both robots' steps (i)-(iii) as tiny_cell.left and tiny_cell.right,
    then the coordination and the cell's tables."""
    return shared_run(tmp_path_factory, "cell_run",
                      lambda d: run_snakemake(copy_project(d, stations=("tiny_cell",)), CELL_CONFIG))
