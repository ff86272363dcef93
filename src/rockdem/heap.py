"""Memory layout: glibc's threshold for mapping large blocks, freed pages given back, arrays placed apart
(docs/performance.md, "Scaling" and "Memory").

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
(Part of that slowdown was where the mapped arrays sit, not the faults: measured 2026-12-23, the
next paragraph.)

*Where the arrays sit* (:func:`zeros`, :func:`copy`). A mapped block starts 16 bytes past a page
boundary, so element j of every mapped array is at the same place in its page, and the flat-joint
loop, which reads element j of some 25 arrays, asks for 25 lines of one cache set. The state's
arrays of :data:`STAGGER_FROM` bytes or more are therefore placed at successive cache-line offsets
within a page, wherever the allocator puts their blocks.

*Given back after a build* (:func:`give_back`): a specimen is read and a System built once; what
they freed is returned to the system (malloc_trim), so a run's arrays do not come on top of it. A
page reused later costs one fault, once (the tension test: 4,900-7,000 faults either way).
"""

import ctypes
import itertools
import sys

import numpy as np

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


def give_back():
    """Return the heap's free pages to the system (glibc's ``malloc_trim(0)``; a no-op elsewhere).

    glibc keeps a freed heap block resident until it is reused. After a one-time read or build
    (load_specimen, Specimen.to_system) its temporaries are free, and the run's arrays would come on
    top of them; given back, a page that is reused later costs one page fault. Only the memory
    layout changes, never a value (the arrays stay where they are).
    """
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None).malloc_trim(0)
        except (OSError, AttributeError):  # not glibc
            pass


# ------------------------------------------------------------------ staggered arrays
# Measured at 1e4 balls with every array mapped (map_large_arrays(4096)): 1.12-1.32e7 ball-steps/s
# against 1.39-1.48e7 from the heap, and 1.31-1.40e7 once placed (AMD EPYC, 2 threads, noisy machine).
STAGGER_FROM = 64 * 1024  # [bytes]: such blocks may be mapped (glibc: from 128 KiB, or THRESHOLD); a page more is 6%
LINE, PAGE = 64, 4096  # [bytes]
_slots = itertools.count(1)


def zeros(shape, dtype=np.float64):
    """``np.zeros(shape, dtype)``, C-contiguous; from STAGGER_FROM bytes on, placed at the next of 63
    cache-line offsets within a page, in turn (never the first line, where a mapped block of the
    allocator starts): a view of a block one page larger. Values are never affected, only addresses."""
    shape = (shape,) if np.ndim(shape) == 0 else tuple(shape)
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if nbytes < STAGGER_FROM or dtype.hasobject:
        return np.zeros(shape, dtype)
    want = 1 + (11 * next(_slots)) % (PAGE // LINE - 1)  # lines 1..63, 11 on from the last: each in turn
    buf = np.zeros(nbytes + PAGE, np.uint8)
    start = (want * LINE - buf.ctypes.data) % PAGE
    return buf[start : start + nbytes].view(dtype).reshape(shape)


def copy(arr):
    """A C-contiguous copy of ``arr`` placed as :func:`zeros` places a new array."""
    arr = np.asarray(arr)
    out = zeros(arr.shape, arr.dtype)
    out[...] = arr
    return out
