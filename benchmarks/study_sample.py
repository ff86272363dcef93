"""The parametric study measured, not extrapolated from one material: a random sample of its grid.

    python benchmarks/study_sample.py [--materials 12] [--sample-seed 2026] [--workers N] [--out DIR] [--json]
    python benchmarks/study_sample.py --split [--split-materials 2]    # 1 x 2 against 2 x 1

The sample: ``--materials`` materials drawn at random (``random.Random(sample_seed)``) from the
108 of thesis Table 3.1 (rockdem.studies.grid.THESIS_GRID), both tests (compression to the
study's default 90% post-peak and direct tension), on the thesis-parametric specimen (seed 1),
run by the default executor (the local process pool, rockdem.studies.executors) exactly as
``rockdem study parametric`` runs them. Reported: the sample's wall time, the full study
extrapolated from it (``wall x 108 / materials``), and, because the steps to the peak grow as
fj_coh / sqrt(fj_emod), the sample's mean of that factor against the grid's (a sample heavy in
strong, soft materials over-estimates the study; the ``corrected`` figure divides it out).

``--split`` times the same few materials with 1 worker x 2 Numba threads and with 2 workers x
1 thread (each in a fresh study directory) so the executor's default can be the faster one. With
few tasks the wall time favours one worker (the other waits at the end: ``idle_share``); a study
runs at ``steady_steps_per_s``, the pool's rate while its workers are busy.

Each row says how loaded the machine was (timing.py): here the CPU time is that of the
worker processes (they are reaped when the pool closes), against ``cores`` x the wall time.
"""

import argparse
import json
import math
import os
import random
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from timing import children_cpu, machine_speed, speed_probe  # noqa: E402

from rockdem.studies.executors import LocalExecutor, plan_workers
from rockdem.studies.grid import THESIS_GRID
from rockdem.studies.presets import parametric
from rockdem.studies.study import Study
from rockdem.studies.warmup import warm_jit_cache


def steps_factor(material):
    """fj_coh / sqrt(fj_emod) in MPa / sqrt(GPa): the steps to the peak scale with it."""
    return (material["fj_coh"] / 1e6) / math.sqrt(material["fj_emod"] / 1e9)


def _run(out_dir, pick, workers):
    """Run the lab tests of the materials ``pick`` (point ids) in a study at ``out_dir``; returns a row."""
    study = Study(out_dir, parametric(preset="thesis-parametric", seeds=[1]))
    ex = LocalExecutor(workers)
    for sub in ("runs", "results", "specimens"):
        (study.dir / sub).mkdir(exist_ok=True)
    t0 = time.perf_counter()
    list(ex.run(study.pending(study.genesis_tasks())))  # the one shared specimen (seconds), timed apart
    genesis_s = time.perf_counter() - t0
    todo = [t for t in study.lab_tasks() if t["point"] in pick]
    probe0 = speed_probe()
    cpu0, l0, t0 = children_cpu(), os.getloadavg()[0], time.perf_counter()
    results = list(ex.run(todo))
    wall = time.perf_counter() - t0
    speed, slowed = machine_speed(probe0, speed_probe())
    cpu = children_cpu() - cpu0
    steps = sum(int((r.get("properties") or {}).get("steps") or 0) for r in results)
    task_seconds = sum(r.get("seconds", 0.0) for r in results)
    cores = ex.workers * ex.threads
    per_wall = cpu / wall / cores if wall > 0 else 0.0
    return {"workers": ex.workers, "threads": ex.threads, "simulations": len(todo),
            "genesis_seconds": round(genesis_s, 1),
            "seconds": round(wall, 1), "failed": sum(r.get("status") == "failed" for r in results),
            "steps": steps, "task_seconds": round(task_seconds, 1),
            "load_1min_before": round(l0, 2), "load_1min": round(os.getloadavg()[0], 2),
            # busy: the workers got less than 85% of their threads while they ran tasks (a worker left idle
            # at the end, waiting for the last task, lowers cpu_per_wall but is not a busy machine)
            "cpu_per_wall": round(cpu / wall, 2),
            "speed": speed, "slowed": slowed,  # the machine's own speed (timing.py)
            "busy": slowed or bool(cpu / (task_seconds * ex.threads) < 0.85 if task_seconds > 0 else per_wall < 0.85),
            # the pool's rate while its workers run tasks (a study of many tasks runs at it), and the share of
            # worker time left idle at the end
            "steady_steps_per_s": round(steps / (task_seconds / ex.workers), 1) if task_seconds > 0 else None,
            "idle_share": round(1.0 - task_seconds / (ex.workers * wall), 3) if wall > 0 else None}  # fmt: skip


def _materials():
    """{point id: its flat-joint values} of the parametric design, in the grid's order."""
    design = parametric(preset="thesis-parametric", seeds=[1])
    return {p.id: p.fj for p in design.points()}


def sample(n=12, sample_seed=2026, workers=None, out=None):
    """Time ``n`` random materials of the 108 (both tests) with the default executor; returns a row."""
    mats = _materials()
    pick = sorted(random.Random(sample_seed).sample(sorted(mats), n))
    with tempfile.TemporaryDirectory() as tmp:
        row = _run(Path(out or tmp) / "sample", set(pick), workers)
    grid_mean = sum(steps_factor(m) for m in mats.values()) / len(mats)
    sample_mean = sum(steps_factor(mats[p]) for p in pick) / n
    total = row["seconds"] * len(mats) / n
    return {"benchmark": "study_sample", "materials": n, "of": len(mats), "sample_seed": sample_seed,
            "picked": pick, **row, "extrapolated_seconds": round(total),
            "extrapolated_hours": round(total / 3600, 2),
            "sample_over_grid_steps_factor": round(sample_mean / grid_mean, 3),
            "corrected_hours": round(total * grid_mean / sample_mean / 3600, 2)}  # fmt: skip


def split(n=2, sample_seed=2026, cores=None):
    """The same ``n`` materials with 1 x cores and cores x 1 (workers x threads); one row each."""
    mats = _materials()
    pick = set(sorted(random.Random(sample_seed).sample(sorted(mats), n)))
    cores = cores or math.prod(plan_workers())
    rows = []
    for workers in (1, cores):
        with tempfile.TemporaryDirectory() as tmp:
            rows.append({"benchmark": "study_split", "materials": n, **_run(Path(tmp) / "s", pick, workers)})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/study_sample.py", description=__doc__.splitlines()[0])
    ap.add_argument("--materials", type=int, default=12)
    ap.add_argument("--sample-seed", type=int, default=2026)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", default=None, help="keep the sample's study here (default: a temporary folder)")
    ap.add_argument("--split", action="store_true", help="compare 1 x 2 and 2 x 1 instead")
    ap.add_argument("--split-materials", type=int, default=2)
    a = ap.parse_args(argv)
    warm_jit_cache()
    rows = split(a.split_materials, a.sample_seed) if a.split else [sample(a.materials, a.sample_seed, a.workers,
                                                                           a.out)]  # fmt: skip
    for row in rows:
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
