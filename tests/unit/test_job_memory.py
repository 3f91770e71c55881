"""A job's C heap (ecomotion.jobs.memory): freed memory stays in the process, so a solver that allocates and
frees the same work arrays again and again does not take fresh, zeroed pages from the kernel every time."""

from __future__ import annotations

import platform
import subprocess
import sys

import pytest

pytestmark = pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc",
                                reason="glibc's malloc settings")

#: 40 MiB arrays made and freed ten times: above glibc's largest mmap threshold (32 MiB), so by default each is
#: mapped and unmapped, and its pages are faulted in and zeroed every time (10,240 of 4 KiB, or 20 of 2 MiB where
#: the kernel gives transparent huge pages). Page faults are counted by the kernel, not timed: the count does not
#: depend on the machine's load.
CODE = """
import resource, sys
import numpy as np
from ecomotion.jobs.memory import keep_freed_memory
if sys.argv[1] == "kept":
    assert keep_freed_memory()
def touch(n):
    a = np.ones(n)
    return float(a[-1])
touch(5 << 20)
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for i in range(10):
    touch((5 << 20) + 512 * i)
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
"""


def faults(mode: str) -> int:
    r = subprocess.run([sys.executable, "-c", CODE, mode], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return int(r.stdout.split()[-1])


def test_freed_memory_is_used_again_instead_of_faulted_in_again():
    default, kept = faults("default"), faults("kept")
    assert default >= 10 * 20, default  # ten arrays of at least 20 pages each, faulted in every time
    assert kept * 5 < default, (kept, default)


def test_a_jobs_log_says_how_its_heap_is_set(tmp_path):
    log = tmp_path / "job.log"
    code = f"from ecomotion.jobs.log import start_log\nstart_log({str(log)!r})\n"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert " INFO heap: freed memory kept (ecomotion.jobs.memory)" in log.read_text()
