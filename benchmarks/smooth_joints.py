"""Engine throughput with smooth joints: 10% of the contacts as smooth joints against none.

    python benchmarks/smooth_joints.py [--threads 2] [--rounds 5] [--steps 2000] [--fraction 0.1]

The thesis-parametric specimen (seed 1, ~11,600 disks) between two platens closing at 5 mm/s each
(as benchmarks/engine.py), with the thesis material; the jointed copy is the same packing cut by a
DFN (two sets, dips 30 and 120 deg, kappa 20, lengths 5-20 mm, power law a = 2) whose P21 is chosen
(one correction of a first guess) so that the given fraction of the contacts (flat joints and
touching pairs) become bonded smooth joints (strong: nothing breaks while timed). Both systems run
the same timed block in turn, ``rounds`` times; the best ball-steps/s of each is compared (noise only
slows a run), and the best ball-steps per CPU second of the process (steadier on a shared machine).
Each row carries the machine load (benchmarks/timing.py).
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from engine import MATERIAL, platens  # noqa: E402
from timing import machine_load  # noqa: E402

from rockdem.genesis import make_preset_specimen  # noqa: E402
from rockdem.genesis.fractures import fracture_network, with_fractures  # noqa: E402
from rockdem.genesis.presets import preset_raw  # noqa: E402
from rockdem.genesis.config import validate  # noqa: E402
from rockdem.kernels.jit import set_threads  # noqa: E402

SJ = dict(sj_kn=3e13, sj_ks=1.5e13, sj_bonded=1, sj_ten=1e8, sj_coh=1e8, sj_fa=30.0, sj_fric=0.5)


def jointed_copy(spec, fraction, seed=1):
    """(jointed specimen, fraction of contacts that are smooth joints, P21 [m/m^2]) for the target fraction."""
    def make(p21):
        raw = preset_raw("thesis-parametric")
        raw["smooth_joint"] = dict(SJ)
        raw["fracture_sets"] = [{"dip": d, "kappa": 20.0, "length_min": "5mm", "length_max": "20mm",
                                 "exponent": 2.0, "p21": p21 / 2} for d in (30.0, 120.0)]  # fmt: skip
        cfg = validate(raw, seed=seed)
        out = with_fractures(spec, fracture_network(cfg))
        return out, out.n_smooth / (out.n_smooth + out.n_bonds)

    p21 = 250.0 * fraction / 0.1  # ~0.9 crossings per radius of trace: a first guess
    out, got = make(p21)
    p21 *= fraction / got
    out, got = make(p21)
    return out, got, p21


def timed(sim, steps, threads):
    set_threads(threads)
    sim.run(50)  # compile or load the cache, settle
    best = best_cpu = np.inf
    t0 = machine_load()
    for _ in range(3):
        t, c = time.perf_counter(), time.process_time()
        sim.run(steps)
        best = min(best, time.perf_counter() - t)
        best_cpu = min(best_cpu, time.process_time() - c)
    return {"ball_steps_per_s": round(sim.n * steps / best), "ball_steps_per_cpu_s": round(sim.n * steps / best_cpu),
            **machine_load(t0, threads)}  # fmt: skip


def smooth_joint_benchmark(threads=2, rounds=5, steps=2000, fraction=0.1, seed=1):
    """Yield one row per timed block, then the summary row."""
    spec = make_preset_specimen("thesis-parametric", seed=seed).with_params(**MATERIAL)
    jointed, got, p21 = jointed_copy(spec, fraction)
    states = {"none": platens(spec).state_dict(), "smooth": platens(jointed).state_dict()}
    from rockdem import System

    best = {"none": 0.0, "smooth": 0.0}
    cpu = {"none": 0.0, "smooth": 0.0}
    for r in range(rounds):
        for name, state in states.items():
            row = timed(System.from_state_dict(state), steps, threads)
            best[name] = max(best[name], row["ball_steps_per_s"])
            cpu[name] = max(cpu[name], row["ball_steps_per_cpu_s"])
            yield {"round": r, "system": name, "threads": threads, **row}
    yield {"balls": spec.n_balls, "smooth_joints": jointed.n_smooth, "flat_joints": jointed.n_bonds,
           "smooth_fraction": round(got, 4), "p21": round(p21, 1), "threads": threads,
           "best_none": best["none"], "best_smooth": best["smooth"],
           "smooth_over_none": round(best["smooth"] / best["none"], 4), "best_cpu_none": cpu["none"],
           "best_cpu_smooth": cpu["smooth"], "cpu_smooth_over_none": round(cpu["smooth"] / cpu["none"], 4)}  # fmt: skip


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--fraction", type=float, default=0.1)
    a = ap.parse_args(argv)
    for row in smooth_joint_benchmark(a.threads, a.rounds, a.steps, a.fraction):
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
