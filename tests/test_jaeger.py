"""Single plane of weakness (Jaeger; rockdem.analysis.jaeger, docs/model.md 2.3): a jointed specimen in
unconfined compression fails along the joint where 2 c_j / ((1 - mu_j cot b) sin 2b) is below the intact
strength, and through the intact material elsewhere.

The ``small`` specimen (1 x 2 cm, about 470 balls) is cut through its centre by one bonded smooth joint
at dip b (the angle between the load and the joint's normal): sj_coh = 3 MPa, sj_fa = 20 deg, residual
friction tan 20 deg, and the stiffness of a rock joint, sj_kn = 100 GPa/m (about 1/300 of the rock's
contacts). The joint's macroscopic cohesion is its contacts' strength per unit trace length,
c_j = sj_coh sum A / L (rockdem.genesis.fractures.joint_area_per_length), mu_j = tan(sj_fa).

Why a compliant joint: Jaeger's criterion assumes the joint's strength is mobilised over the whole
plane at once. Between much stiffer blocks the displacement jump across a compliant joint is nearly
uniform, so every contact carries nearly the same stress and they fail together (the two-block tests
of tests/test_smooth_joint.py). A joint as stiff as the rock's contacts (sj_kn 29 TPa/m) takes its
contacts' loads from the granular force chains instead (the most loaded ones at 1.8x the mean); its
brittle contacts then fail progressively and the specimen fails at 0.55-0.7 of the curve (measured on
this specimen at b = 30-60 deg; benchmarks/jaeger.py reports both).

Why a joint well below the intact strength: Jaeger's min(joint, intact) treats the blocks as intact
(elastic) up to the joint's slip. Here the curve's least value is 0.47 of the intact UCS. A joint
whose curve lies near the intact strength (sj_coh 5 MPa: 0.78 of it at b = 55 deg) does not reach the
curve: the specimen fails through the rock at about 0.65 of the intact UCS while hardly any of the
joint's contacts break (measured 0.84 of the curve, 2% broken). The comparison with the curve is a
comparison only where the joint clearly governs (docs/model.md 6, item 9).
"""

import math

import numpy as np
import pytest

from rockdem.analysis.jaeger import joint_slip_stress, weakest_angle
from rockdem.genesis import make_specimen
from rockdem.genesis.fractures import explicit_network, joint_area_per_length, with_fractures
from rockdem.labtests import run_labtest

COH, FA = 3e6, 20.0
MU = math.tan(math.radians(FA))
JOINT = dict(sj_kn=1e11, sj_ks=5e10, sj_bonded=1, sj_ten=COH, sj_coh=COH, sj_fa=FA, sj_fric=MU)
TEST = {"speed": "50mm/s", "sample_every": 50}


@pytest.fixture(scope="module")
def runs():
    base = make_specimen("small", seed=1)
    w, h = base.width, base.height
    out = {"intact": run_labtest("ucs", base, TEST).summary()["ucs_pa"]}
    for dip in (15.0, 45.0, 55.0, 60.0):
        spec = with_fractures(base, explicit_network([dict(x=w / 2, y=h / 2, dip=dip, length=1.0, **JOINT)],
                                                     "rectangle", w, h))  # fmt: skip
        job = run_labtest("ucs", spec, TEST)
        modes = job.main.sim.cracks["mode"]
        out[dip] = {
            "ucs": job.summary()["ucs_pa"],
            "curve": joint_slip_stress(dip, COH * joint_area_per_length(spec), MU),
            "joint_broken": float(np.sum(modes >= 3)) / spec.n_smooth,
            "valid": job.summary()["valid"]["ucs_pa"],
        }
    strong = dict(JOINT, sj_coh=5e6, sj_ten=5e6)
    spec = with_fractures(base, explicit_network([dict(x=w / 2, y=h / 2, dip=55.0, length=1.0, **strong)],
                                                 "rectangle", w, h))  # fmt: skip
    job = run_labtest("ucs", spec, TEST)
    out["strong"] = {
        "ucs": job.summary()["ucs_pa"],
        "curve": joint_slip_stress(55.0, 5e6 * joint_area_per_length(spec), MU),
        "joint_broken": float(np.sum(job.main.sim.cracks["mode"] >= 3)) / spec.n_smooth,
        "valid": job.summary()["valid"]["ucs_pa"],
    }
    return out


@pytest.mark.parametrize("dip", [45.0, 55.0, 60.0])
def test_where_the_joint_governs_the_strength_follows_the_jaeger_curve(runs, dip):
    r = runs[dip]
    assert r["curve"] < 0.6 * runs["intact"]  # the joint governs here
    assert r["valid"]
    assert r["ucs"] == pytest.approx(r["curve"], rel=0.10)
    assert r["joint_broken"] > 0.3  # it failed along the joint (at 15 deg: none of its contacts broke)


def test_the_weakest_dip_is_near_45_plus_half_the_friction_angle(runs):
    dips = np.array([45.0, 55.0, 60.0])
    ucs = np.array([runs[d]["ucs"] for d in dips])
    assert dips[np.argmin(ucs)] == 55.0
    a, b, _ = np.polyfit(dips, ucs, 2)  # the vertex of the parabola through the three
    assert -b / (2 * a) == pytest.approx(weakest_angle(FA), abs=5.0)


def test_below_the_friction_angle_it_fails_through_the_intact_material(runs):
    r = runs[15.0]
    assert math.isinf(r["curve"])  # b < phi_j: the joint cannot slip
    assert r["joint_broken"] < 0.1  # the joint holds; the flat joints break
    assert 0.75 * runs["intact"] < r["ucs"] < 1.1 * runs["intact"]  # (the compliant joint weakens it a little)


def test_a_joint_near_the_intact_strength_fails_through_the_rock_below_the_curve(runs):
    r = runs["strong"]
    assert r["valid"]
    assert 0.7 * runs["intact"] < r["curve"] < runs["intact"]  # Jaeger: the joint would still govern
    assert r["ucs"] < 0.9 * r["curve"]  # but the specimen fails below the curve,
    assert r["joint_broken"] < 0.2  # through the rock, with the joint (nearly) intact
