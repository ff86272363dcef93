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
    if test == "brazilian":  # a splitting strength that is not the direct one: another dependence on fj_ten, fj_coh
        return {"brazilian_pa": 1.3 * p["fj_ten"] ** 0.9 * 1e6**0.1 * (1 + 0.02 * p["fj_coh"] / p["fj_ten"])}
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
     ({"ucs": 3e7}, 0.01, 0, "--max-sims"), ({"tensile": 3e6, "brazilian": 3.4e6}, 0.01, 10, "both calibrate fj_ten"),
     ({"ucs": 3e6, "brazilian": 4e6}, 0.01, 10, "must exceed the Brazilian")],
)  # fmt: skip
def test_bad_calibration_input(tg, tol, sims, word):
    with pytest.raises(ValueError, match=word):
        Calibration(model, tg, START, tol=tol, max_sims=sims)


# ---------------------------------------------------------------- the search steps, in both modes

E_TARGET, E_TRUE, EXPONENT = 9.3e9, 14e9, 0.7


def power_law(test, p):
    """E = E_TARGET (fj_emod / E_TRUE)^0.7: a straight line in log space, so a secant through two points lands on
    the root, but the proportional first step (exponent 1) does not."""
    return {"young_pa": E_TARGET * (p["fj_emod"] / E_TRUE) ** EXPONENT, "poisson_elastic": 0.2, "ucs_pa": 3e7}


def run(cal, mode):
    return cal.run_sequential() if mode == "sequential" else cal.run_joint()


@pytest.mark.parametrize("mode", ["sequential", "joint"])
def test_secant_step_lands_on_the_root_of_a_power_law(mode):
    """Start fj_emod = E target (y0 = E (9.3/14)^0.7, 25% low), a proportional step (8% low), then the secant in
    log space (sequential) or Broyden's update of the 1x1 Jacobian (joint, the same secant): the third simulation
    is the root, to round-off."""
    cal = Calibration(power_law, {"young": E_TARGET}, START, tol=0.01, max_sims=10)
    res = run(cal, mode)
    ys = [r["properties"]["young_pa"] for r in cal.ev.records]
    assert ys[0] == pytest.approx(E_TARGET * (E_TARGET / E_TRUE) ** EXPONENT, rel=1e-12)
    x1 = E_TARGET * E_TARGET / ys[0]
    assert cal.ev.records[1]["params"]["fj_emod"] == pytest.approx(x1, rel=1e-12)
    assert abs(ys[1] / E_TARGET - 1) > 0.05
    assert res["converged"] and res["simulations"] == 3
    assert res["parameters"]["fj_emod"] == pytest.approx(E_TRUE, rel=1e-9)
    assert abs(res["errors"]["young"]) < 1e-9


def offset(factor_e=1.0, kratio_nu=None):
    """A model E = factor_e fj_emod, nu = 0.32 (1 - 1/k) / (1 + 0.3/k) (the smooth model's nu)."""

    def f(test, p):
        out = model(test, p)
        if test == "ucs":
            out["young_pa"] = factor_e * p["fj_emod"]
        return out

    return f


@pytest.mark.parametrize("mode", ["sequential", "joint"])
def test_tolerance_is_relative_a_close_start_stops_at_once(mode):
    """E 0.5% above its target (4.7e7 Pa away) at the start is within tol = 1%: one simulation, converged."""
    cal = Calibration(offset(1.005), {"young": E_TARGET}, START, tol=0.01, max_sims=10)
    res = run(cal, mode)
    assert res["converged"] and res["simulations"] == 1
    assert res["errors"]["young"] == pytest.approx(0.005, rel=1e-9)


@pytest.mark.parametrize("mode", ["sequential", "joint"])
def test_tolerance_is_relative_a_small_nu_is_not_close_in_absolute_terms(mode):
    """nu 4% off its target (0.005 away, less than tol = 0.01 in absolute terms) is not converged: the
    search goes on until the relative error is within 1%."""
    nu = lambda k: model("ucs", {**TRUE, "fj_kratio": k})["poisson_elastic"]  # noqa: E731
    target = nu(1.8)
    start = {**START, "fj_kratio": 1.9}
    assert 0.03 < nu(1.9) / target - 1 < 0.08 and abs(nu(1.9) - target) < 0.01
    cal = Calibration(offset(), {"poisson": target}, start, tol=0.01, max_sims=20)
    res = run(cal, mode)
    assert res["simulations"] > 1 and res["converged"]
    assert abs(res["errors"]["poisson"]) <= 0.01


def coupled(test, p):
    """E = 0.66 fj_emod; nu = the smooth model's nu(fj_kratio) x (fj_emod / 1e10)^0.05: moving fj_emod after the
    nu search moves nu by ~2% (0.003, less than tol = 0.01 in absolute terms)."""
    out = model(test, p)
    if test == "ucs":
        out["young_pa"] = 0.66 * p["fj_emod"]
        out["poisson_elastic"] *= (p["fj_emod"] / 1e10) ** 0.05
    return out


@pytest.mark.parametrize("mode", ["sequential", "joint"])
def test_tolerance_is_relative_every_target_checked_after_the_last_move(mode):
    """Sequential: nu is searched first, then fj_emod moves and pulls nu ~2% off; a new round must follow until
    every relative error is within tol. Joint: the same check ends the iterations."""
    tg = {"young": 9.3e9, "poisson": coupled("ucs", {**TRUE, "fj_emod": 9.3e9 / 0.66})["poisson_elastic"]}
    cal = Calibration(coupled, tg, START, tol=0.01, max_sims=30)
    res = run(cal, mode)
    assert res["converged"] and all(abs(e) <= 0.01 for e in res["errors"].values()), res


# ---------------------------------------------------------------- a Brazilian target; several packings

@pytest.mark.parametrize("mode", ["sequential", "joint"])
def test_brazilian_target_moves_fj_ten_with_brazilian_tests(mode):
    """--brazilian instead of --tensile: the splitting strength is matched with Brazilian tests (no tension test)."""
    c, b = model("ucs", TRUE), model("brazilian", TRUE)
    t = {"young": c["young_pa"], "ucs": c["ucs_pa"], "brazilian": b["brazilian_pa"]}
    ev = Counting()
    res = run(Calibration(ev, t, START, tol=0.01, max_sims=40), mode)
    assert res["converged"], res
    assert {test for test, _ in ev.calls} == {"ucs", "brazilian"}
    assert res["parameters"]["fj_ten"] == pytest.approx(TRUE["fj_ten"], rel=0.03)
    assert all(abs(e) <= 0.01 for e in res["errors"].values()) and res["spread"] == {}


FACTORS = {1: 0.97, 2: 1.0, 3: 1.03}  # three "packings": the same material, each property scaled


def packings(test, p):
    from rockdem.studies.calibration_run import mean_properties

    return mean_properties({seed: {k: f * v for k, v in model(test, p).items()} for seed, f in FACTORS.items()})


@pytest.mark.parametrize("mode", ["sequential", "joint"])
def test_calibration_over_packings_matches_the_mean_and_reports_the_spread(mode):
    t = {"young": 9.3e9, "ucs": 29.24e6, "brazilian": 3.41e6}
    res = run(Calibration(packings, t, START, tol=0.01, max_sims=40), mode)
    assert res["converged"], res
    final = res["parameters"]
    for prop, key, test in (("young", "young_pa", "ucs"), ("ucs", "ucs_pa", "ucs"), ("brazilian", "brazilian_pa",
                                                                                         "brazilian")):  # fmt: skip
        sp = res["spread"][prop]
        one = model(test, final)[key]
        assert sp["values"] == {str(s): pytest.approx(f * one, rel=1e-12) for s, f in FACTORS.items()}
        assert sp["mean"] == pytest.approx(one, rel=1e-12) == pytest.approx(res["properties"][prop], rel=1e-12)
        assert sp["relative_std"] == pytest.approx(0.03, rel=1e-9)  # std of 0.97, 1, 1.03 (n - 1) is 0.03


def test_mean_over_packings_is_valid_only_where_every_packing_is():
    from rockdem.studies.calibration_run import mean_properties

    m = mean_properties({1: {"ucs_pa": 2.0, "valid": {"ucs_pa": True}, "stop_reason": "post_peak"},
                         2: {"ucs_pa": 4.0, "valid": {"ucs_pa": False}, "not_valid_because": {"ucs_pa": "max_strain"}}})
    assert m["ucs_pa"] == 3.0 and m["valid"] == {"ucs_pa": False} and "seed 2: max_strain" in m["not_valid_because"]["ucs_pa"]
    assert "stop_reason" not in m and set(m["per_seed"]) == {"1", "2"}


# ---------------------------------------------------------------- a step into an invalid region
def crushing_disk(test, p):
    """sigma_B = 3.41 MPa (fj_ten / 5 MPa)^2 (steeper than the joint mode's first Jacobian, so its first step
    overshoots); above fj_ten = 6.5 MPa the disk crushes at the platens: the strength is not valid."""
    ok = p["fj_ten"] <= 6.5e6
    return {"brazilian_pa": 3.41e6 * (p["fj_ten"] / 5e6) ** 2, "valid": {"brazilian_pa": ok},
            "not_valid_because": {} if ok else {"brazilian_pa": "the disk did not split from its centre"}}


def test_joint_mode_backs_off_from_a_step_that_gave_an_invalid_property():
    """The first step (log sigma_B off by 0.77 with slope 1 assumed, slope 2 true) lands at fj_ten 7.33 MPa, where
    the test is not valid: the step is halved in log space from the last valid point (5.0 MPa: the root) instead of
    the calibration stopping there."""
    cal = Calibration(crushing_disk, {"brazilian": 3.41e6}, {"fj_ten": 1e6}, tol=0.01, max_sims=10)
    res = cal.run_joint()
    tens = [r["params"]["fj_ten"] for r in cal.ev.records]
    assert tens[1] > 6.5e6 and not cal.ev.records[1]["properties"]["valid"]["brazilian_pa"]  # the overshoot
    assert res["converged"], res
    assert res["parameters"]["fj_ten"] == pytest.approx(5e6, rel=0.01)
    assert tens[2] == pytest.approx(math.sqrt(tens[0] * tens[1]), rel=1e-9)  # half the step in log space


def crushing_ratio(test, p, crushed=None):
    """sigma_B = fj_ten / 2 and UCS = 3 fj_coh; the disk crushes (sigma_B not valid, split_from_centre False) where
    fj_coh / fj_ten < 1.3, i.e. where sigma_B / UCS > 1 / 7.8: a higher ratio than that is beyond what splits.
    ``crushed``: a list that gets one entry per crushed disk."""
    if test == "ucs":
        return {"ucs_pa": 3.0 * p["fj_coh"]}
    ok = p["fj_coh"] / p["fj_ten"] >= 1.3
    if not ok and crushed is not None:
        crushed.append(p)
    why = {} if ok else {"brazilian_pa": "the disk did not split from its centre"}
    return {"brazilian_pa": 0.5 * p["fj_ten"], "split_from_centre": ok,
            "valid": {"brazilian_pa": ok, "split_from_centre": ok}, "not_valid_because": why}


def _calibrate(mode, targets, max_sims=20, fj_fa=30.0):
    crushed = []
    cal = Calibration(lambda t, p: crushing_ratio(t, p, crushed), targets,
                      {"fj_coh": 8e6, "fj_ten": 5e6, "fj_fa": fj_fa}, max_sims=max_sims)  # fmt: skip
    return getattr(cal, f"run_{mode}")(), len(crushed)


@pytest.mark.parametrize("mode", ["sequential", "joint"])
def test_a_ratio_beyond_what_splits_ends_with_the_fj_fa_hint(mode):
    """sigma_B / UCS = 4 / 29.24 = 0.137 > 1 / 7.8: every parameter set that meets both targets crushes the disk,
    so the calibration cannot converge, and its message counts the crushed disks, gives the ratio asked and the
    largest a valid split reached (at most 1 / 7.8 = 0.128), and names what moves it (fj_fa, docs/studies.md
    section 2). No hint where no disk crushed, or without a UCS target (the ratio is then not asked)."""
    res, n = _calibrate(mode, {"ucs": 29.24e6, "brazilian": 4.0e6}, fj_fa=27.0)
    assert not res["converged"] and n > 0
    msg = res["message"]
    assert f"{n} Brazilian test(s) crushed" in msg and "sigma_B / UCS 0.137" in msg and "fj_fa 27 deg" in msg
    reached = float(msg.split("reached at most ")[1].split(" ")[0])
    assert 0.1 < reached <= 1 / 7.8 + 5e-4
    ok, n = _calibrate(mode, {"ucs": 29.24e6, "brazilian": 3.41e6})  # reachable: 0.117
    assert ok["converged"] and "fj_fa" not in ok["message"]
    short, n = _calibrate(mode, {"ucs": 29.24e6, "brazilian": 3.41e6}, max_sims=2)  # out of budget, no crush
    assert not short["converged"] and n == 0 and "fj_fa" not in short["message"]
    alone, n = _calibrate(mode, {"brazilian": 5.0e6})  # fj_ten 10 MPa against fj_coh 8 MPa: crushed
    assert not alone["converged"] and n > 0 and "fj_fa" not in alone["message"]
