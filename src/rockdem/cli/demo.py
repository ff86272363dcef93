"""``rockdem demo``: a specimen, a compression and a direct tension test, their reports and viewers.

    rockdem demo [-o DIR] [--quick] [--seed N] [--threads N] [--json]

Into DIR (default ./demo-output/):

- ``material.toml``: the thesis material the demo uses (fj_emod 20 GPa, fj_kratio 2,
  fj_ten 4 MPa, fj_coh 10 MPa; the other fj_* from the specimen preset);
- ``specimen.h5``: the ``small`` genesis preset's packing (radii 0.30-0.40 mm) made
  3 cm x 6 cm (about 4,200 balls, big enough for a shear fracture to form), fixed seed
  (``--seed``, 1);
- ``ucs.h5``, ``tension.h5``: the run files (docs/run-file.md) of `rockdem ucs` / `rockdem tension`
  at 5 mm/s per platen or grip, stopped at 90% of the peak after it, with about 50
  snapshots each (``snapshot_every``) for the viewer;
- ``ucs_report/``, ``tension_report/``: the reports (`rockdem report`): ``index.html``, the
  figures and ``viewer.html``, the interactive run viewer;
- ``ucs_vtk/``, ``tension_vtk/``: ParaView files (`rockdem vtk`);
- ``index.html``: the overview: figure thumbnails linking to the reports and viewers, and
  the macro properties.

It prints those paths and the macro properties (UCS, E, nu, sigma_ci, sigma_cd, sigma_t,
UCS / sigma_t, cracks, fragments). About a minute on 2 cores (docs/report-and-vtk.md).
``--quick`` (the test suite's smoke run) uses the 1 cm x 2 cm ``small`` preset as it is,
loads ten times faster and stops at 0.3% strain: the files are the same kinds, the
numbers are not the material's. The quasi-static warning limit (1.1e-8 for a 100 mm
specimen) is scaled with the specimen height, as docs/labtests.md explains (a 60 mm
specimen equilibrates in 60% of the steps).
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
SIZE = {"width": "3cm", "height": "6cm"}  # the demo's specimen: the small preset's packing, bigger
SEED = 1
# steps between snapshots: about 50 per test on the demo specimen (ucs ~180,000 steps, tension ~15,000),
# about 15 on the --quick runs
SNAPSHOT_EVERY = {"ucs": 4000, "tension": 300}
QUICK_SNAPSHOT_EVERY = {"ucs": 1000, "tension": 100}


def _make_specimen(seed, quick):
    """The genesis preset (public API: rockdem.genesis.make_preset_specimen), at the demo's size unless quick."""
    from ..genesis import make_preset_specimen

    return make_preset_specimen(PRESET, seed=seed, overrides=None if quick else SIZE)


def _count(n, word):
    """'1 fragment', '3 fragments'."""
    return f"{n} {word}{'' if n == 1 else 's'}"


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
        # one crack per broken joint element (docs/model.md 5), so a specimen can have more cracks than joints
        ("element cracks (ucs: tension/shear)", f"{ucs.get('cracks_tension')}/{ucs.get('cracks_shear')}, "
                                                f"{_count(ucs.get('fragments'), 'fragment')}"),  # fmt: skip
        ("element cracks (tension: tension/shear)", f"{ten.get('cracks_tension')}/{ten.get('cracks_shear')}, "
                                                    f"{_count(ten.get('fragments'), 'fragment')}"),  # fmt: skip
    ]
    return rows


CSS = """body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1100px;color:#222;padding:0 1em}
h1{font-size:1.6em}h2{font-size:1.2em;border-bottom:1px solid #ddd;margin-top:1.5em}
.tests{display:flex;flex-wrap:wrap;gap:2em}.test{flex:1 1 460px}.thumbs{display:flex;gap:0.8em;align-items:flex-start}
.thumbs img{height:260px;border:1px solid #ddd}.thumbs figure{margin:0}.thumbs figcaption{font-size:12px;color:#555}
a.button{display:inline-block;background:#1565c0;color:#fff;padding:0.35em 0.9em;border-radius:4px;
text-decoration:none;margin:0.4em 0.6em 0.4em 0}td{padding:2px 10px;border-bottom:1px solid #eee}.note{color:#555}"""


def _index_html(out, spec, rows, runs, seconds, quick):
    """The overview page: per test, figure thumbnails linking to the report and the viewer; the properties."""
    items = "".join(f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td></tr>" for a, b in rows)
    names = {"ucs": "Unconfined compression", "tension": "Direct tension"}
    cards = []
    for t in runs:
        thumbs = "".join(
            f"<figure><a href='{t}_report/index.html'><img src='{t}_report/{png}.png' alt='{cap}'></a>"
            f"<figcaption>{cap}</figcaption></figure>"
            for png, cap in (("specimen_cracks", "cracks at the end (red tension, black shear)"),
                             ("stress_strain", "stress, cracks and stages against strain"))
            if (out / f"{t}_report" / f"{png}.png").exists())  # fmt: skip
        cards.append(f"<div class='test'><h2>{names.get(t, t)}</h2>"
                     f"<a class='button' href='{t}_report/viewer.html'>open the viewer</a>"
                     f"<a href='{t}_report/index.html'>report</a> &middot; <a href='{t}.h5'>run file</a> &middot; "
                     f"<a href='{t}_vtk/{t}.pvd'>ParaView (.pvd)</a><div class='thumbs'>{thumbs}</div></div>")
    note = ("<p><b>--quick</b>: a smoke run (fast loading, stopped early); the numbers are not the material's.</p>"
            if quick else "")  # fmt: skip
    return f"""<!doctype html><html lang="en"><head><meta charset="utf-8"><title>rockdem demo</title>
<link rel="icon" href="data:,"><style>{CSS}</style></head><body><h1>rockdem demo</h1>{note}
<p>Specimen: the <code>{PRESET}</code> preset's packing, {spec.n_balls:,d} balls, {spec.n_bonds:,d} flat joints,
{spec.width * 1e3:.3g} mm x {spec.height * 1e3:.3g} mm (<a href="specimen.h5">specimen.h5</a>).
Material: <a href="material.toml">material.toml</a> (fj_emod 20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa).
Both tests load at 5 mm/s per platen or grip{" (--quick: 50 mm/s)" if quick else ""}. Total time {seconds:.0f} s.</p>
<p class="note">The viewer plays through the test's snapshots: the specimen with the cracks as they form,
fragments and stresses, and a cursor on the stress-strain and crack-count curves. Each page works offline.</p>
<div class="tests">{"".join(cards)}</div>
<h2>Macro properties</h2><table>{items}</table></body></html>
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
        size = "" if quick else f" at {SIZE['width']} x {SIZE['height']}"
        say(f"specimen: preset {PRESET!r}{size}, seed {seed} ...")
        spec = _make_specimen(seed, quick)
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
            tp = {**params, "snapshot_every": (QUICK_SNAPSHOT_EVERY if quick else SNAPSHOT_EVERY)[test]}
            job = execute(lambda progress, warn, test=test, run_path=run_path, tp=tp: run_labtest(
                test, spec, tp, material, out=run_path, specimen_info={"specimen_path": str(spec_path.resolve())},
                progress=progress, on_warning=warn), run_path, show_progress=not json_out)  # fmt: skip
            summaries[test] = job.summary()
            t2 = time.perf_counter()
            rep = write_run_report(run_path, out / f"{test}_report")
            vtk = export_run(run_path, out / f"{test}_vtk")
            paths[test] = {"run": str(run_path), "report": str(rep["html"]), "viewer": str(rep["viewer"]),
                           "pvd": str(vtk["pvd"])}  # fmt: skip
            say(f"  {summaries[test]['steps']} steps in {t2 - t1:.1f} s -> {run_path}; report, viewer and "
                f"ParaView files in {time.perf_counter() - t2:.1f} s")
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
        typer.echo(f"viewers:  {paths['ucs']['viewer']}")
        typer.echo(f"          {paths['tension']['viewer']}")
        typer.echo(f"ParaView: {paths['ucs']['pvd']}, {paths['tension']['pvd']}")
        typer.echo(f"overview: {index}")
        typer.echo(f"done in {seconds:.0f} s")
