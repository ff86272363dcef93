"""Study outputs: the tables, the figures and an HTML page (docs/studies.md section 7).

A study over a variable (``design.x``: the mixture fraction, the rod angle, any genesis key)
gets the trend figures (UCS, E, strain at peak against it, mean +- std over seeds), the
stress-strain and crack curves of all members on one figure, the specimens by phase and by
fragment after failure, and the crack rosettes side by side; a parametric grid gets the
property-versus-parameter figures. Every number in a figure is a valid one (the test reached
the state that defines it).
"""

import html
import json
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_text
from ..io.runfile import read_run
from ..io.vtk import specimen_phase
from ..plot import study as F
from .table import column, si_value, study_rows, summary_rows, write_table

TREND_PROPS = ("ucs_pa", "young_pa", "young_elastic_pa", "ucs_strain_at_peak", "tensile_pa")


def x_of(design, value):
    """(numeric x, axis label) of a study variable's value (a list of fractions: percent of the first phase)."""
    name = design.x
    if isinstance(value, str) and value.startswith("["):
        value = json.loads(value)
    if isinstance(value, (list, tuple)):  # phase fractions
        return 100.0 * float(value[0]), "mixture 1 [% of area]" if d_is_mixture(design) else f"{name}[0] [%]"
    col = column(name)
    lab, scale = F.label(col)
    if lab == col and col != name:  # no label: the column name says the unit
        lab = f"{name} [{col[len(name) + 1:]}]"
    return float(si_value(name, value)) * scale, lab


def d_is_mixture(design):
    return design.kind == "heterogeneous"


def _members(study, rows):
    """{material: (x, its first seed's row)} in grid order."""
    out = {}
    for r in rows:
        if r["material"] not in out:
            out[r["material"]] = r
    return out


def _run(study, row, test="ucs", labels=("start", "end")):
    rf = row.get(f"{test}_run_file")
    if not rf or row.get(f"{test}_status") != "ok":
        return None
    try:
        return read_run(study.dir / rf, snapshots=labels)
    except ValueError:
        return None


def trend_outputs(study, rows, fig_dir):
    """The figures of a study over one variable; returns [(path, caption)]."""
    d = study.design
    xcol = column(d.x)
    members = _members(study, rows)
    xlab = None
    points = []
    for mid, first in members.items():
        x, xlab = x_of(d, first.get(xcol))
        vals = {}
        for p in TREND_PROPS:
            vals[p] = [r[p] for r in rows if r["material"] == mid and F._valid(r, p)]
        points.append((x, vals))
    out = []
    p = F.trend_figure(points, TREND_PROPS, xlab, fig_dir / "trend.png", title=f"{d.kind} study")
    if p:
        out.append((p, f"Properties against {xlab}: mean and standard deviation over the packing seeds (error bars), "
                       "each seed a grey dot; only valid values (the test reached the post-peak drop)."))
    curves, phases, frags, roses = [], [], [], []
    for mid, first in members.items():
        x, _ = x_of(d, first.get(xcol))
        lab = f"{x:g}"
        rec = _run(study, first)
        if rec is None:
            continue
        s = rec.main.series
        curves.append((lab, s["strain_axial"], s["stress_axial"], s["cracks_total"]))
        r = rec.specimen["radius"]
        by = {sn["attrs"]["label"]: sn for sn in rec.main.snapshots}
        ph = specimen_phase(rec)
        if "start" in by and ph is not None:
            phases.append((lab, by["start"]["positions"], r, ph, None))
        if "end" in by:
            frags.append((lab, by["end"]["positions"], r, by["end"]["fragment_id"], rec.main.cracks))
        roses.append((lab, rec.main.cracks.get("angle_deg", []), rec.main.cracks.get("mode", [])))
    seed = next(iter(members.values()), {}).get("seed")
    for fn, name, cap in (
        (lambda: F.curves_figure(curves, fig_dir / "curves.png"), "curves",
         f"Stress-strain (left) and crack-count (right) curves of every member (seed {seed}); labels: {xlab}."),
        (lambda: F.specimens_figure(phases, fig_dir / "phases.png", "phase"), "phases",
         f"The specimens by phase (grey the first phase, red the second), seed {seed}; labels: {xlab}."),
        (lambda: F.specimens_figure(frags, fig_dir / "fragments.png", "fragment"), "fragments",
         f"After failure: fragments in colour, cracks in black (seed {seed}); labels: {xlab}."),
        (lambda: F.rosettes_figure(roses, fig_dir / "rosettes.png"), "rosettes",
         f"Crack orientations (tension red, shear black) of each member (seed {seed}); labels: {xlab}."),
    ):
        if (curves if name == "curves" else phases if name == "phases" else frags if name == "fragments" else roses):
            p = fn()
            if p:
                out.append((p, cap))
    return out


def write_study_outputs(study):
    """Write results.csv, summary.csv (and .parquet), figures/*.png and report.html; returns their paths."""
    paths = write_table(study)
    rows = study_rows(study)
    fig_dir = study.dir / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    if study.design.x:
        figs = trend_outputs(study, rows, fig_dir)
    else:
        figs = [(p, f"{p.stem.replace('_vs_', ' against ')} (mean over the other parameters, their range shaded)")
                for p in F.study_figures(rows, fig_dir)]
    grid_cols = [column(k) for k in (*study.design.grid.axes, *study.design.grid.fixed)]
    page = study.dir / "report.html"
    atomic_write_text(page, study_html(study, rows, summary_rows(rows, grid_cols), figs))
    out = {"csv": study.dir / "results.csv", "summary_csv": study.dir / "summary.csv", "html": page}
    if any(str(p).endswith("results.parquet") for p in paths):
        out["parquet"] = study.dir / "results.parquet"
    return out


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    return html.escape("" if v is None else str(v))


def _table(rows, cols):
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "\n".join("<tr>" + "".join(f"<td>{_fmt(r.get(c))}</td>" for c in cols) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>\n{body}</table>"


def study_html(study, rows, summary, figs):
    d = study.design
    grid_cols = [column(k) for k in d.grid.axes]
    props = [c for c in ("ucs_pa", "tensile_pa", "ucs_over_tensile", "young_pa", "poisson", "young_elastic_pa",
                         "poisson_elastic", "sigma_ci_pa", "sigma_cd_pa") if any(c in r for r in rows)]  # fmt: skip
    cols = ["material", "seed", *grid_cols, *props, *[f"{t}_stop_reason" for t in d.tests], "status"]
    cols = [c for c in cols if any(c in r for r in rows)]
    scols = ["material", *grid_cols, "seeds", *[f"{p}_{s}" for p in props for s in ("mean", "std", "n")]]
    scols = [c for c in scols if any(c in r for r in summary)]
    imgs = "\n".join(f'<figure><img src="figures/{Path(p).name}" style="max-width:100%"><figcaption>'
                     f"{html.escape(cap)}</figcaption></figure>" for p, cap in figs)  # fmt: skip
    fixed = ", ".join(f"{k} = {v}" for k, v in d.grid.fixed.items()) or "none"
    seeds = ", ".join(str(s) for s in d.seeds)
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>rockdem {d.kind} study</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse;font-size:12px}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}}figure{{margin:8px 0}}</style>
</head><body><h1>{html.escape(d.kind.capitalize())} study</h1>
<p>{len(summary)} materials x {len(d.seeds)} packing seed(s) ({html.escape(seeds)}), tests: {", ".join(d.tests)};
fixed: {html.escape(fixed)}. Units: SI (Pa; strains as fractions); the column names say the unit.
Tables: <a href="results.csv">results.csv</a> (one row per material and seed),
<a href="summary.csv">summary.csv</a> (mean, standard deviation and count over the seeds of the valid values).</p>
<h2>Figures</h2>{imgs}
<h2>Mean and spread over the packing seeds</h2>{_table(summary, scols)}
<h2>Every run</h2>{_table(rows, cols)}</body></html>
"""
