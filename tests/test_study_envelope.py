"""The strength-envelope study (docs/studies.md section 8, rockdem.studies.envelope).

- The fit from a study's rows, on synthetic rows of a known Mohr-Coulomb material (c, phi): the
  friction angle and cohesion come back, the residual columns are measured - fitted (against an
  independent least-squares line), a test whose peak is not valid stays out of the fit with its
  reason, and fewer than three valid confinements give no fit and say why.
- The confinement list: a unit after the last value applies to all, the schema's range, repeats.
- ``rockdem study envelope`` end to end on a ~170-ball specimen: one biaxial run per confinement,
  the table's biaxial columns, envelope.json with exactly the valid points in the fit (the others
  left out for the reason their own validity gives), the figure when there is a fit, --json
  carrying the fit, a second start running nothing (resumable).
"""

import json
import math

import numpy as np
import pytest
from helpers import invoke
from labtest_specimens import flat_specimen

from rockdem.io.specimen_file import save_specimen
from rockdem.studies.envelope import add_fit_columns, envelope_result, fit_points, parse_confinements


def mc_rows(c=5e6, phi=30.0, confinements=(0.0, 2e6, 5e6, 10e6), noise=(0.0, 0.3e6, -0.2e6, 0.1e6)):
    """Rows as the study's table has them: sigma_1 = C_0 + q sigma_3 (+ noise), q = (1 + sin phi) / (1 - sin phi)."""
    s = math.sin(math.radians(phi))
    q = (1 + s) / (1 - s)
    c0 = 2 * c * math.sqrt(q)
    return [{"material": f"m{i:03d}", "seed": None, "confining_pa": s3, "sigma1_at_peak_pa": c0 + q * s3 + e,
             "sigma1_at_peak_pa_valid": True, "biaxial_status": "ok"}
            for i, (s3, e) in enumerate(zip(confinements, noise))]  # fmt: skip


def test_fit_of_rows_recovers_c_and_phi():
    res = envelope_result(mc_rows(noise=(0.0,) * 4))
    m = res["mohr_coulomb"]
    assert m["phi_deg"] == pytest.approx(30.0, rel=1e-9) and m["cohesion_pa"] == pytest.approx(5e6, rel=1e-9)
    assert m["valid"] and res["hoek_brown"]["m_i"] > 0 and res["excluded"] == []
    assert [b["sigma3_pa"] for b in res["by_confinement"]] == [0.0, 2e6, 5e6, 10e6]


def test_residual_columns_are_measured_minus_fitted():
    rows = add_fit_columns(mc_rows())
    s3 = np.array([r["confining_pa"] for r in rows])
    s1 = np.array([r["sigma1_at_peak_pa"] for r in rows])
    q, c0 = np.polyfit(s3, s1, 1)
    for r, a, b in zip(rows, s3, s1):
        assert r["sigma1_mohr_coulomb_pa"] == pytest.approx(c0 + q * a, rel=1e-12)
        assert r["residual_mohr_coulomb_pa"] == pytest.approx(b - (c0 + q * a), abs=1e-3)
        assert r["residual_hoek_brown_pa"] == pytest.approx(b - r["sigma1_hoek_brown_pa"], abs=1e-6)
    assert sum(r["residual_mohr_coulomb_pa"] for r in rows) == pytest.approx(0.0, abs=1e-3)  # least squares


def test_a_test_whose_peak_is_not_valid_stays_out_with_its_reason():
    rows = mc_rows(confinements=(0.0, 2e6, 5e6, 10e6, 20e6), noise=(0.0,) * 5)
    rows[4].update(sigma1_at_peak_pa=1.0, sigma1_at_peak_pa_valid=False,
                   sigma1_at_peak_pa_not_valid_because="the lateral stress strayed 5% from sigma_3")
    res = envelope_result(rows)
    assert res["mohr_coulomb"]["phi_deg"] == pytest.approx(30.0, rel=1e-9)  # the bad point did not enter
    assert len(res["excluded"]) == 1 and "strayed" in res["excluded"][0]["why"]
    assert "residual_mohr_coulomb_pa" not in add_fit_columns(rows)[4]
    rows[2]["biaxial_status"], rows[3]["biaxial_status"] = "failed", "missing"
    res = envelope_result(rows)
    assert "error" in res and "only 2 confinement" in res["error"] and len(res["excluded"]) == 3
    assert len(fit_points(rows)[0]) == 2


@pytest.mark.parametrize("text, values", [("0,2,5,10,20MPa", [0, 2e6, 5e6, 10e6, 20e6]),
                                          ("0MPa, 500kPa, 1MPa", [0, 5e5, 1e6]), ("0;1e6;2e6", [0, 1e6, 2e6]),
                                          ("1ksi,2ksi,3ksi", [6894757.293168, 2 * 6894757.293168,
                                                             3 * 6894757.293168])])  # fmt: skip
def test_confinements_parse_with_the_last_unit(text, values):
    assert parse_confinements(text) == pytest.approx(values, rel=1e-12)


@pytest.mark.parametrize("text, word", [("0,5MPa", "at least 3"), ("1,1,2MPa", "twice"), ("-1,2,3MPa", "too small"),
                                        ("1,2,3GPa", "too large"), ("", "give")])  # fmt: skip
def test_bad_confinements(text, word):
    with pytest.raises(ValueError, match=word):
        parse_confinements(text)


def test_study_envelope_end_to_end(tmp_path):
    spec = tmp_path / "spec.h5"
    save_specimen(flat_specimen(width=0.006, height=0.012), spec)
    out = tmp_path / "env"
    args = ("study", "envelope", "--specimen", spec, "--confining", "0,1,2MPa", "-s", "speed=50mm/s", "--workers", 2,
            "-o", out, "--json")  # fmt: skip
    r = invoke(*args)
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["total"] == summary["done"] == 3 and summary["failed"] == 0
    env = json.loads((out / "envelope.json").read_text())
    assert summary["envelope"] == env
    import csv

    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [float(r["confining_pa"]) for r in rows] == [0.0, 1e6, 2e6]
    for col in ("peak_deviatoric_pa", "sigma1_at_peak_pa", "sigma3_at_peak_pa", "biaxial_young_pa",
                "lateral_stress_error_pre_peak", "sigma1_at_peak_pa_valid", "biaxial_status", "biaxial_run_file"):
        assert col in rows[0]
    for r in rows:  # sigma_1 = q + the measured sigma_3 at the peak
        assert float(r["sigma1_at_peak_pa"]) > float(r["peak_deviatoric_pa"]) > 0
    valid = {float(r["confining_pa"]) for r in rows if r["sigma1_at_peak_pa_valid"] == "True"}
    left = {e["confining_pa"]: e["why"] for e in env["excluded"]}
    assert set(left) == {float(r["confining_pa"]) for r in rows} - valid
    for r in rows:
        if r["sigma1_at_peak_pa_valid"] != "True":
            assert left[float(r["confining_pa"])] == r["sigma1_at_peak_pa_not_valid_because"]
    if len(valid) >= 3:
        assert sorted(env["mohr_coulomb"]["sigma3_pa"]) == sorted(valid)
        assert (out / "figures" / "envelope.png").exists() and "residual_mohr_coulomb_pa" in rows[0]
    else:
        assert "error" in env and "the fit needs 3" in env["error"]
    assert (out / "figures" / "curves.png").exists() and (out / "report.html").exists()
    r2 = invoke(*args)
    assert r2.exit_code == 0, r2.output
    assert json.loads(r2.stdout.strip().splitlines()[-1])["ran"] == 0
