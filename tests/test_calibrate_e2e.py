"""Calibration on a real (small) specimen: targets made by a known parameter set
are recovered within tolerance; lab CSV targets; bad input."""

import json

import numpy as np
import pytest

from labtest_specimens import flat_specimen
from rockdem.io.specimen_file import save_specimen
from rockdem.labtests import run_labtest
from rockdem.studies.labdata import compression_targets, read_curve, tension_targets
from helpers import invoke as cli

FAST = {"speed": 0.05, "sample_every": 50}  # short runs: the calibration loop is under test
KNOWN = {"fj_emod": 14e9, "fj_coh": 13e6, "fj_ten": 3.2e6}


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    path = tmp_path_factory.mktemp("cal") / "spec.h5"
    s = flat_specimen(width=0.006, height=0.012)
    save_specimen(s, path)
    return s, path




@pytest.fixture(scope="module")
def disk(tmp_path_factory):
    from rockdem.genesis import make_preset_specimen

    path = tmp_path_factory.mktemp("cal") / "disk.h5"
    d = make_preset_specimen("small", seed=1, overrides={"diameter": "8mm"})
    save_specimen(d, path)
    return d, path


def test_calibration_recovers_a_known_material(tmp_path, spec):
    s, path = spec
    c = run_labtest("ucs", s, FAST, KNOWN).summary()
    t = run_labtest("tension", s, FAST, KNOWN).summary()
    out = tmp_path / "cal"
    args = ["calibrate", "--ucs", c["ucs_pa"], "--young", c["young_pa"], "--tensile", t["tensile_pa"], "--specimen",
            path, "--tol", 0.02, "--max-sims", 16, "--set", "speed=0.05", "--set", "sample_every=50", "-o", out,
            "--json"]  # fmt: skip
    r = cli(*args)
    assert r.exit_code == 0, r.output
    res = json.loads(r.stdout.strip().splitlines()[-1])
    assert res["converged"], res
    assert all(abs(e) <= 0.02 for e in res["errors"].values())
    assert res["simulations"] <= 16
    # the outputs: iteration table, figure, calibrated material usable by `rockdem ucs --material`
    rows = (out / "iterations.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + res["simulations"]
    assert (out / "errors.png").exists()
    mat = out / "material.toml"
    r2 = cli("ucs", path, "--material", mat, "--set", "speed=0.05", "--set", "sample_every=50", "-o", tmp_path / "v.h5",
             "--json")  # fmt: skip
    assert r2.exit_code == 0, r2.output
    check = json.loads(r2.stdout.strip().splitlines()[-1])
    assert abs(check["ucs_pa"] / c["ucs_pa"] - 1) <= 0.02
    # resuming the finished calibration runs no new simulation
    r3 = cli(*args)
    assert r3.exit_code == 0 and json.loads(r3.stdout.strip().splitlines()[-1])["simulations"] == res["simulations"]


def test_lab_csv_targets_use_the_simulation_definitions(tmp_path):
    e = np.linspace(0, 0.004, 200)
    E = 10e9
    stress = np.where(e < 0.003, E * e, E * 0.003 - 2 * E * (e - 0.003))  # peak 30 MPa at 0.3%
    p = tmp_path / "ucs.csv"
    p.write_text("axial_strain [%],axial_stress [MPa],lateral_strain\n" + "\n".join(
        f"{a * 100},{s / 1e6},{-0.21 * a}" for a, s in zip(e, stress)))  # fmt: skip
    t = compression_targets(p)
    assert t["ucs"] == pytest.approx(stress.max(), rel=1e-12)
    assert t["young"] == pytest.approx(E, rel=1e-9) and t["poisson"] == pytest.approx(0.21, rel=1e-9)
    q = tmp_path / "ten.csv"
    q.write_text("strain,stress_MPa\n0,0\n0.0001,2.5\n0.0002,3.4\n0.0003,1.0\n")
    assert tension_targets(q)["tensile"] == pytest.approx(3.4e6)


@pytest.mark.parametrize(
    "content, word",
    [("", "header"), ("a,b\n1,2\n3,4\n", "axial_strain"), ("strain,stress\n0,1\n0.1,x\n", "line 3"),
     ("strain,stress [furlong]\n0,1\n1,2\n", "unit")],
)  # fmt: skip
def test_malformed_csv(tmp_path, content, word):
    p = tmp_path / "bad.csv"
    p.write_text(content)
    with pytest.raises(ValueError, match=word):
        read_curve(p)


@pytest.mark.parametrize(
    "args, word",
    [([], "at least one target"), (["--ucs", "-3MPa"], "--ucs"), (["--ucs", "30MPa", "--tol", "0.7"], "--tol"),
     (["--ucs", "30MPa", "--tol", "0"], "--tol"), (["--poisson", "0.6"], "--poisson"),
     (["--brazilian", "3MPa"], "--disk-specimen"), (["--tensile", "3MPa", "--brazilian", "3MPa"], "both calibrate"),
     (["--ucs", "3MPa", "--brazilian", "4MPa"], "must exceed"), (["--ucs", "30MPa", "--seeds", "1,2"], "--preset"),
     (["--ucs", "30MPa", "--disk-specimen", "{disk}"], "--disk-specimen"),
     (["--brazilian", "3MPa", "--disk-specimen", "{spec}"], "not a disk"),
     (["--brazilian", "3MPa", "--disk-specimen", "{missing}"], "does not exist")],
)  # fmt: skip
def test_bad_calibration_cli_input(tmp_path, spec, disk, args, word):
    args = [a.format(disk=disk[1], spec=spec[1], missing=tmp_path / "no.h5") for a in args]
    r = cli("calibrate", *args, "--specimen", spec[1], "-o", tmp_path / "x")
    assert r.exit_code == 2 and word in r.output, r.output
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("args, word", [(["--seed", "1", "--seeds", "1,2"], "not both"),
                                        (["--seeds", "1,1"], "repeats")])  # fmt: skip
def test_bad_calibration_seeds(tmp_path, args, word):
    r = cli("calibrate", "--ucs", "30MPa", "--preset", "small", *args, "-o", tmp_path / "x")
    assert r.exit_code == 2 and word in r.output, r.output


def test_brazilian_calibration_recovers_a_known_material(tmp_path, disk):
    """--brazilian: the splitting strength of Brazilian tests on the disk (no direct tension test); a disk as
    --specimen serves a Brazilian-only calibration."""
    d, dpath = disk
    b = run_labtest("brazilian", d, FAST, KNOWN).summary()
    assert b["valid"]["brazilian_pa"], b["not_valid_because"]
    out = tmp_path / "cal"
    r = cli("calibrate", "--brazilian", b["brazilian_pa"], "--specimen", dpath, "--tol", 0.02, "--max-sims", 6,
            "--set", f"fj_coh={KNOWN['fj_coh']}", "--set", f"fj_emod={KNOWN['fj_emod']}", "--set", "speed=0.05",
            "--set", "sample_every=50", "-o", out,
            "--json")  # fmt: skip
    assert r.exit_code == 0, r.output
    res = json.loads(r.stdout.strip().splitlines()[-1])
    assert res["converged"] and abs(res["errors"]["brazilian"]) <= 0.02, res
    assert set(res["properties"]) == {"brazilian"} and res["spread"] == {}
    assert {json.loads(p.read_text())["test"] for p in (out / "results").glob("*.json")} == {"brazilian"}
