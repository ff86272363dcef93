"""The golden cases: fixed inputs whose outputs must stay bit-identical across refactors.

Each case returns {name: value}: sha256 digests of the physics arrays (forces, crack
records, positions) and the exact macro properties of short lab tests. The values of
today's main were recorded once with ``python tests/golden/cases.py --write`` into
golden.json; tests/test_golden.py recomputes them and compares bit for bit.
"""

import hashlib
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent


def digest(arr):
    a = np.ascontiguousarray(arr)
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())
    return h.hexdigest()


def _system_digests(sim):
    b, fj = sim.balls, sim.fj
    out = {f"balls.{k}": digest(getattr(b, k)) for k in ("pos", "vel", "theta", "omega", "force", "moment")}
    out.update({f"fj.{k}": digest(getattr(fj, k)) for k in ("out", "fse", "bonded", "active")})
    out["lin.out"] = digest(sim.lin.out)
    out["wc.out"] = digest(sim.wc.out)
    out["walls.force"] = digest(sim.walls.force)
    cr = sim.cracks
    out.update({f"cracks.{k}": digest(v) for k, v in sorted(cr.items())})
    out["n_cracks"] = int(sim.n_cracks)
    out["step"] = int(sim.step)
    out["time"] = repr(float(sim.time))
    out["dt"] = repr(float(sim.dt))
    return out


def engine_platens():
    """A jittered-lattice specimen between closing platens, run through breakage (1500 steps)."""
    from rockdem import System
    from rockdem.genesis.lattice import jittered_lattice, lattice_pairs

    mat = dict(fj_emod=20e9, fj_kratio=2.0, fj_ten=4e6, fj_coh=10e6, fj_fa=30.0, fj_fric=0.5, fj_nr=4)
    pos, radius = jittered_lattice(0.01, 0.02, 0.3e-3, 0.4e-3, seed=0)
    sim = System(pos, radius, 2400.0, lin_emod=mat["fj_emod"], lin_kratio=mat["fj_kratio"], lin_fric=0.5)
    sim.add_flat_joints(lattice_pairs(pos, radius, 0.2e-3), **mat)
    lo, hi = pos[:, 1].min() - radius.max(), pos[:, 1].max() + radius.max()
    x0, x1 = pos[:, 0].min() - 0.01, pos[:, 0].max() + 0.01
    sim.add_wall((x0, lo), (x1, lo), velocity=(0.0, 0.5))
    sim.add_wall((x1, hi), (x0, hi), velocity=(0.0, -0.5))
    sim.run(1500)
    return _system_digests(sim)


def engine_friction_walls():
    """Undamped, fixed time step, a frictional wall, random velocities: linear and wall shear paths."""
    from rockdem import System
    from rockdem.genesis.lattice import jittered_lattice, lattice_pairs

    pos, rad = jittered_lattice(5e-3, 5e-3, 0.3e-3, 0.4e-3, seed=4)
    sim = System(pos, rad, 2600.0, lin_emod=5e9, lin_fric=0.5, damping=0.0, timestep=5e-8)
    sim.add_flat_joints(lattice_pairs(pos, rad, 0.15e-3)[::2], fj_emod=5e9, fj_kratio=2.0, fj_ten=2e6,
                        fj_coh=4e6, fj_nr=3)  # fmt: skip
    sim.add_wall((-1e-3, 0.2e-3), (6e-3, 0.2e-3), fric=0.5)
    rng = np.random.default_rng(1)
    sim.balls.vel[:] = rng.normal(0, 0.3, (sim.n, 2)) - 1000.0 * (pos - pos.mean(axis=0))
    sim.balls.omega[:] = rng.normal(0, 0.3, sim.n) / rad
    sim.run(1200)
    return _system_digests(sim)


def _clean(v):
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else str(v)
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    return v


def _labtest(test):
    try:
        from rockdem.genesis.lattice import flat_lattice_specimen
    except ImportError:  # before the structure change
        from rockdem.bench_labtests import flat_lattice_specimen
    from rockdem.labtests import run_labtest

    spec = flat_lattice_specimen(0.006, 0.012, seed=1)
    params = {"speed": "50mm/s", "sample_every": 50}
    if test == "tension":
        params["stop_rule"] = "post_peak"  # the stop rule the golden values were recorded with
    job = run_labtest(test, spec, params, {"fj_ten": "3MPa"})
    t = job.main
    out = {"summary": _clean({k: v for k, v in job.summary().items() if k != "seconds"})}
    out["macro"] = _clean(t.result["macro"].to_dict())
    out["macro_circle"] = _clean(t.result["macro_circle"].to_dict())
    out["stages"] = _clean([{k: v for k, v in s.items() if k != "name"} for s in t.result["stages"]])
    out["fragment_sizes"] = digest(t.result["fragments"].sizes)
    series = t.series_arrays()
    out.update({f"series.{k}": digest(v) for k, v in sorted(series.items()) if k not in ("time_wall",)})
    out.update({f"cracks.{k}": digest(v) for k, v in sorted(t.sim.cracks.items())})
    return out


def labtest_ucs():
    return _labtest("ucs")


def labtest_tension():
    return _labtest("tension")


def genesis_small():
    from rockdem.genesis import make_preset_specimen

    spec = make_preset_specimen("small", seed=1)
    return {"hash": spec.content_hash(), "balls": spec.n_balls, "bonds": spec.n_bonds}


CASES = {f.__name__: f for f in (engine_platens, engine_friction_walls, labtest_ucs, labtest_tension, genesis_small)}


def compute(names=None):
    import numba

    numba.set_num_threads(1)
    return {name: CASES[name]() for name in (names or CASES)}


if __name__ == "__main__":
    values = compute()
    text = json.dumps(values, indent=1, sort_keys=True)
    if "--write" in sys.argv:
        (HERE / "golden.json").write_text(text + "\n")
    else:
        print(text)
