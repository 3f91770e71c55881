"""A job's log: where its output goes, the thread counts it runs with, and what it cost.

Every job starts with :func:`start_log`, which sends Python logging and the process's own
stdout/stderr (C++ solvers' output too) to the rule's log file, logs the BLAS/OpenMP thread
counts it was started with and, when the process ends, one ``resources:`` line: wall time since
the interpreter started, the part of it before the job's own code ran (start-up and imports),
CPU time and peak memory. The benchmarks read these lines (there is no Snakemake ``benchmark:``
file: its sampler runs in the Snakemake process and polls every process of the machine).

It also freezes the garbage collector's view of what the start-up made (:func:`gc.freeze`): the
modules, classes and functions of the libraries live as long as the job, and without it every
later full collection, and those of the interpreter's exit, walked all of them again (0.05 to 0.1 s
of every job's CPU; docs/performance.md, "Overhead"). What the job makes afterwards is collected as always.
And it sets the C heap to keep what the solvers free (:mod:`.memory`), which the log's second line states.
"""

from __future__ import annotations

import atexit
import gc
import logging
import os
import resource
import sys
import time
from pathlib import Path

from .memory import keep_freed_memory

THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def thread_settings() -> str:
    """The BLAS/OpenMP thread counts of this process, as logged by every job.

    Snakemake starts a rule's script with these variables set to the job's ``threads``
    (1 for every rule here), before numpy or casadi are loaded, so ``--cores N`` runs N
    single-threaded jobs side by side, locally and on SLURM.
    """
    return " ".join(f"{k}={os.environ.get(k, 'unset')}" for k in THREAD_VARS)


def process_age_s() -> float:
    """Seconds since this process started (Linux: /proc/self/stat; else since this module was imported)."""
    try:
        start_ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return time.monotonic() - _IMPORTED


_IMPORTED = time.monotonic()


def resource_line(startup_s: float) -> str:
    r = resource.getrusage(resource.RUSAGE_SELF)
    c = resource.getrusage(resource.RUSAGE_CHILDREN)  # processes the job started and waited for (figures)
    cpu = r.ru_utime + r.ru_stime + c.ru_utime + c.ru_stime
    return (f"resources: wall {process_age_s():.2f} s, start-up {startup_s:.2f} s, cpu {cpu:.2f} s, "
            f"max_rss {r.ru_maxrss / 1024:.0f} MB")


def start_log(log_path: str | None) -> None:
    """Send Python logging and the process's stdout/stderr (also C++ output) to the job's log; freeze
    what the start-up made out of the garbage collector's passes; keep freed memory in the C heap (see the
    module docstring)."""
    gc.freeze()
    kept = keep_freed_memory()
    startup = process_age_s()
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s", force=True)
    logging.info("threads: %s", thread_settings())
    logging.info("heap: %s", "freed memory kept (ecomotion.jobs.memory)" if kept else "the C library's own settings")
    atexit.register(lambda: logging.info(resource_line(startup)))
