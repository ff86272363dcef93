"""``rockdem calibrate``: flat-joint parameters that reproduce lab targets."""

import json
from pathlib import Path
from typing import List, Optional

import typer

from .common import check_output_dir, emit_json, fail, new_output_dir, parse_sets, preset_specimen


def register(app):
    @app.command()
    def calibrate(
        out: Path = typer.Option(..., "-o", "--out", help="Calibration directory (created, or resumed)."),
        ucs: Optional[str] = typer.Option(None, "--ucs", help="Target UCS, e.g. 29.24MPa."),
        young: Optional[str] = typer.Option(None, "--young", help="Target Young's modulus, e.g. 9.3GPa."),
        tensile: Optional[str] = typer.Option(None, "--tensile", help="Target tensile strength, e.g. 3.41MPa."),
        poisson: Optional[str] = typer.Option(None, "--poisson", help="Target Poisson's ratio."),
        lab_compression: Optional[Path] = typer.Option(None, "--lab-compression", help="Lab compression CSV."),
        lab_tension: Optional[Path] = typer.Option(None, "--lab-tension", help="Lab tension CSV."),
        specimen: Optional[Path] = typer.Option(None, "--specimen", help="Saved specimen (HDF5)."),
        preset: Optional[str] = typer.Option(None, "--preset", help="Make the specimen from a preset instead."),
        seed: int = typer.Option(1, "--seed", help="Packing seed with --preset."),
        sets: List[str] = typer.Option([], "--set", "-s", help="name=value: fixed flat-joint or test parameter."),
        tol: float = typer.Option(0.01, "--tol", help="Relative tolerance on every property, in (0, 0.5)."),
        max_sims: int = typer.Option(30, "--max-sims", help="Simulation budget."),
        mode: str = typer.Option("sequential", "--mode", help="sequential (thesis order) or joint (Broyden)."),
        executor: str = typer.Option("local", "--executor", help="local or dask."),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address."),
        json_out: bool = typer.Option(False, "--json", help="Print the result as JSON only."),
    ):
        """Calibrate fj_kratio, fj_ten, fj_emod, fj_coh to UCS, sigma_t, E (and nu) targets."""
        from ..labtests.params import TEST, split_parameters
        from ..studies import labdata
        from ..studies.calibrate import Calibration
        from ..studies.calibration_run import make_evaluator, write_outputs
        from ..studies.executors import make_executor
        from ..studies.warmup import warm_jit_cache

        from ..genesis.config import parse_seed
        from ..genesis.presets import preset_names
        from ..io.specimen_file import load_specimen
        from ..studies.calibrate import PROPERTIES, check_targets

        try:
            check_output_dir(out)
            if mode not in ("sequential", "joint"):
                raise ValueError(f"--mode: {mode!r} is not sequential or joint")
            parse_seed(seed)
            given = {}  # target -> where it came from
            targets = {}
            for src, path, read in (("--lab-compression", lab_compression, labdata.compression_targets),
                                    ("--lab-tension", lab_tension, labdata.tension_targets)):  # fmt: skip
                if path is not None:
                    for k, v in read(path).items():
                        targets[k], given[k] = v, src
            for prop, text in (("ucs", ucs), ("young", young), ("tensile", tensile), ("poisson", poisson)):
                if text is not None:
                    if prop in given:
                        raise ValueError(f"--{prop} and {given[prop]} both give the {prop} target: give one")
                    targets[prop], given[prop] = labdata.target_value(text, prop), f"--{prop}"
            if not targets:
                raise ValueError("give at least one target: --ucs, --young, --tensile, --poisson or a --lab-* file")
            check_targets(targets)
            test_raw, fj_p = split_parameters(parse_sets(sets))
            test_p = {k: TEST[k].parse(v) for k, v in test_raw.items()}  # fixed test options, SI
            for prop in targets:
                name = PROPERTIES[prop][1]
                if name in fj_p:
                    raise ValueError(f"--set {name} fixes the parameter that calibrates {prop} ({given[prop]}): "
                                     "drop the target or the --set")  # fmt: skip
            if (specimen is None) == (preset is None):
                raise ValueError("give --specimen FILE.h5 or --preset NAME (one of them)")
            if preset is not None and preset not in preset_names():
                raise ValueError(f"--preset: unknown preset {preset!r}; known: {', '.join(preset_names())}")
            if specimen is not None:
                load_specimen(specimen)  # a missing or damaged file fails here, before anything is written
            ex = make_executor(executor, 1, scheduler)
        except ValueError as e:
            fail(str(e))
        try:
            with new_output_dir(out):
                spec_path = specimen if specimen is not None else preset_specimen(out, preset, seed)
                spec = load_specimen(spec_path)
                start = {k: float(v.mean()) for k, v in spec.fj_params.items()}
                start.update(fj_p)
                cal = Calibration(None, targets, {**start, **test_p}, tol=tol, max_sims=max_sims,
                                  progress=None if json_out else _progress)  # fmt: skip
                warm_jit_cache()
                cal.ev.evaluate = make_evaluator(out, Path(spec_path).resolve(), ex)
                result = cal.run_sequential() if mode == "sequential" else cal.run_joint()
        except ValueError as e:
            fail(str(e))
        finally:
            if hasattr(ex, "close"):
                ex.close()
        fj_names = set(spec.fj_params)
        result["parameters"] = {k: v for k, v in result["parameters"].items() if k in fj_names}
        write_outputs(out, cal, result)
        summary = {k: result[k] for k in ("converged", "simulations", "parameters", "properties", "errors", "message")}
        if json_out:
            emit_json(json.loads(json.dumps(summary)))
        else:
            typer.echo(f"{result['message']}: {result['simulations']} simulations; material {out / 'material.toml'}")
            for k, v in result["properties"].items():
                typer.echo(f"  {k}: {v:.4g} (target {cal.targets[k]:.4g}, error {100 * result['errors'][k]:+.2f}%)")
        if not result["converged"]:
            typer.echo(f"error: the calibration did not converge: {result['message']}", err=True)
            raise typer.Exit(1)


def _progress(mode, sims, params, values, errors):
    errs = ", ".join(f"{k} {100 * e:+.2f}%" for k, e in errors.items())
    typer.echo(f"[{mode}] {sims} simulations: {errs}", err=True)
