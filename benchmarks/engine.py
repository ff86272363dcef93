"""Engine throughput: a bonded ~11,600-disk specimen between closing platens, ball-steps per second.

    python benchmarks/engine.py            # one JSON object per thread count (1, 2)

Each row: balls, contacts, bonds, threads, steps, seconds (the fastest of ``repeats``
timed blocks), steps_per_s, ball_steps_per_s, compile_seconds (the first, untimed call).
"""

import json
import time

import numba
import numpy as np

from timing import machine_load

from rockdem import System
from rockdem.genesis import make_preset_specimen
from rockdem.genesis.lattice import jittered_lattice, lattice_pairs
from rockdem.kernels.jit import set_threads

MATERIAL = dict(fj_emod=20e9, fj_kratio=2.0, fj_ten=4e6, fj_coh=10e6, fj_fa=30.0, fj_fric=0.5, fj_nr=4)


def bonded_specimen(width=0.05, height=0.10, rmin=0.3e-3, rmax=0.4e-3, gap=0.2e-3, seed=0, speed=5e-3):
    """A jittered-lattice specimen, flat joints on every gap <= ``gap``, two platens closing at ``speed`` each."""
    pos, radius = jittered_lattice(width, height, rmin, rmax, seed=seed)
    sim = System(pos, radius, 2400.0, lin_emod=MATERIAL["fj_emod"], lin_kratio=MATERIAL["fj_kratio"], lin_fric=0.5)
    sim.add_flat_joints(lattice_pairs(pos, radius, gap), **MATERIAL)
    lo = pos[:, 1].min() - radius.max()
    hi = pos[:, 1].max() + radius.max()
    x0, x1 = pos[:, 0].min() - width, pos[:, 0].max() + width
    sim.add_wall((x0, lo), (x1, lo), velocity=(0.0, speed))
    sim.add_wall((x1, hi), (x0, hi), velocity=(0.0, -speed))
    return sim


def genesis_system(seed=1, speed=5e-3):
    """The thesis-parametric genesis specimen (~11,600 disks) between two platens closing at ``speed`` each."""
    return platens(make_preset_specimen("thesis-parametric", seed=seed).with_params(**MATERIAL), speed)


def platens(spec, speed=5e-3):
    """A System of ``spec`` between two wide platens closing at ``speed`` [m/s] each."""
    sim = spec.to_system()
    xmin, ymin, xmax, ymax = spec.bounds()
    w = xmax - xmin
    sim.add_wall((xmin - w, ymin), (xmax + w, ymin), velocity=(0.0, speed))
    sim.add_wall((xmax + w, ymax), (xmin - w, ymax), velocity=(0.0, -speed))
    return sim


def fastest_block(sim, steps=2000, repeats=3):
    """(seconds, machine load) of the fastest of ``repeats`` blocks of ``steps`` steps of ``sim`` (advanced by them).

    The load carries ``capped_stretches``: the block's stretches that ran on fewer threads than asked because the
    cores were shared (rockdem.threadcap; 0 on cores of its own)."""
    sec, load = np.inf, None
    for _ in range(repeats):
        snap = machine_load()
        capped = sim.thread_cap.capped_stretches
        t0 = time.perf_counter()
        sim.run(steps)
        dt = time.perf_counter() - t0
        if dt < sec:
            sec, load = dt, machine_load(snap, threads=numba.get_num_threads())
            load["capped_stretches"] = sim.thread_cap.capped_stretches - capped
    return sec, load


def state_rate(state, steps=2000, repeats=3, warm=50):
    """The engine alone on a System made from ``state`` (a state dict): (ball-steps/s, the machine's ``speed``
    over that block), the fastest of ``repeats`` blocks of ``steps`` steps after ``warm`` untimed ones."""
    sim = System.from_state_dict(state)
    sim.run(warm)
    sec, load = fastest_block(sim, steps, repeats)
    return round(sim.n * steps / sec), load["speed"]


def engine_benchmark(threads=(1, 2), steps=2000, seed=1, repeats=3, specimen="genesis"):
    """Yield one result dict per thread count (same specimen and steps each time).

    ``specimen``: "genesis" (the thesis-parametric preset) or "lattice" (the
    jittered-lattice stand-in). The timed block of ``steps`` steps is repeated
    ``repeats`` times and the fastest is reported (as timeit does): shared
    machines are noisy.
    """
    make = genesis_system if specimen == "genesis" else bonded_specimen
    base = make(seed=seed)
    state = base.state_dict()
    for nt in threads:
        set_threads(nt)
        sim = System.from_state_dict(state)
        t0 = time.perf_counter()
        sim.run(1)  # compile or load the cache; never timed below
        compile_s = time.perf_counter() - t0
        sim.run(50)
        sec, load = fastest_block(sim, steps, repeats)
        active = int(sim.fj.active.sum())
        contacts = sim.contacts()["a"].size + int(np.count_nonzero(sim.wc.out[:, 1]))
        yield {
            "balls": sim.n,
            "contacts": contacts,
            "bonds": active,
            "threads": nt,
            "steps": steps,
            "seconds": round(sec, 4),
            "steps_per_s": round(steps / sec, 1),
            "ball_steps_per_s": round(sim.n * steps / sec, 0),
            "compile_seconds": round(compile_s, 3),
            **load,
        }


def main(threads=(1, 2), steps=2000):
    for row in engine_benchmark(threads, steps):
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
