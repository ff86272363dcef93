"""Specimen genesis (docs/genesis.md; docs/genesis.md): cloud, rearrangement,
grain scaling, bonding, relaxation.

    from rockdem.genesis import make_specimen
    spec = make_specimen("thesis-parametric", seed=1)           # a preset name
    spec = make_specimen(cfg)                                   # a GenesisConfig (config.validate)
    spec = make_specimen("small", seed=2, overrides={"fj_emod": "30GPa"})

Procedure of method ``pack`` (the modelling choices are listed in docs/genesis.md):

1. vessel: frictionless walls around the specimen (4 sides, or a polygon for a disk);
2. cloud at porosity n_c, random centres, overlaps allowed (:func:`cloud.make_cloud`);
3. rearrangement: static equilibrium of frictionless linear contacts (FIRE
   minimisation, :mod:`rockdem.genesis.fire`) until the unbalanced-force ratio is
   below ``rearrange_ratio``;
4. grain scaling: all radii times one factor, re-equilibrated each time, the factor
   from a secant estimate of the packing's stiffness, until the mean isotropic stress
   of the measurement circles is P_m within half of ``pressure_tol`` and the ratio is
   below half of ``ratio_limit``; then *checked with the engine*: one System step of
   the same contacts must show P_m within ``pressure_tol`` and the ratio <= ``ratio_limit``;
5. flat joints (the material's parameters, phase rule for mixed pairs) on every
   pair with gap <= g_i; other contacts linear with the balls' phase parameters;
6. vessel removed (the bonded System has no walls), cycled with the engine until
   the ratio is <= ``ratio_limit`` (at most ``relax_steps``), velocities dropped;
7. fractures (explicit and stochastic sets, :mod:`rockdem.genesis.fractures`), if any: the
   flat joints and touching pairs whose centre-to-centre segment crosses one become smooth
   joints with its plane and parameters (installed at zero force, so the state stays relaxed);
8. balls numbered for locality (:func:`~rockdem.genesis.cloud.bonded_order`: Morton order, strips
   from 1e5 balls); a :class:`~rockdem.specimen.Specimen` with the generator parameters, seed,
   statistics and code version in ``meta``.

Method ``hex-lattice``: a regular triangular lattice of equal disks (radius
rmax of phase 0), every pair with gap <= g_i bonded.
"""

import math
import os
import time

import numpy as np

from .. import heap
from .._version import __version__
from ..engine import System
from ..kernels.laws import linear_normal_stiffness
from ..measure.circle import circle_stress, mean_stress
from ..measure.stress import unbalanced_ratio
from ..specimen import Specimen
from . import cloud as C
from .config import GenesisConfig, apply_set, check_top, merge_raw, validate
from .fire import relax_packing
from .fractures import fracture_network, fracture_stats, install_fractures
from .lattice import hex_lattice, lattice_pairs
from .phases import joint_params, position_rule
from .presets import preset_config, preset_raw
from .stats import specimen_stats, touching_pairs

MAX_SCALING_ITERATIONS = 80
MAX_CHECKS = 3


class GenesisError(RuntimeError):
    """The packing did not reach the required pressure and equilibrium within its step budget."""


def as_config(config, seed=None, overrides=None):
    """A GenesisConfig from a preset name, a raw dict or a GenesisConfig (+ ``--set``-style overrides)."""
    if isinstance(config, GenesisConfig):
        if overrides:
            raise ValueError("overrides: apply them to the raw configuration, not to a validated GenesisConfig")
        if seed is not None and seed != config.seed:
            config = GenesisConfig(**{**config.__dict__, "seed": int(seed)})
        return config
    preset = None
    sets = {}
    if isinstance(config, str):
        preset = config
        raw = preset_raw(config)
    elif isinstance(config, dict):
        check_top(config)
        raw = dict(config)
        sets = raw.pop("set", {}) or {}
        if raw.get("preset"):
            preset = raw["preset"]
            raw = merge_raw(preset_raw(preset), raw)
    else:
        raise ValueError(f"config: expected a preset name, a table or a GenesisConfig, got {type(config).__name__}")
    sets = {**sets, **(overrides or {})}
    raw = merge_raw(None, raw)
    for k, v in sets.items():
        apply_set(raw, k, v)
    return validate(raw, seed=seed, preset=preset)


# genesis beyond this many balls is refused unless forced (the largest benchmarked size is 1e6)
MAX_BALLS = 2_000_000
GENESIS_BYTES_PER_BALL = 4000  # a generous peak (benchmarks/memory.py measures genesis: 1.4 kB per ball at 1e5)


def size_problem(cfg):
    """Why a specimen of ``cfg`` should not be started (text), or '' (ball count, memory)."""
    n = cfg.estimated_balls()
    need = n * GENESIS_BYTES_PER_BALL
    try:
        avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        avail = math.inf
    if n > MAX_BALLS or need > 0.8 * avail:
        return (f"the specimen would have about {n:.3g} balls (needing about {need / 1e9:.3g} GB of memory, "
                f"{avail / 1e9:.3g} GB free): make it smaller or the balls larger")  # fmt: skip
    return ""


def make_specimen(config, seed=None, overrides=None, progress=None, force=False):
    """Make a specimen (see the module docstring). ``progress``: optional callable(str).

    Raises ValueError for bad parameters (naming the field) or, unless ``force``, for a
    specimen too large to make (:func:`size_problem`), and GenesisError if the packing does
    not converge within ``max_steps``.
    """
    cfg = as_config(config, seed, overrides)
    problem = "" if force else size_problem(cfg)
    if problem:
        raise ValueError(problem + " (or force it: --force)")
    heap.for_balls(cfg.estimated_balls())  # large specimens: freed temporaries leave the process (rockdem.heap)
    say = progress or (lambda msg: None)
    t0 = time.perf_counter()
    if cfg.method == "hex-lattice":
        spec, extra = _hex_lattice(cfg)
    else:
        spec, extra = _pack(cfg, say)
    rods = extra.pop("rods", None)
    stats = specimen_stats(spec, cfg.area, C.measurement_circles(cfg))
    stats.update(extra)
    stats.update(gap=cfg.gap, gap_ratio=cfg.gap_ratio, radius_mean_nominal=cfg.mean_radius)  # docs/genesis.md
    if spec.fractures:
        stats.update(fracture_stats(spec, cfg.area))
    stats["seconds"] = round(time.perf_counter() - t0, 3)
    spec.meta = {
        "kind": "genesis",
        "preset": cfg.preset,
        "seed": cfg.seed,
        "code_version": __version__,
        "generator": cfg.to_dict(),
        "stats": stats,
    }
    if rods is not None:
        spec.meta["rods"] = rods  # (x, y, ux, uy) of each rod: centre [m] and unit axis
    return spec


def add_fractures(sim, cfg, say=None):
    """Install the fracture network of ``cfg`` on a bonded, relaxed System; returns the network (or {} if none)."""
    if not (cfg.fractures or cfg.fracture_sets):
        return {}
    network = fracture_network(cfg)
    n = install_fractures(sim, network)
    if say is not None:
        say(f"fractures: {network['segments'].shape[0]} traces, {n} smooth joints")
    return network


def make_preset_specimen(name, seed=None, overrides=None, progress=None):
    """Make the specimen of preset ``name`` (see :func:`make_specimen`)."""
    return make_specimen(preset_config(name, seed=seed, overrides=overrides), progress=progress)


# --------------------------------------------------------------- helpers
def circle_pressure(pos, radius, emod, circles):
    """(mean isotropic stress p [Pa], compression positive; affine stiffness dp/d(ln s) [Pa]).

    Over the measurement circles, from the frictionless linear contacts of the
    packing (the engine's law and circle_stress's definition: contacts whose
    contact point lies in the circle, branch vector length d). The affine
    stiffness is sum k d^2 / (2 V): the pressure rise per unit relative radius
    growth if no ball moved.
    """
    cp = touching_pairs(pos, radius, 0.0)
    a, b = cp[:, 0], cp[:, 1]
    br = pos[b] - pos[a]
    d = np.hypot(br[:, 0], br[:, 1])
    rsum = radius[a] + radius[b]
    k = linear_normal_stiffness(emod, radius[a], radius[b])
    f = k * (rsum - d)
    x = pos[a] + (radius[a] + 0.5 * (d - rsum))[:, None] * br / d[:, None]
    ps, ks = [], []
    for c, rc in circles:
        inside = np.sum((x - c) ** 2, axis=1) <= rc * rc
        vol = math.pi * rc * rc
        ps.append(float(np.sum(f[inside] * d[inside])) / (2.0 * vol))
        ks.append(float(np.sum(k[inside] * d[inside] ** 2)) / (2.0 * vol))
    return float(np.mean(ps)), float(np.mean(ks))


def engine_check(cfg, pos, radius, density, emod, circles, p0, p1):
    """(pressure [Pa], ratio) of the packing evaluated by one engine step (frictionless linear contacts)."""
    sim = System(pos, radius, density, lin_emod=emod, lin_kratio=1.0, lin_fric=0.0)
    for a, b in zip(p0, p1):
        sim.add_wall(a, b, emod=emod, fric=0.0)
    sim.run(1)  # forces of the given positions (the move of this step is not kept)
    con = sim.contacts()
    p = float(np.mean([-mean_stress(circle_stress(sim, c, rc, con)) for c, rc in circles]))
    return p, unbalanced_ratio(sim)


def _phase_arrays(cfg, phase, key):
    return np.array([getattr(p, key) if key in ("density",) else p.fj[key] for p in cfg.phases], float)[phase]


# --------------------------------------------------------------- packing
def _pack(cfg, say):
    seed = cfg.seed
    rule, rule_info = position_rule(cfg, seed)
    same_radii = len({(p.rmin, p.rmax) for p in cfg.phases}) == 1
    early = rule is not None and not same_radii
    pos, r, phase = C.make_cloud(cfg, seed, rule if early else None)
    n_cloud = r.size
    rmax = float(r.max())
    order = C.morton_order(pos, 2.0 * rmax)
    pos, r, phase = pos[order].copy(), r[order].copy(), phase[order].copy()
    r_cloud = r.copy()
    say(f"cloud: {n_cloud} balls at porosity {cfg.porosity:g}")

    p0, p1 = C.vessel_walls(cfg)
    circles = C.measurement_circles(cfg)
    emod = cfg.packing_modulus
    budget = cfg.max_steps
    used = 0
    fire_tol = 0.5 * cfg.ratio_limit
    p_tol = 0.5 * cfg.pressure_tol
    # a contact force at P_m is about P_m x 2 R t: residual forces far below it mean "no load" (loose packing)
    f_ref = cfg.pressure * 2.0 * float(np.mean(r))

    steps, ratio, ok = relax_packing(pos, r, p0, p1, emod, cfg.rearrange_ratio, budget, cfg.fire_dtmax,
                                     fabs=0.1 * cfg.rearrange_ratio * f_ref)  # fmt: skip
    used += steps
    if not ok:
        raise GenesisError(f"max_steps: the rearrangement did not reach equilibrium in {budget} steps "
                           f"(ratio {ratio:.3g}); raise max_steps")  # fmt: skip
    p, kaff = circle_pressure(pos, r, emod, circles)
    say(f"rearranged: {steps} steps, p = {p:.4g} Pa")
    keff = 0.7 * kaff
    iterations = 0
    density = _phase_arrays(cfg, phase, "density")
    for _check in range(MAX_CHECKS):
        for _ in range(MAX_SCALING_ITERATIONS):
            if abs(p / cfg.pressure - 1.0) <= p_tol and ratio <= fire_tol:
                break
            iterations += 1
            if p <= 0.01 * cfg.pressure or kaff <= 0.0:  # loose: grow towards a dense packing
                phi = float(np.sum(np.pi * r * r)) / cfg.area
                eps = math.sqrt(0.80 / phi) - 1.0 if phi < 0.79 else 0.005
            else:
                eps = (cfg.pressure - p) / keff
                eps = min(max(eps, -cfg.unload * p / kaff), 0.01)
            r *= 1.0 + eps
            steps, ratio, ok = relax_packing(pos, r, p0, p1, emod, fire_tol, budget - used, cfg.fire_dtmax,
                                             fabs=0.1 * fire_tol * f_ref)  # fmt: skip
            used += steps
            if not ok:
                raise GenesisError(f"max_steps: grain scaling used all {budget} steps (pressure {p:.4g} Pa, "
                                   f"ratio {ratio:.3g}); raise max_steps")  # fmt: skip
            p_old = p
            p, kaff = circle_pressure(pos, r, emod, circles)
            if p_old > 0.0 and p > 0.0 and eps != 0.0:
                keff = min(max((p - p_old) / eps, 0.05 * kaff), kaff)
            say(f"grain scaling {iterations}: radius x {1 + eps:.8f}, p = {p:.5g} Pa, ratio {ratio:.3g}")
        else:
            raise GenesisError(f"grain scaling did not reach P_m = {cfg.pressure:g} Pa in {iterations} "
                               f"iterations (p = {p:.4g} Pa)")  # fmt: skip
        p_eng, ratio_eng = engine_check(cfg, pos, r, density, emod, circles, p0, p1)
        if abs(p_eng / cfg.pressure - 1.0) <= cfg.pressure_tol and ratio_eng <= cfg.ratio_limit:
            break
        fire_tol *= 0.5  # the engine disagrees: tighten and go on
        p_tol *= 0.5
        ratio = math.inf
    else:
        raise GenesisError(f"the packing failed the engine check (p = {p_eng:.4g} Pa, ratio {ratio_eng:.3g})")
    say(f"packed: {used} minimiser steps, p = {p_eng:.5g} Pa, ratio {ratio_eng:.3g} (engine)")
    scale = float(np.median(r / r_cloud))

    if rule is not None and not early:
        phase = np.asarray(rule(pos[:, 0], pos[:, 1]), np.int64)
    order = C.bonded_order(pos, 2.0 * rmax)
    pos, r, phase = pos[order].copy(), r[order].copy(), phase[order].copy()
    sim = _bonded_system(cfg, pos, r, phase)
    relax_steps, relax_ratio = _relax(sim, cfg)
    say(f"bonded: {sim.fj.a.size} flat joints; relaxed in {relax_steps} steps")
    network = add_fractures(sim, cfg, say)
    spec = Specimen.from_system(sim, phase=phase, shape=cfg.shape, width=cfg.width, height=cfg.height,
                                phases=[p.as_dict() for p in cfg.phases], fractures=network)  # fmt: skip
    extra = {
        "cloud_balls": n_cloud,
        "pressure_pa": p_eng,
        "pressure_error": p_eng / cfg.pressure - 1.0,
        "packing_ratio": ratio_eng,
        "packing_steps": used,
        "scaling_iterations": iterations,
        "radius_scale": scale,
        "relax_steps": relax_steps,
        "relax_ratio": relax_ratio,
    }
    if "rods" in rule_info:
        extra["rods"] = rule_info["rods"].tolist()
    return spec, extra


def _bonded_system(cfg, pos, r, phase):
    """The material System: phase densities and linear parameters, flat joints on gaps <= g_i, no walls."""
    per_ball = {k: _phase_arrays(cfg, phase, k) for k in ("density", "fj_emod", "fj_kratio", "fj_fric")}
    sim = System(pos, r, per_ball["density"], lin_emod=per_ball["fj_emod"], lin_kratio=per_ball["fj_kratio"],
                 lin_fric=per_ball["fj_fric"])  # fmt: skip
    pairs = lattice_pairs(pos, r, cfg.gap)
    sim.add_flat_joints(pairs, **joint_params(cfg, phase, pairs))
    return sim


def _relax(sim, cfg, chunk=200):
    """Cycle until the unbalanced-force ratio is <= ratio_limit (at most relax_steps). Returns (steps, ratio)."""
    sim.run(1)
    ratio = unbalanced_ratio(sim)
    while ratio > cfg.ratio_limit and sim.step < cfg.relax_steps:
        sim.run(min(chunk, cfg.relax_steps - sim.step))
        ratio = unbalanced_ratio(sim)
    sim.balls.vel[:] = 0.0
    sim.balls.omega[:] = 0.0
    return sim.step, ratio


# ----------------------------------------------------------- hex lattice
def _hex_lattice(cfg):
    rad = cfg.phases[0].rmax
    w, h = cfg.width, cfg.height
    s3 = math.sqrt(3.0)
    if cfg.shape == "rectangle":
        nx = int((w - rad) // (2.0 * rad) + 1e-9)
        ny = int((h - 2.0 * rad) // (s3 * rad) + 1e-9) + 1
        pos = hex_lattice(nx, ny, rad)
        pos += np.array([0.5 * (w - (2.0 * rad * nx + rad)), 0.5 * (h - ((ny - 1) * s3 * rad + 2.0 * rad))])
    else:
        nx = int(w // (2.0 * rad)) + 2
        ny = int(w // (s3 * rad)) + 2
        pos = hex_lattice(nx, ny, rad)
        pos -= pos.mean(axis=0) - 0.5 * w
        keep = np.hypot(*(pos - 0.5 * w).T) <= 0.5 * w - rad * (1 + 1e-9)
        pos = pos[keep]
    n = pos.shape[0]
    order = C.bonded_order(pos, 2.0 * rad)
    pos = np.ascontiguousarray(pos[order])
    a = cfg.assignment
    rule, info = position_rule(cfg, cfg.seed)
    if rule is not None:
        phase = np.asarray(rule(pos[:, 0], pos[:, 1]), np.int64)
    elif a.kind == "random":
        rng = np.random.default_rng(np.random.SeedSequence(cfg.seed).spawn(3)[2])
        counts = np.floor(np.asarray(a.fractions) * n + 0.5).astype(np.int64)
        counts[int(np.argmax(a.fractions))] += n - counts.sum()
        phase = np.repeat(np.arange(len(counts)), counts)[rng.permutation(n)]
    else:
        phase = np.zeros(n, np.int64)
    radius = np.full(n, rad)
    sim = _bonded_system(cfg, pos, radius, phase)
    network = add_fractures(sim, cfg)
    spec = Specimen.from_system(sim, phase=phase, shape=cfg.shape, width=w, height=h,
                                phases=[p.as_dict() for p in cfg.phases], fractures=network)  # fmt: skip
    extra = {"pressure_pa": 0.0, "pressure_error": None, "packing_ratio": 0.0, "packing_steps": 0,
             "scaling_iterations": 0, "radius_scale": 1.0, "relax_steps": 0, "relax_ratio": 0.0}  # fmt: skip
    if "rods" in info:
        extra["rods"] = info["rods"].tolist()
    return spec, extra
