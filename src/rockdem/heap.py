"""Freed arrays go back to the system: glibc's threshold for mapping large blocks (docs/performance.md, "Scaling").

glibc's malloc serves a block from its heap unless the block is larger than the mmap threshold,
and it raises that threshold (up to 32 MiB) to the size of every mapped block that is freed.
After the first few temporaries of a large specimen are freed, the next ones (0.1 - 30 MB each
at 1e4 - 1e6 balls) come from the heap, and a freed heap block stays resident: the process's
peak then counts every temporary that was ever alive, not the most alive at once.

:func:`map_large_arrays` fixes the threshold at :data:`THRESHOLD` (fixing it switches the
raising off): larger arrays are mapped when made and unmapped when freed. Only the memory
layout changes, never a value. Called for specimens of :data:`LARGE` balls or more (System,
genesis, loading); a no-op where the C library has no ``mallopt`` (not glibc).

*Why not below LARGE* (measured 2026-12-15, docs/performance.md "Memory"): a mapped block
costs a page fault for every page each time it is made, a reused heap block none. At 1e4
balls a threshold fixed at the size of a per-ball array (80 kB) brought the peak of loading,
building and running (benchmarks/memory.py --warm-io) from 1,069-1,090 to 807-823 bytes per
ball, but the lab tests of the ~11,500-ball stand-in specimen, whose snapshots and
measurements make per-ball temporaries all the time, took 14 times the page faults (34,000
instead of 2,400 in 6,000 steps of direct tension: 2.17-2.21 s against 2.09 s on an idle
machine) and genesis at 1e4 balls 3-6 times (2.50-2.53 s against 2.46 s). Where the memory
of such a specimen matters more than its speed, call ``map_large_arrays(8 * n)`` first.
"""

import ctypes
import sys

M_MMAP_THRESHOLD = -3  # glibc's mallopt parameter
THRESHOLD = 256 * 1024  # [bytes]: an array of 32,768 float64 values
LARGE = 32_768  # [balls]: per-ball arrays of float64 are larger than THRESHOLD from here on

_state = {"threshold": None, "unsupported": False}


def map_large_arrays(threshold=THRESHOLD):
    """Fix glibc's mmap threshold at ``threshold`` bytes unless it is already fixed at that or lower.

    Returns the threshold now fixed [bytes], or None where it cannot be set (not glibc).
    """
    cur = _state["threshold"]
    if _state["unsupported"] or (cur is not None and cur <= threshold):
        return cur
    ok = False
    if sys.platform.startswith("linux"):
        try:
            ok = bool(ctypes.CDLL(None).mallopt(M_MMAP_THRESHOLD, int(threshold)))
        except (OSError, AttributeError):  # no mallopt: another C library
            pass
    if ok:
        _state["threshold"] = int(threshold)
    else:
        _state["unsupported"] = True
    return _state["threshold"]


def threshold():
    """The mmap threshold fixed in this process [bytes], or None (glibc's moving threshold, or not glibc)."""
    return _state["threshold"]


def for_balls(n):
    """:func:`map_large_arrays` when ``n`` balls make arrays beyond the threshold (n >= LARGE)."""
    if n >= LARGE:
        map_large_arrays()
