"""Regular packings: the triangular (hexagonal) lattice and a jittered variant.

The jittered lattice is a quick stand-in for a dense random packing (used by the
engine benchmark); genesis proper lives in :mod:`rockdem.genesis.pack`.
"""

import numpy as np


def hex_lattice(nx, ny, radius, spacing=None):
    """Centres of a triangular lattice of ``ny`` rows of ``nx`` disks [m].

    Rows are ``spacing * sqrt(3)/2`` apart and every other row is shifted by half
    a spacing (default spacing 2 * radius: touching disks). Returns (N, 2) with
    the lower-left centre at (radius, radius).
    """
    s = 2.0 * radius if spacing is None else spacing
    j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    x = radius + i * s + 0.5 * s * (j % 2)
    y = radius + j * s * np.sqrt(3.0) / 2.0
    return np.column_stack([x.ravel(), y.ravel()])


def lattice_pairs(pos, radius, max_gap):
    """Pairs (a < b) of balls whose surface gap is <= max_gap [m], sorted."""
    from ..kernels.neighbors import candidate_pairs

    r = np.broadcast_to(np.asarray(radius, float), (pos.shape[0],)).copy()
    a, b, _ = candidate_pairs(np.ascontiguousarray(pos, float), r, float(max_gap) + 1e-12)
    gap = np.linalg.norm(pos[b] - pos[a], axis=1) - r[a] - r[b]
    keep = gap <= max_gap
    return np.column_stack([a[keep], b[keep]])


def jittered_lattice(width, height, rmin, rmax, seed=0, jitter=0.05):
    """A dense specimen-like packing filling width x height [m].

    A triangular lattice with the spacing that gives the ball count of a
    porosity-0.1 cloud of radii uniform in [rmin, rmax], radii drawn at random,
    centres moved by ``jitter`` * spacing at random; then all radii are scaled by
    one factor so that no two disks overlap (a lattice this dense cannot hold the
    nominal radii). Returns (pos (N, 2), radius (N,)).
    """
    rng = np.random.default_rng(seed)
    rmean2 = (rmin**2 + rmin * rmax + rmax**2) / 3.0
    n_target = 0.9 * width * height / (np.pi * rmean2)
    s = np.sqrt(width * height / (n_target * np.sqrt(3.0) / 2.0))
    nx = int(round((width - 0.5 * s) / s))
    ny = int(round(height / (s * np.sqrt(3.0) / 2.0)))
    pos = hex_lattice(nx, ny, 0.5 * s, spacing=s)
    pos += rng.uniform(-jitter * s, jitter * s, pos.shape)
    radius = rng.uniform(rmin, rmax, pos.shape[0])
    pairs = lattice_pairs(pos, radius, 0.0)
    if pairs.size:
        a, b = pairs[:, 0], pairs[:, 1]
        ratio = np.linalg.norm(pos[b] - pos[a], axis=1) / (radius[a] + radius[b])
        radius *= min(1.0, float(ratio.min()) * (1.0 - 1e-9))
    return pos, radius
