"""``rockdem ucs``, ``tension``, ``brazilian``, ``biaxial``, ``resume``: lab tests on a saved specimen.

    rockdem ucs SPECIMEN.h5 [--set name=value ...] [--material FILE.toml] [--stop-fraction F]
                [--speed V] [--check-rate] -o RUN.h5 [--json]
    rockdem tension SPECIMEN.h5 [...the same...] -o RUN.h5 [--json]
    rockdem brazilian DISK.h5 [...the same...] -o RUN.h5 [--json]
    rockdem biaxial SPECIMEN.h5 --confining 5MPa [...the same...] -o RUN.h5 [--json]
    rockdem resume RUN.h5 [--json]

With --json stdout holds exactly one JSON object (the result); progress goes to
stderr, and only when stderr is a terminal. Bad input (missing or foreign
specimen file, unknown parameter, bad value) prints ``error: ...`` on stderr
and exits with status 2 before anything is written.
"""

from pathlib import Path

import typer

from .common import check_output_file, emit_json, execute, fail, parse_sets, use_threads


def _length_or_fraction(name, value, ref, ref_name):
    """'0.05' -> 0.05 (fraction of ref); '5mm' -> 5e-3 / ref."""
    from ..model.units import parse_quantity

    text = str(value).strip()
    try:
        return float(text)
    except ValueError:
        pass
    metres = parse_quantity(text, "length", name)
    if not ref > 0:
        raise ValueError(f"{name}: the specimen has no {ref_name} to relate {text!r} to")
    return metres / ref


def _load_specimen(path):
    """The specimen in ``path``; ValueError with a clear message for a missing or foreign file."""
    from ..io.specimen_file import load_specimen

    path = Path(path)
    if not path.exists():
        raise ValueError(f"specimen file {str(path)!r} does not exist")
    try:
        return load_specimen(path)
    except ValueError:
        raise
    except (OSError, KeyError, TypeError) as exc:
        raise ValueError(f"{str(path)!r} is not a readable rockdem specimen file ({exc})") from None


def _prepare(specimen_path, out, sets, material_file, stop_fraction, speed, grip_thickness, circle_size,
             max_strain, checkpoint_every, snapshot_every, sample_every, confining=None):  # fmt: skip
    """Validate everything before any work, once: (specimen, TestParams, Material)."""
    from ..labtests.params import TestParams, split_parameters
    from ..model.params import Material, load_material

    test_p, fj = split_parameters(parse_sets(sets))
    material = Material({**(load_material(material_file) if material_file is not None else {}), **fj})
    for name, v in (("stop_fraction", stop_fraction), ("speed", speed), ("max_strain", max_strain),
                    ("checkpoint_every", checkpoint_every), ("snapshot_every", snapshot_every),
                    ("sample_every", sample_every), ("confining", confining)):  # fmt: skip
        if v is not None:
            test_p[name] = v
    params = TestParams(test_p)  # every value checked once, before the specimen is read
    out = check_output_file(out)
    spec = _load_specimen(specimen_path)
    if out.resolve() == Path(specimen_path).resolve():
        raise ValueError("the run file must not overwrite the specimen file")
    if grip_thickness is not None:
        params = params.replace(grip_fraction=_length_or_fraction("--grip-fraction", grip_thickness, spec.height,
                                                                  "height"))  # fmt: skip
    if circle_size is not None:
        params = params.replace(circle_fraction=_length_or_fraction("--circle-fraction", circle_size, spec.width, "width"))
    return spec, params, material


def _value(summary, key, scale=1.0, unit="", digits=4):
    """``key`` of the summary as text with its unit, marked when it is not valid."""
    v = summary.get(key)
    text = "n/a" if v is None else f"{v * scale:.{digits}g}{(' ' + unit) if unit else ''}"
    if not summary.get("valid", {}).get(key, True):
        text += " (not valid)"
    return text


def _print_result(test, summary, json_out, path):
    """The result on stdout: one line, or with ``json_out`` one JSON object (the summary and the run file's
    ``path``)."""
    if json_out:
        emit_json({**summary, "path": str(Path(path).resolve())})
        return
    if test == "ucs":
        typer.echo(f"UCS {_value(summary, 'ucs_pa', 1e-6, 'MPa')}  E {_value(summary, 'young_pa', 1e-9, 'GPa')}  "
                   f"nu {_value(summary, 'poisson', digits=3)}  (circle: E {_value(summary, 'young_circle_pa', 1e-9, 'GPa')}"
                   f", nu {_value(summary, 'poisson_circle', digits=3)}; before cracking: E "
                   f"{_value(summary, 'young_elastic_pa', 1e-9, 'GPa')}, nu {_value(summary, 'poisson_elastic', digits=3)})"
                   f"  strain at peak {_value(summary, 'strain_at_peak', 100, '%')}")  # fmt: skip
    elif test == "brazilian":
        typer.echo(f"Brazilian sigma_t {_value(summary, 'brazilian_pa', 1e-6, 'MPa')} (peak force "
                   f"{_value(summary, 'force_peak_n', 1e-3, 'kN')}, centre circle "
                   f"{_value(summary, 'tensile_circle_pa', 1e-6, 'MPa')})  first cracks at r/D "
                   f"{_value(summary, 'first10_r_over_d', digits=3)} (first 10), "
                   f"{_value(summary, 'first5pct_r_over_d', digits=3)} (first 5%): "
                   f"{'split from the centre' if summary.get('split_from_centre') else 'not from the centre'}"
                   )  # fmt: skip
    elif test == "biaxial":
        typer.echo(f"sigma_3 {_value(summary, 'confining_pa', 1e-6, 'MPa')}: peak q "
                   f"{_value(summary, 'peak_deviatoric_pa', 1e-6, 'MPa')}, sigma_1 at peak "
                   f"{_value(summary, 'sigma1_at_peak_pa', 1e-6, 'MPa')}  E {_value(summary, 'young_pa', 1e-9, 'GPa')}"
                   f"  nu {_value(summary, 'poisson', digits=3)}  strain at peak "
                   f"{_value(summary, 'strain_at_peak', 100, '%')}  lateral stress error "
                   f"{_value(summary, 'lateral_stress_error_max', 100, '%', 3)}  dilatancy from strain "
                   f"{_value(summary, 'dilatancy_onset_strain', 100, '%', 3)}")  # fmt: skip
    else:
        typer.echo(f"sigma_t {_value(summary, 'tensile_pa', 1e-6, 'MPa')} (grips "
                   f"{_value(summary, 'tensile_grip_pa', 1e-6, 'MPa')})  strain at peak "
                   f"{_value(summary, 'strain_at_peak', 100, '%')}")  # fmt: skip
    frag = summary["fragments"]
    typer.echo(f"cracks: {summary['cracks_tension']} tension, {summary['cracks_shear']} shear; {frag} "
               f"fragment{'' if frag == 1 else 's'}; {summary['steps']} steps in {summary['seconds']:.1f} s; max step "
               f"strain rate {summary['max_step_strain_rate']:.3g}; stopped by {summary['stop_reason']}")  # fmt: skip
    for key, why in summary.get("not_valid_because", {}).items():
        typer.echo(f"not valid: {key}: {why}")
    if "rate_change" in summary and summary["rate_change"] is not None:
        typer.echo(f"rate check: half speed changes the peak by {100 * summary['rate_change']:+.2f}%")


def _lab_command(test):
    def command(
        specimen: Path = typer.Argument(..., help="Specimen file (HDF5, from `rockdem specimen`)."),
        out: Path = typer.Option(..., "-o", "--out", help="Run file to write (HDF5)."),
        sets: list[str] | None = typer.Option(None, "--set", "-s", help="name=value: fj_* or a test parameter."),
        material: Path | None = typer.Option(None, "--material", help="TOML of fj_* values (with units)."),
        stop_fraction: str | None = typer.Option(None, "--stop-fraction", help="Post-peak stop fraction (0.9)."),
        speed: str | None = typer.Option(None, "--speed", help="Platen/grip speed each, e.g. 5mm/s (default)."),
        grip_thickness: str | None = typer.Option(
            None, "--grip-fraction", "--grip-thickness", hidden=test != "tension",
            help="Tension grips' thickness: grip_fraction of H (0.05) or a length (5mm).",
        ),
        circle_size: str | None = typer.Option(
            None, "--circle-fraction", "--circle-size", help="Circle diameter: circle_fraction of W (0.8) or a length."
        ),
        max_strain: str | None = typer.Option(None, "--max-strain", help="Stop at this strain anyway (0.02)."),
        checkpoint_every: int | None = typer.Option(
            50000, "--checkpoint-every", help="Steps between checkpoints (0: none)."
        ),
        snapshot_every: int | None = typer.Option(None, "--snapshot-every", help="Steps between snapshots."),
        sample_every: int | None = typer.Option(None, "--sample-every", help="Steps between samples (100)."),
        threads: int | None = typer.Option(None, "--threads", help="Numba threads (default: all cores)."),
        check_rate: bool = typer.Option(False, "--check-rate", help="Rerun at half speed; report the change."),
        force: bool = typer.Option(False, "--force", help="Start a test that is far from quasi-static or too long."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON object only."),
        confining: str | None = typer.Option(None, "--confining", hidden=test != "biaxial",
                                             help="Confining stress sigma_3, e.g. 5MPa (required)."),
    ):
        from ..labtests.job import make_job

        try:
            if confining is not None and test != "biaxial":
                raise ValueError("--confining: only the biaxial test has a confining stress")
            if grip_thickness is not None and test != "tension":
                raise ValueError("--grip-fraction: only the tension test has grips")
            spec, test_p, mat = _prepare(specimen, out, sets, material, stop_fraction, speed, grip_thickness,
                                         circle_size, max_strain, checkpoint_every, snapshot_every,
                                         sample_every, confining)  # fmt: skip
            use_threads(threads)
            info = {"specimen_path": str(Path(specimen).resolve())}
            job = make_job(test, spec, test_p, mat, out=out, check_rate=check_rate, specimen_info=info, force=force)
        except ValueError as exc:
            fail(str(exc))
        execute(lambda progress, warn: job.run(progress=progress, on_warning=warn), out)
        _print_result(test, job.summary(), json_out, out)

    command.__doc__ = {
        "ucs": "Unconfined compression test: UCS, E, nu, crack stresses, cracks, fragments.",
        "tension": "Direct tension test: tensile strength (circle and grips), cracks, fragments.",
        "brazilian": "Brazilian (splitting) test of a disk: sigma_t = 2F/(pi D t), where the first cracks formed.",
        "biaxial": "Biaxial test at a confining stress: peak deviatoric stress, E, nu, dilatancy, servo error.",
    }[test]
    return command


def register(app):
    app.command("ucs")(_lab_command("ucs"))
    app.command("tension")(_lab_command("tension"))
    app.command("brazilian")(_lab_command("brazilian"))
    app.command("biaxial")(_lab_command("biaxial"))

    @app.command("resume")
    def resume_cmd(
        run_file: Path = typer.Argument(..., help="Run file of a killed lab-test run."),
        threads: int | None = typer.Option(None, "--threads", help="Numba threads (default: all cores)."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON object only."),
    ):
        """Finish a killed lab-test run from its last checkpoint (bit-identical to an uninterrupted run)."""
        from ..labtests.job import load_job

        try:
            job = load_job(run_file)
            use_threads(threads)
        except ValueError as exc:
            fail(str(exc))
        if job.complete:
            typer.echo(f"{run_file}: the run is already complete", err=True)
        else:
            execute(lambda progress, warn: job.run(progress=progress, on_warning=warn), run_file)
        _print_result(job.test, job.summary(), json_out, run_file)
