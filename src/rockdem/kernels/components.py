"""Connected components of the bonded-contact graph (the fragments of docs/model.md section 9).

A union-find over the pairs: on the thesis-parametric specimen (11,646 balls, 32,480 joints) it takes
about a tenth of the time of building a SciPy sparse graph and calling its ``connected_components``
(which checks, converts and symmetrises the matrix first), and a lab test counts the fragments at every
sample where a joint lost its last bonded element (rockdem.labtests.recorders). tests/test_analysis.py checks it against
SciPy's on random graphs, and :func:`canonical_labels` against the NumPy (``np.unique``) labelling it replaced.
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


@njit
def canonical_labels(comp, ok):
    """(labels (n,), sizes): fragment ids 0, 1, ... by size, largest first (ties: smallest eligible ball id first);
    -1 for the balls not ``ok``. ``comp``: :func:`components` (each id in [0, n)); ``ok``: (n,) bool, the balls
    that count. ``sizes``: each fragment's eligible balls, in id order."""
    n = comp.shape[0]
    size = np.zeros(n, np.int64)
    first = np.full(n, -1, np.int64)
    for i in range(n):
        if ok[i]:
            r = comp[i]
            size[r] += 1
            if first[r] < 0:
                first[r] = i
    roots = np.nonzero(size)[0]
    # one key per fragment: (n - size) n + first ball orders by size descending, then first ball (all distinct)
    key = (n - size[roots]) * n + first[roots]
    order = np.argsort(key)
    rank = np.full(n, -1, np.int64)
    sizes = np.empty(roots.shape[0], np.int64)
    for k in range(order.shape[0]):
        rank[roots[order[k]]] = k
        sizes[k] = size[roots[order[k]]]
    labels = np.full(n, -1, np.int64)
    for i in range(n):
        if ok[i]:
            labels[i] = rank[comp[i]]
    return labels, sizes
