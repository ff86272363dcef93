"""Running a calibration in a directory: simulations as resumable tasks, outputs.

DIR/runs/ID.h5 and DIR/results/ID.json as in a parametric study (ID = test plus a
hash of the parameters, so a resumed calibration finds its earlier simulations),
DIR/iterations.csv (iteration, test, micro parameters, properties, errors),
DIR/errors.png (error of each property per iteration), DIR/material.toml (the
calibrated material, accepted by ``rockdem ucs --material``), DIR/calibration.json.
"""

import csv
import hashlib
import io
import json
from pathlib import Path

from ..io.atomic import atomic_write_text
from .calibrate import RESULT_KEY, Calibration


def task_for(out_dir, specimen, test, params):
    h = hashlib.sha256(json.dumps([test, sorted(params.items())]).encode()).hexdigest()[:10]
    tid = f"{test}-{h}"
    d = Path(out_dir)
    return {"id": tid, "test": test, "material": dict(params), "specimen": str(specimen),
            "run_file": str(d / "runs" / f"{tid}.h5"), "result_file": str(d / "results" / f"{tid}.json"),
            "lock_file": str(d / "locks" / f"{tid}.lock")}  # fmt: skip


def make_evaluator(out_dir, specimen, executor):
    """evaluate(test, params) -> properties, through the executor; failures raise."""
    for sub in ("runs", "results"):
        (Path(out_dir) / sub).mkdir(parents=True, exist_ok=True)

    def evaluate(test, params):
        (result,) = list(executor.run([task_for(out_dir, specimen, test, params)]))
        if result["status"] != "ok":
            raise RuntimeError(f"{test} simulation failed: {result.get('error')}")
        return result["properties"]

    return evaluate


def material_toml(params):
    """The calibrated material as TOML (SI values; fj_fa in degrees)."""
    lines = ["# rockdem calibrated material (SI units: Pa; fj_fa in degrees)"]
    for k in sorted(params):
        v = params[k]
        lines.append(f"{k} = {int(v) if k == 'fj_nr' else repr(float(v))}")
    return "\n".join(lines) + "\n"


def write_outputs(out_dir, cal: Calibration, result):
    out = Path(out_dir)
    targets = cal.targets
    buf = io.StringIO()
    names = sorted({k for r in cal.ev.records for k in r["params"]})
    w = csv.writer(buf)
    w.writerow(["iteration", "test", *names, *[RESULT_KEY[t] for t in targets], *[f"error_{t}" for t in targets]])
    for r in cal.ev.records:
        vals = [r["properties"].get(RESULT_KEY[t]) for t in targets]
        errs = [(v - targets[t]) / targets[t] if v is not None else None for v, t in zip(vals, targets)]
        w.writerow([r["iteration"], r["test"], *[r["params"].get(n) for n in names], *vals, *errs])
    atomic_write_text(out / "iterations.csv", buf.getvalue())
    atomic_write_text(out / "material.toml", material_toml(result["parameters"]))
    atomic_write_text(out / "calibration.json", json.dumps({**result, "targets": targets, "tol": cal.tol}, indent=1))
    error_figure(cal, out / "errors.png")


def error_figure(cal, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for t in cal.targets:
        key = RESULT_KEY[t]
        pts = [(r["iteration"], 100 * (r["properties"][key] - cal.targets[t]) / cal.targets[t])
               for r in cal.ev.records if r["properties"].get(key) is not None]  # fmt: skip
        if pts:
            ax.plot(*zip(*pts), "o-", label=t)
    ax.axhspan(-100 * cal.tol, 100 * cal.tol, color="g", alpha=0.12, label="tolerance")
    ax.set_xlabel("simulation")
    ax.set_ylabel("error [%]")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
