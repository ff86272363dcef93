"""The engine beside a busy process: 2 threads with the thread cap (rockdem.threadcap), without it, and 1 thread.

    python benchmarks/shared_cores.py [--rounds 2] [--steps 2000]

The thesis-parametric genesis specimen between closing platens (benchmarks/engine.py), each block from the same
saved state, while one other process spins on a core (``python -c "while True: pass"``, started before and
stopped after). Each round times, in turn (the order reversed in odd rounds): 2 threads with the cap, 2 threads
with it off (``System.thread_cap`` disabled: the count asked for whatever the cores do) and 1 thread. Reported:
the fastest block of each [ball-steps/s], the cap's over the others', and, for the capped blocks, the stretches
that ran on fewer threads. Every row is ``busy`` by design (the spinning process); what it compares is three ways
of sharing the same cores in the same minutes.
"""

import argparse
import json
import subprocess
import sys
import time

import numba

from engine import genesis_system
from timing import machine_load

from rockdem import System
from rockdem.kernels.jit import set_threads
from rockdem.threadcap import ThreadCap

MODES = ("cap", "no_cap", "one_thread")


def _block(state, mode, steps, cap):
    set_threads(1 if mode == "one_thread" else 2)
    sim = System.from_state_dict(state)
    sim.thread_cap = cap if mode == "cap" else ThreadCap(enabled=False)
    sim.run(20)  # loaded; the cap judges the cores (a first, capped stretch is part of the timed block below)
    capped = cap.capped_stretches
    t0 = time.perf_counter()
    sim.run(steps)
    return sim.n * steps / (time.perf_counter() - t0), cap.capped_stretches - capped


def shared_cores_benchmark(rounds=2, steps=2000):
    """One row: the fastest block of each mode beside one spinning process, and their ratios."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        return {"skipped": "fewer than 2 Numba threads"}
    before = numba.get_num_threads()
    state = genesis_system().state_dict()
    _block(state, "no_cap", 50, ThreadCap(enabled=False))  # compile or load the JIT cache, untimed
    snap = machine_load()
    spin = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    best = dict.fromkeys(MODES, 0.0)
    capped = []
    try:
        time.sleep(0.5)
        for r in range(rounds):
            cap = ThreadCap(enabled=True)  # a fresh cap each round: it learns the shared cores inside the block
            for mode in MODES if r % 2 == 0 else MODES[::-1]:
                rate, n_capped = _block(state, mode, steps, cap)
                best[mode] = max(best[mode], rate)
                if mode == "cap":
                    capped.append(n_capped)
    finally:
        spin.kill()
        spin.wait()
        set_threads(before)
    load = machine_load(snap, threads=2)  # over the whole, the spinning process included: busy by design
    return {"balls": len(state["balls/radius"]), "steps": steps,
            "rounds": rounds, **{f"{m}_ball_steps_per_s": round(v) for m, v in best.items()},
            "cap_over_no_cap": round(best["cap"] / best["no_cap"], 2),
            "cap_over_one_thread": round(best["cap"] / best["one_thread"], 2),
            "capped_stretches": capped, **load}  # fmt: skip


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/shared_cores.py", description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--steps", type=int, default=2000)
    a = ap.parse_args(argv)
    if a.rounds < 1 or a.steps < 1:
        ap.error("--rounds and --steps must be >= 1")
    print(json.dumps(shared_cores_benchmark(a.rounds, a.steps)))


if __name__ == "__main__":
    main()
