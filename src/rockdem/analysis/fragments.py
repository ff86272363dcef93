"""Fragments (docs/model.md section 9): connected components of balls
joined by contacts that still have at least one bonded element.

Balls that had no bond at all at the start of the test (loose grains left by the
packing, "rattlers") are not fragments: they get id -1 and are not counted.
A ball that loses its last bond during the test is a fragment of size 1.
Fragment ids are ordered by size, largest first (ties: smallest ball id first).
"""

from dataclasses import dataclass

import numpy as np

from ..kernels.components import canonical_labels, components, joined


@dataclass
class Fragments:
    """labels: (N,) fragment id per ball (-1: never bonded); sizes: (count,) balls per fragment, descending."""

    labels: np.ndarray
    sizes: np.ndarray

    @property
    def count(self):
        return int(self.sizes.size)

    def histogram(self):
        """(size, number of fragments of that size), sizes ascending."""
        u, c = np.unique(self.sizes, return_counts=True)
        return u, c


def fragments(n_balls, a, b, bonded, eligible=None):
    """Fragments of ``n_balls`` balls joined by the pairs (a[k], b[k]) with bonded[k] > 0.

    bonded: (K,) number of bonded elements per pair (or a bool mask), or (K, R) the joints' per-element
    flags (FlatJoints.bonded: a pair with any element bonded joins its balls).
    eligible: (N,) bool, balls that can form fragments (default: every ball).
    """
    n = int(n_balls)
    a = np.asarray(a, np.int64)
    b = np.asarray(b, np.int64)
    bonded = np.asarray(bonded)
    keep = joined(np.ascontiguousarray(bonded)) if bonded.ndim == 2 else bonded > 0
    if not (a.shape == b.shape == keep.shape == (a.size,)):
        raise ValueError(f"fragments: {a.size} first balls, {b.size} second balls and {keep.size} bonded flags: one "
                         "of each per pair")  # fmt: skip
    if a.size and (min(a.min(), b.min()) < 0 or max(a.max(), b.max()) >= n):
        raise ValueError(f"fragments: a ball id outside 0 ... {n - 1}")
    ok = np.ones(n, np.bool_) if eligible is None else np.ascontiguousarray(eligible, np.bool_)
    if ok.shape != (n,):
        raise ValueError(f"fragments: {ok.size} eligible flags for {n} balls: one per ball")
    labels, sizes = canonical_labels(components(n, a, b, keep), ok)
    return Fragments(labels=labels, sizes=sizes)


def system_fragments(sim, eligible=None):
    """:func:`fragments` of a System's current bonds."""
    return fragments(sim.n, sim.fj.a, sim.fj.b, sim.fj.bonded, eligible)


def bonded_balls(n_balls, a, b, bonded):
    """(N,) bool: balls with at least one bonded contact."""
    out = np.zeros(int(n_balls), bool)
    keep = np.asarray(bonded) > 0
    out[np.asarray(a)[keep]] = True
    out[np.asarray(b)[keep]] = True
    return out
