import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
STATIONS = ROOT / "stations"


@pytest.fixture(scope="session")
def root():
    return ROOT


#: the scenario paper of config/config.yaml: the paper's rigid-body model, no drives, no torque-rate limit.
#: The unit tests of a mechanism (the verdict, the trust region, the tables) run on it, as the paper states
#: the method; the default dynamics (drive model, rate limit) have their own fixtures and tests.
PAPER = {"drives": {"rotor_inertia": False, "friction": False}, "torque_rate": {"enabled": False},
         "optimization": {"wrist_turns": False}}


@pytest.fixture(scope="session")
def tiny_station():
    from ecomotion.station.check import load_station

    return load_station(STATIONS / "tiny", PAPER)


@pytest.fixture(scope="session")
def two_dof_station():
    from ecomotion.station.check import load_station

    return load_station(STATIONS / "two_dof", PAPER)


@pytest.fixture(scope="session")
def tiny_default():
    """The tiny station with the default dynamics: the drive model and the torque-rate limit."""
    from ecomotion.station.check import load_station

    return load_station(STATIONS / "tiny")


@pytest.fixture(scope="session")
def two_dof_default():
    """The two-joint station with the default dynamics: the drive model and the torque-rate limit."""
    from ecomotion.station.check import load_station

    return load_station(STATIONS / "two_dof")


os.environ.setdefault("OMP_NUM_THREADS", "1")

# The tests' Snakemake runs are local: SLURM_CONF=/dev/null makes the SLURM plugin's `scontrol show config`
# (run whenever Snakemake loads its plugins) fail at once instead of waiting ~9 s for a controller that does not
# answer (docs/performance.md). tests/workflow/test_slurm.py gives its commands the environment without it.
if "SLURM_CONF" not in os.environ:
    os.environ["SLURM_CONF"] = os.devnull
    os.environ["ECOMOTION_TEST_SLURM_CONF_UNSET"] = "1"

# One cache of derived data (convex covers, self-collision matrices) for the whole session, the
# workflow runs in their temporary copies included: each robot and tool is derived once.
if "ECOMOTION_CACHE_DIR" not in os.environ:
    import atexit
    import shutil
    import tempfile

    os.environ["ECOMOTION_CACHE_DIR"] = tempfile.mkdtemp(prefix="ecomotion-test-cache-")
    atexit.register(shutil.rmtree, os.environ["ECOMOTION_CACHE_DIR"], True)


# `make test` runs the suite on two pytest-xdist workers (`-n 2 --dist loadgroup`). What must stay on one
# worker is grouped (an xdist_group mark): the SLURM tests (one 2-CPU test node), and every module with a
# module-scoped fixture, so that a module's fixture (a run, a browser) is built once, not once per worker.
# The workers take the workflow tests first, the longest units first (SLURM's, which mostly waits for its jobs,
# then the input edits' runs), the unit tests fill in at the end. The session's shared runs
# (tests/workflow/conftest.py) are built once for all workers, under a file lock.
LONG_FIRST = ("test_slurm.py", "test_tracking.py", "test_drives_workflow.py", "test_browser.py")


def _first(item) -> tuple[int, int]:
    if "/tests/workflow/" not in item.path.as_posix():
        return 2, 0
    name = item.path.name
    return (0, LONG_FIRST.index(name)) if name in LONG_FIRST else (1, 0)


def pytest_collection_modifyitems(config, items):
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return
    for item in items:
        if item.get_closest_marker("xdist_group"):
            continue
        info = getattr(item, "_fixtureinfo", None)
        defs = info.name2fixturedefs.values() if info else ()
        if any(d and d[-1].scope == "module" for d in defs):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
    items.sort(key=_first)  # stable: the same order on every worker
