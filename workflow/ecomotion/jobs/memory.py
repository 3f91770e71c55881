"""A job's C heap: what the solvers free stays in the process for their next allocation.

glibc's malloc gives freed memory back to the kernel: a block above the mmap threshold (128 KiB at
first, rising with what is freed, to at most 32 MiB) is unmapped when it is freed, and the top of the
heap is trimmed when more than the trim threshold is free there. The next allocation of that size
takes fresh pages, which the kernel zeroes at their first touch. IPOPT's MUMPS allocates and frees
its work arrays at every factorisation: a step (iii) job (stud_welding seg09 at c_e = 1e-8) took
760,000 page faults and 1.9-2.3 s of system time beside its 11.6-13.9 s of user time.

:func:`keep_freed_memory` sets malloc (``mallopt``) to keep freed memory in the heap: no trimming
below 1 GiB, blocks up to 1 GiB from the heap, 64 MiB of padding each time the heap grows. The same
job then takes 27,000 page faults and 0.2 s of system time, writes the same outputs to the bit and
peaks 8 MB higher (docs/performance.md, "A job's heap"). A job's memory is its peak, as before; it is
given back when the job ends. Where the C library has no ``mallopt`` (macOS) nothing changes; musl's
accepts the call and ignores it.
"""

from __future__ import annotations

import ctypes

M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_THRESHOLD = -1, -2, -3  # glibc's malloc.h
SETTINGS = ((M_TRIM_THRESHOLD, 1 << 30), (M_TOP_PAD, 64 << 20), (M_MMAP_THRESHOLD, 1 << 30))


def keep_freed_memory() -> bool:
    """Set the C library's malloc to keep what is freed (see the module docstring); whether every setting took."""
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    return all([mallopt(param, value) == 1 for param, value in SETTINGS])  # a list: every setting is made
