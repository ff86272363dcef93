"""The thesis's chapter-4 studies end to end: wall time, the summary table and what it shows.

    python benchmarks/studies.py [--study heterogeneous,lineation] [--seeds 1] [--quick] [--out DIR]

Runs ``rockdem study heterogeneous`` and ``rockdem study lineation`` (full size by default:
10 cm x 20 cm, radii 0.7-0.9 mm; ``--quick`` is the 3 cm x 6 cm version) in DIR/<study>
(resumed if it exists, so a killed benchmark goes on where it stopped; the wall time is
then that of the last part only) and prints one JSON line per study: wall seconds, the
1-minute load average before and after (other work on the machine slows it), the
per-material means and spreads, and the findings the issue asks for:

- heterogeneous: whether UCS and E rise from 100% mixture 1 to 100% mixture 2 *within the
  replicate spread* (a step counts as a reversal only when the mean falls by more than the
  two members' standard deviations together; with one seed any fall counts);
- lineation: the angle of the UCS minimum, its depth (minimum / the larger of the 0 and 90
  degree strengths) and whether the strength is highest with the rods perpendicular (90).
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path


def _num(v):
    return float(v) if v not in ("", None) else None


def read_summary(path):
    """summary.csv as a list of dicts with numbers where there are numbers."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = []
    for r in rows:
        row = {}
        for k, v in r.items():
            try:
                row[k] = _num(v)
            except ValueError:
                row[k] = v
        out.append(row)
    return out


def reversals(xs, means, stds):
    """Steps where the mean falls by more than the two members' spreads together (one seed: any fall)."""
    bad = []
    for i in range(len(xs) - 1):
        m0, m1 = means[i], means[i + 1]
        if m0 is None or m1 is None:
            continue
        spread = (stds[i] or 0.0) + (stds[i + 1] or 0.0)
        if m1 < m0 - spread:
            bad.append([xs[i], xs[i + 1]])
    return bad


def mixture_findings(rows):
    """UCS and E from 100% mixture 1 to 0%: reversals beyond the spread."""
    col = next(k for k in rows[0] if k.startswith("assignment.fractions"))
    pct = [100.0 * json.loads(r[col])[0] if isinstance(r[col], str) else 100.0 * r[col] for r in rows]
    order = sorted(range(len(rows)), key=lambda i: -pct[i])
    out = {"percent_mixture1": [pct[i] for i in order]}
    for prop in ("ucs_pa", "young_pa"):
        means = [rows[i].get(f"{prop}_mean") for i in order]
        stds = [rows[i].get(f"{prop}_std") for i in order]
        out[prop] = {"mean": means, "std": stds, "reversals_beyond_spread": reversals(out["percent_mixture1"], means,
                                                                                       stds)}  # fmt: skip
    return out


def lineation_findings(rows):
    """The UCS minimum's angle and depth, and the strength at 0 and 90 degrees."""
    col = next(k for k in rows[0] if k.startswith("assignment.angle"))
    rows = sorted(rows, key=lambda r: r[col])
    ang = [r[col] for r in rows]
    ucs = [r.get("ucs_pa_mean") for r in rows]
    std = [r.get("ucs_pa_std") for r in rows]
    valid = [(a, u) for a, u in zip(ang, ucs) if u is not None]
    a_min, u_min = min(valid, key=lambda t: t[1])
    by = dict(valid)
    ends = [by[a] for a in (0.0, 90.0) if a in by]
    return {"angle_deg": ang, "ucs_mean": ucs, "ucs_std": std, "min_angle_deg": a_min, "min_ucs_pa": u_min,
            "depth": u_min / max(ends) if ends else None,
            "highest_at_90": bool(by.get(90.0) is not None and by[90.0] >= max(u for _, u in valid))}  # fmt: skip


def run_study(study, out_dir, seeds, quick):
    """Run (or resume) one study through the CLI; returns (wall seconds, summary JSON)."""
    cmd = [str(Path(sys.executable).parent / "rockdem"), "study", study, "-o", str(out_dir), "--seeds", seeds, "--json"]
    if quick:
        cmd.append("--quick")
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True)
    sec = time.perf_counter() - t0
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({res.returncode}): {res.stderr.strip()[-2000:]}")
    return sec, json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/studies.py", description=__doc__.splitlines()[0])
    ap.add_argument("--study", default="heterogeneous,lineation")
    ap.add_argument("--seeds", default="1")
    ap.add_argument("--quick", action="store_true", help="3 cm x 6 cm specimens")
    ap.add_argument("--out", default="bench-studies", help="directory of the study directories")
    a = ap.parse_args(argv)
    root = Path(a.out)
    root.mkdir(parents=True, exist_ok=True)
    for study in [s.strip() for s in a.study.split(",") if s.strip()]:
        load0 = os.getloadavg()[0]
        d = root / f"{study}-{'quick' if a.quick else 'full'}-seeds{a.seeds.replace(',', '_')}"
        sec, summary = run_study(study, d, a.seeds, a.quick)
        rows = read_summary(d / "summary.csv")
        find = mixture_findings(rows) if study == "heterogeneous" else lineation_findings(rows)
        print(json.dumps({"benchmark": "study-" + study, "quick": a.quick, "seeds": a.seeds,
                          "wall_seconds": round(sec, 1), "tasks": summary.get("total"), "failed": summary.get("failed"),
                          "load_1min_before": load0, "load_1min_after": os.getloadavg()[0], "dir": str(d), **find}),
              flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
