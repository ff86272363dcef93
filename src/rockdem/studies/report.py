"""Study outputs: the tables, the figures, the per-run pages and the dashboard (docs/studies.md section 7).

    write_study_outputs(study)                    # tables, figures, dashboard (links the run pages there are)
    write_study_outputs(study, run_reports=True)  # also each run's report and viewer (runs/ID_report/)

A study over a variable (``design.x``: the mixture fraction, the rod angle, any genesis key)
gets the trend figures (UCS, E, strain at peak against it, mean +- std over seeds), the
stress-strain and crack curves of all members on one figure, the specimens by phase and by
fragment after failure, and the crack rosettes side by side; a parametric grid gets the
property-versus-parameter figures; an envelope study (rockdem.studies.envelope) the Mohr
circles with both envelopes, DIR/envelope.json and the q-strain curves. Every number in a figure is a valid one (the test reached
the state that defines it). ``rockdem study ...`` writes the first; ``rockdem report DIR``
the second. A run page is rewritten only when its run file is newer than it.
"""

import json
import os
from pathlib import Path

from ..io.atomic import atomic_write_text
from ..io.runfile import read_run
from ..io.vtk import specimen_phase
from ..plot import columns as C
from ..plot import study as F
from .dashboard import dashboard_html
from .table import grid_column, si_value, study_rows, summary_rows, write_table

# E three ways: the 40-60% tangent (not valid past sigma_cd), the secant to half the peak, before the first crack
TREND_PROPS = ("ucs_pa", "young_pa", "young_secant_pa", "young_elastic_pa", "ucs_strain_at_peak", "tensile_pa")


def x_of(design, value):
    """(numeric x, axis label) of a study variable's value (a list of fractions: percent of the first phase)."""
    name = design.x
    if isinstance(value, str) and value.startswith("["):
        value = json.loads(value)
    if isinstance(value, (list, tuple)):  # phase fractions
        return 100.0 * float(value[0]), "mixture 1 [% of area]" if d_is_mixture(design) else f"{name}[0] [%]"
    col = grid_column(design.grid, name)  # the table's column: ``value`` may be a table value already
    return float(C.shown(col, float(si_value(name, value)))), C.label(col)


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
    xcol = grid_column(d.grid, d.x)
    members = _members(study, rows)
    xlab = None
    points = []
    for mid, first in members.items():
        x, xlab = x_of(d, first.get(xcol))
        vals = {}
        for p in TREND_PROPS:
            vals[p] = [r[p] for r in rows if r["material"] == mid and F.valid(r, p)]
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


def _rel(path, start):
    return Path(os.path.relpath(path, start)).as_posix()


def _page_of(run, out_dir, study_dir):
    """{"report", "viewer", "thumb", "run"} (relative to the study directory) of a run's existing page."""
    page = {"run": _rel(run, study_dir)}
    index = out_dir / "index.html"
    if index.exists():
        page["report"] = _rel(index, study_dir)
        if (out_dir / "viewer.html").exists():
            page["viewer"] = _rel(out_dir / "viewer.html", study_dir)
        for name in ("thumbnail.png", "specimen_cracks.png"):
            if (out_dir / name).exists():
                page["thumb"] = _rel(out_dir / name, study_dir)
                break
    return page


def run_pages(study, write=False, progress=None):
    """{task id: page dict} for the study's run files; with ``write`` the missing or stale pages are (re)written.

    progress: callable(done, total, task id) after each page written. A run file that
    cannot be read gets no page (its row still links the file).
    """
    from ..io.runfile import RunFileError
    from ..plot.report import default_report_dir, write_run_report

    tasks = [t for t in study.lab_tasks() if Path(t["run_file"]).exists()]
    pages = {}
    for i, t in enumerate(tasks):
        run = Path(t["run_file"])
        out_dir = default_report_dir(run)
        index = out_dir / "index.html"
        stale = not index.exists() or index.stat().st_mtime < run.stat().st_mtime
        if write and stale:
            try:
                write_run_report(run, out_dir)
            except (RunFileError, ValueError, OSError):
                pass
            if progress:
                progress(i + 1, len(tasks), t["id"])
        pages[t["id"]] = _page_of(run, out_dir, study.dir)
    return pages


def specimen_facts(study):
    """{"n_specimens", "n_balls", "width", "height"} of the study's (first) specimen, or None before one exists."""
    from ..io.specimen_file import load_specimen

    files = [study.dir / "specimen.h5"] + sorted((study.dir / "specimens").glob("*.h5"))
    files = [f for f in files if f.exists()]
    if not files:
        return None
    try:
        spec = load_specimen(files[0])
    except (ValueError, OSError, KeyError):
        return None
    return {"n_specimens": len(files), "n_balls": int(spec.n_balls), "width": float(spec.width),
            "height": float(spec.height)}  # fmt: skip


def write_study_outputs(study, run_reports=False, progress=None):
    """Write results.csv, summary.csv (and .parquet), figures/*.png and report.html (and, with
    ``run_reports``, every run's report and viewer); returns their paths and the number of run pages."""
    paths = write_table(study)
    rows = study_rows(study)
    fig_dir = study.dir / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    if study.design.kind == "envelope":
        from .envelope import envelope_outputs

        figs = envelope_outputs(study, rows, fig_dir)
    else:
        figs = trend_outputs(study, rows, fig_dir) if study.design.x else F.study_figures(rows, fig_dir)
    grid_cols = [grid_column(study.design.grid, k) for k in (*study.design.grid.axes, *study.design.grid.fixed)]
    pages = run_pages(study, write=run_reports, progress=progress)
    page = study.dir / "report.html"
    html = dashboard_html(study, rows, summary_rows(rows, grid_cols), figs, pages, specimen_facts(study))
    atomic_write_text(page, html)
    out = {"csv": study.dir / "results.csv", "summary_csv": study.dir / "summary.csv", "html": page,
           "run_pages": sum(1 for p in pages.values() if "report" in p)}  # fmt: skip
    if any(str(p).endswith("results.parquet") for p in paths):
        out["parquet"] = study.dir / "results.parquet"
    return out
