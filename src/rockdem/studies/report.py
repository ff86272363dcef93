"""Study outputs: the results table, the figures, the per-run pages and the dashboard (report.html).

    write_study_outputs(study)                    # table, figures, dashboard (links the run pages there are)
    write_study_outputs(study, run_reports=True)  # also each run's report and viewer (runs/ID_report/)

``rockdem study parametric`` writes the first (quick); ``rockdem report DIR`` the second. A
run page is rewritten only when its run file is newer than it.
"""

import os
from pathlib import Path

from ..io.atomic import atomic_write_text
from ..plot.study import study_figures
from .dashboard import dashboard_html
from .table import study_rows, write_table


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

    tasks = [t for t in study.tasks() if Path(t["run_file"]).exists()]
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


def _specimen_facts(study):
    try:
        from ..io.specimen_file import load_specimen

        spec = load_specimen(study.specimen_path)
        return {"n_balls": int(spec.n_balls), "width": float(spec.width), "height": float(spec.height)}
    except (ValueError, OSError, KeyError):
        return None


def write_study_outputs(study, run_reports=False, progress=None):
    """Write results.csv/.parquet, figures/*.png and report.html (and, with ``run_reports``, every run's
    report and viewer); returns their paths and the number of run pages."""
    paths = write_table(study)
    rows = study_rows(study)
    figs = study_figures(rows, study.dir / "figures")
    pages = run_pages(study, write=run_reports, progress=progress)
    page = study.dir / "report.html"
    atomic_write_text(page, dashboard_html(study, rows, figs, pages, _specimen_facts(study)))
    out = {"csv": paths[0], "html": page, "run_pages": sum(1 for p in pages.values() if "report" in p)}
    if len(paths) > 1:
        out["parquet"] = paths[1]
    return out
