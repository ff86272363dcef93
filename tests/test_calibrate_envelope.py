"""Friction-angle and cohesion targets (rockdem.studies.envelope_target) and the Brazilian and biaxial lab CSV
targets (rockdem.studies.labdata), on fake evaluators and written files; the command line's refusals.

The fake material below has an envelope that responds to fj_fric analytically (phi = PHI_REF (fj_fric /
0.5)^EXPO, an exponent unlike the calibration's first-step 0.3, so the secant steps must find it) and a cohesion
proportional to fj_coh (weakly coupled to fj_fric); its UCS is the envelope's C_0 = 2 c cos phi / (1 - sin phi),
so a UCS and a friction-angle target are consistent with a cohesion as they are for a fitted envelope.
"""

import math

import numpy as np
import pytest

from helpers import invoke as cli
from rockdem.analysis.envelope import mohr_coulomb_fit
from rockdem.studies import labdata
from rockdem.studies.calibrate import FRICTION_MAX_FACTOR, PROPERTIES, Calibration, check_targets
from rockdem.studies.calibration_run import make_evaluator, task_for
from rockdem.analysis.envelope import implied_ucs
from rockdem.studies.envelope_target import envelope_properties, parse_calibration_confinements

PHI_REF, EXPO = 50.0, 0.2  # the fake material's phi(fj_fric) [deg]
TRUE = {"fj_emod": 14e9, "fj_coh": 12e6, "fj_ten": 4.5e6, "fj_fric": 0.8}
START = {"fj_emod": 14e9, "fj_kratio": 2.5, "fj_coh": 3e6, "fj_ten": 4.5e6, "fj_fa": 30.0, "fj_fric": 0.5}


def fake(test, p):
    phi = PHI_REF * (p["fj_fric"] / 0.5) ** EXPO
    c = 0.4 * p["fj_coh"] * (1.0 + 0.1 * (p["fj_fric"] - 0.5))
    if test == "envelope":
        return {"friction_angle_deg": phi, "cohesion_pa": c, "valid": {"friction_angle_deg": True, "cohesion_pa": True}}
    if test == "ucs":
        return {"ucs_pa": implied_ucs(c, phi), "young_pa": 0.6 * p["fj_emod"], "poisson_elastic": 0.2}
    raise AssertionError(f"no {test} test expected")


class Counting:
    def __init__(self):
        self.calls = []

    def __call__(self, test, p):
        self.calls.append((test, tuple(sorted(p.items()))))
        return fake(test, p)


def run(cal, mode):
    return cal.run_sequential() if mode == "sequential" else cal.run_joint()


@pytest.mark.parametrize("mode", ["sequential", "joint"])
@pytest.mark.parametrize("with_ucs", [True, False])
def test_envelope_target_moves_fj_fric_and_converges(mode, with_ucs):
    """--friction-angle with --ucs (or with --cohesion): fj_fric and fj_coh reach the fake material's values."""
    t = {"friction_angle": fake("envelope", TRUE)["friction_angle_deg"]}
    t.update({"ucs": fake("ucs", TRUE)["ucs_pa"]} if with_ucs else {"cohesion": fake("envelope", TRUE)["cohesion_pa"]})
    ev = Counting()
    res = run(Calibration(ev, t, START, tol=0.01, max_sims=40), mode)
    assert res["converged"], res
    assert res["parameters"]["fj_fric"] == pytest.approx(TRUE["fj_fric"], rel=0.06)  # phi ~ fric^0.2: 1% -> 5%
    assert res["parameters"]["fj_coh"] == pytest.approx(TRUE["fj_coh"], rel=0.03)
    for k in ("fj_emod", "fj_ten", "fj_fa", "fj_kratio"):  # nothing else moves
        assert res["parameters"][k] == START[k]
    assert {test for test, _ in ev.calls} == ({"envelope", "ucs"} if with_ucs else {"envelope"})
    assert len(ev.calls) == len(set(ev.calls)) == res["simulations"]


def test_friction_steps_follow_the_study_exponent_then_secants_each_move_bounded():
    """fj_fric starts as given; the first move is x (target / phi)^(1 / 0.3), then log-space secant steps (on the
    fake's power law a secant lands on the root), no move by more than FRICTION_MAX_FACTOR."""
    for true_fric in (0.8, 4.0):
        ev = Counting()
        target = PHI_REF * (true_fric / 0.5) ** EXPO
        cal = Calibration(ev, {"friction_angle": target}, START, tol=0.001, max_sims=12)
        res = cal.run_sequential()
        assert res["converged"], res
        frics = [dict(p)["fj_fric"] for _, p in ev.calls]
        assert frics[0] == START["fj_fric"]
        first = frics[0] * (target / (PHI_REF * (frics[0] / 0.5) ** EXPO)) ** (1.0 / PROPERTIES["friction_angle"][2])
        assert frics[1] == pytest.approx(min(first, FRICTION_MAX_FACTOR * frics[0]), rel=1e-12)
        assert all(1 / FRICTION_MAX_FACTOR - 1e-12 <= b / a <= FRICTION_MAX_FACTOR + 1e-12 for a, b in zip(frics, frics[1:]))
        assert res["parameters"]["fj_fric"] == pytest.approx(true_fric, rel=5e-3)
    assert len(frics) >= 4  # a factor 8 in moves of at most 2


@pytest.mark.parametrize(
    "tg, word",
    [({"ucs": 30e6, "friction_angle": 35.0, "cohesion": 7e6}, "give two of the three"),
     ({"cohesion": 7e6}, "needs a friction-angle"), ({"cohesion": 7e6, "ucs": 30e6}, "needs a friction-angle"),
     ({"friction_angle": 90.0}, "outside (0, 90)"), ({"friction_angle": 120.0}, "outside (0, 90)"),
     ({"friction_angle": 35.0, "cohesion": 0.5e6, "tensile": 3e6}, "must exceed")],
)  # fmt: skip
def test_contradictory_envelope_targets(tg, word):
    with pytest.raises(ValueError, match=word.replace("(", r"\(").replace(")", r"\)")):
        check_targets(tg)


def test_implied_ucs_is_the_envelope_intercept():
    """2 c cos phi / (1 - sin phi) = C_0 of sigma_1 = C_0 + q sigma_3 (phi = 30 deg: q = 3, C_0 = 2 sqrt(3) c)."""
    assert implied_ucs(5e6, 30.0) == pytest.approx(2.0 * math.sqrt(3.0) * 5e6, rel=1e-12)


# ----------------------------------------------------------- the envelope evaluation (fake executor)
class FakeExecutor:
    """Results of a known envelope: UCS 30 MPa, sigma_1 = 30 MPa + 3 sigma_3 (phi = 30 deg)."""

    def __init__(self, invalid_at=None):
        self.tasks = []
        self.invalid_at = invalid_at

    def run(self, tasks):
        for t in tasks:
            self.tasks.append(t)
            s3 = t["material"].get("confining")
            if t["test"] == "ucs":
                props = {"ucs_pa": 30e6, "valid": {"ucs_pa": True}}
            else:
                ok = s3 != self.invalid_at
                props = {"sigma1_at_peak_pa": 30e6 + 3.0 * s3 + (0.0 if ok else 5e6),
                         "valid": {"sigma1_at_peak_pa": ok},
                         "not_valid_because": {} if ok else {"sigma1_at_peak_pa": "servo lag"}}  # fmt: skip
            yield {"id": t["id"], "status": "ok", "test": t["test"], "properties": props}


def test_envelope_evaluation_runs_the_ucs_and_biaxial_tasks_and_fits(tmp_path):
    ex = FakeExecutor()
    ev = make_evaluator(tmp_path, tmp_path / "spec.h5", ex, confining=(2e6, 5e6, 10e6))
    p = {"fj_coh": 1e7, "fj_fa": 30.0, "speed": 0.01}
    props = ev("envelope", p)
    assert [t["test"] for t in ex.tasks] == ["ucs", "biaxial", "biaxial", "biaxial"]
    assert [t["material"].get("confining") for t in ex.tasks] == [None, 2e6, 5e6, 10e6]
    assert all({k: t["material"][k] for k in p} == p for t in ex.tasks)  # the calibrated parameters, every test
    # the UCS point is the UCS target's own task (same id, run file, result): simulated once
    assert ex.tasks[0]["id"] == task_for(tmp_path, tmp_path / "spec.h5", "ucs", p)["id"]
    assert props["friction_angle_deg"] == pytest.approx(30.0, abs=1e-9)
    assert props["cohesion_pa"] == pytest.approx(30e6 / (2.0 * math.sqrt(3.0)), rel=1e-9)
    assert props["valid"] == {"friction_angle_deg": True, "cohesion_pa": True}
    assert props["envelope_points"][0] == [0.0, 30e6] and len(props["envelope_points"]) == 4


def test_envelope_over_packings_is_the_mean_of_their_fits(tmp_path):
    ex = FakeExecutor()
    specs = {1: {"envelope": tmp_path / "a.h5"}, 2: {"envelope": tmp_path / "b.h5"}}
    props = make_evaluator(tmp_path, specs, ex, confining=(2e6, 5e6))("envelope", {"fj_fa": 30.0})
    assert len(ex.tasks) == 6 and {t["id"][-3:] for t in ex.tasks} == {"-s1", "-s2"}
    assert props["friction_angle_deg"] == pytest.approx(30.0) and set(props["per_seed"]) == {"1", "2"}


def test_one_invalid_point_makes_the_envelope_invalid(tmp_path):
    """A calibration compares iterations fitted to the same confinements: an invalid point is not dropped."""
    props = make_evaluator(tmp_path, tmp_path / "s.h5", FakeExecutor(invalid_at=5e6), confining=(2e6, 5e6, 10e6))(
        "envelope", {"fj_fa": 30.0})  # fmt: skip
    assert props["valid"]["friction_angle_deg"] is False
    assert "sigma_3 = 5 MPa: servo lag" in props["not_valid_because"]["friction_angle_deg"]


def test_envelope_properties_checks_the_fit():
    """A strength that falls with confinement has no Mohr-Coulomb envelope (q <= 1): not valid, and says so."""
    props = envelope_properties({"ucs_pa": 30e6}, {2e6: {"sigma1_at_peak_pa": 30e6}, 5e6: {"sigma1_at_peak_pa": 31e6}})
    assert props["valid"]["friction_angle_deg"] is False and "q =" in props["not_valid_because"]["cohesion_pa"]


@pytest.mark.parametrize("text, word", [("5MPa", "at least 2 besides the UCS"), ("0,5,10MPa", "lists 0"),
                                        ("-2,5MPa", "too small"), ("2,2MPa", "twice")])  # fmt: skip
def test_bad_calibration_confinements(text, word):
    with pytest.raises(ValueError, match=word):
        parse_calibration_confinements(text)


# ----------------------------------------------------------------------------- lab CSV files
def test_lab_brazilian_is_2f_over_pi_d_t(tmp_path):
    """Peak force 12.5 kN on a 54 mm x 27 mm disk: sigma_t = 2 x 12500 / (pi 0.054 0.027) = 5.458 MPa."""
    p = tmp_path / "braz.csv"
    p.write_text("displacement [mm],force [kN]\n0,0\n0.05,6.0\n0.10,12.5\n0.12,4.0\n")
    got = labdata.brazilian_targets(p, 0.054, 0.027)["brazilian"]
    assert got == pytest.approx(2 * 12500.0 / (math.pi * 0.054 * 0.027), rel=1e-12)
    assert got == pytest.approx(5.4578e6, rel=1e-4)  # the same by hand
    q = tmp_path / "braz_n.csv"
    q.write_text("displacement_mm,force_N\n0,0\n0.1,12500\n0.2,100\n")
    assert labdata.brazilian_targets(q, 0.054, 0.027)["brazilian"] == pytest.approx(got, rel=1e-12)


def test_lab_biaxial_point_is_sigma1_at_the_peak_of_q(tmp_path):
    """sigma_1 at the peak of q, with sigma_3 from FILE@5MPa, a confining_stress column, or q given."""
    e = np.linspace(0.0, 0.01, 101)
    q = 40e6 * np.sin(np.pi * e / 0.012)  # peak q 40 MPa at e = 0.006
    a = tmp_path / "b5.csv"
    a.write_text("axial_strain [%],axial_stress [MPa]\n" + "\n".join(f"{x * 100},{(y + 5e6) / 1e6}" for x, y in zip(e, q)))
    path, s3 = labdata.split_confinement(f"{a}@5MPa")
    assert path == a and s3 == 5e6
    assert labdata.biaxial_point(path, s3) == pytest.approx((5e6, 45e6), rel=1e-12)
    b = tmp_path / "b5q.csv"
    b.write_text("axial_strain,deviatoric_stress [MPa],confining_stress [kPa]\n" + "\n".join(
        f"{x},{y / 1e6},{5000 - 10 * (x > 0.0061)}" for x, y in zip(e, q)))  # fmt: skip
    assert labdata.biaxial_point(b) == pytest.approx((5e6, 45e6), rel=1e-12)


def test_lab_envelope_targets_fit_the_points_with_the_ucs():
    pts = [(2e6, 30e6 + 3 * 2e6), (6e6, 30e6 + 3 * 6e6)]
    t = labdata.envelope_targets(pts, ucs=30e6)
    assert t["friction_angle"] == pytest.approx(30.0, abs=1e-9)
    assert t["cohesion"] == pytest.approx(mohr_coulomb_fit([(0.0, 30e6), *pts]).cohesion, rel=1e-12)
    with pytest.raises(ValueError, match="needs at least 3"):
        labdata.envelope_targets(pts)


@pytest.mark.parametrize(
    "content, word",
    [("force [kN]\n1\n", "header"), ("displacement,load\n0,1\n1,2\n", "no force column"),
     ("force [tonne]\n0\n1\n", "unknown force unit"), ("force\n0\n-1\n", "never rises above 0"),
     ("displacement [furlong],force\n0,0\n1,2\n", "unknown length unit"), ("force\n0\nabc\n", "line 3")],
)  # fmt: skip
def test_malformed_brazilian_csv(tmp_path, content, word):
    p = tmp_path / "bad.csv"
    p.write_text(content)
    with pytest.raises(ValueError, match=word):
        labdata.brazilian_targets(p, 0.05, 0.025)


@pytest.mark.parametrize(
    "content, s3, word",
    [("axial_strain,axial_stress\n0,0\n1,2\n", None, "FILE@5MPa"),
     ("axial_strain,axial_stress,confining_stress\n0,1,1\n1,2,1\n", 1e6, "one of them"),
     ("axial_strain,axial_stress,deviatoric_stress\n0,0,0\n1,2,1\n", 1e6, "one of them"),
     ("axial_strain,confining_stress\n0,1\n1,1\n", None, "axial_stress"),
     ("axial_strain,axial_stress [MPa]\n0,5\n1,4\n", 5e6, "never rises above 0"),
     ("axial_stress\n0\n1\n", 1e6, "no axial_strain")],
)  # fmt: skip
def test_malformed_biaxial_csv(tmp_path, content, s3, word):
    p = tmp_path / "bad.csv"
    p.write_text(content)
    with pytest.raises(ValueError, match=word):
        labdata.biaxial_point(p, s3)


@pytest.mark.parametrize("text, word", [("f.csv@-5MPa", ">= 0"), ("f.csv@5mm", "pressure"),
                                        ("f.csv@five", "cannot read")])  # fmt: skip
def test_bad_confinement_suffix(text, word):
    with pytest.raises(ValueError, match=word):
        labdata.split_confinement(text)


# ----------------------------------------------------------------------------- the command line
@pytest.fixture(scope="module")
def lab_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("lab")
    for s3 in (2, 5, 10):
        (d / f"b{s3}.csv").write_text(f"axial_strain,axial_stress [MPa]\n0,{s3}\n0.002,{30 + 3 * s3}\n0.003,{s3 + 1}\n")
    (d / "braz.csv").write_text("force [kN]\n0\n10\n")
    return d


@pytest.mark.parametrize(
    "args, word",
    [(["--ucs", "30MPa", "--friction-angle", "35deg", "--cohesion", "7MPa"], "give two of the three"),
     (["--cohesion", "7MPa"], "needs a friction-angle"), (["--friction-angle", "95deg"], "below 90"),
     (["--friction-angle", "0deg"], "> 0"), (["--friction-angle", "35MPa"], "angle unit"),
     (["--ucs", "30MPa", "--friction-angle", "35deg", "--confining", "5MPa"], "besides the UCS"),
     (["--ucs", "30MPa", "--friction-angle", "35deg", "--confining", "0,5MPa"], "lists 0"),
     (["--ucs", "30MPa", "--confining", "2,5MPa"], "only with a friction-angle"),
     (["--ucs", "30MPa", "--friction-angle", "35deg", "-s", "confining=1MPa"], "--set confining"),
     (["--ucs", "30MPa", "--friction-angle", "35deg", "-s", "fj_fric=0.3"], "--set fj_fric"),
     (["--lab-brazilian", "{lab}/braz.csv"], "--lab-diameter"),
     (["--ucs", "30MPa", "--lab-diameter", "5cm"], "only with --lab-brazilian"),
     (["--lab-brazilian", "{lab}/braz.csv", "--lab-diameter", "5cm", "--lab-thickness", "2cm", "--brazilian", "3MPa"],
      "both give the brazilian"),
     (["--lab-biaxial", "{lab}/b2.csv@2MPa", "--lab-biaxial", "{lab}/b5.csv@5MPa"], "needs at least 3"),
     (["--ucs", "30MPa", "--lab-biaxial", "{lab}/b2.csv"], "FILE@5MPa"),
     (["--ucs", "30MPa", "--lab-biaxial", "{lab}/none.csv@2MPa", "--lab-biaxial", "{lab}/b5.csv@5MPa"],
      "does not exist"),
     (["--ucs", "30MPa", "--friction-angle", "30deg", "--lab-biaxial", "{lab}/b2.csv@2MPa", "--lab-biaxial",
       "{lab}/b5.csv@5MPa"], "both give the friction_angle"),
     (["--lab-biaxial", "{lab}/b2.csv@2MPa", "--lab-biaxial", "{lab}/b5.csv@5MPa", "--lab-biaxial",
       "{lab}/b10.csv@10MPa", "--ucs", "30MPa", "--cohesion", "8MPa"], "both give the cohesion")],
)  # fmt: skip
def test_bad_envelope_cli_input(tmp_path, lab_files, args, word):
    args = [a.format(lab=lab_files) for a in args]
    r = cli("calibrate", *args, "--preset", "small", "-o", tmp_path / "x")
    assert r.exit_code == 2 and word in r.output, r.output
    assert not (tmp_path / "x").exists()


# ----------------------------------------------------------------------------- end to end, a real small specimen
def test_envelope_calibration_end_to_end(tmp_path):
    """Two envelope evaluations on a ~170-ball specimen: the UCS test and biaxial tests at 1, 2, 4 MPa per
    evaluation (run files and results on disk), the friction angle the Mohr-Coulomb fit of those runs' points,
    the second evaluation's fj_fric moved by (target / phi)^(1 / 0.3), at most a factor FRICTION_MAX_FACTOR, and
    nothing else; a second start runs nothing new."""
    import csv
    import json

    from labtest_specimens import flat_specimen
    from rockdem.io.specimen_file import save_specimen

    spec = tmp_path / "spec.h5"
    save_specimen(flat_specimen(width=0.006, height=0.012), spec)
    out = tmp_path / "cal"
    args = ("calibrate", "--specimen", spec, "--friction-angle", "2deg", "--confining", "1,2,4MPa", "-s",
            "speed=20mm/s", "--max-sims", 2, "-o", out, "--json")  # fmt: skip
    r = cli(*args)
    assert r.exit_code in (0, 1), r.output
    rows = list(csv.DictReader((out / "iterations.csv").open()))
    assert [row["test"] for row in rows] == ["envelope", "envelope"]
    results = [json.loads(p.read_text()) for p in sorted((out / "results").glob("*.json"))]
    assert sorted(x["test"] for x in results) == ["biaxial"] * 6 + ["ucs"] * 2
    first = float(rows[0]["fj_fric"])
    pts = [(x["material"].get("confining", 0.0), x["properties"]["ucs_pa"] if x["test"] == "ucs" else
            x["properties"]["sigma1_at_peak_pa"]) for x in results if x["material"]["fj_fric"] == first]  # fmt: skip
    assert sorted(p[0] for p in pts) == [0.0, 1e6, 2e6, 4e6]
    phi = float(rows[0]["friction_angle_deg"])  # valid on this specimen (every point: docs/studies.md section 2)
    assert phi == pytest.approx(mohr_coulomb_fit(pts).phi_deg, rel=1e-9)
    step = (2.0 / phi) ** (1.0 / PROPERTIES["friction_angle"][2])
    second = float(rows[1]["fj_fric"])
    assert second == pytest.approx(first * min(max(step, 1 / FRICTION_MAX_FACTOR), FRICTION_MAX_FACTOR), rel=1e-9)
    for name in ("fj_emod", "fj_coh", "fj_ten", "fj_fa"):
        assert rows[0][name] == rows[1][name]
    n_runs = len(list((out / "runs").glob("*.h5")))
    r2 = cli(*args)
    assert r2.exit_code == r.exit_code and len(list((out / "runs").glob("*.h5"))) == n_runs
