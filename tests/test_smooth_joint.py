"""The smooth joint (docs/model.md 2.3) against its analytic behaviour: two blocks across a joint plane.

- Kinematic two blocks (every ball's motion prescribed, random radii and positions, the joint at
  several dips): the joint's normal and shear forces are sj_kn and sj_ks times the summed contact
  areas times the displacement; a bonded joint lets go, every contact in the same step, when
  tau = sj_coh + sigma tan(sj_fa) (sigma compression positive), then slides at tau = sj_fric sigma;
  an unbonded one slides at tau = sj_fric sigma; with dilation the stress-free opening grows by
  tan(sj_da) per unit of slip (and the normal force with it, the opening being held); a joint pulled
  apart breaks in tension at sj_ten. Crack records of kind 3 / 4.
- Load-controlled block (one free ball on several fixed ones across the joint, forces applied): it
  holds at 0.99 and slides at 1.01 of the analytic sliding load (bonded and unbonded), whatever the
  radii and positions; sliding under load with dilation opens the joint by tan(sj_da) per unit slip.
- Linear and angular momentum are conserved, energy too while the joints are elastic.
"""

import math

import numpy as np
import pytest

from rockdem import System
from rockdem.genesis.lattice import hex_lattice, jittered_lattice, lattice_pairs
from rockdem.measure.energy import strain_energy

KN, KS = 3e13, 1.2e13  # [Pa/m]


def joint_frame(dip):
    d = math.radians(dip)
    n_up = np.array([-math.sin(d), math.cos(d)])
    return n_up, np.array([math.cos(d), math.sin(d)])


# ------------------------------------------------------------------ kinematic two blocks
def two_blocks(seed, dip, **sj):
    """Disks of random radii (0.24-0.4 mm) at jittered lattice points in about 6 x 6 mm, a joint through the
    centre at ``dip``, smooth joints on the neighbour pairs across it whose shadows on the joint overlap;
    every ball's motion prescribed."""
    rng = np.random.default_rng(seed)
    pos = hex_lattice(8, 9, 0.4e-3)
    pos += rng.normal(0.0, 0.03e-3, pos.shape)
    rad = rng.uniform(0.24e-3, 0.4e-3, len(pos))
    n_up, t_up = joint_frame(dip)
    side = (pos - pos.mean(axis=0)) @ n_up
    pairs = lattice_pairs(pos, rad, 0.35e-3)
    cross = pairs[side[pairs[:, 0]] * side[pairs[:, 1]] < 0]
    shadows = np.abs((pos[cross[:, 1]] - pos[cross[:, 0]]) @ t_up) < rad[cross[:, 0]] + rad[cross[:, 1]]
    cross = cross[shadows]  # pairs side by side along the joint never meet across it (docs/model.md 2.3)
    sim = System(pos, rad, 2600.0, lin_emod=5e9, lin_fric=0.5)
    sim.add_smooth_joints(cross, dip=dip, sj_kn=KN, sj_ks=KS, **sj)
    sim.fix_balls(np.arange(sim.n), velocity=(0.0, 0.0), omega=0.0)
    upper = side > 0
    area = np.sum(2.0 * sj.get("sj_rmul", 1.0) * np.minimum(rad[cross[:, 0]], rad[cross[:, 1]]))
    return sim, upper, n_up, t_up, area


def block_forces(sim, upper, n_up, t_up):
    """(N compression positive, T along t_up) on the upper block from its smooth joints [N]."""
    sj = sim.sj
    sign = np.where(upper[sj.b], 1.0, -1.0)  # the slot holds the force on b
    f = (sign[:, None] * sj.out[:, :2]).sum(axis=0)
    return float(f @ n_up), float(f @ t_up)


def move(sim, upper, velocity, steps, record=None):
    sim.balls.vel[upper] = velocity
    rows = []
    for _ in range(steps):
        sim.run(1)
        if record is not None:
            rows.append(record())
    return rows


@pytest.mark.parametrize("seed,dip", [(1, 0.0), (2, 30.0), (3, 125.0)])
def test_joint_stiffness_is_kn_ks_times_the_summed_areas(seed, dip):
    sim, upper, n_up, t_up, area = two_blocks(seed, dip, sj_fric=0.6)
    assert sim.sj.a.size >= 8
    dt, v = sim.dt, 0.01
    move(sim, upper, -v * n_up, 20)  # close the joint by 20 v dt
    n, t = block_forces(sim, upper, n_up, t_up)
    assert n == pytest.approx(KN * area * 20 * v * dt, rel=1e-9)
    assert abs(t) < 1e-9 * n
    move(sim, upper, v * t_up, 7)  # shear by 7 v dt, below the friction limit
    n2, t2 = block_forces(sim, upper, n_up, t_up)
    assert n2 == pytest.approx(n, rel=1e-9)
    assert -t2 == pytest.approx(KS * area * 7 * v * dt, rel=1e-9)
    assert 7 * KS < 0.6 * 20 * KN  # (it did not slip)


@pytest.mark.parametrize("seed,dip,fa,fric", [(4, 20.0, 30.0, 0.3), (5, 65.0, 10.0, 0.5), (6, 160.0, 40.0, 0.2)])
def test_bonded_block_lets_go_at_the_coulomb_strength_then_slides_on_friction(seed, dip, fa, fric):
    coh = 2e6
    sim, upper, n_up, t_up, area = two_blocks(seed, dip, sj_bonded=1, sj_ten=1e7, sj_coh=coh, sj_fa=fa,
                                              sj_fric=fric)  # fmt: skip
    m = sim.sj.a.size
    dt, v = sim.dt, 0.01
    move(sim, upper, -v * n_up, 10)
    sigma = KN * 10 * v * dt  # compression [Pa]
    rows = move(sim, upper, v * t_up, 400, lambda: (*block_forces(sim, upper, n_up, t_up), sim.n_cracks))
    n, t, cracks = (np.array(c) for c in zip(*rows))
    k = int(np.argmax(cracks > 0))
    assert cracks[k] == m, "every contact of the block breaks in the same step"
    strength = (coh + sigma * math.tan(math.radians(fa))) * area
    t_max = -t[k - 1]  # the largest shear force held
    assert 0.0 <= strength - t_max <= KS * area * v * dt * (1 + 1e-9)
    assert -t[k + 1:] == pytest.approx(fric * n[k + 1:], rel=1e-9)  # then Coulomb sliding on sj_fric
    cr = sim.cracks
    assert set(cr["mode"].tolist()) == {4}  # smooth-joint shear
    assert np.allclose(cr["angle_deg"], dip % 180.0, atol=1e-9)
    np.testing.assert_allclose(np.sort(cr["length"]), np.sort(sim.sj.area))
    a, b = sim.sj.a[cr["contact"]], sim.sj.b[cr["contact"]]
    np.testing.assert_array_equal(cr["ball_a"], a)
    np.testing.assert_array_equal(cr["ball_b"], b)


@pytest.mark.parametrize("seed,dip,fric", [(7, 0.0, 0.5), (8, 45.0, 0.8), (9, 100.0, 0.3)])
def test_unbonded_block_slides_at_friction_times_normal_force(seed, dip, fric):
    sim, upper, n_up, t_up, area = two_blocks(seed, dip, sj_fric=fric)
    dt, v = sim.dt, 0.01
    move(sim, upper, -v * n_up, 10)
    rows = move(sim, upper, v * t_up, 60, lambda: block_forces(sim, upper, n_up, t_up))
    n, t = (np.array(c) for c in zip(*rows))
    assert n == pytest.approx(KN * area * 10 * v * dt, rel=1e-9)  # no dilation: the normal force stays
    slip = -t >= fric * n * (1 - 1e-12)
    k = int(np.argmax(slip))
    assert k > 0 and slip[k:].all()
    assert -t[k - 1] == pytest.approx(KS * area * k * v * dt, rel=1e-9) and -t[k - 1] < fric * n[k - 1]
    assert -t[k:] == pytest.approx(fric * n[k:], rel=1e-9)


@pytest.mark.parametrize("da", [5.0, 20.0])
def test_dilation_raises_the_stress_free_opening_by_tan_da_per_unit_slip(da):
    fric = 0.4
    sim, upper, n_up, t_up, area = two_blocks(10, 35.0, sj_fric=fric, sj_da=da)
    dt, v = sim.dt, 0.01
    move(sim, upper, -v * n_up, 10)
    rows = move(sim, upper, v * t_up, 80, lambda: (*block_forces(sim, upper, n_up, t_up), float(sim.sj.ud.mean())))
    n, t, ud = (np.array(c) for c in zip(*rows))
    sliding = -t >= fric * n * (1 - 1e-12)
    k = int(np.argmax(sliding))
    plastic = v * dt * np.arange(1, 81) - (-t) / (KS * area)  # total shear displacement minus the elastic part
    tan = math.tan(math.radians(da))
    np.testing.assert_allclose(ud[k:] - ud[k], tan * (plastic[k:] - plastic[k]), rtol=1e-7, atol=1e-20)
    np.testing.assert_allclose(n[k:] - n[k], KN * area * tan * (plastic[k:] - plastic[k]), rtol=1e-7)
    assert np.all(np.diff(n[k:]) > 0)  # the held opening makes the normal force grow


def test_bonded_joint_breaks_in_tension_at_sj_ten():
    ten = 1.5e6
    sim, upper, n_up, t_up, area = two_blocks(11, 70.0, sj_bonded=1, sj_ten=ten, sj_coh=1e8, sj_fric=0.5)
    dt, v = sim.dt, 0.01
    rows = move(sim, upper, v * n_up, 200, lambda: (*block_forces(sim, upper, n_up, t_up), sim.n_cracks))
    n, t, cracks = (np.array(c) for c in zip(*rows))
    k = int(np.argmax(cracks > 0))
    assert cracks[k] == sim.sj.a.size
    assert 0.0 <= ten * area - (-n[k - 1]) <= KN * area * v * dt * (1 + 1e-9)
    assert np.all(n[k:] == 0.0) and np.all(t[k:] == 0.0)  # open: nothing carried
    assert set(sim.cracks["mode"].tolist()) == {3}


# ---------------------------------------------------------------- a loaded block
def loaded_ball(seed, dip, **sj):
    """One free ball (rotation held) across the joint from 3-4 fixed balls of random radii and positions."""
    rng = np.random.default_rng(seed)
    n_up, t_up = joint_frame(dip)
    rb = rng.uniform(0.4e-3, 1.2e-3)
    pos = [rng.uniform(0.5, 1.0) * rb * n_up]
    rad = [rb]
    for _ in range(rng.integers(3, 5)):
        r = rng.uniform(0.3e-3, 1.2e-3)
        pos.append(rng.uniform(-0.7, 0.7) * (r + rb) * t_up - rng.uniform(0.2, 1.0) * r * n_up)
        rad.append(r)
    pos, rad = np.array(pos), np.array(rad)
    sim = System(pos, rad, 2600.0, lin_emod=5e9, lin_fric=0.5)
    pairs = [(0, i) for i in range(1, len(rad))]
    sim.add_smooth_joints(pairs, dip=dip, sj_kn=KN, sj_ks=KS, **sj)
    sim.fix_balls(np.arange(1, len(rad)), velocity=(0.0, 0.0), omega=0.0)
    sim.balls.fix[0] = 2  # rotation held, translation free
    area = float(np.sum(2.0 * np.minimum(rad[0], rad[1:])))
    return sim, n_up, t_up, area


def load(sim, normal_force, shear_force, ramp=600, hold=600, chunk=10):
    """On ball 0: ramp ``normal_force`` (2,) [N] linearly and let it settle, then ramp ``shear_force`` on top and
    hold both; returns the ball's path during the shear phase (k, 2) and its position before it."""
    for k in range((ramp + hold) // chunk):
        sim.balls.ext_force[0] = np.asarray(normal_force) * min(1.0, (k + 1) * chunk / ramp)
        sim.run(chunk)
    start = sim.balls.pos[0].copy()
    path = []
    for k in range((ramp + hold) // chunk):
        sim.balls.ext_force[0] = normal_force + np.asarray(shear_force) * min(1.0, (k + 1) * chunk / ramp)
        sim.run(chunk)
        path.append(sim.balls.pos[0].copy())
    return np.array(path), start


@pytest.mark.parametrize("seed,dip", [(1, 10.0), (2, 50.0), (3, 140.0)])
def test_loaded_block_slides_at_the_friction_load_whatever_the_balls(seed, dip):
    fric, normal = 0.45, 200.0  # [-], [N]
    for factor, slides in ((0.99, False), (1.01, True)):
        sim, n_up, t_up, area = loaded_ball(seed, dip, sj_fric=fric)
        path, x0 = load(sim, -normal * n_up, factor * fric * normal * t_up)
        slid = (path[-1] - x0) @ t_up
        elastic = factor * fric * normal / (KS * area)
        if slides:
            assert slid > 20 * elastic
        else:
            assert slid < 1.5 * elastic and np.linalg.norm(sim.balls.vel[0]) * sim.dt < 1e-3 * elastic


@pytest.mark.parametrize("seed,dip", [(4, 25.0), (5, 80.0)])
def test_loaded_bonded_block_lets_go_at_the_coulomb_load_whatever_the_balls(seed, dip):
    coh, fa, normal = 1e6, 25.0, 300.0
    for factor, breaks in ((0.99, False), (1.01, True)):
        sim, n_up, t_up, area = loaded_ball(seed, dip, sj_bonded=1, sj_ten=1e7, sj_coh=coh, sj_fa=fa, sj_fric=0.1)
        strength = coh * area + normal * math.tan(math.radians(fa))  # tau A = c A + sigma A tan(phi)
        path, x0 = load(sim, -normal * n_up, factor * strength * t_up)
        slid = (path[-1] - x0) @ t_up
        assert (sim.n_cracks == sim.sj.a.size) == breaks and (sim.n_cracks == 0) != breaks
        if breaks:
            assert slid > 20 * strength / (KS * area)


@pytest.mark.parametrize("da", [8.0, 25.0])
def test_sliding_under_load_opens_the_joint_by_tan_da_per_unit_slip(da):
    """Under a constant normal load the ball is dragged slowly along the joint by a soft spring (its force
    updated every 10 steps): quasi-static sliding, the normal opening grows by tan(sj_da) per unit of slip."""
    fric, normal = 0.3, 200.0
    sim, n_up, t_up, area = loaded_ball(6, 30.0, sj_fric=fric, sj_da=da)
    load(sim, -normal * n_up, 0.0 * t_up, ramp=300, hold=300)
    x0 = sim.balls.pos[0].copy()
    k_drive = 0.02 * KS * area  # [N/m], soft against the joint
    s0 = fric * normal / k_drive  # the spring's stretch at which sliding starts
    path = []
    for k in range(400):
        target = s0 * min(1.0, k / 50) + 3e-9 * max(0, k - 50)  # then 3 nm per 10 steps
        sim.balls.ext_force[0] = -normal * n_up + k_drive * (target - (sim.balls.pos[0] - x0) @ t_up) * t_up
        sim.run(10)
        path.append(sim.balls.pos[0] - x0)
    s, u = np.array(path) @ t_up, np.array(path) @ n_up
    assert s[-1] - s[200] > 100 * fric * normal / (KS * area)  # slid far more than the elastic shear
    assert (u[-1] - u[200]) / (s[-1] - s[200]) == pytest.approx(math.tan(math.radians(da)), rel=2e-3)


# ---------------------------------------------------------------- conservation
def free_cluster(seed, bonded=1, **sj):
    pos, rad = jittered_lattice(4e-3, 4e-3, 0.3e-3, 0.4e-3, seed=seed)
    pos = pos - pos.mean(axis=0)
    sim = System(pos, rad, 2600.0, damping=0.0, lin_emod=5e9, lin_fric=0.5)
    pairs = lattice_pairs(pos, rad, 0.1e-3)
    rng = np.random.default_rng(seed)
    sim.add_flat_joints(pairs[::2], fj_emod=5e9, fj_kratio=2.0, fj_ten=1e15, fj_coh=1e15)
    sim.add_smooth_joints(pairs[1::2], dip=rng.uniform(0, 180, len(pairs[1::2])), sj_kn=1e13, sj_ks=5e12,
                          sj_bonded=bonded, **sj)  # fmt: skip
    v = rng.normal(0.0, 0.05, (sim.n, 2))
    b = sim.balls
    b.vel[:] = v - (b.mass[:, None] * v).sum(axis=0) / b.mass.sum()
    b.omega[:] = rng.normal(0.0, 0.05, sim.n) / rad
    return sim


def test_momentum_conserved_with_smooth_joints_breaking_and_sliding():
    sim = free_cluster(3, sj_ten=2e5, sj_coh=4e5, sj_fric=0.4, sj_da=10.0)
    b = sim.balls

    def momenta():
        p = (b.mass[:, None] * b.vel).sum(axis=0)
        ang = np.sum(b.mass * (b.pos[:, 0] * b.vel[:, 1] - b.pos[:, 1] * b.vel[:, 0]) + b.inertia * b.omega)
        return p, ang

    p0, l0 = momenta()
    scale_p = float(np.sum(b.mass * np.hypot(*b.vel.T)))
    scale_l = float(np.sum(b.mass * np.hypot(*b.pos.T) * np.hypot(*b.vel.T)))
    sim.run(3000)
    p1, l1 = momenta()
    assert sim.n_cracks > 5 and np.any(sim.sj.ud > 0), "joints broke and slid"
    assert np.all(np.abs(p1 - p0) < 1e-12 * scale_p)
    assert abs(l1 - l0) < 1e-12 * scale_l


def test_energy_constant_with_elastic_smooth_joints():
    sim = free_cluster(4, sj_ten=1e15, sj_coh=1e15)
    b = sim.balls
    energies = []
    for k in range(101):  # 10^4 steps
        if k:
            sim.run(99)
        v_minus, w_minus = b.vel.copy(), b.omega.copy()
        sim.run(1)  # forces of the positions before this step
        ke = 0.5 * np.sum(b.mass * np.sum(v_minus * b.vel, axis=1)) + 0.5 * np.sum(b.inertia * w_minus * b.omega)
        assert not np.any(sim.lin.out), "a linear contact touched"
        energies.append(ke + strain_energy(sim))  # elastic joints: exact energies of the step's forces
    e = np.array(energies)
    assert np.ptp(e) < 1e-3 * e.mean()


@pytest.mark.parametrize("kw,msg", [
    ({"dip": 0.0, "sj_ks": 1e13}, "sj_kn"),
    ({"dip": 0.0, "sj_kn": 1e13, "sj_ks": 0.0}, "sj_ks"),
    ({"dip": 0.0, "sj_kn": 1e13, "sj_ks": 1e13, "sj_fa": 90.0}, "sj_fa"),
    ({"dip": 0.0, "sj_kn": 1e13, "sj_ks": 1e13, "sj_da": -1.0}, "sj_da"),
    ({"dip": 0.0, "sj_kn": 1e13, "sj_ks": 1e13, "sj_bonded": True, "sj_coh": 1e6}, "sj_ten"),
    ({"sj_kn": 1e13, "sj_ks": 1e13}, "normal=... or dip="),
    ({"normal": (0.0, 0.0), "sj_kn": 1e13, "sj_ks": 1e13}, "no direction"),
    ({"dip": 0.0, "sj_kn": "3GPa", "sj_ks": 1e13}, "unit"),
    ({"dip": 0.0, "sj_kn": 1e13, "sj_ks": 1e13, "sj_bogus": 1}, "sj_bogus"),
])  # fmt: skip
def test_bad_smooth_joint_parameters_are_refused(kw, msg):
    sim = System([[0.0, 0.0], [0.0, 2e-3]], 1e-3, 2600.0)
    with pytest.raises(ValueError, match=msg):
        sim.add_smooth_joints([[0, 1]], **kw)
    assert sim.sj.a.size == 0
