"""All Numba JIT options live here (one place to change them).

- ``cache=True``: compiled kernels are written next to the sources and reused.
- no ``fastmath``: no reassociation of sums (results must not depend on the
  thread count) and no dropped NaN checks (blow-ups must be detectable).
- ``error_model="numpy"``: division by zero gives inf/nan instead of raising,
  which keeps the loops branch-free; blow-ups are caught by the integrator.

- :func:`vjit`: a serial kernel whose array arguments never overlap (each is its own allocation, or
  views that share no element), declared so to the compiler (LLVM ``noalias``): it may then run a
  loop over them in SIMD lanes, gathers included, where it could not prove that a store does not feed
  a later load. The compiler keeps every operation and its order (no ``fastmath``): the results are
  those of the scalar loop, bit for bit.

``NUMBA_DISABLE_JIT=1`` turns every kernel into plain Python (``prange`` becomes
``range``), for debugging the small tests.
"""

import numba
from numba.core.compiler import CompilerBase, DefaultPassBuilder

_OPTIONS = dict(cache=True, nogil=True, error_model="numpy", fastmath=False, boundscheck=False)


def njit(func=None, **kw):
    """Serial kernel."""
    opts = {**_OPTIONS, **kw}
    if func is None:
        return numba.njit(**opts)
    return numba.njit(**opts)(func)


class _NoAliasPipeline(CompilerBase):
    """Numba's nopython pipeline with every array argument declared not to alias another (see :func:`vjit`)."""

    def define_pipelines(self):
        self.state.flags.noalias = True
        return [DefaultPassBuilder.define_nopython_pipeline(self.state)]


def vjit(func=None, **kw):
    """Serial kernel whose array arguments do not overlap (the caller's promise), so its loops may vectorise.

    Write such a loop branch-free (selects, not early exits), with no inner loop of variable length, and
    store through 1-D arrays or flat views: a 2-D store ``a[k, j]`` has a run-time row length that the
    compiler cannot prove to be at least the column count, so it must assume the rows overlap. The kernel
    must not return or keep a view of an argument (the declaration covers the call's memory too).
    """
    return njit(func, pipeline_class=_NoAliasPipeline, **kw)


def pjit(func=None, **kw):
    """Parallel kernel (uses ``prange``); every thread writes only what it owns."""
    return njit(func, parallel=True, **kw)


prange = numba.prange


def get_threads():
    """The number of Numba threads in use (called outside the kernels: inside one it would stop caching)."""
    return numba.get_num_threads()


def set_threads(n=None):
    """Use ``n`` Numba threads (None: all; at most NUMBA_NUM_THREADS); returns the count in use.

    ValueError if ``n`` is not a whole number >= 1. Results do not depend on it.
    """
    limit = numba.config.NUMBA_NUM_THREADS
    if n is not None:
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"threads: {n!r} must be a whole number >= 1")
        numba.set_num_threads(min(int(n), limit))
    else:
        numba.set_num_threads(limit)
    return numba.get_num_threads()
