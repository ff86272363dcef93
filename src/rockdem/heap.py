"""Freed arrays go back to the system: glibc's threshold for mapping large blocks (docs/performance.md, "Scaling").

glibc's malloc serves a block from its heap unless the block is larger than the mmap threshold,
and it raises that threshold (up to 32 MiB) to the size of every mapped block that is freed.
After the first few temporaries of a large specimen are freed, the next ones (0.1 - 30 MB each
at 1e4 - 1e6 balls) come from the heap, and a freed heap block stays resident: the process's
peak then counts every temporary that was ever alive, not the most alive at once.

:func:`for_balls` fixes the threshold (fixing it switches the raising off) at
:func:`threshold_for` n balls: the size of an array of n float64 values (8 n bytes), at most
:data:`THRESHOLD`, so that the per-ball and per-joint arrays and their temporaries are mapped
when made and unmapped when freed. Below :data:`LARGE` balls nothing is set (glibc's own
moving threshold, 128 KiB at first): a per-ball array is then under 64 KiB, and mapping such
small blocks would cost page faults for little memory. Measured by benchmarks/memory.py at
1e4 balls (10,030; the peak above the baseline of loading, building and running): 1,090 bytes
per ball with glibc's moving threshold, 958 with 256 KiB fixed, 847-856 with 32-64 KiB
(docs/performance.md). Only the memory layout changes, never a value. Called by System,
genesis and specimen loading; a no-op where the C library has no ``mallopt`` (not glibc).
"""

import ctypes
import sys

M_MMAP_THRESHOLD = -3  # glibc's mallopt parameter
THRESHOLD = 256 * 1024  # [bytes]: the largest threshold set (an array of 32,768 float64 values)
SMALLEST = 64 * 1024  # [bytes]: the smallest threshold set (an array of 8,192 float64 values)
LARGE = SMALLEST // 8  # [balls]: from here on the threshold is fixed

_state = {"threshold": None, "unsupported": False}


def threshold_for(n):
    """The mmap threshold [bytes] for a specimen of ``n`` balls: min(8 n, THRESHOLD), or None below LARGE balls."""
    n = int(n)
    return min(8 * n, THRESHOLD) if n >= LARGE else None


def map_large_arrays(threshold=THRESHOLD):
    """Fix glibc's mmap threshold at ``threshold`` bytes unless it is already fixed at that or lower.

    The threshold only goes down in a process (a larger specimen after a smaller one keeps the
    smaller threshold: more blocks mapped, none kept). Returns the threshold now fixed [bytes],
    or None where it cannot be set (not glibc).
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
    """The mmap threshold this module fixed [bytes], or None (not fixed: glibc's moving threshold, or not glibc)."""
    return _state["threshold"]


def for_balls(n):
    """:func:`map_large_arrays` at :func:`threshold_for` ``n`` balls (nothing below LARGE balls)."""
    t = threshold_for(n)
    if t is not None:
        map_large_arrays(t)
