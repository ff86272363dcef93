"""``rockdem calibrate``: flat-joint parameters that reproduce lab targets."""

import json
from pathlib import Path
from typing import List, Optional

import typer

from .common import check_output_dir, emit_json, fail, new_output_dir, parse_sets


def register(app):
    @app.command()
    def calibrate(
        out: Path = typer.Option(..., "-o", "--out", help="Calibration directory (created, or resumed)."),
        ucs: Optional[str] = typer.Option(None, "--ucs", help="Target UCS, e.g. 29.24MPa."),
        young: Optional[str] = typer.Option(None, "--young", help="Target Young's modulus, e.g. 9.3GPa."),
        tensile: Optional[str] = typer.Option(None, "--tensile", help="Target direct tensile strength, e.g. 3.41MPa."),
        brazilian: Optional[str] = typer.Option(None, "--brazilian", help="Target Brazilian (splitting) strength "
                                                "2F/(pi D t), e.g. 3.41MPa: matched with Brazilian tests on a disk."),
        poisson: Optional[str] = typer.Option(None, "--poisson", help="Target Poisson's ratio."),
        lab_compression: Optional[Path] = typer.Option(None, "--lab-compression", help="Lab compression CSV."),
        lab_tension: Optional[Path] = typer.Option(None, "--lab-tension", help="Lab tension CSV."),
        friction_angle: Optional[str] = typer.Option(None, "--friction-angle", help="Target Mohr-Coulomb friction "
                                                     "angle, e.g. 35deg: biaxial tests at --confining and the UCS "
                                                     "test, fitted (moves fj_fric)."),
        cohesion: Optional[str] = typer.Option(None, "--cohesion", help="Target Mohr-Coulomb cohesion, e.g. 7MPa "
                                               "(with --friction-angle, instead of --ucs)."),
        confining: Optional[str] = typer.Option(None, "--confining", help="Confinements of the envelope target's "
                                                "biaxial tests, e.g. 2,5,10MPa (the default; the UCS test is "
                                                "sigma_3 = 0). Default with --lab-biaxial: the files' confinements."),
        lab_brazilian: Optional[Path] = typer.Option(None, "--lab-brazilian", help="Lab Brazilian force-displacement "
                                                     "CSV (with --lab-diameter, --lab-thickness)."),
        lab_diameter: Optional[str] = typer.Option(None, "--lab-diameter", help="The lab Brazilian disk's diameter, "
                                                   "e.g. 54mm."),
        lab_thickness: Optional[str] = typer.Option(None, "--lab-thickness", help="The lab Brazilian disk's "
                                                    "thickness, e.g. 27mm."),
        lab_biaxial: List[str] = typer.Option([], "--lab-biaxial", help="Lab biaxial stress-strain CSV at a "
                                              "confinement, FILE@5MPa (repeat; 3+ points with the UCS)."),
        specimen: Optional[Path] = typer.Option(None, "--specimen", help="Saved specimen (HDF5)."),
        disk_specimen: Optional[Path] = typer.Option(None, "--disk-specimen", help="Saved disk specimen for the "
                                                     "Brazilian tests (with --specimen)."),
        preset: Optional[str] = typer.Option(None, "--preset", help="Make the specimen from a preset instead (the "
                                             "Brazilian disk: PRESET-disk if there is one, else PRESET as a disk)."),
        seed: Optional[int] = typer.Option(None, "--seed", help="Packing seed with --preset (default 1)."),
        seeds: Optional[str] = typer.Option(None, "--seeds", help="Packing seeds with --preset, e.g. 1,2,3: calibrate "
                                            "the mean over the packings and report the spread."),
        sets: List[str] = typer.Option([], "--set", "-s", help="name=value: fixed flat-joint or test parameter."),
        tol: float = typer.Option(0.01, "--tol", help="Relative tolerance on every property, in (0, 0.5)."),
        max_sims: int = typer.Option(30, "--max-sims", help="Simulation budget."),
        mode: Optional[str] = typer.Option(None, "--mode", help="sequential (thesis order; the default) or joint "
                                           "(Broyden; the default with --prior)."),
        prior: Optional[Path] = typer.Option(None, "--prior", help="A finished parametric study's directory: its "
                                             "table as a response surface for the first guess and the Jacobian "
                                             "(implies --mode joint)."),
        executor: str = typer.Option("local", "--executor", help="local or dask."),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address."),
        json_out: bool = typer.Option(False, "--json", help="Print the result as JSON only."),
    ):
        """Calibrate fj_kratio, fj_ten, fj_emod, fj_coh (and fj_fric) to UCS, sigma_t (or the Brazilian strength), E
        (nu, the friction angle and cohesion)."""
        from ..labtests.params import TEST, split_parameters
        from ..studies import labdata
        from ..studies.calibrate import Calibration
        from ..studies.calibration_run import make_evaluator, write_outputs
        from ..studies.executors import cores, make_executor
        from ..studies.warmup import warm_jit_cache

        from ..genesis.config import parse_seed
        from ..studies.grid import parse_seeds
        from ..genesis.presets import preset_names
        from ..io.specimen_file import load_specimen
        from ..studies.calibrate import PROPERTIES, check_budget, check_targets

        try:
            check_output_dir(out)
            if mode is not None and mode not in ("sequential", "joint"):
                raise ValueError(f"--mode: {mode!r} is not sequential or joint")
            if prior is not None and mode == "sequential":
                raise ValueError("--prior: the study's surface gives a Jacobian for the joint mode; drop --mode "
                                 "sequential (--prior implies --mode joint)")  # fmt: skip
            mode = mode or ("joint" if prior is not None else "sequential")
            if seed is not None and seeds is not None:
                raise ValueError("give --seed or --seeds, not both")
            seed_list = parse_seeds(seeds, "--seeds") if seeds is not None else [parse_seed(1 if seed is None else seed)]
            if seeds is not None and preset is None:
                raise ValueError("--seeds: replicate packings need --preset (a saved specimen is one packing)")
            given = {}  # target -> where it came from
            targets = {}
            for src, path, read in (("--lab-compression", lab_compression, labdata.compression_targets),
                                    ("--lab-tension", lab_tension, labdata.tension_targets)):  # fmt: skip
                if path is not None:
                    for k, v in read(path).items():
                        targets[k], given[k] = v, src
            _lab_brazilian_target(targets, given, lab_brazilian, lab_diameter, lab_thickness)
            for prop, text in (("ucs", ucs), ("young", young), ("tensile", tensile), ("brazilian", brazilian),
                               ("poisson", poisson), ("friction_angle", friction_angle),
                               ("cohesion", cohesion)):  # fmt: skip
                if text is not None:
                    opt = f"--{prop.replace('_', '-')}"
                    if prop in given:
                        raise ValueError(f"{opt} and {given[prop]} both give the {prop} target: give one")
                    targets[prop], given[prop] = labdata.target_value(text, prop), opt
            lab_s3 = _lab_biaxial_targets(targets, given, lab_biaxial)
            if not targets:
                raise ValueError("give at least one target: --ucs, --young, --tensile, --brazilian, --poisson, "
                                 "--friction-angle or a --lab-* file")  # fmt: skip
            check_targets(targets)
            check_budget(tol, max_sims)  # before the specimens are made
            test_raw, fj_p = split_parameters(parse_sets(sets))
            conf = _envelope_confinements(targets, confining, lab_s3, test_raw)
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
            tests = {PROPERTIES[p][0] for p in targets}
            if disk_specimen is not None and (specimen is None or "brazilian" not in tests):
                raise ValueError("--disk-specimen: only with --specimen and a Brazilian target (--brazilian)")
            if specimen is not None:
                rect = _checked_specimen(specimen, "--specimen")  # a missing or damaged file fails here
                disk = _checked_specimen(disk_specimen, "--disk-specimen") if disk_specimen is not None else None
                if disk is None and "brazilian" in tests:
                    if rect.shape != "disk":
                        raise ValueError("--brazilian: the Brazilian test needs a disk specimen: give --disk-specimen")
                    if tests != {"brazilian"}:
                        raise ValueError(f"--specimen is a disk; the {', '.join(sorted(tests - {'brazilian'}))} "
                                         "test(s) need a rectangular one (give it, and the disk as --disk-specimen)")
                elif rect.shape != "rectangle":
                    raise ValueError(f"--specimen: a {rect.shape} specimen; the compression and tension tests need a "
                                     "rectangle")  # fmt: skip
                if disk is not None and disk.shape != "disk":
                    raise ValueError(f"--disk-specimen: a {disk.shape} specimen, not a disk")
            parallel = len(seed_list) * (len(conf) + 1 if "envelope" in tests else 1)  # an envelope's tests at once
            surface = None
            if prior is not None:
                from ..studies.prior import ResponseSurface

                surface = ResponseSurface(prior, targets)
            ex = make_executor(executor, min(parallel, cores()) if executor == "local" else parallel, scheduler)
        except ValueError as e:
            fail(str(e))
        try:
            with new_output_dir(out):
                paths = _specimen_paths(out, tests, specimen, disk_specimen, preset, seed_list)
                spec = load_specimen(next(iter(next(iter(paths.values())).values())))
                start = {k: float(v.mean()) for k, v in spec.fj_params.items()}
                start.update(fj_p)
                cal = Calibration(None, targets, {**start, **test_p}, tol=tol, max_sims=max_sims,
                                  progress=None if json_out else _progress)  # fmt: skip
                warm_jit_cache()
                cal.ev.evaluate = make_evaluator(out, paths if seeds is not None else paths[seed_list[0]], ex,
                                                 confining=conf)  # fmt: skip
                prior_record = None
                if surface is not None:
                    jac, guess, prior_record = _prior(surface, cal, json_out)
                    result = cal.run_joint(jacobian=jac, start=guess)
                else:
                    result = cal.run_sequential() if mode == "sequential" else cal.run_joint()
        except ValueError as e:
            fail(str(e))
        finally:
            if hasattr(ex, "close"):
                ex.close()
        fj_names = set(spec.fj_params)
        result["parameters"] = {k: v for k, v in result["parameters"].items() if k in fj_names}
        result["parameter_sets"] = len({tuple(sorted(r["params"].items())) for r in cal.ev.records})
        if prior_record is not None:
            result["prior"] = prior_record
        write_outputs(out, cal, result)
        summary = {k: result[k] for k in ("converged", "simulations", "parameter_sets", "parameters", "properties",
                                          "errors", "message", "spread", "prior") if k in result}  # fmt: skip
        if json_out:
            emit_json(json.loads(json.dumps(summary)))
        else:
            typer.echo(f"{result['message']}: {result['simulations']} simulations; material {out / 'material.toml'}")
            for k, v in result["properties"].items():
                sp = result["spread"].get(k)
                over = (f"; over {len(sp['values'])} packings +- {100 * sp['relative_std']:.2f}% (std)"
                        if sp else "")  # fmt: skip
                typer.echo(f"  {k}: {v:.4g} (target {cal.targets[k]:.4g}, error {100 * result['errors'][k]:+.2f}%"
                           f"{over})")
        if not result["converged"]:
            typer.echo(f"error: the calibration did not converge: {result['message']}", err=True)
            raise typer.Exit(1)


def _lab_brazilian_target(targets, given, path, diameter, thickness):
    """The brazilian target of --lab-brazilian FILE (2 F_max / (pi D t), D and t from --lab-diameter and
    --lab-thickness), into ``targets``."""
    from ..model.units import parse_quantity
    from ..studies import labdata

    if path is None:
        if diameter is not None or thickness is not None:
            raise ValueError("--lab-diameter, --lab-thickness: only with --lab-brazilian")
        return
    if diameter is None or thickness is None:
        raise ValueError("--lab-brazilian: give the lab disk's --lab-diameter and --lab-thickness (2F / (pi D t))")
    d = parse_quantity(diameter, "length", "--lab-diameter")
    t = parse_quantity(thickness, "length", "--lab-thickness")
    for opt, v in (("--lab-diameter", d), ("--lab-thickness", t)):
        if not v > 0:
            raise ValueError(f"{opt}: must be a positive length")
    if "brazilian" in given:
        raise ValueError(f"--lab-brazilian and {given['brazilian']} both give the brazilian target: give one")
    targets["brazilian"] = labdata.brazilian_targets(path, d, t)["brazilian"]
    given["brazilian"] = "--lab-brazilian"


def _lab_biaxial_targets(targets, given, files):
    """The friction_angle (and, without a UCS target, cohesion) targets of the --lab-biaxial files' Mohr-Coulomb
    fit (the UCS target the sigma_3 = 0 point), into ``targets``; returns the files' confinements [Pa]."""
    from ..studies import labdata

    if not files:
        return []
    points = []
    for text in files:
        path, s3 = labdata.split_confinement(text)
        points.append(labdata.biaxial_point(path, s3))
    for prop in ("friction_angle", "cohesion"):
        if prop in given:
            raise ValueError(f"--lab-biaxial and {given[prop]} both give the {prop} target: give one")
    fit = labdata.envelope_targets(points, targets.get("ucs"))
    targets["friction_angle"], given["friction_angle"] = fit["friction_angle"], "--lab-biaxial"
    if "ucs" not in targets:  # with a UCS the friction angle fixes the cohesion: c and phi and UCS contradict
        targets["cohesion"], given["cohesion"] = fit["cohesion"], "--lab-biaxial"
    return sorted({p[0] for p in points if p[0] > 0})


def _envelope_confinements(targets, text, lab_s3, test_raw):
    """The confinements [Pa] of the envelope target's biaxial tests: --confining, else the lab files' positive
    ones when there are two or more, else DEFAULT_CONFINING; [] without a friction-angle target."""
    from ..studies.envelope_target import DEFAULT_CONFINING, parse_calibration_confinements

    if "friction_angle" not in targets:
        if text is not None:
            raise ValueError("--confining: only with a friction-angle target (--friction-angle or --lab-biaxial)")
        return []
    if "confining" in test_raw:
        raise ValueError("--set confining: the envelope target sets the confinements itself (give --confining)")
    if text is not None:
        return parse_calibration_confinements(text)
    if len(lab_s3) >= 2:
        return list(lab_s3)
    return list(DEFAULT_CONFINING)


def _prior(surface, cal, quiet):
    """(Jacobian, first guess, record for calibration.json) from a study's response surface."""
    from ..studies.calibrate import PROPERTIES

    start = cal.starting_values()
    guess, predicted = surface.first_guess(cal.targets, start)
    names = [PROPERTIES[p][1] for p in cal.targets]
    jac = surface.jacobian({**start, **guess}, names)
    record = surface.record(cal.targets, start, guess, predicted, jac)
    if not quiet:
        g = ", ".join(f"{k} {v:.4g}" for k, v in guess.items())
        e = ", ".join(f"{k} {100 * v:+.2f}%" for k, v in record["predicted_errors"].items())
        typer.echo(f"[prior] first guess from {surface.study}: {g} (surface errors: {e})", err=True)
        if record["outside_grid"]:
            typer.echo(f"[prior] outside the study's grid (edge values held): {', '.join(record['outside_grid'])}",
                       err=True)  # fmt: skip
    return jac, guess, record


def _checked_specimen(path, what):
    from ..io.specimen_file import load_specimen

    if not Path(path).is_file():
        raise ValueError(f"{what}: {str(path)!r} does not exist or is not a file")
    try:
        return load_specimen(path)
    except (OSError, KeyError, TypeError) as exc:
        raise ValueError(f"{what}: {str(path)!r} is not a readable rockdem specimen file ({exc})") from None


def _specimen_paths(out, tests, specimen, disk_specimen, preset, seeds):
    """{seed: {test: specimen path}}: the saved files, or the preset's made once per seed in OUT (reused on resume).

    With --preset the rectangle is OUT/specimen.h5 (one seed) or OUT/specimens/sN.h5, the Brazilian disk
    OUT/specimen-disk.h5 or OUT/specimens/sN-disk.h5: preset PRESET-disk where there is one (thesis-calibration ->
    thesis-calibration-disk, the mortar's cylinders), else PRESET with shape = disk (diameter = its width).
    """
    from ..genesis import make_preset_specimen
    from ..genesis.presets import preset_names
    from ..io.specimen_file import save_specimen

    if specimen is not None:
        rect = Path(specimen).resolve()
        disk = Path(disk_specimen).resolve() if disk_specimen is not None else rect
        return {seeds[0]: {t: disk if t == "brazilian" else rect for t in tests}}
    out = Path(out)
    disk_preset = f"{preset}-disk" if f"{preset}-disk" in preset_names() else preset
    disk_over = None if disk_preset != preset else {"shape": "disk"}
    paths = {}
    for seed in seeds:
        base = out / "specimen" if len(seeds) == 1 else out / "specimens" / f"s{seed}"
        base.parent.mkdir(parents=True, exist_ok=True)
        paths[seed] = {}
        for t in sorted(tests):
            disk = t == "brazilian"
            path = Path(f"{base}-disk.h5" if disk else f"{base}.h5")
            if not path.exists():
                made = make_preset_specimen(disk_preset if disk else preset, seed=seed, overrides=disk_over if disk
                                            else None)  # fmt: skip
                save_specimen(made, path)
            paths[seed][t] = path.resolve()
    return paths


def _progress(mode, sims, params, values, errors):
    errs = ", ".join(f"{k} {100 * e:+.2f}%" for k, e in errors.items())
    typer.echo(f"[{mode}] {sims} simulations: {errs}", err=True)
