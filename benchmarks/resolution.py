"""Resolution study: what carries over between ball sizes, gaps and specimens (docs/genesis.md, "Resolution
and the installation gap").

    python benchmarks/resolution.py                     # the reduced study (W / R_mean 30-80; ~35 min on 2 cores)
    python benchmarks/resolution.py --jobs 2            # two runs at once
    python benchmarks/resolution.py --full              # W / R_mean 30-150, 7 gap ratios at W / R_mean 80
    python benchmarks/resolution.py --only gap,cause --seeds 1,2 --out /tmp/res
    python benchmarks/resolution.py --figures docs/images   # also write the figures there (resolution-*.png)

Every point is a genesis specimen (the ``small`` preset's procedure, H = 2 W, radii uniform in
R_mean (1 +- d)) with the mortar material of the thesis calibration (``MORTAR``), tested in
unconfined compression and direct tension at the lab tests' default speed (5 mm/s per platen or
grip, so the strain applied per wave crossing, 2 v / c, is the same at every size), three packing
seeds each (a tension run neither split nor bridged by 0.3% strain, about 8 x its peak strain, is
stopped there and counts as invalid: a cost cap; docs/labtests.md, stop rules). Reported per point, mean +- standard deviation over the seeds whose
value is valid (the runs' ``valid`` flags, docs/labtests.md): bonds per ball, E / fj_emod (ISRM
tangent), E_el / fj_emod (before the first crack), nu (side balls) and nu_circle (measurement circle), sigma_t / fj_ten,
UCS / fj_coh. The groups:

- ``gap``: the gap ratio g_i / R_mean at a fixed resolution;
- ``resolution``: W / R_mean at a fixed gap ratio (0.57: the thesis-parametric specimen's);
- ``cause``: what differs between the thesis-parametric and thesis-calibration specimens at an equal
  gap ratio, one factor at a time on the resolution of the ``gap`` group, the same packings where the
  factor is not the packing (so the differences are paired, seed by seed): the parametric study's
  material (fj_emod 20 GPa, fj_ten 4 MPa, fj_coh 15 MPa, density 2400), the mortar with only its
  fj_coh / fj_ten raised to the parametric one's (3.75), the mortar with only fj_emod and density of
  the parametric material, and the calibration specimen's radius range (0.7-0.9 mm: d = 1/8 instead of
  1/7); and the parametric material again at W / R_mean 60 (``--full``: 150), paired with the mortar there;
- ``thesis`` (``--full`` only): the two thesis specimens' resolutions and radius ranges (W / R_mean
  142.9 with d = 1/7, 125 with d = 1/8) with the mortar at the same gap ratio.

The model has no length scale of its own (2D, unit thickness; tests/test_resolution.py checks that a
specimen with every length doubled gives the same numbers), so R_mean is fixed at 0.35 mm and the
resolution is set by W. Results go to OUT/runs/*.json (a killed study resumes where it stopped),
OUT/results.csv (one row per run), OUT/summary.json, OUT/table.txt (a Markdown table) and the figures
OUT/{gap,resolution,cause}.png.
Numba runs on one thread (``--threads``): the machine is shared and small systems gain nothing.
"""

import argparse
import csv
import json
import math
import os
import sys
import textwrap
import time
from pathlib import Path

R_MEAN = 0.35e-3  # [m]; any value gives the same ratios (no length scale in the model)
D_PARAMETRIC = 0.05 / 0.35  # radii 0.30-0.40 mm: R_mean (1 +- 1/7)
D_CALIBRATION = 0.10 / 0.80  # radii 0.70-0.90 mm: R_mean (1 +- 1/8)
# The mortar of the thesis calibration (the thesis-calibration specimen's material), and the parametric study's
# material of the same comparison (fj_kratio as the mortar's, so only the named factors differ).
MORTAR = {"fj_emod": 8.1e9, "fj_kratio": 2.5, "fj_ten": 4.52e6, "fj_coh": 14.6e6, "fj_fa": 30.0, "density": 2245.0}
MATERIALS = {
    "mortar": MORTAR,
    "parametric": {**MORTAR, "fj_emod": 20e9, "fj_ten": 4e6, "fj_coh": 15e6, "density": 2400.0},
    "mortar-coh3.75": {**MORTAR, "fj_coh": 3.75 * MORTAR["fj_ten"]},
    "mortar-stiff": {**MORTAR, "fj_emod": 20e9, "density": 2400.0},
}
PACK_EMOD = 20e9  # every specimen is packed with the presets' placeholder modulus: the same packing for any material
SPEED = 5e-3  # [m/s] each platen or grip (the lab tests' default)

TENSION_MAX_STRAIN = 3e-3  # about 8x the tensile peak strain: a tension run not split by then is invalid (cost cap)

REDUCED = {"gap_wr": 40, "gap_ratios": [0.1, 0.25, 0.57, 0.8], "res_gap": 0.57, "resolutions": [30, 40, 60, 80],
           "cause_wr": 40, "cause_check_wr": 60, "thesis": False}  # fmt: skip
FULL = {"gap_wr": 80, "gap_ratios": [0.1, 0.2, 0.25, 0.3, 0.4, 0.57, 0.7, 0.8], "res_gap": 0.57,
        "resolutions": [30, 40, 60, 80, 110, 150], "cause_wr": 80, "cause_check_wr": 150, "thesis": True}  # fmt: skip
METRICS = [  # (name, label, summary key, test, normalising material key or None, validity key)
    ("bonds_per_ball", "bonds/ball", None, None, None, None),
    ("e_ratio", "E/fj_emod", "young_pa", "ucs", "fj_emod", "young_pa"),
    ("e_el_ratio", "E_el/fj_emod", "young_elastic_pa", "ucs", "fj_emod", "young_elastic_pa"),
    ("nu", "nu", "poisson", "ucs", None, "poisson"),
    ("nu_circle", "nu_circle", "poisson_circle", "ucs", None, "poisson_circle"),
    ("t_ratio", "sigma_t/fj_ten", "tensile_pa", "tension", "fj_ten", "tensile_pa"),
    ("ucs_ratio", "UCS/fj_coh", "ucs_pa", "ucs", "fj_coh", "ucs_pa"),
]


def point(group, x, wr, gap, material="mortar", d=D_PARAMETRIC, label=None):
    return {"group": group, "x": x, "wr": wr, "gap": gap, "material": material, "d": d, "label": label or f"{x:g}"}


def design(cfg, only):
    pts = []
    if "gap" in only:
        pts += [point("gap", g, cfg["gap_wr"], g) for g in cfg["gap_ratios"]]
    if "resolution" in only:
        pts += [point("resolution", w, w, cfg["res_gap"]) for w in cfg["resolutions"]]
    if "cause" in only:
        w, g = cfg["cause_wr"], cfg["res_gap"]
        pts += [point("cause", 0, w, g, label="mortar (base)"),
                point("cause", 1, w, g, "parametric", label="parametric material"),
                point("cause", 2, w, g, "mortar-coh3.75", label="mortar, fj_coh/fj_ten 3.75"),
                point("cause", 3, w, g, "mortar-stiff", label="mortar, fj_emod 20 GPa"),
                point("cause", 4, w, g, d=D_CALIBRATION, label="mortar, radii 0.7-0.9 (d 1/8)")]  # fmt: skip
        w2 = cfg.get("cause_check_wr")
        if w2:  # the material factor again at a higher resolution, paired with the mortar there
            pts += [point("cause", 5, w2, g, label=f"mortar (base), W/R {w2:g}"),
                    point("cause", 6, w2, g, "parametric", label=f"parametric material, W/R {w2:g}")]  # fmt: skip
    if "thesis" in only and cfg["thesis"]:  # the two thesis specimens' resolutions and radius ranges, mortar, 0.57 R
        pts += [point("thesis", 0, 0.05 / 0.35e-3, cfg["res_gap"], label="thesis-parametric 5 x 10 cm"),
                point("thesis", 1, 0.10 / 0.80e-3, cfg["res_gap"], d=D_CALIBRATION,
                      label="thesis-calibration 10 x 20 cm")]  # fmt: skip
    return pts


def config_id(p, seed):
    return f"wr{p['wr']:g}-g{p['gap']:g}-d{p['d']:.4f}-{p['material']}-s{seed}"


def overrides(p):
    """Genesis overrides of a point (on the ``small`` preset: its material and procedure)."""
    w = p["wr"] * R_MEAN
    m = MATERIALS[p["material"]]
    return {"rmin": R_MEAN * (1 - p["d"]), "rmax": R_MEAN * (1 + p["d"]), "width": w, "height": 2 * w,
            "gap": f"{p['gap']:g}R", "pack_emod": PACK_EMOD, **m}  # fmt: skip


def run_point(p, seed, runs):
    """Specimen, compression and tension of one point and seed (cached in ``runs``): a dict row."""
    path = runs / f"{config_id(p, seed)}.json"
    if path.exists():
        return json.loads(path.read_text())
    from rockdem.genesis import make_specimen
    from rockdem.labtests import compression_test, tension_test

    t0 = time.perf_counter()
    spec = make_specimen("small", seed=seed, overrides=overrides(p))
    st = spec.meta["stats"]
    row = {"id": config_id(p, seed), "seed": seed, **{k: p[k] for k in ("wr", "gap", "material", "d")},
           "balls": spec.n_balls, "bonds_per_ball": st["bonds_per_ball"], "coordination": st["coordination"],
           "porosity": st["porosity"], "gap_ratio": st["gap_ratio"],
           "genesis_s": round(time.perf_counter() - t0, 2)}  # fmt: skip
    for test, fn, extra in (("ucs", compression_test, {}), ("tension", tension_test,
                                                              {"max_strain": TENSION_MAX_STRAIN})):  # fmt: skip
        t1 = time.perf_counter()
        s = fn(spec, speed=SPEED, **extra).summary()
        row[test] = {k: v for k, v in s.items() if not isinstance(v, (list, dict)) or k in ("valid",
                                                                                             "not_valid_because")}
        row[test]["wall_s"] = round(time.perf_counter() - t1, 2)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(row, sort_keys=True))
    tmp.replace(path)  # a killed study never leaves a half-written result
    return row


def value(row, metric):
    """(value, valid) of one metric of a run row."""
    name, _, key, test, norm, vkey = metric
    if test is None:
        return row[name], True
    s = row[test]
    v = s.get(key)
    if v is None or not math.isfinite(v):
        return math.nan, False
    if norm:
        v = v / MATERIALS[row["material"]][norm]
    return v, bool(s.get("valid", {}).get(vkey, False))


def stats(vals):
    """(mean, std (n - 1), n) of the finite values; std NaN for one value."""
    v = [x for x in vals if math.isfinite(x)]
    n = len(v)
    if n == 0:
        return math.nan, math.nan, 0
    m = sum(v) / n
    s = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1)) if n > 1 else math.nan
    return m, s, n


def summarise(pts, rows_by):
    out = []
    for p in pts:
        rows = rows_by[id(p)]
        entry = {k: p[k] for k in ("group", "x", "label", "wr", "gap", "material", "d")}
        entry["balls"] = stats([r["balls"] for r in rows])[0]
        entry["seeds"] = [r["seed"] for r in rows]
        for metric in METRICS:
            vals = [value(r, metric) for r in rows]
            m, s, n = stats([v for v, ok in vals if ok])
            entry[metric[0]] = {"mean": m, "std": s, "n": n, "per_seed": [v if ok else None for v, ok in vals]}
        mat = MATERIALS[p["material"]]
        entry["strain_per_crossing"] = 2 * SPEED / math.sqrt(mat["fj_emod"] / mat["density"])  # 2 v / c
        entry["step_strain_rate"] = stats([r["ucs"].get("max_step_strain_rate", math.nan) for r in rows])[0]
        entry["ucs_seconds"] = stats([r["ucs"]["wall_s"] for r in rows])[0]
        out.append(entry)
    return out


def _fmt(e, name, digits=3):
    d = e[name]
    if d["n"] == 0:
        return "invalid"
    s = f"{d['mean']:.{digits}f}"
    if d["n"] > 1:
        s += f" +- {d['std']:.{digits}f}"
    return s + ("" if d["n"] == len(e["seeds"]) else f" ({d['n']}/{len(e['seeds'])})")


def table(summary):
    head = "| group | point | W/R_mean | g_i/R_mean | balls | " + " | ".join(m[1] for m in METRICS) + " |"
    lines = [head, "|" + "---|" * (5 + len(METRICS))]
    for e in summary:
        cells = [e["group"], e["label"], f"{e['wr']:g}", f"{e['gap']:g}", f"{e['balls']:.0f}"]
        cells += [_fmt(e, m[0], 2 if m[0] == "bonds_per_ball" else 3) for m in METRICS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _beyond(a, b):
    """(difference of means, combined spread, beyond): a difference counts when it exceeds both spreads together."""
    if a["n"] == 0 or b["n"] == 0:
        return math.nan, math.nan, False
    spread = (a["std"] if math.isfinite(a["std"]) else 0.0) + (b["std"] if math.isfinite(b["std"]) else 0.0)
    diff = b["mean"] - a["mean"]
    return diff, spread, abs(diff) > spread


def paired(base, other, name):
    """Seed-by-seed differences other - base (same packings): mean, std, n."""
    d = [o - b for b, o in zip(base[name]["per_seed"], other[name]["per_seed"]) if b is not None and o is not None]
    return stats(d)


def findings(summary):
    """Which ratios change along each group beyond the replicate spread, and the cause group's paired effects."""
    out = {}
    for group in ("gap", "resolution", "thesis"):
        es = sorted((e for e in summary if e["group"] == group), key=lambda e: e["x"])
        if len(es) < 2:
            continue
        lo, hi = es[0], es[-1]
        out[group] = {"from": lo["x"], "to": hi["x"]}
        for m in METRICS:
            diff, spread, beyond = _beyond(lo[m[0]], hi[m[0]])
            rel = diff / lo[m[0]]["mean"] if lo[m[0]]["n"] and lo[m[0]]["mean"] else math.nan
            out[group][m[0]] = {"change": diff, "relative": rel, "spread": spread, "beyond_spread": beyond}
    es = [e for e in summary if e["group"] == "cause"]
    if es:
        bases = {e["wr"]: e for e in es if e["material"] == "mortar" and e["d"] == D_PARAMETRIC}
        out["cause"] = {}
        for e in es:
            base = bases.get(e["wr"], es[0])
            if e is base:
                continue
            row = {}
            for m in METRICS:
                if e["d"] == base["d"] and e["wr"] == base["wr"]:  # same packings: paired differences
                    mm, ss, n = paired(base, e, m[0])
                    row[m[0]] = {"paired_change": mm, "std": ss, "n": n,
                                 "relative": mm / base[m[0]]["mean"] if base[m[0]]["n"] else math.nan,
                                 "beyond_spread": bool(n > 1 and abs(mm) > 2 * ss / math.sqrt(n))}  # fmt: skip
                else:
                    diff, spread, beyond = _beyond(base[m[0]], e[m[0]])
                    row[m[0]] = {"change": diff, "spread": spread, "beyond_spread": beyond,
                                 "relative": diff / base[m[0]]["mean"] if base[m[0]]["n"] else math.nan}  # fmt: skip
            out["cause"][e["label"]] = row
    return out


def figures(summary, folder, prefix=""):
    """PREFIXgap.png, PREFIXresolution.png, PREFIXcause.png: each ratio against the group's variable (mean +- std
    over seeds)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    written = []
    for group, xlabel in (("gap", "installation gap g_i / R_mean"), ("resolution", "resolution W / R_mean")):
        es = sorted((e for e in summary if e["group"] == group), key=lambda e: e["x"])
        if not es:
            continue
        fig = Figure(figsize=(10, 5.2))
        axes = fig.subplots(2, 3).ravel()
        panels = [("bonds_per_ball", "bonds per ball"), ("e_ratio", "E / fj_emod"), ("nu", "nu"),
                  ("t_ratio", "sigma_t / fj_ten"), ("ucs_ratio", "UCS / fj_coh"), ("nu_circle", "nu (circle)")]
        for ax, (name, ylabel) in zip(axes, panels):
            xs = [e["x"] for e in es if e[name]["n"]]
            ms = [e[name]["mean"] for e in es if e[name]["n"]]
            ss = [e[name]["std"] if math.isfinite(e[name]["std"]) else 0.0 for e in es if e[name]["n"]]
            ax.errorbar(xs, ms, yerr=ss, marker="o", capsize=3)
            if name == "e_ratio":
                xe = [e["x"] for e in es if e["e_el_ratio"]["n"]]
                ax.errorbar(xe, [e["e_el_ratio"]["mean"] for e in es if e["e_el_ratio"]["n"]],
                            yerr=[e["e_el_ratio"]["std"] if math.isfinite(e["e_el_ratio"]["std"]) else 0.0
                                  for e in es if e["e_el_ratio"]["n"]],
                            marker="s", capsize=3, label="before 1st crack")  # fmt: skip
                ax.legend(fontsize=7)
            ax.set_ylabel(ylabel)
            ax.set_xlabel(xlabel, fontsize=8)
            ax.grid(alpha=0.3)
        fixed = (f"W / R_mean = {es[0]['wr']:g}" if group == "gap" else f"g_i / R_mean = {es[0]['gap']:g}")
        fig.suptitle(f"{group}: {fixed}, mortar material, mean +- std over seeds {es[0]['seeds']}", fontsize=10)
        fig.tight_layout()
        path = Path(folder) / f"{prefix}{group}.png"
        fig.savefig(path, dpi=70)
        written.append(str(path))
    es = [e for e in summary if e["group"] == "cause"]
    if es:
        fig = Figure(figsize=(10, 4.0))
        axes = fig.subplots(1, 4)
        for ax, (name, ylabel) in zip(axes, [("e_ratio", "E / fj_emod"), ("nu", "nu"), ("t_ratio", "sigma_t / fj_ten"),
                                             ("ucs_ratio", "UCS / fj_coh")]):  # fmt: skip
            ys = [e[name]["mean"] if e[name]["n"] else math.nan for e in es]
            ss = [e[name]["std"] if e[name]["n"] > 1 else 0.0 for e in es]
            ax.bar(range(len(es)), ys, yerr=ss, capsize=3, color=["0.5"] + ["C0"] * (len(es) - 1))
            ax.set_xticks(range(len(es)))
            ax.set_xticklabels([str(i) for i in range(len(es))])
            ax.set_ylabel(ylabel)
            ax.set_ylim(bottom=min(0.0, min((y for y in ys if math.isfinite(y)), default=0.0)))
            ax.grid(alpha=0.3, axis="y")
        names = "; ".join(f"{i}: {e['label']}" for i, e in enumerate(es))
        fig.suptitle(textwrap.fill(f"cause (W / R_mean {es[0]['wr']:g} unless named, g_i / R_mean {es[0]['gap']:g}): "
                                   f"{names}", 140), fontsize=8)  # fmt: skip
        fig.tight_layout()
        path = Path(folder) / f"{prefix}cause.png"
        fig.savefig(path, dpi=70)
        written.append(str(path))
    return written


def write_csv(rows, path):
    cols = ["id", "seed", "wr", "gap", "material", "d", "balls", "bonds_per_ball", "coordination", "porosity",
            "gap_ratio", "genesis_s"]  # fmt: skip
    keys = {"ucs": ["ucs_pa", "young_pa", "young_elastic_pa", "young_secant_pa", "poisson", "poisson_circle",
                    "strain_at_peak", "steps", "max_step_strain_rate", "stop_reason", "wall_s"],
            "tension": ["tensile_pa", "strain_at_peak", "steps", "stop_reason", "wall_s"]}  # fmt: skip
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols + [f"{t}_{k}" for t, ks in keys.items() for k in ks] +
                   [f"{t}_valid_{k}" for t, ks in keys.items() for k in ks[:1]])  # fmt: skip
        for r in rows:
            w.writerow([r[c] for c in cols] + [r[t].get(k) for t, ks in keys.items() for k in ks] +
                       [r[t].get("valid", {}).get(ks[0]) for t, ks in keys.items()])  # fmt: skip


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--full", action="store_true", help="the full study (W / R_mean up to 150; hours on 2 cores)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at once, one process each (default 1)")
    ap.add_argument("--only", default="gap,resolution,cause,thesis",
                    help="groups to run: gap, resolution, cause, thesis (the last with --full only)")
    ap.add_argument("--seeds", default="1,2,3", help="packing seeds (default 1,2,3)")
    ap.add_argument("--out", default="resolution-study", help="output folder (resumed if it exists)")
    ap.add_argument("--figures", default=None, help="also write the figures into this folder (e.g. docs/images)")
    ap.add_argument("--threads", type=int, default=1, help="Numba threads (default 1)")
    args = ap.parse_args(argv)
    os.environ["NUMBA_NUM_THREADS"] = str(args.threads)  # before numba is imported (run_point imports it)
    only = {s.strip() for s in args.only.split(",") if s.strip()}
    bad = only - {"gap", "resolution", "cause", "thesis"}
    if bad:
        ap.error(f"--only: unknown group(s) {sorted(bad)}")
    seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    if args.jobs < 1:
        ap.error("--jobs must be >= 1")
    cfg = FULL if args.full else REDUCED
    out = Path(args.out)
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from timing import machine_load

    pts = design(cfg, only)
    start = machine_load(children=True)
    t0 = time.perf_counter()
    tasks = {}  # config id -> (point, seed): points shared between groups run once
    for p in pts:
        for seed in seeds:
            tasks.setdefault(config_id(p, seed), (p, seed))
    order = sorted(tasks, key=lambda k: -tasks[k][0]["wr"])  # the largest first: the jobs end together
    done = {}

    def report(key, r):
        done[key] = r
        print(f"[{len(done)}/{len(tasks)}] {key}: {r['balls']} balls, UCS {r['ucs'].get('ucs_pa', 0) / 1e6:.3g} MPa "
              f"({r['ucs']['wall_s']:.0f} s), sigma_t {r['tension'].get('tensile_pa', 0) / 1e6:.3g} MPa "
              f"({time.perf_counter() - t0:.0f} s so far)", file=sys.stderr, flush=True)  # fmt: skip

    if args.jobs == 1:
        for key in order:
            report(key, run_point(*tasks[key], runs))
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(args.jobs, mp_context=mp.get_context("spawn")) as pool:
            futs = {pool.submit(run_point, *tasks[key], runs): key for key in order}
            for f in as_completed(futs):
                report(futs[f], f.result())
    rows_by = {id(p): [done[config_id(p, seed)] for seed in seeds] for p in pts}
    summary = summarise(pts, rows_by)
    result = {"config": cfg, "seeds": seeds, "speed": SPEED, "r_mean": R_MEAN, "pack_emod": PACK_EMOD,
              "materials": MATERIALS, "wall_s": round(time.perf_counter() - t0, 1),
              "load": machine_load(start, threads=args.threads, children=True), "summary": summary,
              "findings": findings(summary)}  # fmt: skip
    write_csv([done[k] for k in tasks], out / "results.csv")
    (out / "summary.json").write_text(json.dumps(result, indent=1, default=float))
    text = table(summary)
    (out / "table.txt").write_text(text + "\n")
    figs = figures(summary, out)
    if args.figures:
        Path(args.figures).mkdir(parents=True, exist_ok=True)
        figs += figures(summary, args.figures, prefix="resolution-")
    print(text)
    print(json.dumps({"wall_s": result["wall_s"], "load": result["load"], "figures": figs,
                      "findings": result["findings"]}, default=float))  # fmt: skip


if __name__ == "__main__":
    main()
