"""One run of the tiny station for the whole session: the workflow tests that only read a finished run
(outputs, reports, caching decisions, SLURM against local) share it instead of running it again each."""

import subprocess
import sys

import pytest

from runs import CELL_CONFIG, SEQUENCE_CONFIG, TEST_CONFIG, clone_run, copy_project


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """A temporary project copy in which `snakemake --cores 2 --configfile config/test/config.yaml` ran to
    the end (the command of docs/workflow.md on the tiny station). Read it; a test that changes files works on
    :func:`tiny_copy`."""
    d = copy_project(tmp_path_factory.mktemp("tiny_run"))
    r = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", TEST_CONFIG], cwd=d,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return d


@pytest.fixture(scope="module")
def tiny_copy(tiny_run, tmp_path_factory):
    """A module's own copy of :func:`tiny_run` (results, Snakemake's records, mtimes kept)."""
    return clone_run(tiny_run, tmp_path_factory.mktemp("tiny_copy") / "p")


@pytest.fixture(scope="session")
def sequence_run(tmp_path_factory):
    """A project copy in which the weld-sequencing station ran to the end (`snakemake --cores 2
    --configfile config/sequence_test/config.yaml`): its 12 pair jobs, the order, steps (i)-(iii) on it."""
    d = copy_project(tmp_path_factory.mktemp("sequence_run"), stations=("tiny_sequence",))
    r = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", SEQUENCE_CONFIG], cwd=d,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return d


@pytest.fixture(scope="session")
def cell_run(tmp_path_factory):
    """A project copy in which the two-robot station ran to the end (`snakemake --cores 2 --configfile
    config/cell_test/config.yaml`): both robots' steps (i)-(iii) as tiny_cell.left and tiny_cell.right,
    then the coordination and the cell's tables."""
    d = copy_project(tmp_path_factory.mktemp("cell_run"), stations=("tiny_cell",))
    r = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", CELL_CONFIG], cwd=d,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return d
