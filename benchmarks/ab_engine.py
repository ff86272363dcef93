"""Interleaved A/B of the engine: this checkout against another source tree, on the thesis specimen.

    python benchmarks/ab_engine.py --base /tmp/base/src [--rounds 5] [--threads 2] [--steps 2000]

Both sides run the same timed block (benchmarks/engine.py: the thesis-parametric specimen, seed 1,
between closing platens; the fastest of 3 blocks of ``steps`` steps) in their own process, A then B,
``rounds`` times (B then A in odd rounds, so that a drift of the machine's speed does not favour one
side); the best ball-steps/s of each side is compared (the machine's noise only ever slows a run
down), and so is each round's pair, run a minute apart: on a machine whose speed swings between
rounds the best of each side can come from different speeds, and the rounds' ratios (their median,
range, and whether every round puts the same side ahead, :func:`summarize`) say how firm the verdict
is. Each row also has ball-steps per CPU second of the process: on a machine shared with other jobs
that is the steadier figure (with 1 thread it is the work alone; with 2 it includes the threads'
short spins at the barriers). The specimen is made once with this checkout and saved to a temporary
file that both read (a specimen file without smooth joints is format 1, which any rockdem reads). Each row
carries the machine load (benchmarks/timing.py). The other tree is typically ``git archive`` of a
commit: ``git archive HEAD~1 | tar -x -C /tmp/base``.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from timing import ratio_spread, round_order  # noqa: E402

CHILD = r"""
import json, sys, time
sys.path.insert(0, {bench!r})
import numpy as np
from rockdem.io.specimen_file import load_specimen
from rockdem.kernels.jit import set_threads
from timing import machine_load
MAT = dict(fj_emod=20e9, fj_kratio=2.0, fj_ten=4e6, fj_coh=10e6, fj_fa=30.0, fj_fric=0.5, fj_nr=4)
spec = load_specimen({path!r}).with_params(**MAT)
sim = spec.to_system()
xmin, ymin, xmax, ymax = spec.bounds(); w = xmax - xmin
sim.add_wall((xmin - w, ymin), (xmax + w, ymin), velocity=(0.0, 5e-3))
sim.add_wall((xmax + w, ymax), (xmin - w, ymax), velocity=(0.0, -5e-3))
set_threads({threads})
sim.run(50)
best = np.inf
best_cpu = np.inf
t0 = machine_load()
for _ in range(3):
    t = time.perf_counter(); c = time.process_time(); sim.run({steps})
    best = min(best, time.perf_counter() - t); best_cpu = min(best_cpu, time.process_time() - c)
print(json.dumps({{"ball_steps_per_s": sim.n * {steps} / best, "ball_steps_per_cpu_s": sim.n * {steps} / best_cpu,
                  "balls": sim.n, **machine_load(t0, {threads})}}))
"""


def run_side(src, path, threads, steps):
    env = {**os.environ, "PYTHONPATH": str(src)} if src else dict(os.environ)
    code = CHILD.format(bench=str(HERE), path=str(path), threads=threads, steps=steps)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="src folder of the other tree (A)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--specimen", default=None, help="a thesis-parametric specimen file (default: made once)")
    args = ap.parse_args(argv)
    if args.rounds < 1 or args.steps < 1:
        ap.error(f"--rounds {args.rounds} and --steps {args.steps} must be >= 1")
    with tempfile.TemporaryDirectory() as tmp:
        path = args.specimen
        if path is None:
            from rockdem.genesis import make_preset_specimen
            from rockdem.io.specimen_file import save_specimen

            path = Path(tmp) / "thesis.h5"
            save_specimen(make_preset_specimen("thesis-parametric", seed=1), path)
        rows = []
        for r in range(args.rounds):
            sides = (("A", args.base), ("B", None))
            for side, src in (sides[i] for i in round_order(r, 2)):
                row = {"round": r, "side": side, **run_side(src, path, args.threads, args.steps)}
                rows.append(row)
                print(json.dumps(row), flush=True)
        print(json.dumps({"threads": args.threads, **summarize(rows)}))


def summarize(rows):
    """The verdict of the rounds (``rows``: round, side "A" or "B", ball_steps_per_s, ball_steps_per_cpu_s): the
    best of each side and B over A of the bests (``B_over_A``; also per CPU second), each round's B over A
    (``round_ratios``), their median and range, and ``consistent``: every round puts the same side ahead."""
    best = {side: max(r["ball_steps_per_s"] for r in rows if r["side"] == side) for side in "AB"}
    cpu = {side: max(r["ball_steps_per_cpu_s"] for r in rows if r["side"] == side) for side in "AB"}
    rate = {(r["round"], r["side"]): r["ball_steps_per_s"] for r in rows}
    both = sorted(k for k, side in rate if side == "A" and (k, "B") in rate)
    ratios = [rate[k, "B"] / rate[k, "A"] for k in both]
    median, spread = ratio_spread(ratios, 4)
    return {"best_A": round(best["A"]), "best_B": round(best["B"]), "B_over_A": round(best["B"] / best["A"], 4),
            "best_cpu_A": round(cpu["A"]), "best_cpu_B": round(cpu["B"]),
            "cpu_B_over_A": round(cpu["B"] / cpu["A"], 4), "round_ratios": [round(x, 4) for x in ratios],
            "median_round_ratio": median, "round_ratio_range": spread,
            "consistent": all(x > 1 for x in ratios) or all(x < 1 for x in ratios)}  # fmt: skip


if __name__ == "__main__":
    main()
