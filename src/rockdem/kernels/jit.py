"""All Numba JIT options live here (one place to change them).

- ``cache=True``: compiled kernels are written next to the sources and reused.
- no ``fastmath``: no reassociation of sums (results must not depend on the
  thread count) and no dropped NaN checks (blow-ups must be detectable).
- ``error_model="numpy"``: division by zero gives inf/nan instead of raising,
  which keeps the loops branch-free; blow-ups are caught by the integrator.

``NUMBA_DISABLE_JIT=1`` turns every kernel into plain Python (``prange`` becomes
``range``), for debugging the small tests.
"""

import numba

_OPTIONS = dict(cache=True, nogil=True, error_model="numpy", fastmath=False, boundscheck=False)


def njit(func=None, **kw):
    """Serial kernel."""
    opts = {**_OPTIONS, **kw}
    if func is None:
        return numba.njit(**opts)
    return numba.njit(**opts)(func)


def pjit(func=None, **kw):
    """Parallel kernel (uses ``prange``); every thread writes only what it owns."""
    return njit(func, parallel=True, **kw)


prange = numba.prange
