"""``rockdem vtk``: ParaView files (.vtp per snapshot, .pvd indexes) from a run file.

    rockdem vtk RUN.h5 [-o DIR] [--ascii] [--json]   # DIR defaults to RUN_vtk/ next to RUN.h5

Data arrays are binary (appended, zlib-compressed) unless ``--ascii`` asks for plain text.

Open DIR/RUN_balls.pvd in ParaView and apply a Glyph filter (Sphere, scale array
``radius``, scale factor 2), or DIR/RUN.pvd for everything (balls, bonds, cracks,
platens as blocks). See docs/report-and-vtk.md. Bad input (a missing file, a file
that is not a rockdem run file) prints ``error: ...`` on stderr and exits with
status 2 before anything is written.
"""

from pathlib import Path
from typing import Optional

import typer

from .common import emit_json, fail


def default_vtk_dir(run_path):
    p = Path(run_path)
    return p.with_name(p.stem + "_vtk")


def register(app):
    @app.command("vtk")
    def vtk(
        run_file: Path = typer.Argument(..., help="Run file (of ucs, tension, brazilian or biaxial)."),
        out: Optional[Path] = typer.Option(None, "-o", "--out", help="Output folder (default: RUN_vtk/)."),
        ascii_: bool = typer.Option(False, "--ascii", help="Plain-text data arrays (default: binary, zlib)."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON object (the paths) only."),
    ):
        """ParaView export: balls (radius, phase, fragment, velocity, stresses), bonds (state, force) and
        cracks of every snapshot as .vtp files, indexed by .pvd files."""
        from ..io.runfile import read_run
        from ..io.vtk import export_record

        try:
            rec = read_run(run_file)
        except ValueError as exc:
            fail(str(exc))
        if not rec.main.snapshots:
            fail(f"run file {str(run_file)!r} has no snapshots to export")
        target = out if out is not None else default_vtk_dir(run_file)
        if target.exists() and not target.is_dir():
            fail(f"output {str(target)!r} exists and is not a directory")
        if not target.exists() and not target.parent.exists():
            fail(f"output folder {str(target.parent)!r} does not exist")
        res = export_record(rec, target, run_file.stem, ascii=ascii_)
        if json_out:
            emit_json({"pvd": str(res["pvd"]), "pvd_kinds": {k: str(v) for k, v in res["pvd_kinds"].items()},
                       "files": len(res["files"]), "snapshots": res["snapshots"], "csv": str(res["csv"])})  # fmt: skip
        else:
            size = sum(p.stat().st_size for p in res["files"]) / 1e6
            typer.echo(f"{len(res['snapshots'])} snapshots, {len(res['files'])} .vtp files "
                       f"({'ASCII' if ascii_ else 'binary, zlib'}, {size:.3g} MB) in {target}")
            typer.echo(f"ParaView: open {res['pvd_kinds'].get('balls', res['pvd'])} (Glyph: Sphere, scale array "
                       f"radius, factor 2), or {res['pvd']} for all parts")  # fmt: skip
