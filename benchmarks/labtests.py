"""End-to-end lab tests: compression to 90% post-peak and direct tension, steps and seconds.

    python benchmarks/labtests.py [THREADS]     # on the full-size stand-in specimen

Material: fj_emod 20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa (fj_fa 30 deg,
fj_fric 0.5, fj_nr 4 from the specimen or the defaults). The JIT cache is warmed first
and not timed.

Besides steps and seconds, each test reports ``in_steps`` (the share of its wall time spent
inside System.run: the rest is the test's own measurements, snapshots and files) and
``end_state_ball_steps_per_s`` (the engine alone on a copy of the state the test ended in).
A test's effective throughput below the engine benchmark's is then told apart: overhead
(``in_steps`` < 1) or a costlier state (after the peak more joints are partly broken and take
the element loop, and broken ones leave linear contacts), which is physics, not overhead.
"""

import json
import time

import numba

from timing import machine_load

from rockdem import System
from rockdem.genesis.lattice import flat_lattice_specimen
from rockdem.kernels.jit import set_threads
from rockdem.labtests.job import run_labtest

MATERIAL = {"fj_emod": 20e9, "fj_kratio": 2.0, "fj_ten": 4e6, "fj_coh": 10e6}


def standin_specimen(seed=0):
    """The full-size stand-in: 50 x 100 mm, radii 0.3-0.4 mm (rockdem.genesis.lattice.flat_lattice_specimen)."""
    return flat_lattice_specimen(seed=seed)


def end_state_rate(sim, steps=500, repeats=3):
    """The engine alone on a copy of a finished test's state (more contacts, broken joints): ball-steps/s."""
    copy = System.from_state_dict(sim.state_dict())
    copy.run(10)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        copy.run(steps)
        best = min(best, time.perf_counter() - t0)
    return round(copy.n * steps / best)


def labtest_benchmark(specimen, speed=5e-3, threads=None, stop_fraction=0.9, tests=("ucs", "tension"),
                      progress=None):  # fmt: skip
    """Run the benchmark tests on ``specimen``; returns a dict with steps, seconds and results per test."""
    if threads is not None:
        set_threads(threads)
    warm = flat_lattice_specimen(0.004, 0.008)
    for test in tests:  # compile or load the JIT cache outside the timing
        run_labtest(test, warm, {"max_steps": 200}, MATERIAL)
    out = {"balls": specimen.n_balls, "bonds": specimen.n_bonds, "threads": numba.get_num_threads(), "speed": speed}
    for test in tests:
        snap = machine_load()
        t0 = time.perf_counter()
        job = run_labtest(test, specimen, {"speed": speed, "stop_fraction": stop_fraction}, MATERIAL,
                          progress=progress)  # fmt: skip
        sec = time.perf_counter() - t0
        s = job.summary()
        out[test] = {**s, "wall_seconds": round(sec, 2), "steps_per_s": round(s["steps"] / sec, 1),
                     "in_steps": round(job.main.sim.run_seconds / sec, 3),
                     "end_state_ball_steps_per_s": end_state_rate(job.main.sim),
                     "stop_reason": job.main.state.stop_reason,
                     **machine_load(snap, threads=out["threads"])}  # fmt: skip
    return out


def main():
    import sys

    threads = int(sys.argv[1]) if len(sys.argv) > 1 else None
    print(json.dumps(labtest_benchmark(standin_specimen(), threads=threads)), flush=True)


if __name__ == "__main__":
    main()
