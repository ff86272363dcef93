"""``rockdem study parametric``: a grid of materials on one packing, resumable."""

from pathlib import Path
from typing import Optional

import typer

from .common import check_output_dir, emit_json, fail, new_output_dir, preset_specimen


def register(app):
    study_app = typer.Typer(no_args_is_help=True, help="Studies: parametric grids (and calibration).")
    app.add_typer(study_app, name="study")

    @study_app.command("parametric")
    def parametric(
        out: Path = typer.Option(..., "-o", "--out", help="Study directory (created, or resumed if it exists)."),
        specimen: Optional[Path] = typer.Option(None, "--specimen", help="Saved specimen (HDF5) shared by all runs."),
        preset: Optional[str] = typer.Option(None, "--preset", help="Make the specimen from a preset instead."),
        seed: int = typer.Option(1, "--seed", help="Packing seed with --preset."),
        grid: Optional[Path] = typer.Option(None, "--grid", help="Grid TOML (default: thesis Table 3.1, 108 materials)."),
        tests: str = typer.Option("ucs,tension", "--tests", help="Comma-separated: ucs, tension."),
        executor: str = typer.Option("local", "--executor", help="local (process pool) or dask."),
        workers: Optional[int] = typer.Option(None, "--workers", help="Worker processes (default: cores)."),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address (tcp://host:8786)."),
        quick: bool = typer.Option(False, "--quick", help="Small specimen and a 2x2x2x2 grid (smoke test)."),
        force: bool = typer.Option(False, "--force", help="Run a grid larger than the size limit."),
        json_out: bool = typer.Option(False, "--json", help="Print a JSON summary only."),
    ):
        """Run (or resume) a parametric study; writes run files, results table, figures and a report."""
        from ..studies import grid as G
        from ..studies.executors import make_executor
        from ..studies.warmup import warm_jit_cache
        from ..studies.parametric import Study, parse_tests, print_progress
        from ..studies.report import write_study_outputs

        from ..genesis.config import parse_seed
        from ..genesis.presets import preset_names

        try:
            check_output_dir(out)
            test_list = parse_tests(tests)
            parse_seed(seed)
            if grid is not None:
                the_grid = G.Grid.from_toml(grid, force=force)
            else:
                the_grid = G.Grid(G.QUICK_GRID if quick else G.THESIS_GRID)
            if specimen is not None and preset is not None:
                raise ValueError("give --specimen or --preset, not both")
            if specimen is not None and not specimen.is_file():
                raise ValueError(f"--specimen: {str(specimen)!r} does not exist or is not a file")
            if preset is not None and preset not in preset_names():
                raise ValueError(f"--preset: unknown preset {preset!r}; known: {', '.join(preset_names())}")
            ex = make_executor(executor, workers, scheduler)  # a Dask address that does not answer stops here
        except ValueError as e:
            fail(str(e))
        try:
            with new_output_dir(out):
                spec_path = specimen
                if spec_path is None:
                    spec_path = preset_specimen(out, preset or ("small" if quick else "thesis-parametric"), seed)
                study = Study(out, the_grid, test_list, spec_path)
        except ValueError as e:
            if hasattr(ex, "close"):
                ex.close()
            fail(str(e))
        try:
            warm_jit_cache()
            summary = study.run(ex, progress=None if json_out else print_progress)
        finally:
            if hasattr(ex, "close"):
                ex.close()
        outputs = write_study_outputs(study)
        summary.update({k: str(v) for k, v in outputs.items()})
        if json_out:
            emit_json(summary)
        else:
            typer.echo(f"{summary['done']}/{summary['total']} runs done, {summary['failed']} failed; "
                       f"table {outputs['csv']}, report {outputs['html']}")  # fmt: skip
