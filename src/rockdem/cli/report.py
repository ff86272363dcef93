"""``rockdem report``: an HTML page with the figures and tables of a run file, or of a study.

    rockdem report RUN.h5 [-o DIR] [--json]     # DIR defaults to RUN_report/ next to RUN.h5
                                                 # (index.html, PNGs, viewer.html: the run viewer)
    rockdem report STUDY_DIR [--no-runs] [--json]  # a study directory (has study.json): its dashboard
                                                   # report.html and every run's report and viewer

Bad input (a missing file, a file that is not a rockdem run file, a folder that is
not a study) prints ``error: ...`` on stderr and exits with status 2 before anything
is written. See docs/report-and-vtk.md.
"""

from pathlib import Path
from typing import Optional

import typer

from .common import emit_json, fail


def _study_report(path, out, json_out, runs):
    from ..studies.report import write_study_outputs
    from ..studies.study import load_study

    if out is not None:
        fail("-o is not used for a study directory: the study's report is written into the study directory")
    try:
        study = load_study(path)
    except (ValueError, KeyError, OSError) as exc:
        fail(f"{str(path)!r} is not a readable study directory ({exc})")

    def progress(done, total, task):
        if not json_out:
            typer.echo(f"  run page {done}/{total}: {task}", err=True)

    outputs = write_study_outputs(study, run_reports=runs, progress=progress)
    outputs = {k: v if isinstance(v, int) else str(v) for k, v in outputs.items()}
    if json_out:
        emit_json({"kind": "study", **outputs})
    else:
        typer.echo(f"report {outputs['html']} ({outputs.get('run_pages', 0)} run pages linked)")
        typer.echo(f"table  {outputs['csv']}")


def _check_out_dir(out):
    if out.exists() and not out.is_dir():
        fail(f"output {str(out)!r} exists and is not a directory")
    if not out.exists() and not out.parent.exists():
        fail(f"output folder {str(out.parent)!r} does not exist")


def register(app):
    @app.command("report")
    def report(
        path: Path = typer.Argument(..., help="Run file (from a lab-test command) or a study directory."),
        out: Optional[Path] = typer.Option(None, "-o", "--out",
                                           help="Report folder (default: RUN_report/ next to the run file)."),
        runs: bool = typer.Option(True, "--runs/--no-runs",
                                  help="Study: also write each run's report and viewer (only those out of date)."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON object (the paths) only."),
    ):
        """HTML report with figures (stress-strain + cracks + stages, cracks, fragments, principal stresses,
        rosette) and tables (macro properties, parameters) of a run file; or a study's report."""
        from ..plot.report import default_report_dir, read_report_data, write_report

        if path.is_dir():
            if (path / "study.json").exists():
                _study_report(path, out, json_out, runs)
                return
            fail(f"{str(path)!r} is a directory but not a study directory (no study.json)")
        try:
            data = read_report_data(path)
        except ValueError as exc:
            fail(str(exc))
        target = out if out is not None else default_report_dir(path)
        _check_out_dir(target)
        res = write_report(data, target)
        if json_out:
            emit_json({"kind": "run", "html": str(res["html"]), "dir": str(res["dir"]),
                       "viewer": str(res["viewer"]) if res["viewer"] else None,
                       "figures": {k: str(v) for k, v in res["figures"].items()}})  # fmt: skip
        else:
            typer.echo(f"report {res['html']}")
            if res["viewer"]:
                typer.echo(f"viewer {res['viewer']}")
            typer.echo(f"figures: {', '.join(Path(p).name for p in res['figures'].values())}")
