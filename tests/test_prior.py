"""``rockdem calibrate --prior STUDY_DIR``: a study's table as a response surface (rockdem.studies.prior).

A synthetic study directory in the real layout (study.json from a StudyDesign, summary.csv with the table's
columns) holds an analytic material: power laws, so ln(property / its parameter) is linear in the logs of the
parameters and the multilinear surface reproduces it exactly between the nodes. The first guess must then meet
the targets of the analytic model, the Jacobian equal its exponents, and a calibration against a fake evaluator
built from the same model converge in fewer simulations than without the prior.
"""

import csv
import json
import math

import numpy as np
import pytest

from rockdem.studies.calibrate import Calibration
from rockdem.studies.design import StudyDesign
from rockdem.studies.grid import Grid
from rockdem.studies.prior import ResponseSurface
from helpers import invoke as cli

GRID = {"fj_emod": [5e9, 10e9, 20e9], "fj_kratio": [1.5, 3.0], "fj_coh": [5e6, 10e6, 20e6], "fj_ten": [2e6, 4e6, 8e6]}
TRUE = {"fj_emod": 8.3e9, "fj_kratio": 2.2, "fj_coh": 12.7e6, "fj_ten": 3.1e6}  # inside the grid, off its nodes


def model(p, e_factor=1.0):
    """The analytic material (SI): E, UCS, sigma_t, the Brazilian strength, nu before the first crack."""
    k, c, t = p["fj_kratio"], p["fj_coh"], p["fj_ten"]
    return {"young_pa": e_factor * 1.1 * p["fj_emod"] * k**-0.1,
            "ucs_pa": 2.5 * c * (t / c) ** 0.2,
            "tensile_pa": 0.75 * t * (c / t) ** 0.05,
            "brazilian_pa": 0.9 * t * (c / t) ** 0.1 * k**0.05,
            "poisson_elastic": 0.05 + 0.1 * math.log(k)}  # fmt: skip


# d ln P / d ln p of the model (nu: d ln nu / d ln k = 0.1 / nu)
def analytic_jacobian(p):
    nu = model(p)["poisson_elastic"]
    return {("young", "fj_emod"): 1.0, ("young", "fj_kratio"): -0.1, ("young", "fj_coh"): 0.0, ("young", "fj_ten"): 0.0,
            ("ucs", "fj_coh"): 0.8, ("ucs", "fj_ten"): 0.2, ("ucs", "fj_emod"): 0.0, ("ucs", "fj_kratio"): 0.0,
            ("brazilian", "fj_ten"): 0.9, ("brazilian", "fj_coh"): 0.1, ("brazilian", "fj_kratio"): 0.05,
            ("brazilian", "fj_emod"): 0.0, ("poisson", "fj_kratio"): 0.1 / nu, ("poisson", "fj_emod"): 0.0,
            ("poisson", "fj_coh"): 0.0, ("poisson", "fj_ten"): 0.0}  # fmt: skip


KEY = {"young": "young_pa", "ucs": "ucs_pa", "tensile": "tensile_pa", "brazilian": "brazilian_pa",
       "poisson": "poisson_elastic"}  # fmt: skip


def write_study(d, grid=GRID, tests=("ucs", "brazilian"), props=None, drop=(), axes_extra=None):
    """A finished study in directory ``d``: study.json and summary.csv (``drop``: material ids without values)."""
    d.mkdir(parents=True, exist_ok=True)
    g = Grid({**grid, **(axes_extra or {})})
    design = StudyDesign("parametric", g, tests, base="small", seeds=[1])
    (d / "study.json").write_text(json.dumps({**design.to_dict(), "specimen_hash": None, "version": "test"}))
    cols = {"ucs": ["ucs_pa", "young_pa", "poisson_elastic"], "tension": ["tensile_pa"], "brazilian": ["brazilian_pa"]}
    props = props or [c for t in tests for c in cols.get(t, [])]
    rows = []
    for i, pt in enumerate(g.points()):
        mid = f"m{i:03d}"
        row = {"material": mid, **{(k + "_pa" if k != "fj_kratio" else k): v for k, v in pt.items()}, "seeds": 1}
        vals = model(pt)
        for c in props:
            row[f"{c}_mean"] = "" if mid in drop else vals[c]
            row[f"{c}_n"] = 0 if mid in drop else 1
        rows.append(row)
    with open(d / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return d


def targets_of(p, props=("young", "ucs", "brazilian", "poisson")):
    m = model(p)
    return {q: m[KEY[q]] for q in props}


START = {"fj_emod": 20e9, "fj_kratio": 2.0, "fj_coh": 10e6, "fj_ten": 4e6, "fj_fa": 30.0}


def test_first_guess_meets_the_analytic_targets(tmp_path):
    d = write_study(tmp_path / "study")
    t = targets_of(TRUE)
    s = ResponseSurface(d, t)
    guess, pred = s.first_guess(t, START)
    for k, v in TRUE.items():
        assert guess[k] == pytest.approx(v, rel=1e-7), k
    for k in t:
        assert pred[k] == pytest.approx(t[k], rel=1e-8), k
    # the surface at a node is the table's value; between nodes the analytic one (exact for power laws)
    node = {"fj_emod": 10e9, "fj_kratio": 3.0, "fj_coh": 5e6, "fj_ten": 8e6}
    for p in (node, TRUE):
        assert s.predict(p)["young"] == pytest.approx(model(p)["young_pa"], rel=1e-12)
        assert s.predict(p)["brazilian"] == pytest.approx(model(p)["brazilian_pa"], rel=1e-12)


def test_jacobian_equals_the_analytic_derivatives(tmp_path):
    d = write_study(tmp_path / "study")
    t = targets_of(TRUE)
    s = ResponseSurface(d, t)
    jac = s.jacobian(TRUE, list(TRUE))
    ref = analytic_jacobian(TRUE)
    for key, v in ref.items():
        assert jac[key] == pytest.approx(v, abs=1e-6), key


def test_outside_the_grid_the_ratio_keeps_its_edge_value(tmp_path):
    d = write_study(tmp_path / "study")
    s = ResponseSurface(d, targets_of(TRUE))
    far = {**TRUE, "fj_emod": 80e9, "fj_coh": 60e6}  # above the grid in fj_emod and fj_coh
    edge = {**TRUE, "fj_emod": 20e9, "fj_coh": 20e6}
    # E / fj_emod: the edge ratio (E proportional to fj_emod beyond the grid)
    assert s.predict(far)["young"] / 80e9 == pytest.approx(model(edge)["young_pa"] / 20e9, rel=1e-12)
    # UCS / fj_coh held at the fj_coh edge: proportional to fj_coh, its slope in fj_ten kept
    assert s.predict(far)["ucs"] / 60e6 == pytest.approx(model(edge)["ucs_pa"] / 20e6, rel=1e-12)
    jac = s.jacobian(far, ["fj_emod", "fj_coh", "fj_ten"])
    assert jac[("young", "fj_emod")] == pytest.approx(1.0)
    assert jac[("ucs", "fj_coh")] == pytest.approx(1.0)  # the clamped coordinate adds no slope
    assert jac[("ucs", "fj_ten")] == pytest.approx(0.2)
    assert s.record(targets_of(TRUE), far, {}, {}, {})["outside_grid"] == ["fj_emod", "fj_coh"]


def test_a_parameter_held_fixed_is_used_in_the_surface(tmp_path):
    """fj_kratio varied by the study, not calibrated (no nu target; fixed e.g. with --set): its value enters."""
    d = write_study(tmp_path / "study")
    held = {**START, "fj_kratio": 1.7}
    t = targets_of({**TRUE, "fj_kratio": 1.7}, ("young", "ucs", "brazilian"))
    guess, _ = ResponseSurface(d, t).first_guess(t, held)
    assert set(guess) == {"fj_emod", "fj_coh", "fj_ten"}
    for k in guess:
        assert guess[k] == pytest.approx(TRUE[k], rel=1e-7)


def test_missing_nodes_are_filled_from_a_neighbour(tmp_path):
    d = write_study(tmp_path / "study", drop=("m000", "m005"))
    s = ResponseSurface(d, targets_of(TRUE))
    assert s.filled["young"] == 2


def fake_evaluator(e_factor=1.0):
    def evaluate(test, params):
        m = model(params, e_factor)
        keys = {"ucs": ("young_pa", "ucs_pa", "poisson_elastic"), "brazilian": ("brazilian_pa",),
                "tension": ("tensile_pa",)}[test]  # fmt: skip
        return {k: m[k] for k in keys}

    return evaluate


def calibrate(study, targets, e_factor=1.0, prior=True):
    cal = Calibration(fake_evaluator(e_factor), targets, dict(START), tol=0.01, max_sims=40)
    if not prior:
        return cal.run_joint(), cal
    s = ResponseSurface(study, targets)
    start = cal.starting_values()
    guess, _ = s.first_guess(targets, start)
    jac = s.jacobian({**start, **guess}, list(guess))
    return cal.run_joint(jacobian=jac, start=guess), cal


@pytest.mark.parametrize("props", [("young", "ucs", "brazilian"), ("young", "ucs", "brazilian", "poisson")])
def test_calibration_from_the_prior_converges_at_once(tmp_path, props):
    d = write_study(tmp_path / "study")
    t = targets_of(TRUE, props)
    res, cal = calibrate(d, t)
    assert res["converged"], res
    assert res["simulations"] == 2  # one parameter set: one compression and one Brazilian test
    base, _ = calibrate(d, t, prior=False)
    assert base["simulations"] > res["simulations"]


def test_a_material_off_the_surface_is_corrected_in_few_steps(tmp_path):
    """The simulated material's E 4% above the study's (another packing): Broyden corrects the first guess."""
    d = write_study(tmp_path / "study")
    t = targets_of(TRUE, ("young", "ucs", "brazilian", "poisson"))
    res, cal = calibrate(d, t, e_factor=1.04)
    assert res["converged"], res
    sets = len({tuple(sorted(r["params"].items())) for r in cal.ev.records})
    assert sets <= 3
    base, _ = calibrate(d, t, e_factor=1.04, prior=False)
    assert base["simulations"] > res["simulations"]
    for k in ("fj_coh", "fj_ten", "fj_kratio"):
        assert res["parameters"][k] == pytest.approx(TRUE[k], rel=0.02)


# ---------------------------------------------------------------------------------------------- bad input
def test_bad_studies_are_refused(tmp_path):
    t = targets_of(TRUE, ("young", "ucs", "brazilian"))
    with pytest.raises(ValueError, match="does not exist"):
        ResponseSurface(tmp_path / "nope", t)
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="not a study directory"):
        ResponseSurface(tmp_path / "empty", t)
    d = write_study(tmp_path / "no-brazilian", tests=("ucs", "tension"))
    with pytest.raises(ValueError, match=r"no brazilian tests.*--tests ucs,brazilian"):
        ResponseSurface(d, t)
    d = write_study(tmp_path / "all-invalid", drop=tuple(f"m{i:03d}" for i in range(54)))
    with pytest.raises(ValueError, match="no usable young_pa"):
        ResponseSurface(d, t)
    d = write_study(tmp_path / "unfinished")
    (d / "summary.csv").unlink()
    with pytest.raises(ValueError, match="has not finished"):
        ResponseSurface(d, t)
    d = write_study(tmp_path / "genesis", axes_extra={"porosity": [0.1, 0.15]})
    with pytest.raises(ValueError, match="varies porosity"):
        ResponseSurface(d, t)


def test_cli_refuses_bad_prior_before_any_work(tmp_path):
    good = write_study(tmp_path / "study")
    base = ["calibrate", "--ucs", "29MPa", "--young", "9GPa", "--preset", "small"]
    cases = [
        (base + ["--brazilian", "3MPa", "--prior", tmp_path / "missing"], "does not exist"),
        (base + ["--tensile", "3MPa", "--prior", good], "no tension tests"),
        (base + ["--brazilian", "3MPa", "--prior", good, "--mode", "sequential"], "implies --mode joint"),
    ]
    for i, (args, msg) in enumerate(cases):
        out = tmp_path / f"out{i}"
        r = cli(*args, "-o", out)
        assert r.exit_code == 2, r.output
        lines = [ln for ln in r.output.strip().splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("error:") and msg in lines[0], r.output
        assert not out.exists()  # nothing made


def test_cli_records_the_prior(tmp_path):
    """A real calibration on the small preset from a synthetic study: the first guess is what runs first, and
    calibration.json records the study, the guess and the Jacobian (one parameter set: the budget is 2)."""
    study = write_study(tmp_path / "study")
    true = {**TRUE, "fj_kratio": 2.0}  # the small preset's fj_kratio, held (no nu target)
    t = targets_of(true, ("young", "ucs", "brazilian"))
    out = tmp_path / "cal"
    r = cli("calibrate", "--ucs", t["ucs"], "--young", t["young"], "--brazilian", t["brazilian"], "--preset", "small",
            "--prior", study, "--max-sims", 2, "--set", "speed=0.05", "--set", "sample_every=50", "--set",
            "max_steps=3000", "-o", out, "--json")  # fmt: skip
    assert r.exit_code in (0, 1), r.output
    rec = json.loads((out / "calibration.json").read_text())
    prior = rec["prior"]
    assert prior["study"] == str(study.resolve())
    guess = prior["first_guess"]
    for k in ("fj_emod", "fj_coh", "fj_ten"):
        assert guess[k] == pytest.approx(true[k], rel=1e-6)
    assert max(abs(e) for e in prior["predicted_errors"].values()) < 1e-8
    assert prior["jacobian"]["ucs"]["fj_ten"] == pytest.approx(0.2, abs=1e-6)
    assert rec["mode"] == "joint" and rec["simulations"] <= 2
    with open(out / "iterations.csv") as f:
        first = next(csv.DictReader(f))
    assert float(first["fj_emod"]) == pytest.approx(guess["fj_emod"], rel=1e-9)
    assert np.isfinite(rec["parameter_sets"])


# ---------------------------------------------------------------------- studies with Brazilian tests
def test_a_parametric_study_makes_a_disk_for_its_brazilian_tests(tmp_path):
    from pathlib import Path

    from rockdem.studies import presets
    from rockdem.studies.study import Study

    study = Study(tmp_path / "s", presets.parametric(quick=True, tests=("ucs", "brazilian")))
    gen = {t["id"]: t for t in study.genesis_tasks()}
    assert len(gen) == 2  # one rectangle and one disk (one seed, no genesis axis)
    for t in study.lab_tasks():
        raw = gen[Path(t["specimen"]).stem]["raw"]
        assert raw["specimen"].get("shape", "rectangle") == ("disk" if t["test"] == "brazilian" else "rectangle")
        assert raw["specimen"]["width"] == "1cm"  # small has no -disk preset: the disk's diameter is its width
    # a preset with a -disk preset: that one, with the point's genesis overrides
    d = StudyDesign("grid", Grid({"fj_coh": [5e6, 10e6]}, {"width": "3.2cm", "height": "6.4cm"}), ("ucs", "brazilian"),
                    base="thesis-calibration")  # fmt: skip
    p = d.points()[0]
    cfg = d.disk_config(p.genesis, p.seed)
    assert (cfg.shape, cfg.width, cfg.preset) == ("disk", pytest.approx(0.032), "thesis-calibration-disk")
    assert p.disk_specimen != p.specimen
    # without Brazilian tests nothing changes (no disk)
    assert presets.parametric(quick=True).points()[0].disk_specimen is None


def test_a_study_on_one_rectangle_refuses_brazilian_tests(tmp_path):
    from labtest_specimens import flat_specimen
    from rockdem.io.specimen_file import save_specimen

    spec = tmp_path / "rect.h5"
    save_specimen(flat_specimen(width=0.006, height=0.012), spec)
    r = cli("study", "parametric", "--specimen", spec, "--tests", "ucs,brazilian", "-o", tmp_path / "st")
    assert r.exit_code == 2, r.output
    assert r.output.strip().startswith("error: --tests brazilian: a Brazilian test needs a disk"), r.output
    assert len(r.output.strip().splitlines()) == 1
    assert not (tmp_path / "st").exists()
