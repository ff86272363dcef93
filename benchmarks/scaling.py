"""How the cost grows with the specimen: genesis seconds, engine ball-steps/s and memory per ball.

    python benchmarks/scaling.py [--sizes 1e3,1e4,1e5,1e6] [--steps 300] [--json]

For each target ball count N: a genesis specimen (the ``small`` preset's radii 0.30-0.40 mm,
porosity 0.1, gap 0.2 mm, the thesis material, in a W x 2W rectangle sized for N balls) is
made in a fresh process (``genesis_seconds``, wall clock; ``genesis_peak_bytes_per_ball``), then
loaded in another fresh process, moved into its System (Specimen.into_system) and run between
two closing platens (5 mm/s each): ``ball_steps_per_s`` (the fastest of ``--repeats`` timed
blocks after an untimed warm-up block), ``state_bytes_per_ball`` (every array of the System's
state) and ``peak_bytes_per_ball``: the process's peak resident memory (VmHWM) while it loads
the specimen, builds the system and runs, less its resident memory before loading (after the
imports and the JIT warm-up: the baseline, ``baseline_mb``), over N. That increment is the
per-ball cost of a specimen, and the 1 kB per ball target applies to it; the ``..._total_...``
figures add the baseline (150-250 MB of Python, NumPy, Numba and LLVM with a warm cache, far
more while the JIT compiles), which dominates small specimens. benchmarks/memory.py breaks the
peak down by stage. Each row also says how loaded the machine was (timing.py).

*Interleaved* (since 2026-12-24): the rows above are timed in their own processes, minutes apart (the 1e6
genesis alone takes about 8 minutes), and on a machine whose speed swings from minute to minute their ratios mix
the machine's speed with the program's (docs/performance.md, "The 1e4-to-1e6 ratio measured block for block").
So once every specimen is made, one more process loads them all and times one block of each in turn,
``--rounds`` times (the order reversed in odd rounds; timing.round_order), each block from the same start state
(the state after the first block; engine.state_rate: System.from_state_dict, then 20 untimed steps), of
``block_steps`` (:func:`block_steps`: ``--steps`` x 1e5 / N, at most 2,000 but never fewer than ``--steps``), so
that a small specimen's block is not too short to time. The rows this yields after the per-size rows
(``interleaved``: true; :func:`interleaved_rows`) give each size's fastest block, each round's ratio to the same
round's block of the size nearest 1e4 balls (``of_ref``: the median over rounds, ``of_ref_range``) and the ratio
of the fastest blocks (``of_ref_best``), with the machine's load over the whole process, the range of its
blocks' speed probes and the median ratio over the rounds in which neither block ran slowed
(``of_ref_unslowed``): the ratio moves with the machine's speed (a slowed round slows the cache-held 1e4 block,
hardly the 1e6 one), so that is the figure at full speed, as far as the probe follows the machine (since
session 15 it follows the sharp slowdowns, not a slow drift of 10%: docs/performance.md, "Session 15"). One
process holds every size, so the smaller ones run with its allocation threshold (rockdem.heap) set for the
largest, not their own.
"""

import argparse
import contextlib
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from memory import hwm, reset_hwm, rss  # noqa: E402
from timing import is_slowed, machine_load, ratio_spread, round_order, speed_probe  # noqa: E402

ROUNDS = 5  # interleaved rounds by default (scaling.py and run.py)
CLOUD_AREA_PER_BALL = math.pi * (0.30**2 + 0.30 * 0.40 + 0.40**2) / 3.0 * 1e-6 / 0.9  # [m^2], porosity 0.1


def held_bytes(a):
    """Bytes an array holds (a read-only view of one repeated value holds one value)."""
    a = np.asarray(a)
    return int(np.prod([n for n, st in zip(a.shape, a.strides) if st != 0], dtype=np.int64)) * a.itemsize


def state_bytes(sim):
    """Bytes held by a System's arrays: balls, walls, joints, contacts, parameters, crack records."""
    arrays = [*sim.balls, *sim.walls, *sim.fj, *sim.lin, *sim.wc, *sim.fj_params.values(), sim._crack_int,
              sim._crack_float, sim.density]  # fmt: skip
    return sum(held_bytes(a) for a in arrays)


def make(n, path):
    """Genesis of about ``n`` balls into ``path``; returns seconds and counts (run in its own process)."""
    from rockdem.genesis import make_specimen
    from rockdem.io.specimen_file import save_specimen

    w = math.sqrt(n * CLOUD_AREA_PER_BALL / 2.0)
    make_specimen("small", seed=1, overrides={"width": 0.02, "height": 0.04})  # JIT warm-up, not timed
    base = rss()
    reset_hwm()
    t0 = time.perf_counter()
    spec = make_specimen("small", seed=1, overrides={"width": w, "height": 2.0 * w,
                                                     "max_steps": 4000000, "relax_steps": 200000})  # fmt: skip
    sec = time.perf_counter() - t0
    save_specimen(spec, path)
    peak = hwm()
    n = spec.n_balls
    return {"balls": n, "bonds": spec.n_bonds, "genesis_seconds": round(sec, 2), "width_m": round(w, 4),
            "genesis_peak_bytes_per_ball": round((peak - base) / n),
            "genesis_peak_total_bytes_per_ball": round(peak / n)}  # fmt: skip


def run_specimen(path, steps, repeats, stage=None, keep_specimen=False):
    """(System, best seconds, its load) of ``repeats`` timed blocks of ``steps`` steps on the specimen in ``path``,
    loaded with the thesis material, between two closing platens, after one untimed block.

    The specimen moves into the System (Specimen.into_system); ``keep_specimen``: it is copied
    (Specimen.to_system) and kept beside it, as a lab test keeps its specimen. ``stage(name)``: a
    context manager around each stage (benchmarks/memory.py meters them). The caller sets the Numba threads.
    """
    from engine import fastest_block
    from rockdem.io.specimen_file import load_specimen

    stage = stage or (lambda name: contextlib.nullcontext())
    with stage("load + with_params"):
        spec = load_specimen(path).with_params(fj_emod=20e9, fj_kratio=2.0, fj_ten=4e6, fj_coh=10e6)
    xmin, ymin, xmax, ymax = spec.bounds()
    w = xmax - xmin
    with stage("to_system" if keep_specimen else "into_system"):
        sim = spec.to_system() if keep_specimen else spec.into_system()
    if not keep_specimen:
        del spec
    sim.add_wall((xmin - w, ymin), (xmax + w, ymin), velocity=(0.0, 5e-3))
    sim.add_wall((xmax + w, ymax), (xmin - w, ymax), velocity=(0.0, -5e-3))
    with stage("first block (neighbour lists, caches)"):
        sim.run(steps)
    with stage("timed blocks"):
        best, load = fastest_block(sim, steps, repeats)
    return sim, best, load


def run(path, steps, repeats, threads):
    """Engine throughput and memory on the specimen in ``path`` (run in its own process)."""
    from rockdem.kernels.jit import set_threads
    from rockdem.studies.warmup import warm_jit_cache

    set_threads(threads)
    warm_jit_cache()
    speed_probe(1)  # its tables (12 MB) and its compilation are in the baseline, not the specimen's bytes
    base = rss()
    reset_hwm()
    sim, best, load = run_specimen(path, steps, repeats)
    peak = hwm()
    state = state_bytes(sim)
    return {"threads": threads, "steps": steps, "seconds": round(best, 4),
            "ball_steps_per_s": round(sim.n * steps / best), "state_bytes_per_ball": round(state / sim.n),
            "peak_bytes_per_ball": round((peak - base) / sim.n), "peak_total_bytes_per_ball": round(peak / sim.n),
            "baseline_mb": round(base / 1e6), **load}  # fmt: skip


def interleaved(paths, steps, rounds, threads):
    """Every specimen in ``paths`` loaded in this process and timed block for block (module docstring,
    "Interleaved"); returns {"balls", "block_steps", "rates": rates[round][size] in ball-steps/s, "speeds": the
    machine's speed over each block (timing.speed_probe, engine.state_rate), "load"}."""
    from engine import state_rate
    from rockdem.kernels.jit import set_threads
    from rockdem.studies.warmup import warm_jit_cache

    set_threads(threads)
    warm_jit_cache()
    starts, balls, block = [], [], []
    for path in paths:
        sim, _, _ = run_specimen(path, steps, 0)
        starts.append(sim.state_dict())
        balls.append(sim.n)
        block.append(block_steps(sim.n, steps))
        del sim
    rates, speeds = [], []
    snap = machine_load()
    for r in range(rounds):
        row, sp = [0.0] * len(paths), [0.0] * len(paths)
        for k in round_order(r, len(paths)):
            row[k], sp[k] = state_rate(starts[k], block[k], 1, 20)
        rates.append(row)
        speeds.append(sp)
    return {"balls": balls, "block_steps": block, "rates": rates, "speeds": speeds,
            "load": machine_load(snap, threads=threads)}  # fmt: skip


def block_steps(n, steps):
    """Steps of an interleaved block of ``n`` balls: ``steps`` x 1e5 / n, at most 2,000, never fewer than ``steps``."""
    return int(max(steps, min(2000, math.ceil(steps * 1e5 / n))))


def interleaved_rows(result):
    """One row per size from :func:`interleaved`'s ``result``: its fastest block (``ball_steps_per_s``), each
    round's rate over the same round's rate of the size nearest 1e4 balls on a log scale (``ref_balls``): their
    median (``of_ref``) and range (``of_ref_range``), the ratio of the two fastest blocks (``of_ref_best``), and
    the process's machine load; the range of its blocks' ``speeds`` (``speed_range``) and the median ratio over
    the rounds in which neither its block nor the reference's ran slowed (timing.is_slowed: ``of_ref_unslowed``,
    None if no round; ``unslowed_rounds``)."""
    balls, rates = result["balls"], np.asarray(result["rates"], float)
    ref = int(np.argmin([abs(math.log10(n) - 4.0) for n in balls]))
    speeds = np.asarray(result["speeds"], float)
    rows = []
    for k, n in enumerate(balls):
        ratios = rates[:, k] / rates[:, ref]
        of_ref, of_ref_range = ratio_spread(ratios, 3)
        row = {"interleaved": True, "balls": n, "block_steps": result["block_steps"][k],
               "rounds": len(rates), "ball_steps_per_s": round(float(rates[:, k].max())),
               "ref_balls": balls[ref], "of_ref": of_ref, "of_ref_range": of_ref_range,
               "of_ref_best": round(float(rates[:, k].max() / rates[:, ref].max()), 3),
               "speed_range": [float(speeds[:, k].min()), float(speeds[:, k].max())]}  # fmt: skip
        fast = np.array([not (is_slowed(a) or is_slowed(b)) for a, b in zip(speeds[:, k], speeds[:, ref])])
        row["unslowed_rounds"] = int(fast.sum())
        row["of_ref_unslowed"] = ratio_spread(ratios[fast], 3)[0] if fast.any() else None
        rows.append({**row, **result.get("load", {})})
    return rows


def _child(fn, *args):
    out = subprocess.run([sys.executable, __file__, "--child", fn, *map(str, args)], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{fn} failed: {out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def scaling(sizes=(1e3, 1e4, 1e5, 1e6), steps=300, repeats=3, threads=2, rounds=ROUNDS):
    """Yield one row per size, then (``rounds`` > 0) one interleaved row per size (see the module docstring)."""
    with tempfile.TemporaryDirectory() as d:
        paths = []
        for n in sizes:
            path = Path(d) / f"s{int(n)}.h5"
            row = {"target_balls": int(n), **_child("make", int(n), path)}
            reps = repeats if n < 5e5 else max(1, repeats - 1)
            row.update(_child("run", path, steps, reps, threads))
            paths.append(path)
            yield row
        if rounds > 0:
            yield from interleaved_rows(_child("interleaved", steps, rounds, threads, *paths))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/scaling.py", description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1e3,1e4,1e5,1e6")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=ROUNDS, help="interleaved rounds (0: none)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    if a.steps < 1 or a.repeats < 1 or a.rounds < 0:
        ap.error(f"--steps {a.steps} and --repeats {a.repeats} must be >= 1, --rounds {a.rounds} >= 0")
    for row in scaling(tuple(float(s) for s in a.sizes.split(",")), a.steps, a.repeats, a.threads, a.rounds):
        print(json.dumps({"benchmark": "scaling", **row}) if a.json else interleaved_line(row) if
              row.get("interleaved") else
              f"scaling: {row['balls']:>8d} balls  genesis {row['genesis_seconds']:8.1f} s  "
              f"{row['ball_steps_per_s']:.3g} ball-steps/s  state {row['state_bytes_per_ball']} B/ball  "
              f"peak {row['peak_bytes_per_ball']} B/ball above {row['baseline_mb']} MB, genesis peak "
              f"{row['genesis_peak_bytes_per_ball']} B/ball  (load {row['load_1min']:.2f}, cpu/wall "
              f"{row['cpu_per_wall']:.2f}{', BUSY' if row['busy'] else ''})", flush=True)  # fmt: skip


def interleaved_line(row):
    """The text line of an interleaved row."""
    lo, hi = row["of_ref_range"]
    u = row["of_ref_unslowed"]
    return (f"scaling, interleaved: {row['balls']:>8d} balls  {row['ball_steps_per_s']:.3g} ball-steps/s  "
            f"{row['of_ref']:.2f} of the {row['ref_balls']}-ball row (rounds {lo:.2f}-{hi:.2f}, "
            f"{row['rounds']} rounds of {row['block_steps']} steps; fastest blocks {row['of_ref_best']:.2f}; "
            f"speed {row['speed_range'][0]:.2f}-{row['speed_range'][1]:.2f}, rounds not slowed "
            f"{row['unslowed_rounds']}{'' if u is None else f' at {u:.2f}'}; "
            f"load {row.get('load_1min', float('nan')):.2f}, cpu/wall "
            f"{row.get('cpu_per_wall', float('nan')):.2f}{', BUSY' if row.get('busy') else ''})")


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--child":
        fn, args = sys.argv[2], sys.argv[3:]
        if fn == "make":
            print(json.dumps(make(int(args[0]), args[1])))
        elif fn == "interleaved":
            print(json.dumps(interleaved(args[3:], int(args[0]), int(args[1]), int(args[2]))))
        else:
            print(json.dumps(run(args[0], int(args[1]), int(args[2]), int(args[3]))))
    else:
        main()
