"""``rockdem specimen PRESET|CONFIG.toml [--seed N] [--set name=value ...] -o FILE.h5 [--json]``.

Makes a specimen (docs/genesis.md) and saves it (docs/specimen-file.md). Bad input
(unknown preset or parameter, R_min > R_max, porosity outside (0, 1), a specimen
smaller than a few ball diameters, an unreadable config) is reported as
``error: ...`` on stderr with exit code 2, and no file is written.
"""

from pathlib import Path
from typing import List, Optional

import typer

from .common import check_output_file, emit_json, fail, parse_sets

JSON_KEYS = ("balls", "porosity", "coordination", "bonds", "bonds_per_ball", "gap_ratio", "bulk_density",
             "pressure_pa")  # fmt: skip


def read_source(source):
    """The raw configuration of ``source``: a preset name or a TOML file (ValueError if neither)."""
    from ..genesis.presets import preset_names, preset_raw

    path = Path(source)
    looks_like_file = path.suffix.lower() == ".toml" or path.exists() or "/" in source
    if not looks_like_file:
        if source not in preset_names():
            raise ValueError(f"unknown preset {source!r}; known presets: {', '.join(preset_names())} "
                             f"(or give a CONFIG.toml)")  # fmt: skip
        preset_raw(source)
        return {"preset": source}
    if not path.exists():
        raise ValueError(f"config file {source!r} does not exist")
    if not path.is_file():
        raise ValueError(f"config file {source!r} is not a file")
    import tomllib

    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {source!r} is not valid TOML ({exc})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"config file {source!r} cannot be read ({exc})") from None
    for table in raw.get("fractures") or []:  # a fracture CSV is found next to its config file
        if isinstance(table, dict) and isinstance(table.get("csv"), str) and not Path(table["csv"]).is_absolute():
            table["csv"] = str(path.parent / table["csv"])
    return raw


def summary_lines(spec, out):
    """The human summary (list of lines)."""
    st = spec.meta.get("stats", {})
    gen = spec.meta.get("generator", {})
    lines = []
    label = spec.meta.get("preset") or "config"
    lines.append(f"specimen {label} (seed {spec.meta.get('seed')}) -> {out}")
    size = (f"{spec.width * 1e3:.4g} mm disk" if spec.shape == "disk"
            else f"{spec.width * 1e3:.4g} x {spec.height * 1e3:.4g} mm rectangle")  # fmt: skip
    lines.append(f"  {st['balls']} balls in a {size}, {st['bonds']} flat joints ({st['bonds_per_ball']:.3f} per ball)")
    if st.get("gap_ratio") is not None:
        lines.append(f"  installation gap {st['gap'] * 1e3:.4g} mm = {st['gap_ratio']:.3f} R_mean "
                     f"(R_mean {st['radius_mean_nominal'] * 1e3:.4g} mm nominal)")  # fmt: skip
    lines.append(f"  porosity {st['porosity']:.4f}, bulk density {st['bulk_density']:.1f} kg/m^3, "
                 f"coordination {st['coordination']:.3f}")  # fmt: skip
    pm = gen.get("genesis", {}).get("pressure")
    if st.get("pressure_error") is not None and pm:
        lines.append(f"  packing pressure {st['pressure_pa'] / 1e3:.5g} kPa (P_m {pm / 1e3:.4g} kPa, "
                     f"{100 * st['pressure_error']:+.2f}%), unbalanced-force ratio {st['packing_ratio']:.2g}, "
                     f"{st['packing_steps']} minimiser steps")  # fmt: skip
    lines.append(f"  fabric anisotropy {st['fabric_anisotropy']:.4f} (interior; {st['fabric_anisotropy_all']:.4f} "
                 f"all contacts), {st['few_contacts']} balls with < 2 contacts, "
                 f"{st['few_bonds']} with < 2 bonds")  # fmt: skip
    if "fractures" in st:
        lines.append(f"  {st['fractures']} fractures ({st['fracture_length'] * 1e3:.4g} mm of traces, P21 "
                     f"{st['fracture_p21']:.4g} m/m^2), {st['smooth_joints']} smooth joints "
                     f"({st['smooth_joints_bonded']} bonded)")  # fmt: skip
    if len(st.get("phase_counts", [])) > 1:
        rows = zip(spec.phases, st["phase_counts"], st["phase_area_fractions"])
        fr = ", ".join(f"{p.get('name', i)} {c} balls ({100 * a:.1f}% of area)" for i, (p, c, a) in enumerate(rows))
        lines.append(f"  phases: {fr}")
    counts, edges = st.get("radius_hist_counts", []), st.get("radius_hist_edges", [])
    if counts:
        lines.append("  radius histogram [mm]:")
        top = max(counts) or 1
        for c, lo, hi in zip(counts, edges[:-1], edges[1:]):
            lines.append(f"    {lo * 1e3:.4f}-{hi * 1e3:.4f}  {'#' * int(round(30 * c / top)):<30} {c}")
    lines.append(f"  {st.get('seconds', 0):.1f} s, hash {spec.content_hash()}")
    return lines


def register(app):
    @app.command("specimen")
    def specimen(
        source: str = typer.Argument(..., metavar="PRESET|CONFIG.toml",
                                     help="A preset (thesis-parametric, thesis-calibration, thesis-calibration-disk, "
                                          "small, hex-lattice) or a TOML config (docs/genesis.md)."),  # fmt: skip
        out: Path = typer.Option(..., "-o", "--out", help="Specimen file to write (HDF5, .h5)."),
        seed: Optional[int] = typer.Option(None, "--seed", help="Packing seed (default: the config's, else 1)."),
        sets: Optional[List[str]] = typer.Option(None, "--set", "-s", help="name=value override, units allowed "
                                                 "(e.g. gap=0.2mm, fj_emod=10GPa); repeatable."),  # fmt: skip
        force: bool = typer.Option(False, "--force", help="Make a specimen larger than the size limit."),
        verbose: bool = typer.Option(False, "-v", "--verbose", help="Print the packing's progress on stderr."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON object only."),
    ):
        """Make a bonded specimen (PFC-style flat-joint genesis) and save it."""
        from ..genesis.pack import GenesisError, as_config, make_specimen, size_problem
        from ..io.specimen_file import save_specimen

        try:
            check_output_file(out)
            cfg = as_config(read_source(source), seed=seed, overrides=parse_sets(sets))
            problem = "" if force else size_problem(cfg)
            if problem:
                raise ValueError(problem + " (or force it: --force)")
        except ValueError as exc:
            fail(str(exc))
        say = (lambda msg: typer.echo(msg, err=True)) if verbose and not json_out else None
        try:
            spec = make_specimen(cfg, progress=say, force=True)
        except ValueError as exc:
            fail(str(exc))
        except GenesisError as exc:
            fail(f"genesis failed: {exc}", code=1)
        try:
            save_specimen(spec, out)
        except OSError as exc:
            fail(f"cannot write {str(out)!r}: {exc}")
        st = spec.meta["stats"]
        if json_out:
            row = {k: st[k] for k in JSON_KEYS}
            row.update({k: st[k] for k in ("fractures", "smooth_joints") if k in st})
            row["seconds"] = st["seconds"]
            row["hash"] = spec.content_hash()
            row["path"] = str(Path(out).resolve())
            emit_json(row)
        else:
            for line in summary_lines(spec, out):
                typer.echo(line)
