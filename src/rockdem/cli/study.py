"""``rockdem study ...``: studies from one command each, resumable (docs/studies.md).

    rockdem study parametric [--preset P | --specimen F] [--grid G.toml] [--seeds 1,2,3] -o DIR
    rockdem study heterogeneous [--fractions 100,94.44,...] [--seeds 1,2,3] [--quick] -o DIR
    rockdem study lineation [--angles 0,10,...,90] [--seeds 1,2,3] [--quick] -o DIR
    rockdem study run GRID.toml -o DIR        # any grid: genesis keys, fj_*, test parameters, seeds
    rockdem study envelope (--specimen F | --preset P [--seeds 1,2,3]) --confining 0,2,5,10,20MPa
                           [--material M.toml] [-s name=value] -o DIR [--json]   # biaxial tests, MC + HB fits

Every study validates everything first (each specimen configuration included), then makes
the specimens and runs the tests on the chosen executor; a second run of the same command
finishes what is missing.
"""

from pathlib import Path
from typing import Optional

import typer

from .common import check_output_dir, emit_json, fail, new_output_dir


def _floats(text, what):
    try:
        return [float(v) for v in text.replace(";", ",").split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"{what}: {text!r} is not a comma-separated list of numbers") from None


def _merge_grid(design, grid_file, force):
    """A grid file's [grid] and [fixed] added to a preset design (its entries win)."""
    from ..studies.grid import Grid

    if grid_file is None:
        return design
    extra, _ = Grid.from_toml(grid_file, force=force)
    axes = {**design.grid.axes, **extra.axes}
    fixed = {k: v for k, v in {**design.grid.fixed, **extra.fixed}.items() if k not in axes}
    grid = Grid.__new__(Grid)
    grid.axes, grid.fixed, grid.seeds = axes, fixed, extra.seeds
    design.grid = grid
    if extra.seeds is not None:
        design.seeds = extra.seeds
    return design


def _execute(out, design, specimen, executor, workers, scheduler, force, json_out, extra=None):
    """Validate, then make the specimens and run the tests; print or emit the summary.

    ``extra(study) -> (dict for --json, lines to print)``: what a study adds to its summary (the envelope fit).
    """
    from ..studies.executors import make_executor
    from ..studies.report import write_study_outputs
    from ..studies.study import Study, print_progress
    from ..studies.warmup import warm_jit_cache

    try:
        check_output_dir(out)
        if specimen is not None and not Path(specimen).is_file():
            raise ValueError(f"--specimen: {str(specimen)!r} does not exist or is not a file")
        design.check(force=force)
        design.points()
        ex = make_executor(executor, workers, scheduler)  # a Dask address that does not answer stops here
    except ValueError as e:
        fail(str(e))
    try:
        with new_output_dir(out):
            study = Study(out, design, specimen_path=specimen)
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
    more, lines = extra(study) if extra else ({}, [])
    summary.update(more)
    if json_out:
        emit_json(summary)
    else:
        for line in lines:
            typer.echo(line)
        typer.echo(f"{summary['done']}/{summary['total']} tasks done, {summary['failed']} failed; "
                   f"tables {outputs['csv']}, {outputs['summary_csv']}; report {outputs['html']}")  # fmt: skip


def _seeds(seeds, seed=None):
    from ..studies.grid import parse_seeds

    if seeds is not None and seed is not None:
        raise ValueError("give --seeds or --seed, not both")
    if seeds is not None:
        return parse_seeds(seeds, "--seeds")
    return parse_seeds([seed], "--seed") if seed is not None else None


OUT = typer.Option(..., "-o", "--out", help="Study directory (created, or resumed if it exists).")
SEEDS = typer.Option(None, "--seeds", help="Packing seeds, comma-separated: replicates of every material.")
TESTS = typer.Option(None, "--tests", help="Comma-separated: ucs, tension, brazilian (on a disk the study makes: "
                     "preset P-disk, or P as a disk), biaxial.")
EXECUTOR = typer.Option("local", "--executor", help="local (process pool) or dask.")
WORKERS = typer.Option(None, "--workers", help="Worker processes (default: the fastest split of the cores).")
SCHEDULER = typer.Option(None, "--scheduler", help="Dask scheduler address (tcp://host:8786).")
FORCE = typer.Option(False, "--force", help="Run a grid or specimens larger than the size limits.")
JSON = typer.Option(False, "--json", help="Print a JSON summary only.")
ADD_GRID = typer.Option(None, "--grid", help="Grid TOML added to the study (more axes, fixed).")
QUICK_SPECIMEN = typer.Option(False, "--quick", help="A 3 cm x 6 cm specimen (smoke test, not the thesis's).")


def register(app):
    study_app = typer.Typer(no_args_is_help=True, help="Studies: parametric grids, mixtures, lineation, any grid.")
    app.add_typer(study_app, name="study")

    @study_app.command("parametric")
    def parametric(
        out: Path = OUT,
        specimen: Optional[Path] = typer.Option(None, "--specimen", help="Saved specimen (HDF5) shared by all runs."),
        preset: Optional[str] = typer.Option(None, "--preset", help="Make the specimen(s) from a preset instead."),
        seed: Optional[int] = typer.Option(None, "--seed", help="One packing seed with --preset (default 1)."),
        seeds: Optional[str] = SEEDS,
        grid: Optional[Path] = typer.Option(None, "--grid", help="Grid TOML (default: thesis Table 3.1, 108 materials)."),
        tests: Optional[str] = TESTS,
        executor: str = EXECUTOR,
        workers: Optional[int] = WORKERS,
        scheduler: Optional[str] = SCHEDULER,
        quick: bool = typer.Option(False, "--quick", help="Small specimen and a 2x2x2x2 grid (smoke test)."),
        force: bool = FORCE,
        json_out: bool = JSON,
    ):
        """A grid of flat-joint materials on one packing (or on several seeds); run files, tables, figures, report."""
        from ..studies import presets
        from ..studies.design import StudyDesign
        from ..studies.grid import Grid

        try:
            if specimen is not None and preset is not None:
                raise ValueError("give --specimen or --preset, not both")
            s = _seeds(seeds, seed)
            design = presets.parametric(quick=quick, seeds=s, preset=preset, tests=tests or ("ucs", "tension"))
            if grid is not None:
                design.grid, _ = Grid.from_toml(grid, force=force)
            if specimen is not None:
                design = StudyDesign("parametric", design.grid, design.tests, base=None, seeds=s or [None])
            else:
                design = StudyDesign("parametric", design.grid, design.tests, base=design.base, seeds=s or [1])
        except ValueError as e:
            fail(str(e))
        _execute(out, design, specimen, executor, workers, scheduler, force, json_out)

    @study_app.command("heterogeneous")
    def heterogeneous(
        out: Path = OUT,
        fractions: Optional[str] = typer.Option(None, "--fractions", help="Percent of mixture 1 by area, comma-"
                                                "separated (default: the thesis's 100,94.44,72.22,50,27.78,5.56,0)."),
        seeds: Optional[str] = SEEDS,
        grid: Optional[Path] = ADD_GRID,
        tests: Optional[str] = TESTS,
        executor: str = EXECUTOR,
        workers: Optional[int] = WORKERS,
        scheduler: Optional[str] = SCHEDULER,
        quick: bool = QUICK_SPECIMEN,
        force: bool = FORCE,
        json_out: bool = JSON,
    ):
        """Thesis Tables 4.1-4.2: two mixtures at random by area, compression to 50% post-peak."""
        from ..studies import presets

        try:
            pct = _floats(fractions, "--fractions") if fractions else presets.HETEROGENEOUS_PERCENT
            design = presets.heterogeneous(pct, seeds=_seeds(seeds) or [1], quick=quick, tests=tests or ("ucs",))
            design = _merge_grid(design, grid, force)
        except ValueError as e:
            fail(str(e))
        _execute(out, design, None, executor, workers, scheduler, force, json_out)

    @study_app.command("lineation")
    def lineation(
        out: Path = OUT,
        angles: Optional[str] = typer.Option(None, "--angles", help="Rod angles to the loading axis [deg], comma-"
                                             "separated (default 0,10,...,90)."),
        seeds: Optional[str] = SEEDS,
        grid: Optional[Path] = ADD_GRID,
        tests: Optional[str] = TESTS,
        executor: str = EXECUTOR,
        workers: Optional[int] = WORKERS,
        scheduler: Optional[str] = SCHEDULER,
        quick: bool = QUICK_SPECIMEN,
        force: bool = FORCE,
        json_out: bool = JSON,
    ):
        """Thesis Tables 4.3-4.4: weak rods at an angle to the loading axis, compression to 70% post-peak."""
        from ..studies import presets

        try:
            ang = _floats(angles, "--angles") if angles else presets.LINEATION_ANGLES
            design = presets.lineation(ang, seeds=_seeds(seeds) or [1], quick=quick, tests=tests or ("ucs",))
            design = _merge_grid(design, grid, force)
        except ValueError as e:
            fail(str(e))
        _execute(out, design, None, executor, workers, scheduler, force, json_out)

    @study_app.command("run")
    def run(
        grid: Path = typer.Argument(..., help="Grid TOML with a [study] table (preset or config, tests, seeds)."),
        out: Path = OUT,
        seeds: Optional[str] = SEEDS,
        executor: str = EXECUTOR,
        workers: Optional[int] = WORKERS,
        scheduler: Optional[str] = SCHEDULER,
        force: bool = FORCE,
        json_out: bool = JSON,
    ):
        """Any grid over genesis keys, flat-joint and test parameters, with packing replicates."""
        from ..studies.design import grid_design

        try:
            design, specimen = grid_design(grid, seeds=_seeds(seeds), force=force)
        except ValueError as e:
            fail(str(e))
        _execute(out, design, specimen, executor, workers, scheduler, force, json_out)

    @study_app.command("envelope")
    def envelope(
        out: Path = OUT,
        confining: str = typer.Option(..., "--confining", help="Confining stresses sigma_3, comma-separated, at "
                                      "least three (e.g. 0,2,5,10,20MPa: the unit after the last value applies to all)."),
        specimen: Optional[Path] = typer.Option(None, "--specimen", help="Saved rectangular specimen (HDF5)."),
        preset: Optional[str] = typer.Option(None, "--preset", help="Make the specimen(s) from a preset instead."),
        seeds: Optional[str] = SEEDS,
        material: Optional[Path] = typer.Option(None, "--material", help="TOML of fj_* values (with units)."),
        sets: Optional[list[str]] = typer.Option(None, "--set", "-s", help="name=value: fj_* or a test parameter."),
        executor: str = EXECUTOR,
        workers: Optional[int] = WORKERS,
        scheduler: Optional[str] = SCHEDULER,
        force: bool = FORCE,
        json_out: bool = typer.Option(False, "--json", help="Print a JSON summary with the fit only."),
    ):
        """Strength envelope: one biaxial test per confinement; Mohr-Coulomb (c, phi) and Hoek-Brown (m_i, sigma_ci)."""
        try:
            design, specimen = envelope_inputs(confining, specimen, preset, seeds, material, sets)
        except ValueError as e:
            fail(str(e))
        _execute(out, design, specimen, executor, workers, scheduler, force, json_out, extra=_envelope_extra)


def envelope_inputs(confining, specimen, preset, seeds, material, sets):
    """(StudyDesign, specimen path or None) of ``rockdem study envelope``, everything checked first."""
    from ..genesis.presets import preset_names, preset_raw
    from ..labtests.params import split_parameters
    from ..model.params import load_material
    from ..studies.envelope import envelope_design, parse_confinements
    from .common import parse_sets

    values = parse_confinements(confining)
    if (specimen is None) == (preset is None):
        raise ValueError("give --specimen FILE.h5 or --preset NAME (one of them)")
    test_p, fj = split_parameters(parse_sets(sets or []))
    if "confining" in test_p:
        raise ValueError("--set confining: the envelope study sets the confinement itself (give --confining)")
    fixed = {**(dict(load_material(material)) if material is not None else {}), **dict(fj), **test_p}
    if specimen is not None:
        from ..io.specimen_file import load_specimen
        from ..labtests.biaxial import BiaxialTest

        if seeds is not None:
            raise ValueError("--seeds: replicate packings need --preset (one saved specimen is one packing)")
        if not Path(specimen).is_file():
            raise ValueError(f"--specimen: {str(specimen)!r} does not exist or is not a file")
        try:
            spec = load_specimen(specimen)
        except (OSError, KeyError, TypeError) as exc:
            raise ValueError(f"--specimen: {str(specimen)!r} is not a readable rockdem specimen file ({exc})") from None
        BiaxialTest.check_specimen(spec)  # a disk stops here
        return envelope_design(values, fixed), specimen
    if preset not in preset_names():
        raise ValueError(f"--preset: unknown preset {preset!r}; known: {', '.join(preset_names())}")
    shape = preset_raw(preset).get("specimen", {}).get("shape", "rectangle")
    if shape != "rectangle":
        raise ValueError(f"--preset {preset}: a biaxial test needs a rectangular specimen, not a {shape!r} (a disk is "
                         "for the Brazilian test)")  # fmt: skip
    return envelope_design(values, fixed, base=preset, seeds=_seeds(seeds) or [1]), None


def _envelope_extra(study):
    import json

    from ..studies.envelope import summary_lines

    result = json.loads((study.dir / "envelope.json").read_text())
    return {"envelope": result}, summary_lines(result)
