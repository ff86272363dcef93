"""A flat joint after breakage (docs/model.md section 6, test 4; 2.2 "Unbonded element", "Lifetime").

An interface whose elements are all broken carries no tension, slides with
Coulomb friction mu = fj_fric (per element |F_s,e| <= mu max(0, -F_n,e)), and
still resists a relative rotation while part of it is in compression: the
compressive stress k_n g(xi), g = u_n - theta xi, integrated over the closed
part [xi_0, Rbar] (theta > 0, xi_0 = u_n / theta) gives

    F_n = k_n t [u_n (Rbar - xi_0) - theta (Rbar^2 - xi_0^2) / 2]
    M_c = k_n t [u_n (Rbar^2 - xi_0^2) / 2 - theta (Rbar^3 - xi_0^3) / 3],

whatever the element boundaries are. When it is open at both ends it is
deleted, and a later touch uses the linear model; the last tests check that
model (docs/model.md 2.1) on its own: collisions, a wall bounce, rolling and
sliding on a frictional wall.

The joints are broken the physical way: sheared (both balls spinning
clockwise, see test_two_balls) under a normal compression.
"""

import math

import numpy as np
import pytest

from rockdem import System
from rockdem.state import MODE_SHEAR

SIGMA0 = -5e6  # normal stress during the shear break [Pa]


def spin(sim, w):
    sim.fix_balls([0, 1], velocity=(0.0, 0.0), omega=-w)


def counter_spin(sim, w):
    sim.fix_balls([0], velocity=(0.0, 0.0), omega=-w)
    sim.fix_balls([1], velocity=(0.0, 0.0), omega=w)


def break_in_shear(pair_kit, **kw):
    """A joint broken in shear under SIGMA0, all elements unbonded; returns (sim, slip rate per step)."""
    sim = pair_kit.make_pair(**kw)
    j = pair_kit.joint(sim)
    pair_kit.place_b(sim, SIGMA0 / j.kn)
    f = pair_kit.frame(sim)
    tau_c = j.coh - SIGMA0 * j.tanfa
    ds = tau_c / j.ks / 50.37  # slip per step
    spin(sim, ds / (f.d * sim.dt))
    for _ in range(52):
        pair_kit.step(sim)
    assert sim.n_cracks == j.nr and np.all(sim.cracks["mode"] == MODE_SHEAR)
    assert not sim.fj.bonded.any() and sim.fj.active[0] == 1
    return sim, ds


@pytest.mark.parametrize("mu", [0.2, 0.7])
def test_coulomb_friction_after_break(pair_kit, mu):
    sim, ds = break_in_shear(pair_kit, fj_fric=mu, fj_nr=4)
    j = pair_kit.joint(sim)
    assert j.fric == mu
    w = j.w
    ks_w = j.ks * w  # shear stiffness of the interface [N/m]
    fn0 = SIGMA0 * w
    # sliding on: F_s = -mu |F_n| (opposing the slip of b), F_n unchanged (unbonded elements in
    # full compression carry k_n A_e g_e), F_s resisted by the friction of fj_fric
    for _ in range(20):
        f, r = pair_kit.step(sim)
        assert r.fn == pytest.approx(fn0, rel=1e-9)
        assert r.fs == pytest.approx(-mu * abs(r.fn), rel=1e-12)
    # reverse the slip: elastic unloading with the interface shear stiffness, then sliding the other way
    f = pair_kit.frame(sim)
    spin(sim, -ds / (f.d * sim.dt))
    fs_prev = r.fs
    n_elastic = 0
    for _ in range(200):
        f, r = pair_kit.step(sim)
        expect = min(fs_prev + ks_w * ds, mu * abs(r.fn))
        assert r.fs == pytest.approx(expect, rel=1e-9, abs=1e-9 * abs(fn0))
        n_elastic += expect < mu * abs(r.fn)
        fs_prev = r.fs
    assert r.fs == pytest.approx(mu * abs(fn0), rel=1e-12)
    assert n_elastic >= 5  # the unloading branch was exercised
    assert sim.n_cracks == j.nr  # nothing more to break


def test_no_tension_then_deleted_then_linear_contact(pair_kit):
    ra, rb = 1.0e-3, 0.8e-3
    sim, _ = break_in_shear(pair_kit, ra=ra, rb=rb, fj_nr=3, lin_emod=7e9)
    spin(sim, 0.0)
    # pull apart a little: no tension at all, and the open broken joint is deleted
    pair_kit.place_b(sim, 1e-8)
    pair_kit.step(sim)
    assert np.all(sim.fj.out[0] == 0.0)
    assert sim.fj.active[0] == 0
    # a later touch is a linear contact: k_n = E*_lin 2 min(R) t / (R_a + R_b), pushing b away
    f = pair_kit.frame(sim)
    overlap = 2e-7
    sim.balls.pos[1] = sim.balls.pos[0] + (ra + rb - overlap) * f.n
    f, r = pair_kit.step(sim)
    kn_lin = 7e9 * 2 * min(ra, rb) / (ra + rb)
    np.testing.assert_allclose(sim.fj.out[0, :2], kn_lin * overlap * f.n, rtol=1e-9)
    # and separating again carries nothing
    sim.balls.pos[1] = sim.balls.pos[0] + (ra + rb + 1e-7) * f.n
    pair_kit.step(sim)
    assert np.all(sim.fj.out[0] == 0.0)


def closed_part(kn, rbar, un, th):
    """Continuum F_n and M_c of the compressed part of a fully broken interface (theta > 0)."""
    x0 = min(max(un / th, -rbar), rbar) if th > 0 else (-rbar if un < 0 else rbar)
    fn = kn * (un * (rbar - x0) - th * (rbar**2 - x0**2) / 2)
    mc = kn * (un * (rbar**2 - x0**2) / 2 - th * (rbar**3 - x0**3) / 3)
    return fn, mc, x0


@pytest.mark.parametrize("nr", [1, 4, 5])
def test_broken_interface_resists_rotation_in_partial_contact(pair_kit, nr):
    r0 = 1e-3
    sim, _ = break_in_shear(pair_kit, ra=r0, rb=r0, fj_nr=nr, angle_deg=-40.0)
    sim.set_flat_joint_params(fj_fric=0.0)  # so that the moment on b is M_c alone
    j = pair_kit.joint(sim)
    kn, rbar = j.kn, j.rbar
    u0 = pair_kit.frame(sim).un
    assert u0 < 0
    # rotate b counter-clockwise against a (no slip for equal balls) until xi_0 = -0.1 Rbar
    th_end = -u0 / (0.1 * rbar)
    nsteps = 400
    counter_spin(sim, th_end / nsteps / (2 * sim.dt))
    seen = set()
    for k in range(nsteps + 1):
        f, r = pair_kit.step(sim)
        fn, mc, x0 = closed_part(kn, rbar, f.un, f.th)
        scale = abs(kn) * rbar**2 * (abs(f.un) + abs(f.th) * rbar)
        assert r.fn == pytest.approx(fn, rel=1e-9, abs=1e-12 * scale / rbar), f"step {k}"
        assert r.mc == pytest.approx(mc, rel=1e-9, abs=1e-12 * scale), f"step {k}"
        if k:
            assert np.all(sim.fj.fse[0] == 0.0)  # frictionless now: no element shear force
            assert abs(r.fs) <= 1e-12 * abs(r.fn)
            assert r.mb == -r.ma  # M_b = M_c, M_a = -M_c
            assert r.mc < 0, "a broken interface in contact still resists the rotation of b"
            assert r.fn < 0, "and carries no tension"
        seen.add(x0 > -rbar)
    assert seen == {False, True}  # fully closed first, then partly open
    # open the middle: u_n > 0 but the end at xi = Rbar still closed (xi_0 = 0.5 Rbar)
    th = pair_kit.frame(sim).th
    pair_kit.place_b(sim, 0.5 * th * rbar)
    counter_spin(sim, 0.0)
    f, r = pair_kit.step(sim)
    fn, mc, x0 = closed_part(kn, rbar, f.un, f.th)
    assert f.un > 0 and x0 == pytest.approx(0.5 * rbar)
    assert r.mc == pytest.approx(mc, rel=1e-9) and r.mc < 0
    assert r.fn == pytest.approx(fn, rel=1e-9) and r.fn < 0
    assert sim.fj.active[0] == 1
    # rotate back until the end opens too: the joint is deleted and carries nothing
    counter_spin(sim, -th / 100 / (2 * sim.dt))
    for _ in range(100):
        f, r = pair_kit.step(sim)
        if f.un - f.th * rbar > 0:
            break
        assert sim.fj.active[0] == 1
    assert sim.fj.active[0] == 0 and np.all(sim.fj.out[0] == 0.0)
    assert math.isfinite(sim.dt)


# ---------------------------------------------------------------------------------------------
# The linear model (docs/model.md 2.1): what a deleted joint becomes, and every ball-wall contact.


def test_linear_collision_is_elastic_with_the_linear_stiffness():
    """Two free unbonded balls meet head on: a half period pi sqrt(m_eff / k_n) of contact, e = 1 (no damping)."""
    r, rho, e_lin = 1e-3, 2600.0, 4e9
    m = rho * math.pi * r**2
    kn = e_lin * 2 * r / (2 * r)
    t_contact = math.pi * math.sqrt(0.5 * m / kn)
    dt = t_contact / 400
    gap = 1e-6
    sim = System([[0.0, 0.0], [2 * r + gap, 0.0]], r, rho, lin_emod=e_lin, lin_fric=0.0, damping=0.0, timestep=dt)
    v = 0.05
    sim.balls.vel[:] = [[v, 0.0], [-v, 0.0]]
    touching = []
    for _ in range(int((gap / (2 * v) + 2 * t_contact) / dt)):
        sim.run(1)
        touching.append(bool(np.any(sim.lin.out[:, 0] != 0)))
    touching = np.array(touching)
    assert not touching[-1] and touching.any()
    n_contact = touching.sum()
    assert n_contact * dt == pytest.approx(t_contact, abs=2 * dt)
    np.testing.assert_allclose(sim.balls.vel, [[-v, 0.0], [v, 0.0]], rtol=0, atol=1e-2 * v)
    assert sim.balls.vel[0, 0] < 0 < sim.balls.vel[1, 0]


def test_ball_bounces_off_a_frictionless_wall():
    """Ball-wall k_n = E*_wall 2R t / R = 2 E*_wall t; contact for pi sqrt(m / k_n); it comes back at its speed."""
    r, rho, e_wall = 1e-3, 2600.0, 3e9
    m = rho * math.pi * r**2
    kn = 2 * e_wall
    t_contact = math.pi * math.sqrt(m / kn)
    dt = t_contact / 400
    sim = System([[0.0, r + 1e-6]], r, rho, damping=0.0, timestep=dt)
    sim.add_wall((-0.01, 0.0), (0.01, 0.0), emod=e_wall)
    v = 0.05
    sim.balls.vel[0] = (0.01, -v)
    touching = []
    for _ in range(int((1e-6 / v + 2 * t_contact) / dt)):
        sim.run(1)
        touching.append(bool(np.any(sim.wc.out[:, 1] != 0)))
    assert np.sum(touching) * dt == pytest.approx(t_contact, abs=2 * dt)
    np.testing.assert_allclose(sim.balls.vel[0], (0.01, v), rtol=0, atol=1e-2 * v)
    assert sim.balls.omega[0] == 0.0  # frictionless: no spin
    assert sim.wall_forces[0, 0] == 0.0


@pytest.mark.parametrize("push_over_mu_press", [0.5, 6.0])
def test_disk_on_a_frictional_wall_rolls_or_slides(push_over_mu_press):
    """A disk pressed onto a wall (force P) and pushed along it (force T at the centre).

    Rolling without slip needs friction T/3 (disk, I = m R^2 / 2): a = 2T/(3m), alpha = -a/R.
    If T/3 > mu P it slides: a = (T - mu P)/m, alpha = -mu P R / I. (Contact-point signs:
    docs/model.md 2, delta_s with the wall as b.)
    """
    r, rho, mu = 1e-3, 2600.0, 0.4
    sim = System([[0.0, r]], r, rho, damping=0.0, timestep=2e-8)
    sim.add_wall((-1.0, 0.0), (1.0, 0.0), emod=5e9, kratio=1.5, fric=mu)
    m, inertia = sim.balls.mass[0], sim.balls.inertia[0]
    press = 1.0  # [N]
    push = push_over_mu_press * mu * press
    sim.balls.pos[0, 1] = r - press / (2 * 5e9)  # start at the static overlap
    sim.balls.ext_force[0] = (push, -press)
    n = 4000
    ts, xs, ths = [], [], []
    for _ in range(n // 20):
        sim.run(20)
        ts.append(sim.time)
        xs.append(sim.balls.pos[0, 0])
        ths.append(sim.balls.theta[0])
    ts, xs, ths = map(np.array, (ts, xs, ths))
    a_fit = 2 * np.polyfit(ts, xs, 2)[0]
    alpha_fit = 2 * np.polyfit(ts, ths, 2)[0]
    if push / 3 <= mu * press:
        a, alpha = 2 * push / (3 * m), -2 * push / (3 * m) / r
    else:
        a, alpha = (push - mu * press) / m, -mu * press * r / inertia
    assert a_fit == pytest.approx(a, rel=0.02)
    assert alpha_fit == pytest.approx(alpha, rel=0.02)
