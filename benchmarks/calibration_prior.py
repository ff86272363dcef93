"""The validation calibration from a study (``rockdem calibrate --prior``), against the same without it.

    python benchmarks/calibration_prior.py --out DIR [--width 3.2cm --height 6.4cm | --full] [--no-baseline]
                                           [--jaws flat|curved] [--fa DEG]
                                           [--grid-emod 6GPa,10GPa --grid-coh 6MPa,12MPa --grid-ten 3MPa,6MPa]

1. The prior study: ``rockdem study run`` of a grid around the validation case (fj_emod x fj_coh x fj_ten, two
   values each; fj_kratio 2.5, fj_fa 30 deg, fj_fric 0.5, fj_nr 4 held: the preset's) on the thesis-calibration
   preset, seed 1, with compression and Brazilian tests (the disk: thesis-calibration-disk with the same
   overrides). By default at the reduced size of docs/genesis.md's mortar calibration (3.2 x 6.4 cm, W / R_mean
   40, a 3.2 cm disk); ``--full``: the full size (a compression test 3-4 minutes on one core, the study of
   8 points about 17 minutes on 2 cores).
2. The validation case, ``rockdem calibrate --ucs 29.24MPa --young 9.3GPa --brazilian 3.41MPa --prior STUDY``,
   on the study's own seed-1 specimens (the rectangle and the disk: the study and the calibration share the
   packing, the use the prior is meant for: a study on the calibration's specimen).
3. Unless ``--no-baseline``: the same calibration without ``--prior`` (the default sequential mode).

``--jaws curved`` loads every Brazilian test of the study and the calibrations with the ISRM curved jaws
(``--set jaws=curved``; docs/labtests.md) instead of flat platens. ``--fa DEG`` holds fj_fa at DEG (the study's
[fixed] and the calibrations' ``--set``) instead of the preset's 30 deg: fj_fa shifts the ratio sigma_B / UCS
and the crushing boundary of the disks (docs/studies.md section 2, "What fj_fa does to a disk").

Prints one JSON line per step: wall seconds, the machine load over it (benchmarks/timing.py), and for the
calibrations the simulations (per-test records), parameter sets, final errors and parameters, converged.
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from timing import machine_load  # noqa: E402

TARGETS = ["--ucs", "29.24MPa", "--young", "9.3GPa", "--brazilian", "3.41MPa"]


def rockdem(*args):
    """Run the CLI; (exit code, last stdout line parsed as JSON or None, wall seconds, load)."""
    load0 = machine_load(children=True)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "rockdem.cli", *map(str, args)], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    load = machine_load(load0, threads=2, children=True)  # the CLI's CPU time, 2 cores
    lines = [ln for ln in r.stdout.strip().splitlines() if ln.startswith("{")]
    if r.returncode not in (0, 1):
        sys.stderr.write(r.stderr)
    return r.returncode, json.loads(lines[-1]) if lines else None, wall, load


def grid_toml(args):
    lines = ['[study]', 'preset = "thesis-calibration"', 'tests = ["ucs", "brazilian"]', 'seeds = [1]', '[grid]',
             f"fj_emod = {json.dumps(args.grid_emod.split(','))}", f"fj_coh = {json.dumps(args.grid_coh.split(','))}",
             f"fj_ten = {json.dumps(args.grid_ten.split(','))}", '[fixed]', f'jaws = "{args.jaws}"']  # fmt: skip
    if args.fa is not None:
        lines.append(f"fj_fa = {args.fa}")
    if not args.full:
        lines += [f'width = "{args.width}"', f'height = "{args.height}"']
    return "\n".join(lines) + "\n"


def study_specimens(study):
    """(rectangle, disk) specimen files of the study (seed 1)."""
    from rockdem.io.specimen_file import load_specimen

    by_shape = {load_specimen(p).shape: p for p in sorted((study / "specimens").glob("*.h5"))}
    return by_shape["rectangle"], by_shape["disk"]


def calibration_row(name, code, res, wall, load):
    row = {"run": name, "exit_code": code, "wall_s": round(wall, 1), "load": load}
    if res:
        row.update({k: res.get(k) for k in ("converged", "simulations", "parameter_sets", "errors", "parameters",
                                            "message")})  # fmt: skip
        if "prior" in res:
            row["first_guess"] = res["prior"]["first_guess"]
            row["outside_grid"] = res["prior"]["outside_grid"]
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--width", default="3.2cm")
    ap.add_argument("--height", default="6.4cm")
    ap.add_argument("--full", action="store_true", help="the full-size thesis-calibration specimens")
    ap.add_argument("--grid-emod", default="6GPa,10GPa")
    ap.add_argument("--grid-coh", default="6MPa,12MPa")
    ap.add_argument("--grid-ten", default="3MPa,6MPa")
    ap.add_argument("--max-sims", type=int, default=30)
    ap.add_argument("--no-baseline", action="store_true")
    ap.add_argument("--jaws", choices=("flat", "curved"), default="flat")
    ap.add_argument("--fa", type=float, default=None, help="hold fj_fa at this angle [deg] (default: the preset's)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    grid = args.out / "grid.toml"
    grid.write_text(grid_toml(args))
    study = args.out / "study"
    code, res, wall, load = rockdem("study", "run", grid, "-o", study, "--workers", 2, "--json")
    print(json.dumps({"run": "study", "exit_code": code, "wall_s": round(wall, 1), "load": load,
                      "tasks": (res or {}).get("total"), "failed": (res or {}).get("failed")}), flush=True)
    rect, disk = study_specimens(study)
    spec = ["--specimen", rect, "--disk-specimen", disk, "--max-sims", args.max_sims, "--set", f"jaws={args.jaws}",
            "--json", *(["--set", f"fj_fa={args.fa}"] if args.fa is not None else [])]
    print(json.dumps(calibration_row("calibrate --prior", *rockdem("calibrate", *TARGETS, *spec, "--prior", study,
                                                                  "-o", args.out / "cal-prior"))), flush=True)
    if not args.no_baseline:
        print(json.dumps(calibration_row("calibrate (no prior, sequential)", *rockdem(
            "calibrate", *TARGETS, *spec, "-o", args.out / "cal-base"))), flush=True)


if __name__ == "__main__":
    main()
