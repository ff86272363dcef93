"""End-to-end lab tests: compression to 90% post-peak and direct tension, steps and seconds.

    python benchmarks/labtests.py [THREADS]     # on the full-size stand-in specimen

Material: fj_emod 20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa (fj_fa 30 deg,
fj_fric 0.5, fj_nr 4 from the specimen or the defaults). The JIT cache is warmed first
and not timed.

Besides steps and seconds, each test reports ``in_steps`` (the share of its wall time spent
inside System.run: the rest is the test's own measurements, snapshots and files) and
``end_state_ball_steps_per_s`` (the engine alone on a copy of the state the test ended in: fastest of 3 blocks
of 1,000 steps after 20, since 2026-12-24; of 500 after 10 before).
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

*Its share of the engine along the test* (``of_engine_along``, since 2026-12-24): once the intact joints ran in
SIMD lanes (docs/performance.md) a damaged state costs the engine more than the intact start state (a joint
that is partly broken, breaking or deleted takes the scalar slot), so the start state's engine no longer stands
for the work a whole test does. Every ``keep_every`` steps (at its samples) the test waits while the engine is
timed on a copy of its state (:class:`KeepStates`, :func:`along_rate`), and on the end state right after the test
(``along_states``: [step, ball-steps/s, speed]); that time (``keep_seconds``) is taken off ``wall_seconds`` and
off the machine's load figures as the probes' is. ``of_engine_along`` is the time the engine alone would take
for the test's steps over its wall time (:func:`engine_seconds_along`): what the test's own work, its
measurements, snapshots and files, cost on top of the steps it had to make. (Until session 14 the copies were
timed after the test, minutes later, which on this machine read the machine as much as the test:
docs/performance.md, "Session 14".)
"""

import json
import time

import numba

from engine import fastest_block, state_rate
from timing import SpeedDuring, machine_load

from rockdem import System
from rockdem.genesis.lattice import flat_lattice_specimen
from rockdem.kernels.jit import set_threads
from rockdem.labtests.job import make_job, run_labtest

MATERIAL = {"fj_emod": 20e9, "fj_kratio": 2.0, "fj_ten": 4e6, "fj_coh": 10e6}


def standin_specimen(seed=0):
    """The full-size stand-in: 50 x 100 mm, radii 0.3-0.4 mm (rockdem.genesis.lattice.flat_lattice_specimen)."""
    return flat_lattice_specimen(seed=seed)


class KeepStates:
    """A progress callback that, at the test's first sample and then every ``every`` steps, copies the test's
    state (System.state_dict's own copies) and either keeps it (``states``: [(step, state dict)]) or, given
    ``rate`` (a callable timing the engine on a state dict, returning (ball-steps/s, speed)), times it at once
    while the test waits (``rates``: [step, ball-steps/s, speed]), so that the engine and the test are timed in
    the same minutes. ``seconds``, ``cpu``: the wall and CPU time this took (a copy about 10 ms on the thesis
    specimen; a rate about a second), to be taken off the test's (timing.machine_load's ``off``).
    ``sim_of``: a callable giving the test's System; ``then``: a callable every call's arguments are handed on
    to."""

    def __init__(self, sim_of, every=25_000, then=None, rate=None):
        self.sim_of, self.every, self.then, self.rate = sim_of, every, then, rate
        self.states, self.rates, self.seconds, self.cpu = [], [], 0.0, 0.0
        self._next = 0

    def __call__(self, *args):
        if self.then is not None:
            self.then(*args)
        sim = self.sim_of()
        if sim.step < self._next:
            return
        t0, c0 = time.perf_counter(), time.process_time()
        state = sim.state_dict()
        if self.rate is None:
            self.states.append((sim.step, state))
        else:
            self.rates.append([sim.step, *self.rate(state)])
        self.seconds += time.perf_counter() - t0
        self.cpu += time.process_time() - c0
        self._next = sim.step + self.every


def along_rate(state):
    """The engine on a state along a test: (ball-steps/s, speed), the fastest of 3 blocks of 1,000 steps after
    20 untimed ones (engine.state_rate)."""
    return state_rate(state, 1000, 3, 20)


def engine_seconds_along(points, steps, balls):
    """Seconds the engine alone takes for a test's ``steps`` steps of ``balls`` balls, from its throughput
    [ball-steps/s] on the test's states: ``points`` [(step, ball-steps/s)] in increasing step order.

    Each step between two points costs the mean of the two points' seconds a step (the trapezoid rule on
    balls / throughput); the steps before the first point cost the first point's, those after the last the
    last's.
    """
    if not points:
        raise ValueError("engine_seconds_along: no points")
    per = [(s, balls / r) for s, r in points]
    sec = min(per[0][0], steps) * per[0][1]
    for (s0, t0), (s1, t1) in zip(per, per[1:]):
        sec += (min(s1, steps) - min(s0, steps)) * 0.5 * (t0 + t1)
    return sec + max(0, steps - per[-1][0]) * per[-1][1]


def labtest_benchmark(specimen, speed=5e-3, threads=None, stop_fraction=0.9, tests=("ucs", "tension"),
                      progress=None, keep_every=25_000):  # fmt: skip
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
        snap = machine_load()
        t0 = time.perf_counter()
        job = make_job(test, specimen, params, MATERIAL)
        keep = KeepStates(lambda: job.main.sim, keep_every, then=progress, rate=along_rate)  # noqa: B023 (this test's)
        during = SpeedDuring(then=keep)
        job.run(progress=during)
        sec = time.perf_counter() - t0 - during.seconds - keep.seconds
        load = machine_load(snap, threads=out["threads"], during=during, off=(keep,))
        end_rate = along_rate(job.main.sim.state_dict())  # at once, as the states along it
        after = state_rate(start)
        s = job.summary()
        engine = 0.5 * (before[0] + after[0])
        along = keep.rates + [[s["steps"], *end_rate]]
        along_sec = engine_seconds_along([(p[0], p[1]) for p in along], s["steps"], specimen.n_balls)
        out[test] = {**s, "wall_seconds": round(sec, 2), "steps_per_s": round(s["steps"] / sec, 1),
                     "in_steps": round(job.main.sim.run_seconds / sec, 3),
                     "start_state_ball_steps_per_s": [before[0], after[0]],
                     "start_state_speed": [before[1], after[1]],
                     "of_engine": round(specimen.n_balls * s["steps"] / sec / engine, 3),
                     "end_state_ball_steps_per_s": end_rate[0],
                     "along_states": along, "of_engine_along": round(along_sec / sec, 3),
                     "keep_seconds": round(keep.seconds, 2),
                     "stop_reason": job.main.state.stop_reason, **load}  # fmt: skip
    return out


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description="Compression to 90% post-peak and direct tension on the full-size "
                                             "stand-in specimen: steps, seconds, shares of the engine (one JSON line).")
    ap.add_argument("threads", nargs="?", type=int, help="Numba threads (default: all)")
    a = ap.parse_args(argv)
    if a.threads is not None and a.threads < 1:
        ap.error(f"threads must be at least 1, not {a.threads}")
    print(json.dumps(labtest_benchmark(standin_specimen(), threads=a.threads)), flush=True)


if __name__ == "__main__":
    main()
