"""Regular packings: the triangular (hexagonal) lattice and a jittered variant.

The jittered lattice is a quick stand-in for a dense random packing (the benchmarks,
the tests, the JIT warm-up); genesis proper lives in :mod:`rockdem.genesis.pack`.
"""

import numpy as np

from ..engine import System
from ..kernels.neighbors import candidate_pairs
from ..specimen import Specimen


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


# the thesis-parametric material used by the stand-in specimens
STANDIN_MATERIAL = {"fj_emod": 20e9, "fj_kratio": 2.0, "fj_ten": 4e6, "fj_coh": 10e6, "fj_fa": 30.0, "fj_fric": 0.5,
                    "fj_nr": 4}  # fmt: skip


def flat_lattice_specimen(width=0.05, height=0.10, rmin=0.3e-3, rmax=0.4e-3, seed=0, gap=0.2e-3,
                          material=STANDIN_MATERIAL, density=2400.0):  # fmt: skip
    """A :class:`~rockdem.specimen.Specimen` on a jittered triangular lattice, bonded on every gap <= ``gap``.

    Its top and bottom rows are moved onto two lines, as a vessel leaves them (ragged ends
    would add a long seating phase). The width is the lattice period (nx x spacing), the
    height the outline's. A quick stand-in for a genesis specimen (no packing needed).
    """
    pos, r = jittered_lattice(width, height, rmin, rmax, seed=seed)
    rmean2 = (rmin**2 + rmin * rmax + rmax**2) / 3.0  # the spacing jittered_lattice uses
    spacing = np.sqrt(width * height / (0.9 * width * height / (np.pi * rmean2) * np.sqrt(3.0) / 2.0))
    pitch = spacing * np.sqrt(3.0) / 2.0
    top = pos[:, 1] >= pos[:, 1].max() - 0.5 * pitch
    bot = pos[:, 1] <= pos[:, 1].min() + 0.5 * pitch
    ytop = float(np.min(pos[top, 1] + r[top]))
    ybot = float(np.max(pos[bot, 1] - r[bot]))
    pos[top, 1] = ytop - r[top]
    pos[bot, 1] = ybot + r[bot]
    sim = System(pos, r, density, lin_emod=material["fj_emod"], lin_kratio=material["fj_kratio"],
                 lin_fric=material.get("fj_fric", 0.5))  # fmt: skip
    sim.add_flat_joints(lattice_pairs(pos, r, gap), **material)
    nx = round((width - 0.5 * spacing) / spacing)
    return Specimen.from_system(sim, width=float(nx * spacing), height=float(ytop - ybot),
                                meta={"seed": seed, "kind": "flat-lattice stand-in"})  # fmt: skip
