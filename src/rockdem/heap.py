"""Freed arrays go back to the system: glibc's threshold for mapping large blocks (docs/performance.md, "Scaling").

glibc's malloc serves a block from its heap unless the block is larger than the mmap threshold,
and it raises that threshold (up to 32 MiB) to the size of every mapped block that is freed.
After the first few temporaries of a large specimen are freed, the next ones (0.1 - 30 MB each
at 1e4 - 1e6 balls) come from the heap, and a freed heap block stays resident: the process's
peak then counts every temporary that was ever alive, not the most alive at once (measured by
benchmarks/memory.py: at 1e4 balls the resident memory after building the System was 1,024
bytes per ball with the moving threshold, 751 with a fixed one).

:func:`map_large_arrays` fixes the threshold at :data:`THRESHOLD` (fixing it switches the
raising off): larger arrays are mapped when made and unmapped when freed. Only the memory
layout changes, never a value. Called for specimens of :data:`LARGE` balls or more (System,
genesis); a no-op where the C library has no ``mallopt`` (not glibc).
"""

import ctypes
import sys

M_MMAP_THRESHOLD = -3  # glibc's mallopt parameter
THRESHOLD = 256 * 1024  # [bytes]: an array of 32,768 float64 values
LARGE = 32_768  # [balls]: per-ball arrays of float64 are larger than THRESHOLD from here on

_state = {"done": False, "set": False}


def map_large_arrays():
    """Fix glibc's mmap threshold at THRESHOLD (once per process); returns whether it is set."""
    if not _state["done"]:
        _state["done"] = True
        if sys.platform.startswith("linux"):
            try:
                _state["set"] = bool(ctypes.CDLL(None).mallopt(M_MMAP_THRESHOLD, THRESHOLD))
            except (OSError, AttributeError):  # no mallopt: another C library
                pass
    return _state["set"]


def for_balls(n):
    """:func:`map_large_arrays` when ``n`` balls make arrays beyond the threshold (n >= LARGE)."""
    if n >= LARGE:
        map_large_arrays()
