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

*Its share of the engine* (``of_engine``, since 2026-12-23): the effective throughput over the engine's on
a copy of the test's own start state (the specimen between its platens or grips, as the test built it),
measured right before the test and again right after it (``start_state_ball_steps_per_s``: fastest of 3
blocks of 2,000 steps, each time; ``start_state_speed``: the machine's speed over each), over the mean of
the two. Before, the share divided by the engine section's row, taken minutes earlier: on a machine whose
speed changes from minute to minute it read 1.05 and 1.67 for the same code. A test longer than 10 s is
also probed during it, at its samples, every 10 s (timing.SpeedDuring), so its ``speed`` is the mean over
the whole test, not its two ends (a shorter one: the slower end). The probes' time is not counted in
``wall_seconds`` (the summary's own ``seconds`` and ``peak_seconds``, from the test's clock, include it:
about 0.25%).
"""

import json
import time

import numba

from engine import fastest_block
from timing import SpeedDuring, machine_load

from rockdem import System
from rockdem.genesis.lattice import flat_lattice_specimen
from rockdem.kernels.jit import set_threads
from rockdem.labtests.job import make_job, run_labtest

MATERIAL = {"fj_emod": 20e9, "fj_kratio": 2.0, "fj_ten": 4e6, "fj_coh": 10e6}


def standin_specimen(seed=0):
    """The full-size stand-in: 50 x 100 mm, radii 0.3-0.4 mm (rockdem.genesis.lattice.flat_lattice_specimen)."""
    return flat_lattice_specimen(seed=seed)


def state_rate(state, steps=2000, repeats=3, warm=50):
    """The engine alone on a System made from ``state`` (a state dict): (ball-steps/s, the machine's ``speed``
    over that block), the fastest of ``repeats`` blocks of ``steps`` steps after ``warm`` untimed ones."""
    sim = System.from_state_dict(state)
    sim.run(warm)
    sec, load = fastest_block(sim, steps, repeats)
    return round(sim.n * steps / sec), load["speed"]


def labtest_benchmark(specimen, speed=5e-3, threads=None, stop_fraction=0.9, tests=("ucs", "tension"),
                      progress=None):  # fmt: skip
    """Run the benchmark tests on ``specimen``; returns a dict with steps, seconds and results per test."""
    if threads is not None:
        set_threads(threads)
    warm = flat_lattice_specimen(0.004, 0.008)
    for test in tests:  # compile or load the JIT cache outside the timing
        run_labtest(test, warm, {"max_steps": 200}, MATERIAL)
    out = {"balls": specimen.n_balls, "bonds": specimen.n_bonds, "threads": numba.get_num_threads(),
           "loading_speed": speed}  # fmt: skip
    for test in tests:
        params = {"speed": speed, "stop_fraction": stop_fraction}
        # the start state from a job of its own: the timed job's System must not be run (or rebuilt) before it starts
        start = make_job(test, specimen, params, MATERIAL).main.sim.state_dict()
        before = state_rate(start)
        during = SpeedDuring(then=progress)
        snap = machine_load()
        t0 = time.perf_counter()
        job = make_job(test, specimen, params, MATERIAL)
        job.run(progress=during)
        sec = time.perf_counter() - t0 - during.seconds
        load = machine_load(snap, threads=out["threads"], during=during)
        after = state_rate(start)
        s = job.summary()
        engine = 0.5 * (before[0] + after[0])
        out[test] = {**s, "wall_seconds": round(sec, 2), "steps_per_s": round(s["steps"] / sec, 1),
                     "in_steps": round(job.main.sim.run_seconds / sec, 3),
                     "start_state_ball_steps_per_s": [before[0], after[0]],
                     "start_state_speed": [before[1], after[1]],
                     "of_engine": round(specimen.n_balls * s["steps"] / sec / engine, 3),
                     "end_state_ball_steps_per_s": state_rate(job.main.sim.state_dict(), 500, 3, 10)[0],
                     "stop_reason": job.main.state.stop_reason, **load}  # fmt: skip
    return out


def main():
    import sys

    threads = int(sys.argv[1]) if len(sys.argv) > 1 else None
    print(json.dumps(labtest_benchmark(standin_specimen(), threads=threads)), flush=True)


if __name__ == "__main__":
    main()
