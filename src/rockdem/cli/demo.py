"""``rockdem demo``: a specimen, a compression and a direct tension test, their reports.

    rockdem demo [-o DIR] [--quick] [--seed N] [--threads N] [--json]

Into DIR (default ./demo-output/):

- ``material.toml``: the thesis material the demo uses (fj_emod 20 GPa, fj_kratio 2,
  fj_ten 4 MPa, fj_coh 10 MPa; the other fj_* from the specimen preset);
- ``specimen.h5``: the ``small`` genesis preset with a fixed seed (``--seed``, 1);
- ``ucs.h5``, ``tension.h5``: the run files (docs/run-file.md) of `rockdem ucs` / `rockdem tension`
  at 5 mm/s per platen or grip, stopped at 90% of the peak after it;
- ``ucs_report/index.html``, ``tension_report/index.html``: the reports (`rockdem report`);
- ``ucs_vtk/``, ``tension_vtk/``: ParaView files (`rockdem vtk`);
- ``index.html``: one page linking everything with the macro properties.

It prints those paths and the macro properties (UCS, E, nu, sigma_ci, sigma_cd, sigma_t,
UCS / sigma_t, cracks, fragments). ``--quick`` (the test suite's smoke run) loads ten
times faster and stops at 0.3% strain: the files are the same kinds, the numbers are not
the material's. The quasi-static warning limit (1.1e-8 for a 100 mm specimen) is scaled
with the specimen height, as docs/labtests.md explains (a 20 mm specimen equilibrates in
a fifth of the steps).
"""

import html
import json
import math
import time
from pathlib import Path
from typing import Optional

import typer

from .common import emit_json, execute, fail, use_threads

MATERIAL_TOML = """# The demo's flat-joint material: a thesis material, one point of the thesis's parametric
# grid (Table 3.1). The other fj_* (friction angle, friction, elements per joint) are the
# specimen preset's. Use it with: rockdem ucs SPECIMEN.h5 --material material.toml -o RUN.h5
[material]
name = "rockdem demo (thesis material)"
fj_emod = "20GPa"   # effective modulus E* of the joints (and of the linear contacts)
fj_kratio = 2       # normal / shear stiffness ratio
fj_ten = "4MPa"     # tensile strength of the bonded elements
fj_coh = "10MPa"    # cohesion of the bonded elements
"""
PRESET = "small"
SEED = 1


def _make_specimen(seed):
    """The genesis preset (public API): rockdem.genesis.make_preset_specimen."""
    from ..genesis import make_preset_specimen

    return make_preset_specimen(PRESET, seed=seed)


def _fmt(v, scale=1.0, unit="", digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    return f"{v * scale:.{digits}g}{(' ' + unit) if unit else ''}"


def macro_lines(ucs, ten):
    """The printed macro properties, as (label, text) pairs."""
    rows = [
        ("UCS", _fmt(ucs.get("ucs_pa"), 1e-6, "MPa")),
        ("E (tangent at 50%)", _fmt(ucs.get("young_pa"), 1e-9, "GPa")),
        ("nu", _fmt(ucs.get("poisson"))),
        ("E, nu (measurement circle)", f"{_fmt(ucs.get('young_circle_pa'), 1e-9, 'GPa')}, "
                                       f"{_fmt(ucs.get('poisson_circle'))}"),  # fmt: skip
        ("strain at peak (ucs)", _fmt(ucs.get("strain_at_peak"), 100, "%")),
        ("sigma_ci, sigma_cd", f"{_fmt(ucs.get('sigma_ci_pa'), 1e-6, 'MPa')}, "
                               f"{_fmt(ucs.get('sigma_cd_pa'), 1e-6, 'MPa')}"),  # fmt: skip
        ("sigma_t (circle; grips)", f"{_fmt(ten.get('tensile_pa'), 1e-6, 'MPa')}; "
                                    f"{_fmt(ten.get('tensile_grip_pa'), 1e-6, 'MPa')}"),  # fmt: skip
        ("UCS / sigma_t", _fmt(ucs["ucs_pa"] / ten["tensile_pa"] if ucs.get("ucs_pa") and ten.get("tensile_pa")
                               else None, digits=3)),  # fmt: skip
        ("cracks (ucs: tension/shear)", f"{ucs.get('cracks_tension')}/{ucs.get('cracks_shear')}, "
                                        f"{ucs.get('fragments')} fragments"),  # fmt: skip
        ("cracks (tension: tension/shear)", f"{ten.get('cracks_tension')}/{ten.get('cracks_shear')}, "
                                            f"{ten.get('fragments')} fragments"),  # fmt: skip
    ]
    return rows


def _index_html(out, spec, rows, runs, seconds, quick):
    items = "".join(f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td></tr>" for a, b in rows)
    links = "".join(f"<li>{html.escape(t)}: <a href='{t}_report/index.html'>report</a>, "
                    f"<a href='{t}.h5'>run file</a>, <a href='{t}_vtk/{t}.pvd'>ParaView (.pvd)</a></li>"
                    for t in runs)  # fmt: skip
    note = ("<p><b>--quick</b>: a smoke run (fast loading, stopped early); the numbers are not the material's.</p>"
            if quick else "")  # fmt: skip
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>rockdem demo</title>
<style>body{{font-family:system-ui,sans-serif;margin:2em auto;max-width:900px}}td{{padding:2px 10px;
border-bottom:1px solid #eee}}</style></head><body><h1>rockdem demo</h1>{note}
<p>Specimen: the <code>{PRESET}</code> preset, {spec.n_balls} balls, {spec.n_bonds} flat joints,
{spec.width * 1e3:.3g} x {spec.height * 1e3:.3g} mm (<a href="specimen.h5">specimen.h5</a>).
Material: <a href="material.toml">material.toml</a> (fj_emod 20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa).
Total time {seconds:.0f} s.</p><ul>{links}</ul><h2>Macro properties</h2><table>{items}</table></body></html>
"""


def register(app):
    @app.command("demo")
    def demo(
        out: Path = typer.Option(Path("demo-output"), "-o", "--out", help="Output folder (default ./demo-output)."),
        quick: bool = typer.Option(False, "--quick", help="Smoke run: fast loading, stops early (tests)."),
        seed: int = typer.Option(SEED, "--seed", help="Packing seed of the specimen preset."),
        threads: Optional[int] = typer.Option(None, "--threads", help="Numba threads (default: all cores)."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON object (paths, macro properties)."),
    ):
        """Demo: make a specimen, run compression and direct tension with a thesis material, write reports."""
        from ..io.atomic import atomic_write_text

        if out.exists() and not out.is_dir():
            fail(f"output {str(out)!r} exists and is not a directory")
        try:
            use_threads(threads)
        except ValueError as exc:
            fail(str(exc))
        from ..io.specimen_file import save_specimen
        from ..io.vtk import export_run
        from ..labtests import load_material, run_labtest
        from ..plot.report import write_run_report

        say = (lambda msg: typer.echo(msg, err=True)) if json_out else typer.echo
        t0 = time.perf_counter()
        out.mkdir(parents=True, exist_ok=True)
        mat_path = out / "material.toml"
        atomic_write_text(mat_path, MATERIAL_TOML)
        material = load_material(mat_path)
        say(f"specimen: preset {PRESET!r}, seed {seed} ...")
        spec = _make_specimen(seed)
        spec_path = out / "specimen.h5"
        save_specimen(spec, spec_path)
        say(f"  {spec.n_balls} balls, {spec.n_bonds} flat joints, {spec.width * 1e3:.3g} x {spec.height * 1e3:.3g} mm"
            f" -> {spec_path} ({time.perf_counter() - t0:.1f} s)")  # fmt: skip
        h = spec.height if spec.height > 0 else 0.1
        params = {"speed": "5mm/s", "stop_fraction": 0.9, "quasi_static_limit": 1.1e-8 * 0.1 / h}
        if quick:  # ten times faster: a smoke run, so the quasi-static warning is off
            params.update(speed="50mm/s", max_strain=0.003, sample_every=50, quasi_static_limit=1.0)
        summaries, paths = {}, {}
        for test in ("ucs", "tension"):
            t1 = time.perf_counter()
            say(f"{test}: running ...")
            run_path = out / f"{test}.h5"
            job = execute(lambda progress, warn, test=test, run_path=run_path: run_labtest(
                test, spec, params, material, out=run_path, specimen_info={"specimen_path": str(spec_path.resolve())},
                progress=progress, on_warning=warn), run_path, show_progress=not json_out)  # fmt: skip
            summaries[test] = job.summary()
            rep = write_run_report(run_path, out / f"{test}_report")
            vtk = export_run(run_path, out / f"{test}_vtk")
            paths[test] = {"run": str(run_path), "report": str(rep["html"]), "pvd": str(vtk["pvd"])}
            say(f"  {summaries[test]['steps']} steps in {time.perf_counter() - t1:.1f} s -> {run_path}")
        rows = macro_lines(summaries["ucs"], summaries["tension"])
        seconds = time.perf_counter() - t0
        index = out / "index.html"
        atomic_write_text(index, _index_html(out, spec, rows, ("ucs", "tension"), seconds, quick))
        result = {"dir": str(out), "index": str(index), "specimen": str(spec_path), "material": str(mat_path),
                  "runs": paths, "ucs": summaries["ucs"], "tension": summaries["tension"], "seconds": seconds,
                  "quick": quick}  # fmt: skip
        if json_out:
            emit_json(json.loads(json.dumps(result, default=str)))
            return
        typer.echo("")
        typer.echo("macro properties" + (" (--quick: a smoke run, not the material's values)" if quick else "") + ":")
        width = max(len(a) for a, _ in rows)
        for a, b in rows:
            typer.echo(f"  {a:<{width}}  {b}")
        typer.echo("")
        typer.echo(f"reports:  {paths['ucs']['report']}")
        typer.echo(f"          {paths['tension']['report']}")
        typer.echo(f"ParaView: {paths['ucs']['pvd']}, {paths['tension']['pvd']}")
        typer.echo(f"overview: {index}")
        typer.echo(f"done in {seconds:.0f} s")
