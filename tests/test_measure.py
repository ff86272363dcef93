"""Measurements (rockdem.measure): jitted sums against NumPy twins and exact cases."""

import numba
import numpy as np
import pytest
from labtest_specimens import flat_specimen

from rockdem import System
from rockdem.measure.circle import circle_stress, contact_points
from rockdem.measure.energy import strain_energy
from rockdem.measure.strain import CircleStrain, SideStrain, balls_in_circle, best_fit_gradient, side_balls
from rockdem.measure.stress import ball_stress, circle_stress_slots, principal_stresses


@pytest.fixture(scope="module", params=["plain", "jointed"])
def loaded(request):
    """A small bonded specimen squeezed between platens for a few hundred steps (forces everywhere);
    "jointed": cut by a weak bonded smooth joint (docs/model.md 2.3) that breaks and slides meanwhile."""
    n0 = numba.get_num_threads()
    numba.set_num_threads(1)
    sp = flat_specimen(0.006, 0.012)
    if request.param == "jointed":
        from rockdem.genesis.fractures import explicit_network, with_fractures

        w, h = sp.bounds()[2], sp.bounds()[3]
        frac = dict(x=w / 2, y=h / 2, dip=50.0, length=1.0, sj_kn=3e12, sj_ks=1e12, sj_bonded=1, sj_ten=2e5,
                    sj_coh=3e5, sj_fric=0.3, sj_da=5.0)  # fmt: skip
        sp = with_fractures(sp, explicit_network([frac], "rectangle", w, h))
    sim = sp.to_system()
    p, r = sim.balls.pos, sim.balls.radius
    lo, hi = (p[:, 1] - r).min(), (p[:, 1] + r).max()
    sim.add_wall((-0.01, lo), (0.02, lo), velocity=(0, 0.05))
    sim.add_wall((0.02, hi), (-0.01, hi), velocity=(0, -0.05))
    sim.run(600)
    if sim._stale:  # read the forces of a step, not of a fresh neighbour build
        sim.run(1)
    assert not sim._stale
    if request.param == "jointed":
        assert sim.sj.a.size > 5 and np.any(sim.sj.bonded == 0) and np.any(sim.sj.out != 0)
    yield sim
    numba.set_num_threads(n0)


def test_circle_stress_slots_equals_circle_stress(loaded):
    sim = loaded
    p = sim.balls.pos
    center = 0.5 * (p.min(axis=0) + p.max(axis=0))
    for rad in (0.001, 0.002, 0.0029):
        ref = circle_stress(sim, center, rad)
        got = circle_stress_slots(sim, center, rad)
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-9 * np.abs(ref).max())
        assert ref[1, 1] < 0  # compressed: tension-positive convention


def test_ball_stress_matches_numpy_twin_and_love_sum(loaded):
    sim = loaded
    got = ball_stress(sim)
    c = sim.contacts()
    x = contact_points(sim, c)
    pos, r = sim.balls.pos, sim.balls.radius
    f = np.column_stack([c["fx"], c["fy"]])
    ref = np.zeros((sim.n, 2, 2))
    for k in range(c["a"].size):
        a, b = c["a"][k], c["b"][k]
        ref[a] += np.outer(x[k] - pos[a], -f[k])
        ref[b] += np.outer(x[k] - pos[b], f[k])
    wc = sim.wc
    for k in range(wc.ball.size):
        fw = wc.out[k, :2]
        if np.any(fw != 0):
            i = wc.ball[k]
            ref[i] += np.outer(-r[i] * fw / np.linalg.norm(fw), fw)
    ref /= (np.pi * r**2)[:, None, None]
    ref = 0.5 * (ref + np.swapaxes(ref, 1, 2))
    assert np.allclose(got, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
    # Love: the volume-weighted ball stresses of the contacts alone sum to -sym(sum F L)
    s_contacts = -(f.T @ c["branch"])
    s_contacts = 0.5 * (s_contacts + s_contacts.T)
    vol = np.pi * r**2
    sim_nowall = sim.wc
    sim.wc = sim.wc._replace(out=np.zeros_like(sim.wc.out))
    try:
        total = np.einsum("i,ijk->jk", vol, ball_stress(sim))
    finally:
        sim.wc = sim_nowall
    assert np.allclose(total, s_contacts, rtol=1e-9)


def test_principal_stresses():
    t = np.array([[[3.0, 1.0], [1.0, 3.0]], [[-5.0, 0.0], [0.0, 2.0]]])
    smax, smin, ang = principal_stresses(t)
    assert smax.tolist() == pytest.approx([4.0, 2.0])
    assert smin.tolist() == pytest.approx([2.0, -5.0])
    assert ang.tolist() == pytest.approx([45.0, 90.0])


def test_best_fit_gradient_recovers_an_affine_field():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1, (50, 2))
    g = np.array([[1e-3, -2e-4], [5e-4, -3e-3]])
    u = x @ g.T + np.array([0.1, -0.2])
    ids = np.arange(50)
    assert np.allclose(best_fit_gradient(x, u, ids), g, rtol=1e-10, atol=1e-16)
    assert np.isnan(best_fit_gradient(x, u, ids[:2])).all()
    cs = CircleStrain(x, (0.5, 0.5), 0.4)
    assert np.array_equal(cs.ids, balls_in_circle(x, (0.5, 0.5), 0.4))
    assert np.allclose(cs.strain(x + u), 0.5 * (g + g.T), rtol=1e-10)
    assert np.allclose(cs.rate(x, u), 0.5 * (g + g.T), rtol=1e-10)


def test_side_strain_of_a_uniform_expansion():
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, (300, 2))
    r = np.full(300, 0.02)
    left, right = side_balls(x, r)
    assert left.size and right.size and not set(left) & set(right)
    ss = SideStrain(x, left, right)
    y = x.copy()
    y[:, 0] *= 1.0 + 1e-3
    y[:, 0] += 0.3  # a rigid shift does not count
    assert ss.strain(y) == pytest.approx(1e-3, rel=1e-9)


def test_strain_energy_of_one_joint_stretched_and_bent():
    pos = np.array([[0.0, 0.0], [2e-3, 0.0]])
    sim = System(pos, 1e-3, 2500.0, lin_emod=1e9, damping=0.0)
    sim.add_flat_joints([[0, 1]], fj_emod=1e9, fj_kratio=2.0, fj_ten=1e12, fj_coh=1e12)
    sim.fix_balls([0, 1], velocity=(0, 0))
    delta, theta = 1e-7, 1e-5
    sim.balls.pos[1, 0] += delta
    sim.balls.theta[1] = theta
    sim.run(1)
    kn = 1e9 / 2e-3  # E* / (R_a + R_b) [Pa/m]
    w = 2e-3  # 2 Rbar
    expect = 0.5 * kn * w * delta**2 + 0.5 * kn * w**3 / 12 * theta**2
    # the forces were computed at the displaced state, then the balls did not move
    assert strain_energy(sim) == pytest.approx(expect, rel=1e-9)
