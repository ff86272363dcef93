"""Connected components of the bonded-contact graph (the fragments of docs/model.md section 9).

A union-find over the pairs: on the thesis-parametric specimen (11,646 balls, 32,480 joints) it takes
about a tenth of the time of building a SciPy sparse graph and calling its ``connected_components``
(which checks, converts and symmetrises the matrix first), and a lab test counts the fragments at every
sample whose crack count changed (rockdem.labtests.recorders). tests/test_analysis.py checks it against
SciPy's on random graphs.
"""

import numpy as np

from .jit import njit


@njit
def joined(bonded):
    """(K,) bool: the pairs with at least one bonded element (> 0); ``bonded`` (K, R) per element."""
    k_n, r_n = bonded.shape
    out = np.zeros(k_n, np.bool_)
    for k in range(k_n):
        for e in range(r_n):
            if bonded[k, e] > 0:
                out[k] = True
                break
    return out


@njit(inline="always")
def _root(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]  # path halving
        i = parent[i]
    return i


@njit
def components(n, a, b, keep):
    """(n,) int64: each ball's component, named by its smallest ball id (balls joined by the pairs
    (a[k], b[k]) with keep[k]; a ball without a kept pair is its own component). The caller checks that
    every id is in [0, n) and that ``keep`` has one entry per pair (no bounds checks here)."""
    parent = np.arange(n)
    for k in range(a.shape[0]):
        if keep[k]:
            ra = _root(parent, a[k])
            rb = _root(parent, b[k])
            if ra < rb:
                parent[rb] = ra
            elif rb < ra:
                parent[ra] = rb
    for i in range(n):
        parent[i] = _root(parent, i)
    return parent
