"""Calibration algorithms on a known smooth model (the simulations' stand-in).

The model below has the structure of flat-joint materials (E ~ fj_emod, UCS ~
fj_coh, sigma_t ~ fj_ten, nu rising with fj_kratio) with cross-couplings, so a
calibration that converges here must really solve the coupled problem; the end-to-end
calibration on a real specimen is tested in test_calibrate_e2e.py.
"""

import math

import pytest

from rockdem.studies.calibrate import Calibration

TRUE = {"fj_emod": 14e9, "fj_kratio": 1.8, "fj_coh": 12e6, "fj_ten": 4.5e6}


def model(test, p):
    E = 0.62 * p["fj_emod"] * (p["fj_kratio"] / 2.5) ** -0.15
    nu = 0.32 * (1 - 1 / p["fj_kratio"]) / (1 + 0.3 / p["fj_kratio"])
    ucs = 2.1 * p["fj_coh"] ** 0.92 * 1e6**0.08 * (1 + 0.15 * p["fj_ten"] / p["fj_coh"])
    ten = 0.8 * p["fj_ten"] * (1 + 0.05 * p["fj_coh"] / p["fj_ten"]) ** 0.5
    if test == "ucs":
        return {"young_pa": E, "poisson_elastic": nu, "ucs_pa": ucs}  # calibration targets the elastic nu
    return {"tensile_pa": ten}


def targets(with_nu):
    c, t = model("ucs", TRUE), model("tension", TRUE)
    out = {"young": c["young_pa"], "ucs": c["ucs_pa"], "tensile": t["tensile_pa"]}
    if with_nu:
        out["poisson"] = c["poisson_elastic"]
    return out


class Counting:
    def __init__(self):
        self.calls = []

    def __call__(self, test, p):
        self.calls.append((test, tuple(sorted(p.items()))))
        return model(test, p)


START = {"fj_emod": 5e9, "fj_kratio": 2.5, "fj_coh": 3e6, "fj_ten": 1e6, "fj_fa": 30.0}


@pytest.mark.parametrize("mode", ["sequential", "joint"])
@pytest.mark.parametrize("with_nu", [False, True])
def test_calibration_reaches_the_targets_of_a_known_material(mode, with_nu):
    ev = Counting()
    cal = Calibration(ev, targets(with_nu), START, tol=0.01, max_sims=40)
    res = cal.run_sequential() if mode == "sequential" else cal.run_joint()
    assert res["converged"], res
    assert all(abs(e) <= 0.01 for e in res["errors"].values())
    # the reported properties are those of the reported parameters
    c, t = model("ucs", res["parameters"]), model("tension", res["parameters"])
    assert math.isclose(res["properties"]["ucs"], c["ucs_pa"]) and math.isclose(res["properties"]["tensile"], t["tensile_pa"])
    # no simulation ran twice with the same parameters
    assert len(ev.calls) == len(set(ev.calls)) == res["simulations"]
    assert res["parameters"]["fj_fa"] == 30.0  # untouched parameters stay


def test_unreachable_target_ends_with_the_best_result_and_a_message():
    t = targets(True)
    t["poisson"] = 0.45  # above the model's limit 0.32 / (1 + 0) for any kratio
    cal = Calibration(model, t, START, tol=0.01, max_sims=15)
    res = cal.run_sequential()
    assert not res["converged"]
    assert res["simulations"] <= 15
    assert "not converged" in res["message"] and res["parameters"] and res["properties"]


@pytest.mark.parametrize(
    "tg, tol, sims, word",
    [({}, 0.01, 10, "at least one target"), ({"ucs": -1.0}, 0.01, 10, "ucs"), ({"ucs": 3e7}, 0.6, 10, "--tol"),
     ({"ucs": 3e7}, 0.0, 10, "--tol"), ({"strength": 3e7}, 0.01, 10, "unknown target"),
     ({"ucs": 3e7}, 0.01, 0, "--max-sims")],
)  # fmt: skip
def test_bad_calibration_input(tg, tol, sims, word):
    with pytest.raises(ValueError, match=word):
        Calibration(model, tg, START, tol=tol, max_sims=sims)
