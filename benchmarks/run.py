"""The benchmark figures the issues name: ``make bench`` (or ``rockdem bench``) runs this.

    python benchmarks/run.py [--json] [--only engine,shared_cores,smooth_joints,genesis,labtests,scaling,study,split]
                             [--steps N] [--threads 1,2] [--sizes 1e3,1e4,1e5,1e6] [--rounds 5] [--materials 12]

Sections (``--only`` picks some; default all; the whole takes about an hour on 2 cores):

- engine: ball-steps per second on the thesis-parametric genesis specimen (~11,600 disks), 1 and 2 threads
  (fastest of 3 blocks);
- shared_cores: the engine on 2 threads beside a process that spins on one of the cores, with the thread cap
  (rockdem.threadcap) and without it, against 1 thread (benchmarks/shared_cores.py; busy by design);
- smooth_joints: the same with 10% of its contacts as smooth joints against none, 2 threads
  (benchmarks/smooth_joints.py);
- genesis: time to make the thesis-parametric specimen;
- labtests: compression to 90% post-peak and direct tension on that specimen with
  fj_emod 20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa (steps, seconds, and the effective
  throughput balls x steps / wall seconds against the engine's on the test's start state, measured right
  before and after it: labtests.py);
- scaling: genesis seconds, ball-steps/s and memory per ball at 1e3 ... 1e6 balls, then every size timed
  block for block in one process against the 1e4 row (its `interleaved` rows; scaling.py);
- study: a random sample of 12 of the 108 parametric materials, both tests, run by the default
  executor, timed, and the full study extrapolated from it (study_sample.py);
- split: the same two materials with 1 worker x 2 threads and 2 workers x 1 thread.

Every row records how loaded the machine was (timing.py: the 1-minute load average, the CPU
time the work got against the wall time, the cores other processes used, the machine's speed against
its fastest) and ``busy`` when other processes took more than a quarter of a core, the hypervisor
stole time or the machine ran slower than it can (``slowed``), so a slow figure from a shared
machine is never read as a slow program.
With ``--json`` each figure is one JSON line; the others carry a "benchmark" key.
"""

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

SECTIONS = ("engine", "shared_cores", "smooth_joints", "genesis", "labtests", "scaling", "study", "split")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/run.py", description="rockdem benchmarks")
    ap.add_argument("--json", action="store_true", help="JSON lines only")
    ap.add_argument("--only", default=",".join(SECTIONS), help="comma-separated sections: " + ", ".join(SECTIONS))
    ap.add_argument("--steps", type=int, default=2000, help="engine: timed steps per repeat")
    ap.add_argument("--threads", default="1,2", help="engine: comma-separated Numba thread counts")
    ap.add_argument("--sizes", default="1e3,1e4,1e5,1e6", help="scaling: target ball counts")
    ap.add_argument("--rounds", type=int, default=None, help="scaling: interleaved rounds (0: none; default: "
                                                               "scaling.py's)")
    ap.add_argument("--materials", type=int, default=12, help="study: materials in the random sample")
    a = ap.parse_args(argv)
    if a.rounds is not None and a.rounds < 0:
        ap.error(f"--rounds: {a.rounds} must be 0 or more")
    chosen = [s.strip() for s in a.only.split(",") if s.strip()]
    bad = [s for s in chosen if s not in SECTIONS]
    if bad:
        ap.error(f"--only: unknown section(s) {bad}; use {', '.join(SECTIONS)}")

    def show(row, text, load=True):
        if not a.json and load and "busy" in row:
            busy = (", SLOWED" if row.get("slowed") else "") + (", BUSY" if row["busy"] else "")
            speed = f", speed {row['speed']:.2f}" if "speed" in row else ""
            if "speed_min" in row:
                speed += f" (mean of {row['probes']} probes; slowest {row['speed_min']:.2f})"
            text += f"  [load {row['load_1min']:.2f}, cpu/wall {row['cpu_per_wall']:.2f}{speed}{busy}]"
        print(json.dumps(row) if a.json else text, flush=True)

    if "engine" in chosen:
        from engine import engine_benchmark

        for row in engine_benchmark(tuple(int(t) for t in a.threads.split(",")), a.steps):
            capped = f" (capped stretches {row['capped_stretches']})" if row.get("capped_stretches") else ""
            show({"benchmark": "engine", **row},
                 f"engine: threads={row['threads']} balls={row['balls']} bonds={row['bonds']} steps={row['steps']} "
                 f"seconds={row['seconds']} ball_steps_per_s={row['ball_steps_per_s']:.3g}{capped}")  # fmt: skip
    if "shared_cores" in chosen:
        from shared_cores import shared_cores_benchmark

        row = shared_cores_benchmark()
        if "skipped" not in row:
            show({"benchmark": "shared_cores", **row},
                 f"shared cores: beside a spinning process, 2 threads at {row['cap_ball_steps_per_s']:.3g} "
                 f"ball-steps/s with the thread cap, {row['no_cap_ball_steps_per_s']:.3g} without it "
                 f"(x {row['cap_over_no_cap']}), 1 thread {row['one_thread_ball_steps_per_s']:.3g}")  # fmt: skip
    if "smooth_joints" in chosen:
        from smooth_joints import smooth_joint_benchmark

        for row in smooth_joint_benchmark(threads=2, rounds=3, steps=a.steps):
            if "smooth_over_none" in row:
                show({"benchmark": "smooth_joints", **row},
                     f"smooth joints: {row['smooth_fraction']:.1%} of contacts, 2 threads: "
                     f"{row['best_smooth']:.3g} against {row['best_none']:.3g} ball-steps/s without "
                     f"(x {row['smooth_over_none']})")  # fmt: skip
    spec = None
    if {"genesis", "labtests"} & set(chosen):
        from genesis import genesis_benchmark

        from rockdem.genesis import make_preset_specimen

        if "genesis" in chosen:
            for row in genesis_benchmark("thesis-parametric", seed=1, threads=(2,)):
                show({"benchmark": "genesis", **row},
                     f"genesis: thesis-parametric balls={row['balls']} bonds={row['bonds']} seconds={row['seconds']}")
        spec = make_preset_specimen("thesis-parametric", seed=1)
    if "labtests" in chosen:
        from labtests import labtest_benchmark

        lab = labtest_benchmark(spec, threads=2)
        for test in ("ucs", "tension"):
            r = lab[test]
            row = {"benchmark": test, "balls": lab["balls"], "threads": lab["threads"], "steps": r["steps"],
                   "seconds": r["wall_seconds"], "steps_per_s": r["steps_per_s"],
                   "ball_steps_per_s": round(lab["balls"] * r["steps_per_s"]),
                   "of_engine": r["of_engine"], "start_state_ball_steps_per_s": r["start_state_ball_steps_per_s"],
                   "in_steps": r["in_steps"], "end_state_ball_steps_per_s": r["end_state_ball_steps_per_s"],
                   "of_engine_along": r["of_engine_along"], "along_states": r["along_states"],
                   "peak_pa": r.get("ucs_pa", r.get("tensile_pa")),
                   "stop_reason": r["stop_reason"],
                   "start_state_speed": r["start_state_speed"],
                   **{k: r[k] for k in ("load_1min", "cpu_per_wall", "other_cores", "steal_fraction", "speed",
                                        "slowed", "busy")},
                   **{k: r[k] for k in ("speed_min", "probes") if k in r}}  # fmt: skip
            before, after = row["start_state_ball_steps_per_s"]
            sb, sa = row["start_state_speed"]
            show(row, f"{test}: balls={row['balls']} steps={row['steps']} seconds={row['seconds']} "
                      f"peak={row['peak_pa'] / 1e6:.3g} MPa ({row['stop_reason']}) "
                      f"{row['ball_steps_per_s']:.3g} ball-steps/s, {row['of_engine']:.0%} of the engine on its "
                      f"start state ({before:.3g} before at speed {sb:.2f}, {after:.3g} after at {sa:.2f}), "
                      f"{row['in_steps']:.0%} of the wall time stepping; the engine alone on its end state "
                      f"{row['end_state_ball_steps_per_s']:.3g}; {row['of_engine_along']:.0%} of the engine on the "
                      f"test's own states along it ({len(row['along_states'])} states)")  # fmt: skip
    if "scaling" in chosen:
        from scaling import interleaved_line, scaling

        kw = {} if a.rounds is None else {"rounds": a.rounds}
        for row in scaling(tuple(float(x) for x in a.sizes.split(",")), **kw):
            inter = bool(row.get("interleaved"))  # its line gives the load itself
            show({"benchmark": "scaling", **row}, interleaved_line(row) if inter else
                 f"scaling: {row['balls']:>8d} balls  genesis {row['genesis_seconds']:8.1f} s  "
                 f"{row['ball_steps_per_s']:.3g} ball-steps/s  state {row['state_bytes_per_ball']} B/ball  "
                 f"peak {row['peak_bytes_per_ball']} B/ball", load=not inter)  # fmt: skip
    if "study" in chosen:
        from study_sample import sample

        row = sample(a.materials)
        show(row, f"study: {row['materials']} of {row['of']} materials ({row['simulations']} simulations, "
                  f"{row['workers']} x {row['threads']}) in {row['seconds']} s; the {2 * row['of']} simulations: "
                  f"{row['extrapolated_hours']} h ({row['corrected_hours']} h corrected for the sample's "
                  "mix)")  # fmt: skip
    if "split" in chosen:
        from study_sample import split

        for row in split():
            show(row, f"split: {row['workers']} workers x {row['threads']} threads: {row['simulations']} "
                      f"simulations in {row['seconds']} s")  # fmt: skip


if __name__ == "__main__":
    main()
