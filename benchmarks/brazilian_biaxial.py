"""A Brazilian test on thesis-calibration-disk and a biaxial test on thesis-calibration: steps and seconds.

    python benchmarks/brazilian_biaxial.py [--threads 2] [--seed 1] [--confining 5MPa] [--only brazilian,biaxial]
                                           [--out DIR [--checkpoint-every N]]

The presets' material (placeholders fj_emod 20 GPa, fj_kratio 2.5, fj_ten 4 MPa, fj_coh 10 MPa,
fj_fa 30 deg, fj_fric 0.5, fj_nr 4; docs/genesis.md), the test speed 5 mm/s, stop at 90%
post-peak. Genesis and the JIT warm-up are not timed. Prints one JSON line per test: balls,
steps, seconds (wall clock), ball_steps_per_s, the machine load over the run
(benchmarks/timing.py), the stop reason and the headline results with their validity; with
``--out`` the run files are kept there (``rockdem report`` / ``rockdem vtk`` on them), with
``--checkpoint-every`` also while the tests run (their progress can be read from them).
"""

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from timing import machine_load  # noqa: E402

from rockdem.genesis import make_preset_specimen  # noqa: E402
from rockdem.kernels.jit import set_threads  # noqa: E402
from rockdem.labtests.job import run_labtest  # noqa: E402

KEYS = {
    "brazilian": ("brazilian_pa", "force_peak_n", "strain_at_peak", "first10_r_over_d", "first5pct_r_over_d",
                  "cracks_centre_at_peak", "split_from_centre"),
    "biaxial": ("peak_deviatoric_pa", "sigma1_at_peak_pa", "young_pa", "poisson", "strain_at_peak",
                "lateral_stress_error_pre_peak", "lateral_stress_error_max", "lateral_stress_error_pre_peak_instant",
                "lateral_stress_error_max_instant", "dilatancy_onset_strain", "consolidated", "consolidation_steps"),
}  # fmt: skip
PRESET = {"brazilian": "thesis-calibration-disk", "biaxial": "thesis-calibration"}


def warm_up():
    """Compile (or load the JIT cache of) both tests on tiny specimens; not timed."""
    disk = make_preset_specimen("hex-lattice", overrides={"diameter": "4mm"})
    run_labtest("brazilian", disk, {"max_steps": 200})
    rect = make_preset_specimen("hex-lattice", overrides={"width": "3mm", "height": "6mm"})
    run_labtest("biaxial", rect, {"max_steps": 200, "confining": "1MPa"})


def bench(test, seed, threads, confining, out_dir=None, checkpoint_every=0):
    """Run one test; returns its JSON row."""
    spec = make_preset_specimen(PRESET[test], seed=seed)
    params = {"speed": "5mm/s", "stop_fraction": 0.9, "checkpoint_every": checkpoint_every if out_dir else 0}
    if test == "biaxial":
        params["confining"] = confining
    out = Path(out_dir) / f"{test}.h5" if out_dir else None
    load0 = machine_load()
    t0 = time.perf_counter()
    job = run_labtest(test, spec, params, out=out)
    sec = time.perf_counter() - t0
    s = job.summary()
    return {"benchmark": test, "preset": PRESET[test], "seed": seed, "threads": threads, "balls": spec.n_balls,
            "steps": s["steps"], "seconds": round(sec, 1), "ball_steps_per_s": round(spec.n_balls * s["steps"] / sec),
            "stop_reason": s["stop_reason"], **{k: s.get(k) for k in KEYS[test]},
            "valid": {k: s["valid"][k] for k in KEYS[test] if k in s["valid"]},
            "load": machine_load(load0, threads), "run_file": str(out) if out else None}  # fmt: skip


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/brazilian_biaxial.py", description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--confining", default="5MPa", help="biaxial sigma_3")
    ap.add_argument("--only", default="brazilian,biaxial")
    ap.add_argument("--out", default=None, help="keep the run files in this folder")
    ap.add_argument("--checkpoint-every", type=int, default=0, help="with --out: steps between checkpoints")
    a = ap.parse_args(argv)
    threads = set_threads(a.threads)
    if a.out:
        Path(a.out).mkdir(parents=True, exist_ok=True)
    warm_up()
    for test in [t.strip() for t in a.only.split(",") if t.strip()]:
        if test not in PRESET:
            ap.error(f"--only: {test!r} is not brazilian or biaxial")
        print(json.dumps(bench(test, a.seed, threads, a.confining, a.out, a.checkpoint_every)), flush=True)


if __name__ == "__main__":
    main()
