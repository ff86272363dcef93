"""The benchmark figures the issues name: ``make bench`` (or ``rockdem bench``) runs this.

    python benchmarks/run.py [--json] [--only engine,genesis,labtests,study] [--steps N] [--threads 1,2]

Sections (``--only`` picks some; default all):

- engine: ball-steps per second on the thesis-parametric genesis specimen (~11,600 disks), 1 and 2 threads;
- smooth_joints: the same with 10% of its contacts as smooth joints against none, 2 threads
  (benchmarks/smooth_joints.py);
- genesis: time to make the thesis-parametric specimen;
- labtests: compression to 90% post-peak and direct tension on that specimen with
  fj_emod 20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa (steps, seconds);
- study: the thesis parametric study (108 materials x 2 tests) extrapolated from the
  lab-test timings of the grid's centre material, which is that same material: the
  steps to the peak scale as fj_coh / sqrt(fj_emod) (peak strain ~ UCS / E, time
  step ~ 1 / sqrt(fj_emod)), whose grid mean (2.20) matches the centre's (2.24).

With ``--json`` each figure is one JSON line; the others carry a "benchmark" key.
"""

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

SECTIONS = ("engine", "smooth_joints", "genesis", "labtests", "study")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/run.py", description="rockdem benchmarks")
    ap.add_argument("--json", action="store_true", help="JSON lines only")
    ap.add_argument("--only", default=",".join(SECTIONS), help="comma-separated sections: " + ", ".join(SECTIONS))
    ap.add_argument("--steps", type=int, default=2000, help="engine: timed steps per repeat")
    ap.add_argument("--threads", default="1,2", help="engine: comma-separated Numba thread counts")
    a = ap.parse_args(argv)
    chosen = [s.strip() for s in a.only.split(",") if s.strip()]
    bad = [s for s in chosen if s not in SECTIONS]
    if bad:
        ap.error(f"--only: unknown section(s) {bad}; use {', '.join(SECTIONS)}")

    def show(row, text):
        print(json.dumps(row) if a.json else text, flush=True)

    if "engine" in chosen:
        from engine import engine_benchmark

        for row in engine_benchmark(tuple(int(t) for t in a.threads.split(",")), a.steps):
            show({"benchmark": "engine", **row},
                 f"engine: threads={row['threads']} balls={row['balls']} bonds={row['bonds']} steps={row['steps']} "
                 f"seconds={row['seconds']} ball_steps_per_s={row['ball_steps_per_s']:.3g}")  # fmt: skip
    if "smooth_joints" in chosen:
        from smooth_joints import smooth_joint_benchmark

        for row in smooth_joint_benchmark(threads=2, rounds=3, steps=a.steps):
            if "smooth_over_none" in row:
                show({"benchmark": "smooth_joints", **row},
                     f"smooth joints: {row['smooth_fraction']:.1%} of contacts, 2 threads: "
                     f"{row['best_smooth']:.3g} against {row['best_none']:.3g} ball-steps/s without "
                     f"(x {row['smooth_over_none']})")  # fmt: skip
    spec = None
    if {"genesis", "labtests", "study"} & set(chosen):
        from genesis import genesis_benchmark

        from rockdem.genesis import make_preset_specimen

        if "genesis" in chosen:
            for row in genesis_benchmark("thesis-parametric", seed=1, threads=(2,)):
                show({"benchmark": "genesis", **row},
                     f"genesis: thesis-parametric balls={row['balls']} bonds={row['bonds']} seconds={row['seconds']}")
        spec = make_preset_specimen("thesis-parametric", seed=1)
    lab = None
    if "labtests" in chosen or "study" in chosen:
        from labtests import labtest_benchmark

        t0 = time.perf_counter()
        lab = labtest_benchmark(spec, threads=2)
        for test in ("ucs", "tension"):
            r = lab[test]
            row = {"benchmark": test, "balls": lab["balls"], "threads": lab["threads"], "steps": r["steps"],
                   "seconds": r["wall_seconds"], "steps_per_s": r["steps_per_s"],
                   "ball_steps_per_s": round(lab["balls"] * r["steps_per_s"]),
                   "peak_pa": r.get("ucs_pa", r.get("tensile_pa")), "stop_reason": r["stop_reason"]}  # fmt: skip
            show(row, f"{test}: balls={row['balls']} steps={row['steps']} seconds={row['seconds']} "
                      f"peak={row['peak_pa'] / 1e6:.3g} MPa ({row['stop_reason']})")
        lab["seconds"] = time.perf_counter() - t0
    if "study" in chosen:
        per_material = lab["ucs"]["wall_seconds"] + lab["tension"]["wall_seconds"]
        total = 108 * per_material
        row = {"benchmark": "study", "materials": 108, "simulations": 216, "cores": 2,
               "seconds_per_material": round(per_material, 1), "estimated_seconds": round(total),
               "estimated_hours": round(total / 3600, 2)}  # fmt: skip
        show(row, f"study: 216 simulations on 2 cores, estimated {row['estimated_hours']} h "
                  f"({row['seconds_per_material']} s per material)")


if __name__ == "__main__":
    main()
