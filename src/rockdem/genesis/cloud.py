"""The vessel, the cloud of overlapping balls, spatial orderings, measurement circles.

Coordinates: a rectangle spans [0, W] x [0, H]; a disk of diameter D = W has its
centre at (D/2, D/2). SI units, unit thickness.
"""

import math

import numpy as np


def vessel_walls(cfg):
    """(p0 (K, 2), p1 (K, 2)) wall segments of the vessel [m].

    Rectangle: the four sides (counter-clockwise). Disk: an inscribed regular
    polygon whose sides bulge from the circle by at most 2% of the smallest
    nominal radius (at least 24 sides).
    """
    w, h = cfg.width, cfg.height
    if cfg.shape == "rectangle":
        c = np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])
    else:
        r = 0.5 * w
        rmin = min(p.rmin for p in cfg.phases)
        n = max(24, int(math.ceil(math.pi / math.acos(max(-1.0, 1.0 - 0.02 * rmin / r)))))
        ang = 2.0 * math.pi * np.arange(n) / n
        c = np.column_stack([r + r * np.cos(ang), r + r * np.sin(ang)])
    return c.copy(), np.roll(c, -1, axis=0).copy()


def measurement_circles(cfg):
    """[(centre (2,), radius)] used for the packing pressure [m].

    Rectangle: k = floor(long side / short side) circles of diameter 0.8 x the short
    side, evenly spaced along the long axis. Disk: one circle of diameter 0.8 D at the centre.
    """
    w, h = cfg.width, cfg.height
    if cfg.shape == "disk":
        return [(np.array([0.5 * w, 0.5 * w]), 0.4 * w)]
    short, long_ = min(w, h), max(w, h)
    k = max(1, int(long_ // short))
    out = []
    for i in range(k):
        t = (i + 0.5) / k * long_
        c = np.array([0.5 * w, t]) if h >= w else np.array([t, 0.5 * h])
        out.append((c, 0.4 * short))
    return out


def _draw_radii(rng, phase, area):
    """Radii uniform in [rmin, rmax] drawn until their total disk area is closest to ``area``."""
    if area <= 0:
        return np.zeros(0)
    guess = int(area / (math.pi * phase.mean_r2) * 1.05) + 16
    r = rng.uniform(phase.rmin, phase.rmax, guess)
    cum = np.cumsum(math.pi * r * r)
    while cum[-1] < area:
        more = rng.uniform(phase.rmin, phase.rmax, guess)
        r = np.concatenate([r, more])
        cum = np.cumsum(math.pi * r * r)
    n = int(np.searchsorted(cum, area))  # cum[n] >= area
    if n > 0 and area - cum[n - 1] <= cum[n] - area:
        return r[:n]
    return r[: n + 1]


def _positions(rng, cfg, margin):
    """Uniform random centres in the vessel, ``margin`` [m] (per ball) from its boundary."""
    n = margin.size
    if cfg.shape == "rectangle":
        x = margin + rng.random(n) * (cfg.width - 2.0 * margin)
        y = margin + rng.random(n) * (cfg.height - 2.0 * margin)
        return np.column_stack([x, y])
    rr = 0.5 * cfg.width
    rho = (rr - margin) * np.sqrt(rng.random(n))
    ang = 2.0 * math.pi * rng.random(n)
    return np.column_stack([rr + rho * np.cos(ang), rr + rho * np.sin(ang)])


def make_cloud(cfg, seed=None, phase_fn=None):
    """The cloud (docs/genesis.md, step 2): (pos (N, 2), radius (N,), phase (N,)).

    Radii are uniform in each phase's [rmin, rmax], centres uniform at random in the
    vessel (overlaps allowed, each ball inside it), and the total disk area is
    (1 - n_c) x the specimen area: balls are drawn until the area is closest to
    the target, then all radii are scaled by one factor (within about 1/(2N) of 1)
    to hit it exactly.

    Phases: ``random`` assignment fills each phase's share of the area with its
    own radii (exact area fractions, within one ball); a position rule
    (``phase_fn(x, y)``: rods or a user function), when the phases' radius ranges
    differ, picks each ball's phase from its centre, then its radius. Otherwise
    every ball is phase 0 here (the position rule is applied to the final packing).
    """
    seed = cfg.seed if seed is None else seed
    rs, ps, qs = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3))
    target = (1.0 - cfg.porosity) * cfg.area
    a = cfg.assignment
    rmax = max(p.rmax for p in cfg.phases)
    if phase_fn is not None:
        # positions first, then phase by position, then radius from the phase's range
        pos_chunks, r_chunks, ph_chunks = [], [], []
        total = 0.0
        guess = int(target / (math.pi * min(p.mean_r2 for p in cfg.phases))) + 16
        while total < target:
            pos = _positions(ps, cfg, np.full(guess, rmax))
            ph = np.asarray(phase_fn(pos[:, 0], pos[:, 1]), np.int64)
            lo = np.array([p.rmin for p in cfg.phases])[ph]
            hi = np.array([p.rmax for p in cfg.phases])[ph]
            r = lo + rs.random(guess) * (hi - lo)
            cum = total + np.cumsum(math.pi * r * r)
            k = int(np.searchsorted(cum, target))
            if k < guess:
                if k > 0 and target - cum[k - 1] <= cum[k] - target:
                    k -= 1
                k += 1
                pos_chunks.append(pos[:k]), r_chunks.append(r[:k]), ph_chunks.append(ph[:k])
                break
            pos_chunks.append(pos), r_chunks.append(r), ph_chunks.append(ph)
            total = cum[-1]
        pos, r, phase = np.concatenate(pos_chunks), np.concatenate(r_chunks), np.concatenate(ph_chunks)
    else:
        fractions = a.fractions if a.kind == "random" else [1.0] + [0.0] * (len(cfg.phases) - 1)
        r_list, ph_list = [], []
        for i, (p, f) in enumerate(zip(cfg.phases, fractions)):
            ri = _draw_radii(rs, p, f * target)
            r_list.append(ri)
            ph_list.append(np.full(ri.size, i, np.int64))
        r = np.concatenate(r_list)
        phase = np.concatenate(ph_list)
        order = qs.permutation(r.size)  # mix the phases (positions are random anyway)
        r, phase = r[order], phase[order]
        pos = _positions(ps, cfg, np.full(r.size, rmax))
    if r.size == 0:
        raise ValueError("porosity: the cloud has no balls (porosity too close to 1 for this specimen)")
    r = r * math.sqrt(target / float(np.sum(math.pi * r * r)))
    return pos, r, phase


def _spread_bits(v):
    v = v & 0xFFFF
    v = (v | (v << 8)) & 0x00FF00FF
    v = (v | (v << 4)) & 0x0F0F0F0F
    v = (v | (v << 2)) & 0x33333333
    v = (v | (v << 1)) & 0x55555555
    return v


STRIP_BALLS = 100_000  # [balls]: bonded specimens this large and larger are numbered in strips (bonded_order)


def bonded_order(pos, cell):
    """Permutation numbering a bonded specimen's balls: :func:`morton_order` below :data:`STRIP_BALLS` balls,
    :func:`strip_order` from there on (cells and strips ``cell`` [m] wide).

    *Why two* (docs/performance.md, "Locality"): the specimens below 1e5 balls (every preset) keep the
    Morton numbering they always had, and with it every result already reported for them (a new numbering
    changes the round-off, and a test's path after its peak with it); on this project's machine their state
    (about 0.8 kB per ball) stays in the caches, where the numbering did not change the step's speed (on a
    processor with a smaller last-level cache the crossover is lower). Beyond the caches a joint's
    far-numbered second ball costs a trip to memory, and strips keep every one near.
    """
    return strip_order(pos, cell) if pos.shape[0] >= STRIP_BALLS else morton_order(pos, cell)


def strip_order(pos, cell):
    """Permutation numbering balls strip by strip: strips ``cell`` [m] wide across the bounding box's longer side,
    each one ordered along the shorter side (a W x 2W specimen: horizontal strips from the bottom, each from left
    to right). Stable (lexsort), so the result is deterministic.

    The numbering of a large specimen's balls (:func:`bonded_order`; docs/performance.md, "Locality"):
    a bonded neighbour (up to 2 R_max + the bonding gap away) is in the ball's own strip or one of the next two,
    within about two strips' balls of it in memory, however many balls there are. A Morton (Z-order)
    numbering keeps most of them closer still but sends the ones across its quadrant boundaries arbitrarily
    far: at 1e6 balls, 1% of the joints link balls more than 8,000 apart, and the step ran 2.50e7
    ball-steps/s against 2.81e7 in strips.
    """
    lo = pos.min(axis=0)
    span = pos.max(axis=0) - lo
    across, along = (1, 0) if span[1] >= span[0] else (0, 1)
    strip = np.floor((pos[:, across] - lo[across]) / cell).astype(np.int64)
    return np.lexsort((pos[:, along], strip))


def morton_order(pos, cell):
    """Permutation sorting balls by the Morton (Z-order) code of their cell of size ``cell`` [m].

    Neighbours in space become neighbours in memory, most of them (genesis numbers the cloud so before
    packing it, and a bonded specimen below :data:`STRIP_BALLS` balls: :func:`bonded_order`). Stable: ties
    keep their order, so the result is deterministic.
    """
    lo = pos.min(axis=0)
    ij = np.floor((pos - lo) / cell).astype(np.int64)
    ij = np.clip(ij, 0, 0xFFFF)
    code = _spread_bits(ij[:, 0]) | (_spread_bits(ij[:, 1]) << 1)
    return np.argsort(code, kind="stable")
