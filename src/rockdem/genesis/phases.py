"""Phases: which ball belongs to which material, and what a joint between two phases gets.

Assignment kinds (config ``[assignment]``):
- ``single``: one phase.
- ``random``: each phase fills its area fraction of the cloud with its own radii
  (rockdem.genesis.cloud.make_cloud).
- ``rods``: rod-shaped inclusions (rectangles length x width at ``angle`` degrees
  to the loading axis y; 0 = parallel to loading) placed at random without
  overlapping each other, entirely inside the specimen, until they cover
  ``fraction`` of its area (the number of rods is round(fraction A / (l w))).
  Balls whose centre lies in a rod belong to the inclusion phase, the others to phase 0.
- ``function``: f(x, y) -> phase index per ball (x, y arrays of centres [m]).

Contact rule (``contact_rule``) for a joint between balls of phases p != q
(a joint inside one phase takes that phase's parameters):
- ``weaker`` (default): the *weaker* phase is the one with the smaller fj_ten
  (ties: smaller fj_coh, then the lower index); the joint takes its strengths
  fj_ten, fj_coh, fj_fa, its friction fj_fric and its geometry fj_nr, fj_rmul;
  fj_emod and fj_kratio are the means of the two phases'.
- ``min``: fj_ten, fj_coh, fj_fa, fj_fric each the smaller of the two; fj_emod,
  fj_kratio the means; fj_nr, fj_rmul from the weaker phase.
- ``mean``: every parameter the mean of the two (fj_nr the larger).
- a callable ``rule(params_p, params_q) -> dict`` of the fj_* values (Python API).
"""

import math

import numpy as np

from ..model.params import FLAT_JOINT

STRENGTHS = ("fj_ten", "fj_coh", "fj_fa", "fj_fric")
MODULI = ("fj_emod", "fj_kratio")
GEOMETRY = ("fj_nr", "fj_rmul")


def place_rods(cfg, rng, max_tries=20000):
    """Rod rectangles (N, 4): centre x, y [m], unit axis ux, uy; see the module docstring.

    Raises ValueError (naming assignment.fraction) when the rods cannot be placed
    without overlap.
    """
    a = cfg.assignment
    length, width = a.length, a.width
    th = math.radians(a.angle)
    ux, uy = math.sin(th), math.cos(th)  # angle from the y (loading) axis
    vx, vy = -uy, ux
    # corners relative to the centre
    corners = np.array([[su * 0.5 * length * ux + sv * 0.5 * width * vx, su * 0.5 * length * uy + sv * 0.5 * width * vy]
                        for su in (-1, 1) for sv in (-1, 1)])  # fmt: skip
    ext = np.abs(corners).max(axis=0)
    too_big = (2 * ext[0] > cfg.width or 2 * ext[1] > cfg.height) if cfg.shape == "rectangle" else (
        np.hypot(0.5 * length, 0.5 * width) > 0.5 * cfg.width)
    if too_big:
        raise ValueError(f"assignment.length: a rod {length * 1e3:.4g} mm x {width * 1e3:.4g} mm at "
                         f"{a.angle:g} deg does not fit in the specimen")  # fmt: skip
    n = int(round(a.fraction * cfg.area / (length * width)))
    if n == 0:
        if a.fraction > 0:
            raise ValueError(f"assignment.fraction: {a.fraction:g} of the area is less than half of one rod "
                             f"({length * width / cfg.area:.3g} of the area); make the rods smaller")  # fmt: skip
        return np.zeros((0, 4))
    rods = []
    tries = 0
    while len(rods) < n:
        tries += 1
        if tries > max_tries * n:
            raise ValueError(f"assignment.fraction: could place only {len(rods)} of {n} rods without overlap "
                             f"(fraction {a.fraction:g}); lower the fraction or the rod size")  # fmt: skip
        if cfg.shape == "rectangle":
            c = np.array([rng.uniform(ext[0], cfg.width - ext[0]), rng.uniform(ext[1], cfg.height - ext[1])])
        else:
            r = 0.5 * cfg.width
            c = r + rng.uniform(-r, r, 2)
            if np.max(np.hypot(*(c + corners - r).T)) > r:
                continue
        ok = True
        for q in rods:
            du = abs((c[0] - q[0]) * ux + (c[1] - q[1]) * uy)
            dv = abs((c[0] - q[0]) * vx + (c[1] - q[1]) * vy)
            if du < length and dv < width:  # same orientation: overlap test in the rod frame
                ok = False
                break
        if ok:
            rods.append((c[0], c[1], ux, uy))
    return np.array(rods)


def in_rods(x, y, rods, length, width):
    """Boolean mask: centre (x, y) [m] inside any rod."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    inside = np.zeros(x.shape, bool)
    for cx, cy, ux, uy in rods:
        du = (x - cx) * ux + (y - cy) * uy
        dv = -(x - cx) * uy + (y - cy) * ux
        inside |= (np.abs(du) <= 0.5 * length) & (np.abs(dv) <= 0.5 * width)
    return inside


def position_rule(cfg, seed):
    """(phase_fn(x, y) -> int array, info dict) for rods / function assignments, else (None, {})."""
    a = cfg.assignment
    if a.kind == "rods":
        rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(4)[3])
        rods = place_rods(cfg, rng)
        inc = a.phase

        def rule(x, y):
            return np.where(in_rods(x, y, rods, a.length, a.width), inc, 0).astype(np.int64)

        return rule, {"rods": rods}
    if a.kind == "function":
        f = a.function
        n = len(cfg.phases)

        def rule(x, y):
            ph = np.asarray(f(np.asarray(x, float), np.asarray(y, float)))
            if ph.shape != np.shape(x):
                raise ValueError(f"assignment.function: returned shape {ph.shape}, expected {np.shape(x)}")
            if ph.size and (ph.min() < 0 or ph.max() >= n or np.any(ph != np.round(ph))):
                raise ValueError(f"assignment.function: returned values outside the phase indices 0..{n - 1}")
            return ph.astype(np.int64)

        return rule, {}
    return None, {}


def _weaker(pp, pq, p, q):
    key_p = (pp["fj_ten"], pp["fj_coh"], p)
    key_q = (pq["fj_ten"], pq["fj_coh"], q)
    return (pp, p) if key_p <= key_q else (pq, q)


def pair_params(pp, pq, p, q, rule):
    """fj_* values (dict of floats) of a joint between phases p and q with params pp, pq."""
    if p == q:
        return dict(pp)
    if callable(rule):
        out = dict(rule(dict(pp), dict(pq)))
        missing = set(FLAT_JOINT) - set(out)
        if missing:
            raise ValueError(f"contact_rule: the rule returned no {sorted(missing)}")
        return out
    weak, _ = _weaker(pp, pq, p, q)
    out = {}
    if rule == "mean":
        for k in FLAT_JOINT:
            out[k] = max(pp[k], pq[k]) if k == "fj_nr" else 0.5 * (pp[k] + pq[k])
        return out
    for k in MODULI:
        out[k] = 0.5 * (pp[k] + pq[k])
    for k in GEOMETRY:
        out[k] = weak[k]
    for k in STRENGTHS:
        out[k] = weak[k] if rule == "weaker" else min(pp[k], pq[k])
    return out


def joint_params(cfg, phase, pairs):
    """{fj_* name: (F,) array} for joints ``pairs`` (F, 2) between balls of ``phase`` (N,)."""
    n = len(cfg.phases)
    table = {}
    for p in range(n):
        for q in range(n):
            table[p, q] = pair_params(cfg.phases[p].fj, cfg.phases[q].fj, p, q, cfg.contact_rule)
    pa = phase[pairs[:, 0]] if pairs.size else np.zeros(0, np.int64)
    pb = phase[pairs[:, 1]] if pairs.size else np.zeros(0, np.int64)
    out = {}
    for k in FLAT_JOINT:
        lut = np.array([[table[p, q][k] for q in range(n)] for p in range(n)], float)
        v = lut[pa, pb]
        out[k] = v.astype(np.int64) if k == "fj_nr" else v
    return out
