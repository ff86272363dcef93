"""Every jitted kernel against its NumPy twin in tests/reference.py (docs/model.md section 6, test 8).

The states are random: jittered packings with per-joint random parameters
(N_r 1..5, radius multiplier, strengths), partly broken and deleted joints,
random element shear forces, random positions, rotations, velocities and spins,
overlapping and separated linear contacts, walls including ones a ball touches
only at an end. Tolerances are at round-off level: floats agree to 1e-12 of the
largest value of their array (the kernel's fully bonded fast path uses closed
forms that equal the element sums only up to round-off), integers and flags exactly.
"""

import numpy as np
import pytest
import reference as ref

from rockdem import System
from rockdem import state as S
from rockdem.genesis.lattice import hex_lattice, lattice_pairs
from rockdem.kernels import cracks, forces, integrate, laws, loop, neighbors, servo, timestep

RTOL = 1e-12


def close(actual, desired, rtol=RTOL, what=""):
    actual, desired = np.asarray(actual, float), np.asarray(desired, float)
    scale = float(np.max(np.abs(desired), initial=0.0))
    np.testing.assert_allclose(actual, desired, rtol=rtol, atol=rtol * scale, err_msg=what)


def same_state(kernel_tup, ref_tup, rtol=RTOL, skip=()):
    for name in kernel_tup._fields:
        if name in skip:
            continue
        a, b = getattr(kernel_tup, name), getattr(ref_tup, name)
        if a.dtype.kind in "iub":
            np.testing.assert_array_equal(a, b, err_msg=name)
        else:
            close(a, b, rtol, what=name)


def random_system(seed, n_side=10, walls=True, bonded_every=1, smooth=True, nr_hi=6):
    """A packed System with random joints and a random, partly damaged state (see the module docstring).

    ``nr_hi``: the joints' element counts are drawn from 1 ... nr_hi - 1.

    With ``smooth`` a fifth of the pairs are smooth joints (random planes, parameters and state,
    bonded or not, some far apart with their shadows apart: out of range).
    """
    rng = np.random.default_rng(seed)
    # a disordered triangular packing in which about half the neighbours overlap a little
    spacing = 0.8e-3
    pos = hex_lattice(n_side, n_side, 0.5 * spacing)
    pos += rng.normal(0.0, 0.01 * spacing, pos.shape)
    rad = 0.5 * spacing * rng.uniform(0.96, 1.03, pos.shape[0])
    pairs = lattice_pairs(pos, rad, 0.05 * spacing)
    pairs = pairs[rng.random(len(pairs)) < (0.75 if bonded_every == 1 else 1.0 / bonded_every)]
    k = len(pairs)
    sim = System(
        pos, rad, rng.uniform(2000, 3000, len(rad)), lin_emod=rng.uniform(2e9, 8e9, len(rad)),
        lin_kratio=rng.uniform(1, 3, len(rad)), lin_fric=rng.uniform(0, 0.8, len(rad)),
    )  # fmt: skip
    kn_typ = 5e9 / spacing
    u_typ = 2e-6  # typical opening after the perturbation below [m]
    sim.add_flat_joints(
        pairs,
        fj_emod=rng.uniform(2e9, 8e9, k),
        fj_kratio=rng.uniform(1.0, 3.0, k),
        fj_ten=rng.uniform(0.0, 1.0, k) * kn_typ * u_typ,
        fj_coh=rng.uniform(0.2, 2.0, k) * kn_typ * u_typ,
        fj_fa=rng.uniform(0, 60, k),
        fj_fric=rng.uniform(0, 1, k),
        fj_nr=rng.integers(1, nr_hi, k),
        fj_rmul=rng.uniform(0.5, 1.0, k),
    )
    if smooth:
        _add_random_smooth_joints(sim, rng, pairs, spacing, kn_typ, u_typ)
    if walls:
        lo, hi = pos.min(axis=0) - rad.max(), pos.max(axis=0) + rad.max()
        sim.add_wall((lo[0] - 1e-3, lo[1] + 0.2e-3), (hi[0] + 1e-3, lo[1] + 0.2e-3), velocity=(0, 0.01), fric=0.3)
        sim.add_wall((hi[0] - 0.2e-3, lo[1]), (hi[0] - 0.2e-3, hi[1]), velocity=(-0.02, 0.0), fric=0.0)
        # a short segment whose end pokes into the top balls
        sim.add_wall((0.5 * (lo[0] + hi[0]), hi[1] - 0.3e-3), (0.5 * (lo[0] + hi[0]), hi[1] + 2e-3), fric=0.5)
    sim.rebuild()
    b, fj = sim.balls, sim.fj
    nb = sim.n
    b.pos[:] += rng.normal(0, u_typ, (nb, 2))
    b.theta[:] = rng.normal(0, u_typ / 0.4e-3, nb)
    b.vel[:] = rng.normal(0, 0.5, (nb, 2))
    b.omega[:] = rng.normal(0, 0.5 / 0.4e-3, nb)
    b.ext_force[:] = rng.normal(0, 1.0, (nb, 2))
    b.ext_moment[:] = rng.normal(0, 1e-4, nb)
    b.fix[:] = rng.choice([0, 0, 0, 1, 2, 3], nb)
    # damage: a third intact, a third partly broken, a third fully broken (some of those deleted)
    k = fj.a.size
    kind = rng.integers(0, 3, k)
    nrmax = fj.bonded.shape[1]
    used = np.arange(nrmax)[None, :] < fj.nr[:, None]
    partly = rng.random((k, nrmax)) < 0.5
    fj.bonded[:] = np.where(kind[:, None] == 0, 1, np.where(kind[:, None] == 1, partly, 0)) * used
    fj.active[:] = np.where((kind == 2) & (rng.random(k) < 0.5), 0, 1)
    # and the three most overlapping joints are deleted ones: their slots act as linear contacts
    gap = np.hypot(*(b.pos[fj.b] - b.pos[fj.a]).T) - b.radius[fj.a] - b.radius[fj.b]
    most = np.argsort(gap)[:3]
    fj.active[most] = 0
    fj.bonded[most] = 0
    ks_typ = fj.ks * fj.le
    fj.fse[:] = rng.normal(0, 1, (k, nrmax)) * (ks_typ * u_typ)[:, None] * used
    sim.lin.fs[:] = rng.normal(0, 1, sim.lin.fs.size) * 1e-2
    sim.wc.fs[:] = rng.normal(0, 1, sim.wc.fs.size) * 1e-2
    sj = sim.sj
    m = sj.a.size
    if m:
        sj.bonded[:] = rng.random(m) < 0.5
        sj.un[:] = rng.normal(0, u_typ, m)
        sj.ud[:] = np.where(sj.bonded == 0, rng.uniform(0, u_typ, m), 0.0)
        sj.fs[:] = rng.normal(0, 3, m) * sj.ks * sj.area * u_typ
    return sim


def _add_random_smooth_joints(sim, rng, pairs, spacing, kn_typ, u_typ):
    """A fifth of the bonded pairs become smooth joints, plus three far pairs whose shadows on the joint are apart."""
    pick = pairs[rng.random(len(pairs)) < 0.2]
    far = []
    n = sim.n
    pos = sim.balls.pos
    for i in rng.choice(n, 6, replace=False):
        d = np.hypot(*(pos - pos[i]).T)
        j = int(np.argmin(np.where((d > 2.2 * spacing) & (d < 3.5 * spacing), d, np.inf)))
        far.append(sorted((int(i), j)))
    far = [f for f in {tuple(f) for f in far} if f not in {tuple(p) for p in pick.tolist()}][:3]
    k = len(pick)
    dips = rng.uniform(0, 180, k)
    br = pos[[f[1] for f in far]] - pos[[f[0] for f in far]]
    far_dips = np.degrees(np.arctan2(br[:, 1], br[:, 0]))  # the plane contains the branch: shadows apart
    all_pairs = np.vstack([pick, np.array(far, np.int64).reshape(-1, 2)])
    m = len(all_pairs)
    sim.add_smooth_joints(
        all_pairs, dip=np.concatenate([dips, far_dips]), sj_kn=rng.uniform(0.5, 2.0, m) * kn_typ,
        sj_ks=rng.uniform(0.3, 1.0, m) * kn_typ, sj_bonded=1, sj_ten=rng.uniform(0.0, 1.0, m) * kn_typ * u_typ,
        sj_coh=rng.uniform(0.2, 2.0, m) * kn_typ * u_typ, sj_fa=rng.uniform(0, 60, m), sj_fric=rng.uniform(0, 1, m),
        sj_da=rng.uniform(0, 30, m), sj_rmul=rng.uniform(0.5, 1.0, m),
    )  # fmt: skip


SEEDS = [0, 1, 2, 3]


# ---------------------------------------------------------------------- laws
def test_laws_against_reference():
    rng = np.random.default_rng(11)
    for _ in range(2000):
        fs, cap = rng.normal() * 10, abs(rng.normal()) * rng.choice([0, 1, 10])
        assert laws.coulomb_cap(fs, cap) == ref.coulomb_cap(fs, cap)
        kn, le = 10 ** rng.uniform(11, 13), rng.uniform(1e-4, 1e-3)
        ge = rng.normal() * 1e-6 * rng.choice([0, 1])
        th = rng.normal() * 1e-2 * rng.choice([0, 1, 1])
        got, want = laws.unbonded_element(kn, ge, th, le), ref.unbonded_element(kn, ge, th, le)
        scale = kn * le * (abs(ge) + abs(th) * le)
        assert got[0] == pytest.approx(want[0], rel=RTOL, abs=RTOL * scale)
        assert got[1] == pytest.approx(want[1], rel=RTOL, abs=RTOL * scale * le)
        sig, tau = rng.normal() * 5e6, abs(rng.normal()) * 5e6
        ten, coh, tanfa = abs(rng.normal()) * 3e6, abs(rng.normal()) * 6e6, rng.uniform(0, 2)
        assert laws.bonded_breaks(sig, tau, ten, coh, tanfa) == ref.bonded_breaks(sig, tau, ten, coh, tanfa)


# -------------------------------------------------------------------- forces
@pytest.mark.parametrize("seed", SEEDS)
def test_flat_joint_forces(seed):
    sim = random_system(seed)
    dt = sim.dt
    fj_k, fj_r = ref.copy_state(sim.fj), ref.copy_state(sim.fj)
    got = forces.flat_joint_forces(sim.balls, fj_k, dt)
    want = ref.flat_joint_forces(ref.copy_state(sim.balls), fj_r, dt)
    assert tuple(got) == want
    same_state(fj_k, fj_r)
    # the random state exercised every branch
    assert want[0] > 0 and want[1] > 0
    assert np.any(fj_r.event == 1) and np.any(fj_r.event == 2)
    assert np.any((sim.fj.active == 0) & np.any(fj_r.out[:, :2] != 0, axis=1))  # deleted, touching
    intact = np.all(sim.fj.bonded == (np.arange(sim.fj.bonded.shape[1]) < sim.fj.nr[:, None]), axis=1)
    assert np.any(intact & ~fj_r.flag.astype(bool) & (sim.fj.active == 1))  # the fast path


def test_flat_joint_forces_all_intact_fast_path():
    """Every joint fully bonded and strong: only the kernel's closed forms run; they equal the element sums."""
    sim = random_system(5)
    fj = sim.fj
    fj.bonded[:] = np.arange(fj.bonded.shape[1])[None, :] < fj.nr[:, None]
    fj.active[:] = 1
    fj.ten[:] = fj.coh[:] = 1e15
    fj_k, fj_r = ref.copy_state(fj), ref.copy_state(fj)
    dt = sim.dt
    assert tuple(forces.flat_joint_forces(sim.balls, fj_k, dt)) == (0, 0)
    assert ref.flat_joint_forces(ref.copy_state(sim.balls), fj_r, dt) == (0, 0)
    same_state(fj_k, fj_r)


@pytest.mark.parametrize("seed", SEEDS)
def test_simd_pass_of_the_force_region_is_the_slot_bit_for_bit(seed):
    """The force region does the intact joints that hold in a pass written for SIMD lanes (forces._fj_intact_pass)
    and leaves the others to the slot: the same flat-joint state, bit for bit, as the slot alone
    (flat_joint_forces), on a state with intact joints that hold and that break, partly broken and deleted ones,
    and intact ones of more elements than the pass takes (laws.SHORT_SUM); and the element sums of the reference
    once the intact joints' shear is spread into their elements."""
    sim = random_system(seed, nr_hi=2 * laws.SHORT_SUM)
    fj = sim.fj
    full = fj.active.astype(bool) & np.all(fj.bonded == (np.arange(fj.bonded.shape[1]) < fj.nr[:, None]), axis=1)
    fj.fse[full] = fj.fse[full][:, :1] * (np.arange(fj.fse.shape[1]) < fj.nr[full][:, None])  # equal shears
    forces.mark_intact(fj)  # what a run's first step does
    intact = fj.intact.astype(bool)
    long = fj.nr > laws.SHORT_SUM
    assert np.any(intact & long) and np.any(intact & ~long) and np.any(~intact & fj.active.astype(bool))
    simd, slot = ref.copy_state(fj), ref.copy_state(fj)
    reference = ref.copy_state(fj)
    ref.flat_joint_forces(ref.copy_state(sim.balls), reference, sim.dt)
    got = forces.contact_forces(sim.balls, sim.walls, simd, sim.lin, sim.sj, sim.wc, sim.dt, 2,
                                np.empty(fj.a.size, np.uint32))  # fmt: skip
    want = forces.flat_joint_forces(sim.balls, slot, sim.dt)
    assert got[1] == want[1] and got[0] >= want[0]  # the region's breaks add the smooth joints'
    for name in slot._fields:
        np.testing.assert_array_equal(getattr(simd, name), getattr(slot, name), err_msg=name)
    # the pass alone does intact joints itself, and leaves every other one (and those that break) to the slot
    alone, b = ref.copy_state(fj), sim.balls
    slow = np.full(fj.a.size, 7, np.uint32)
    nslow = forces._fj_intact_pass(np.uint64(0), np.uint64(fj.a.size), b.pos, b.vel, b.radius, b.theta, b.omega,
                                   alone.a, alone.b, alone.active, alone.intact, alone.gc0, alone.dth0, alone.kn,
                                   alone.ks, alone.ten, alone.coh, alone.tanfa, alone.rbar, alone.le, alone.nr,
                                   alone.fs1, alone.out.reshape(-1), slow, sim.dt)  # fmt: skip
    assert np.all(np.isin(slow, (0, 1))) and nslow == slow.sum()
    done = slow == 0
    assert np.any(intact & done) and not np.any(done & (~intact | long))
    assert np.any(intact & ~long & ~done & (simd.intact == 0)), "intact joints that broke went to the slot"
    np.testing.assert_array_equal(alone.out[done], simd.out[done])
    np.testing.assert_array_equal(alone.fs1[done], simd.fs1[done])
    forces.spread_intact(simd)
    same_state(simd, reference, skip=("intact", "fs1"))


@pytest.mark.parametrize("seed", SEEDS)
def test_smooth_joint_forces(seed):
    sim = random_system(seed)
    dt = sim.dt
    sj_k, sj_r = ref.copy_state(sim.sj), ref.copy_state(sim.sj)
    got = forces.smooth_joint_forces(sim.balls, sj_k, dt)
    want = ref.smooth_joint_forces(ref.copy_state(sim.balls), sj_r, dt)
    assert got == want
    same_state(sj_k, sj_r)
    # the random state exercised every branch
    was = sim.sj
    assert np.any(sj_r.event == 1) and np.any(sj_r.event == 2)
    held = (was.bonded == 1) & (sj_r.bonded == 1)
    assert np.any(held)
    unb = was.bonded == 0
    loaded = np.any(sj_r.out[:, :2] != 0, axis=1)
    assert np.any(unb & loaded & (sj_r.ud > was.ud)), "unbonded joints that slip and dilate"
    assert np.any(unb & loaded & (sj_r.ud == was.ud)), "unbonded joints that stick"
    assert np.any(unb & ~loaded & (sj_r.un < sj_r.ud)), "closed but out of range (shadows apart)"
    assert np.any(unb & ~loaded & (sj_r.un >= sj_r.ud)), "open"


def test_smooth_joint_replaces_the_flat_joint_and_is_no_linear_candidate():
    """docs/model.md 2.3: installing a smooth joint on a bonded pair removes its flat joint; the pair never
    appears among the linear candidates."""
    sim = random_system(0, smooth=False)
    pairs = np.column_stack([sim.fj.a[:5], sim.fj.b[:5]])
    nf = sim.fj.a.size
    sim.add_smooth_joints(pairs, dip=30.0, sj_kn=1e13, sj_ks=1e13)
    assert sim.fj.a.size == nf - 5
    key = lambda a, b: set((a * sim.n + b).tolist())  # noqa: E731
    assert not key(sim.fj.a, sim.fj.b) & key(pairs[:, 0], pairs[:, 1])
    sim.rebuild()
    assert not key(sim.lin.a, sim.lin.b) & key(pairs[:, 0], pairs[:, 1])
    with pytest.raises(ValueError, match="already has a smooth joint"):
        sim.add_flat_joints(pairs[:1], fj_emod=1e9, fj_kratio=1.0, fj_ten=1e6, fj_coh=1e6)
    with pytest.raises(ValueError, match="already has a smooth joint"):
        sim.add_smooth_joints(pairs[:1], dip=0.0, sj_kn=1e13, sj_ks=1e13)


@pytest.mark.parametrize("seed", SEEDS)
def test_linear_forces(seed):
    sim = random_system(seed, bonded_every=3)
    lin_k, lin_r = ref.copy_state(sim.lin), ref.copy_state(sim.lin)
    forces.linear_forces(sim.balls, lin_k, sim.dt)
    ref.linear_forces(ref.copy_state(sim.balls), lin_r, sim.dt)
    same_state(lin_k, lin_r)
    touching = np.any(lin_r.out != 0, axis=1)
    assert touching.sum() >= 3 and (~touching).sum() >= 3
    slipping = np.abs(lin_r.fs) == lin_r.mu * np.hypot(*lin_r.out[:, :2].T)
    assert np.any(touching & ~slipping)


@pytest.mark.parametrize("seed", SEEDS)
def test_wall_forces_and_reactions(seed):
    sim = random_system(seed)
    dt = sim.dt
    w_k, w_r = ref.copy_state(sim.walls), ref.copy_state(sim.walls)
    wc_k, wc_r = ref.copy_state(sim.wc), ref.copy_state(sim.wc)
    forces.wall_forces(sim.balls, w_k, wc_k, dt)
    ref.wall_forces(ref.copy_state(sim.balls), w_r, wc_r, dt)
    same_state(wc_k, wc_r)
    assert np.count_nonzero(wc_r.out[:, 1]) >= 3
    integrate.wall_reactions(w_k, wc_k)
    ref.wall_reactions(w_r, wc_r)
    same_state(w_k, w_r)
    touched = set(wc_r.wall[np.any(wc_r.out != 0, axis=1)].tolist())
    assert touched == {0, 1, 2}, "each wall, the short one included, is touched"


def test_move_walls():
    sim = random_system(0)
    w_k, w_r = ref.copy_state(sim.walls), ref.copy_state(sim.walls)
    assert integrate.move_walls(w_k, 1e-4) == pytest.approx(ref.move_walls(w_r, 1e-4), rel=1e-15)
    same_state(w_k, w_r, rtol=1e-15)


# --------------------------------------------------------------- integration
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("alpha,gravity", [(0.0, (0.0, 0.0)), (0.7, (0.0, -9.81)), (0.3, (2.0, 1.0))])
def test_gather_and_integrate(seed, alpha, gravity):
    sim = random_system(seed, bonded_every=2)
    dt = sim.dt
    balls, fj, lin, sj, wc = sim.balls, sim.fj, sim.lin, sim.sj, sim.wc
    forces.flat_joint_forces(balls, fj, dt)  # realistic contact outputs
    forces.linear_forces(balls, lin, dt)
    forces.smooth_joint_forces(balls, sj, dt)
    forces.wall_forces(balls, sim.walls, wc, dt)
    half_skin = 0.5 * sim.sim[S.SIM_SKIN]
    b_k, b_r = ref.copy_state(balls), ref.copy_state(balls)
    got = integrate.gather_and_integrate(b_k, fj, lin, sj, wc, dt, alpha, gravity[0], gravity[1], True, half_skin,
                                         0.25)  # fmt: skip
    want = ref.gather_and_integrate(b_r, fj, lin, sj, wc, dt, alpha, gravity[0], gravity[1], half_skin, 0.25)
    assert tuple(got) == want
    same_state(b_k, b_r)
    # fixed balls kept their prescribed velocity / rotation rate
    fix = balls.fix
    np.testing.assert_array_equal(b_k.vel[(fix & 1) == 1], balls.vel[(fix & 1) == 1])
    np.testing.assert_array_equal(b_k.omega[(fix & 2) == 2], balls.omega[(fix & 2) == 2])
    assert np.any(fix == 0) and np.any(fix == 1) and np.any(fix == 2) and np.any(fix == 3)


def test_smooth_joint_ends_list_each_end_once_in_gather_order():
    """Ball i's ends (SmoothJoints.end_slot) are its joints as a in row order, then as b in trans_idx order."""
    sj = random_system(0).sj
    assert sj.a.size > 10
    n = sj.row_start.size - 1
    for i in range(n):
        want = [2 * c for c in range(sj.row_start[i], sj.row_start[i + 1])]
        want += [2 * c + 1 for c in sj.trans_idx[sj.trans_start[i]:sj.trans_start[i + 1]]]
        assert sj.end_slot[sj.end_start[i]:sj.end_start[i + 1]].tolist() == want
    state = System.from_state_dict(random_system(0).state_dict()).sj  # derived again on loading
    np.testing.assert_array_equal(state.end_slot, sj.end_slot)


def test_gather_and_integrate_flags_moved_and_bad_balls():
    sim = random_system(1, bonded_every=2)
    dt = sim.dt
    b = sim.balls
    b.fix[:] = 0
    b.vel[3] = [0.3 * b.radius[3] / dt, 0.0]  # moves more than blow_frac R in one step
    b.vel[7] = [0.0, 0.3 * b.radius[7] / dt]
    b.omega[9] = np.nan
    b_k, b_r = ref.copy_state(b), ref.copy_state(b)
    got = integrate.gather_and_integrate(b_k, sim.fj, sim.lin, sim.sj, sim.wc, dt, 0.0, 0.0, 0.0, False, 1e-9, 0.25)
    want = ref.gather_and_integrate(b_r, sim.fj, sim.lin, sim.sj, sim.wc, dt, 0.0, 0.0, 0.0, 1e-9, 0.25)
    assert tuple(got) == want and want[1] == 3 and want[0] == sim.n
    assert integrate.find_bad_ball(b_k, dt, 0.25) == ref.find_bad_ball(b_r, dt, 0.25) == 3
    # a fixed ball is never "bad": prescribed motion is the user's business
    b_k.fix[3] = b_k.fix[7] = 1
    assert integrate.find_bad_ball(b_k, dt, 0.25) == ref.find_bad_ball(b_k, dt, 0.25) == 9


# ------------------------------------------------------------------ timestep
@pytest.mark.parametrize("seed", SEEDS)
def test_critical_step(seed):
    sim = random_system(seed, bonded_every=2)
    out = np.empty(sim.n)
    timestep.ball_critical_steps(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, out)
    close(out, ref.ball_critical_steps(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc))
    assert sim.sj.a.size > 0
    for safety in (0.8, 0.3):
        assert timestep.critical_step(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, safety) == pytest.approx(
            ref.critical_step(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, safety), rel=RTOL
        )


@pytest.mark.parametrize("seed", SEEDS)
def test_critical_step_update_after_deletions_is_the_full_pass(seed):
    """The step loop's update after joint deletions (timestep.update_critical_steps: only the balls of the
    deleted joints) gives every ball the value of a full pass, bit for bit, and marks what it has seen."""
    sim = random_system(seed, bonded_every=2)
    out = np.empty(sim.n)
    timestep.ball_critical_steps(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, out)
    seen = sim.fj.active.copy()
    rng = np.random.default_rng(seed)
    for _ in range(3):  # three rounds of deletions, one to three joints each
        sim.fj.active[rng.choice(sim.fj.a.size, rng.integers(1, 4), replace=False)] = 0
        timestep.update_critical_steps(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, out, seen)
        full = np.empty(sim.n)
        timestep.ball_critical_steps(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, full)
        assert np.array_equal(out, full) and np.array_equal(seen, sim.fj.active)
    assert timestep.smallest_step(out, 0.8) == timestep.critical_step(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, 0.8)


def test_scans_8_flags_a_word_reach_every_joint():
    """The crack collection and the critical-step update read the joints' uint8 flags 8 at a time
    (kernels.flags.byte_words) and the last F % 8 one by one: a flag in a word's last byte, in the first of
    the tail and in the very last joint are all found (against the reference's joint-by-joint loops)."""
    sim = next(s for s in map(random_system, range(20)) if s.fj.a.size % 8 >= 2 and s.fj.a.size >= 16)
    fj = sim.fj
    nf = fj.a.size
    picks = [7, 8 * (nf // 8) - 1, 8 * (nf // 8), nf - 1]  # four distinct joints: a tail of 2-7
    fj.flag[:] = 0
    fj.event[:] = 0
    for c in picks:
        fj.flag[c] = 1
        fj.event[c, fj.nr[c] - 1] = 2
    ci_k, cf_k = np.zeros((8, 6), np.int64), np.zeros((8, 7))
    ci_r, cf_r = ci_k.copy(), cf_k.copy()
    fj_r, sj_r = ref.copy_state(fj), ref.copy_state(sim.sj)
    n_k = cracks.collect_cracks(sim.balls, fj, sim.sj, 5, 1e-3, 0.0, 0.0, ci_k, cf_k, 0)
    n_r = ref.collect_cracks(sim.balls, fj_r, sj_r, 5, 1e-3, 0.0, 0.0, ci_r, cf_r, 0)
    assert n_k == n_r == len(picks) and ci_k[:n_k, 4].tolist() == picks
    np.testing.assert_array_equal(ci_k, ci_r)
    assert not fj.flag.any() and not fj.event.any()
    out = np.empty(sim.n)
    timestep.ball_critical_steps(sim.balls, fj, sim.lin, sim.sj, sim.wc, out)
    seen = fj.active.copy()
    fj.active[picks] = 1 - fj.active[picks]
    timestep.update_critical_steps(sim.balls, fj, sim.lin, sim.sj, sim.wc, out, seen)
    full = np.empty(sim.n)
    timestep.ball_critical_steps(sim.balls, fj, sim.lin, sim.sj, sim.wc, full)
    assert np.array_equal(out, full) and np.array_equal(seen, fj.active)


def test_critical_step_free_ball_is_infinite():
    sim = System([[0.0, 0.0], [1.0, 0.0]], 1e-3, 2500.0, timestep=1e-6)
    sim.rebuild()
    assert timestep.critical_step(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, 0.8) == np.inf
    assert ref.critical_step(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, 0.8) == np.inf


# ---------------------------------------------------------------- neighbours
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("spread", ["packed", "outlier", "line"])
def test_candidate_pairs_vs_brute_force(seed, spread):
    rng = np.random.default_rng(seed)
    n = 300
    radius = rng.uniform(0.2e-3, 0.6e-3, n)
    if spread == "packed":
        pos = rng.uniform(0, 10e-3, (n, 2))
    elif spread == "outlier":  # one ball far away: the capped, coarser grid
        pos = rng.uniform(0, 10e-3, (n, 2))
        pos[17] = [5.0, -3.0]
    else:
        pos = np.column_stack([np.linspace(0, 0.1, n), rng.uniform(0, 1e-3, n)])
    skin = 0.1e-3
    got = neighbors.candidate_pairs(pos, radius, skin)
    want = ref.candidate_pairs(pos, radius, skin)
    assert want[0].size > 10
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g, w)


def test_candidate_pairs_edge_cases():
    for pos in (np.zeros((0, 2)), np.zeros((1, 2)), np.array([[0.0, 0.0], [0.0, 0.0]])):
        r = np.full(pos.shape[0], 1e-3)
        for g, w in zip(neighbors.candidate_pairs(pos, r, 1e-4), ref.candidate_pairs(pos, r, 1e-4), strict=True):
            np.testing.assert_array_equal(g, w)


@pytest.mark.parametrize("seed", SEEDS)
def test_unjointed_pairs_are_the_candidates_less_the_joints(seed):
    """A rebuild's linear pairs: every candidate pair without a flat-joint or smooth-joint slot, in order."""
    rng = np.random.default_rng(seed)
    n = 300
    pos = rng.uniform(0, 8e-3, (n, 2))
    radius = rng.uniform(0.2e-3, 0.5e-3, n)
    a, b, _ = neighbors.candidate_pairs(pos, radius, 0.1e-3)
    pick = rng.permutation(a.size)
    fj_idx, sj_idx = np.sort(pick[: a.size // 2]), np.sort(pick[a.size // 2 : 3 * a.size // 4])
    fj_a, fj_b = a[fj_idx], b[fj_idx]
    fj_a, fj_b = np.append(fj_a, 3), np.append(fj_b, 299)  # (a joint between balls now far apart)
    order = np.lexsort((fj_b, fj_a))
    fj_a, fj_b = fj_a[order], fj_b[order]
    fj_row, _, _ = S.csr_transpose(fj_a, fj_b, n)
    sj_row, _, _ = S.csr_transpose(a[sj_idx], b[sj_idx], n)
    joints = set(zip(fj_a.tolist(), fj_b.tolist(), strict=True)) | set(zip(a[sj_idx].tolist(), b[sj_idx].tolist(),
                                                                          strict=True))  # fmt: skip
    got = neighbors.unjointed_pairs(pos, radius, 0.1e-3, fj_row, fj_b, sj_row, b[sj_idx])
    want = ref.unjointed_pairs(pos, radius, 0.1e-3, joints)
    assert 10 < want[0].size < a.size // 2
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g, w)
    none = np.zeros(1, np.int64)  # lists with fewer rows (no joints yet): every candidate
    for g, w in zip(neighbors.unjointed_pairs(pos, radius, 0.1e-3, none, none, none, none),
                    ref.candidate_pairs(pos, radius, 0.1e-3), strict=True):  # fmt: skip
        np.testing.assert_array_equal(g, w)


@pytest.mark.parametrize("seed", SEEDS)
def test_find_in_rows(seed):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 5e-3, (100, 2))
    a, b, row = neighbors.candidate_pairs(pos, np.full(100, 0.3e-3), 0.1e-3)
    qa = np.concatenate([a, rng.integers(0, 100, 50), [99, 0]])
    qb = np.concatenate([b, rng.integers(0, 100, 50), [99, 99]])
    np.testing.assert_array_equal(neighbors.find_in_rows(row, b, qa, qb), ref.find_in_rows(row, b, qa, qb))
    assert np.all(neighbors.find_in_rows(row, b, a, b) == np.arange(a.size))


@pytest.mark.parametrize("seed", SEEDS)
def test_wall_candidates_vs_brute_force(seed):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 10e-3, (200, 2))
    radius = rng.uniform(0.2e-3, 0.5e-3, 200)
    p0 = rng.uniform(-1e-3, 11e-3, (6, 2))
    p1 = rng.uniform(-1e-3, 11e-3, (6, 2))
    p1[5] = p0[5]  # a degenerate (point) wall
    got = neighbors.wall_candidates(pos, radius, p0, p1, 0.2e-3)
    want = ref.wall_candidates(pos, radius, p0, p1, 0.2e-3)
    assert want[0].size > 10
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g, w)


# -------------------------------------------------------------------- cracks
@pytest.mark.parametrize("seed", SEEDS)
def test_collect_cracks(seed):
    sim = random_system(seed)
    fj = ref.copy_state(sim.fj)
    sj = ref.copy_state(sim.sj)
    forces.flat_joint_forces(sim.balls, fj, sim.dt)  # flags the elements that break
    forces.smooth_joint_forces(sim.balls, sj, sim.dt)  # and the smooth joints
    nflag = int(np.count_nonzero(fj.event))
    nsj = int(np.count_nonzero(sj.event))
    assert nflag > 0 and nsj > 0
    cap = nflag + nsj + 5
    ci_k, cf_k = np.zeros((cap, 6), np.int64), np.zeros((cap, 7))
    ci_r, cf_r = ci_k.copy(), cf_k.copy()
    ci_k[0] = ci_r[0] = 42  # an earlier record stays untouched
    fj_k, fj_r = ref.copy_state(fj), ref.copy_state(fj)
    sj_k, sj_r = ref.copy_state(sj), ref.copy_state(sj)
    n_k = cracks.collect_cracks(sim.balls, fj_k, sj_k, 17, 3.5e-3, -2e6, 1e-3, ci_k, cf_k, 1)
    n_r = ref.collect_cracks(sim.balls, fj_r, sj_r, 17, 3.5e-3, -2e6, 1e-3, ci_r, cf_r, 1)
    assert n_k == n_r == 1 + nflag + nsj
    assert set(ci_k[1 + nflag:n_k, 1].tolist()) <= {3, 4} and set(ci_k[1:1 + nflag, 1].tolist()) <= {1, 2}
    same_state(sj_k, sj_r)
    assert not sj_k.event.any()
    np.testing.assert_array_equal(ci_k, ci_r)
    for j, name in enumerate(S.CRACK_FLOAT_FIELDS):
        close(cf_k[:, j], cf_r[:, j], what=name)
    assert np.all((cf_k[1:n_k, 3] >= 0) & (cf_k[1:n_k, 3] < 180))
    same_state(fj_k, fj_r)
    assert not fj_k.flag.any() and not fj_k.event.any()


# ---------------------------------------------------------------- servo walls
def add_servos(sim):
    """Servos on the random system's walls: the bottom one (y, length between walls 1 and 2, an integral term with
    some velocity learnt), the right one (x, fixed length, a speed limit that binds); returns the system."""
    sim.set_servo(0, 1, 2e4, between=(1, 2), alpha=0.5, max_speed=1e4, integral_steps=20)
    sim.servos.integ[0] = 0.01
    sim.set_servo(1, 0, 5e5, length=8e-3, alpha=0.8, max_speed=1e-3)
    return sim


@pytest.mark.parametrize("seed", SEEDS)
def test_servo_walls(seed):
    sim = add_servos(random_system(seed))
    sim.walls.vel[0, 0] = 0.003
    forces.wall_forces(sim.balls, sim.walls, sim.wc, sim.dt)
    integrate.wall_reactions(sim.walls, sim.wc)
    assert np.any(sim.wc.out[sim.wc.wall == 0] != 0) and np.any(sim.wc.out[sim.wc.wall == 1] != 0)
    w_k, w_r = ref.copy_state(sim.walls), ref.copy_state(sim.walls)
    s_k, s_r = ref.copy_state(sim.servos), ref.copy_state(sim.servos)
    servo.servo_walls(w_k, sim.wc, s_k, sim.dt)
    ref.servo_walls(w_r, sim.wc, s_r, sim.dt)
    same_state(w_k, w_r)
    same_state(s_k, s_r)
    assert abs(w_k.vel[1, 0]) == 1e-3  # the speed limit binds
    assert 0 < abs(w_k.vel[0, 1]) < 1e4 and w_k.vel[0, 0] == 0.003  # the other component is kept
    s_k.active[:] = 0
    vel = w_k.vel.copy()
    servo.servo_walls(w_k, sim.wc, s_k, sim.dt)
    np.testing.assert_array_equal(w_k.vel, vel)  # inactive servos leave the walls alone


# ---------------------------------------------------------------- the loop
@pytest.mark.parametrize("seed", [0, 2])
def test_run_steps_against_reference_loop(seed):
    """A few steps of the compiled loop equal the reference kernels composed in the documented order."""
    sim = random_system(seed, bonded_every=2)
    if seed == 0:
        add_servos(sim)
    sim.balls.fix[:] = 0
    sim.balls.vel[:] *= 0.01
    sim.balls.omega[:] *= 0.01
    sim.sim[S.SIM_ALPHA] = 0.7
    sim.rebuild()
    sim.set_context(-1e6, 2e-4)
    cap = int(sim.fj.nr.sum())  # every element could break: the reference's buffers never fill
    cap += sim.sj.a.size
    args = lambda rows: (  # noqa: E731
        ref.copy_state(sim.balls), ref.copy_state(sim.walls), ref.copy_state(sim.fj), ref.copy_state(sim.lin),
        ref.copy_state(sim.sj), ref.copy_state(sim.wc), ref.copy_state(sim.servos), sim.sim.copy(), sim.istate.copy(),
        np.zeros((rows, len(S.CRACK_INT_FIELDS)), np.int64), np.zeros((rows, len(S.CRACK_FLOAT_FIELDS))),
    )  # fmt: skip
    k_args, r_args = args(1), args(cap)  # the kernel starts with one row and grows its buffers
    kept = np.empty(0), np.empty(0, np.uint8)  # no critical steps kept; no marking (as the reference)
    slow = np.empty(sim.fj.a.size, np.uint32)
    *got, ci, cf, _, _ = loop.run_steps(5, *k_args, *kept, True, 0.25, True, 2, False, True, slow)
    want = ref.run_steps(5, *r_args, True, 0.25)
    assert tuple(got) == want
    for k, r in zip(k_args[:7], r_args[:7], strict=True):  # balls, walls, fj, lin, sj, wc, servos
        same_state(k, r, rtol=1e-9)
    close(k_args[7], r_args[7], rtol=1e-12)  # sim
    np.testing.assert_array_equal(k_args[8], r_args[8])  # istate
    n = k_args[8][1]
    assert n > 1  # cracks formed, more than the first buffer held
    assert np.any(ci[:n, 1] >= 3)  # smooth joints among them
    np.testing.assert_array_equal(ci[:n], r_args[9][:n])
    close(cf[:n], r_args[10][:n], rtol=1e-9)


def test_marking_and_spreading_in_the_loop_are_the_passes_around_it():
    """The step loop marks the intact joints in its first step and spreads their shear into the elements in its
    last, inside the force region: the same state, bit for bit, as forces.mark_intact before the loop and
    forces.spread_intact after it (with element breaks and intact joints that stop being intact on the way)."""
    from helpers import platen_lattice_system

    sim = platen_lattice_system(width=0.008, height=0.016, speed=0.5)
    sim.run(1700)  # loaded to just before the peak: elements break in the next steps
    state = {k: v.copy() for k, v in sim.state_dict().items()}
    runs = []
    for inside in (False, True):
        s = System.from_state_dict({k: v.copy() for k, v in state.items()})
        s.rebuild()
        s.fj.intact[:] = 0  # whatever the last run left: each way must mark again
        s.fj.fs1[:] = np.nan
        if not inside:
            forces.mark_intact(s.fj)
        marked = int(s.fj.intact.sum())
        out = loop.run_steps(100, s.balls, s.walls, s.fj, s.lin, s.sj, s.wc, s.servos, s.sim, s.istate, s._crack_int,
                             s._crack_float, np.empty(0), np.empty(0, np.uint8), True, 0.25, False, 2, inside,
                             inside, np.empty(s.fj.a.size, np.uint32))  # fmt: skip
        assert out[1] == loop.DONE and out[0] == 100
        if not inside:
            forces.spread_intact(s.fj)
        runs.append((s, marked, out))
    (a, marked, out_a), (b, _, out_b) = runs
    assert 0 < marked < a.fj.a.size and a.istate[1] > state["istate"][1], "intact joints and new breaks"
    assert int(a.fj.intact.sum()) < marked, "some intact joints went to the element loop"
    for name in ("fse", "intact", "fs1", "bonded", "active", "out"):
        np.testing.assert_array_equal(getattr(a.fj, name), getattr(b.fj, name), err_msg=name)
    for name in ("pos", "vel", "omega", "theta"):
        np.testing.assert_array_equal(getattr(a.balls, name), getattr(b.balls, name), err_msg=name)
    np.testing.assert_array_equal(out_a[3][: a.istate[1]], out_b[3][: b.istate[1]])
    rows = a.fj.intact != 0
    elements = np.arange(a.fj.fse.shape[1]) < a.fj.nr[rows][:, None]
    assert np.all((a.fj.fse[rows] == a.fj.fs1[rows][:, None]) | ~elements), "fse is whole after the run"


def test_a_run_that_blows_up_leaves_the_element_shears_whole():
    """A run that stops before its last step (here a blow-up in its first) still writes the intact joints' one
    shear value into their elements (System.run: fse is whole between runs)."""
    from helpers import platen_lattice_system

    from rockdem import SimulationBlowup

    sim = platen_lattice_system(width=0.008, height=0.016, speed=0.5)
    sim.run(1500)
    before = sim.fj.fse.copy()
    sim.balls.vel[sim.n // 2] = (1e5, 0.0)  # moves far more than a quarter radius in one step
    with pytest.raises(SimulationBlowup):
        sim.run(100)
    assert sim.step == 1501
    rows = sim.fj.intact != 0
    assert rows.sum() > 100
    elements = np.arange(sim.fj.fse.shape[1]) < sim.fj.nr[rows][:, None]
    assert np.all((sim.fj.fse[rows] == sim.fj.fs1[rows][:, None]) | ~elements)
    assert np.any(sim.fj.fse[rows] != before[rows]), "the step changed the shears, so the spread mattered"


def test_the_force_loops_scratch_kept_between_runs_holds_nothing_a_run_reads():
    """System.run keeps the force loop's scratch (``slow``) from run to run; the loop writes it before it reads it
    every step, so whatever the last run left there changes nothing: junk in it gives the same state, bit for bit,
    as a fresh one. The scratch follows the flat joints' count, and the loop refuses one that is too short."""
    from helpers import platen_lattice_system

    sim = platen_lattice_system(width=0.008, height=0.016, speed=0.5)
    sim.run(1700)  # to just before the peak: elements break in the next steps, so joints leave the SIMD lanes
    state = {k: v.copy() for k, v in sim.state_dict().items()}
    runs = []
    for junk in (None, 0xFFFFFFFF, 7):
        s = System.from_state_dict({k: v.copy() for k, v in state.items()})
        s.run(1)
        kept = s._slow
        assert kept is not None and kept.shape == (s.fj.a.size,) and kept.dtype == np.uint32
        if junk is not None:
            kept[:] = junk
        s.run(100)
        assert s._slow is kept, "kept, not made again"
        runs.append(s)
    assert runs[0].istate[1] > state["istate"][1], "elements broke on the way"
    for s in runs[1:]:
        for name in ("fse", "intact", "fs1", "bonded", "active", "out"):
            np.testing.assert_array_equal(getattr(s.fj, name), getattr(runs[0].fj, name), err_msg=name)
        for name in ("pos", "vel", "omega", "theta"):
            np.testing.assert_array_equal(getattr(s.balls, name), getattr(runs[0].balls, name), err_msg=name)
    s = runs[0]
    with pytest.raises(ValueError, match="one entry per flat joint"):
        loop.run_steps(1, s.balls, s.walls, s.fj, s.lin, s.sj, s.wc, s.servos, s.sim, s.istate, s._crack_int,
                       s._crack_float, np.empty(0), np.empty(0, np.uint8), True, 0.25, False, 2, False, True,
                       np.empty(s.fj.a.size - 1, np.uint32))  # fmt: skip
