"""Results do not depend on the thread count, and the same input gives the same output (docs/model.md 3).

Each contact writes only its own slot and each ball gathers its contacts in a
fixed order, so a run with breakage is bit-identical on 1 and 2 Numba threads.
"""

import numba
import numpy as np
import pytest

from helpers import platen_lattice_system as bonded_specimen

STEPS = 1500


def run_specimen(threads):
    numba.set_num_threads(threads)
    sim = bonded_specimen(width=0.01, height=0.02, speed=0.5)
    sim.run(STEPS)
    return sim


def assert_identical(s1, s2):
    b1, b2 = s1.balls, s2.balls
    for name in ("pos", "vel", "theta", "omega", "force", "moment"):
        np.testing.assert_array_equal(getattr(b1, name), getattr(b2, name), err_msg=name)
    for name in ("bonded", "fse", "active", "out"):
        np.testing.assert_array_equal(getattr(s1.fj, name), getattr(s2.fj, name), err_msg=name)
    for name in ("un", "ud", "fs", "bonded", "out"):
        np.testing.assert_array_equal(getattr(s1.sj, name), getattr(s2.sj, name), err_msg=f"sj.{name}")
    np.testing.assert_array_equal(s1.wall_forces, s2.wall_forces)
    assert s1.n_cracks == s2.n_cracks
    c1, c2 = s1.cracks, s2.cracks
    assert c1.keys() == c2.keys()
    for k in c1:
        np.testing.assert_array_equal(c1[k], c2[k], err_msg=k)
    assert s1.step == s2.step and s1.time == s2.time and s1.dt == s2.dt


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
def test_one_and_two_threads_bit_identical(restore_threads):
    one = run_specimen(1)
    two = run_specimen(2)
    assert one.n_cracks > 20, "the run must include breakage"
    assert np.any(one.fj.active == 0) or np.any(one.lin.out), "and contacts that are not intact bonds"
    assert_identical(one, two)


def jointed_specimen():
    """The platen specimen cut by a weak bonded smooth joint at 35 degrees (docs/model.md 2.3)."""
    from rockdem.genesis.fractures import explicit_network, install_fractures

    sim = bonded_specimen(width=0.01, height=0.02, speed=0.5)
    xmin, ymin = sim.balls.pos.min(axis=0)
    xmax, ymax = sim.balls.pos.max(axis=0)
    frac = {"x": 0.5 * (xmin + xmax), "y": 0.5 * (ymin + ymax), "dip": 35.0, "length": 0.05, "sj_kn": 2e13,
            "sj_ks": 1e13, "sj_bonded": 1, "sj_ten": 1e6, "sj_coh": 2e6, "sj_fa": 20.0, "sj_fric": 0.4, "sj_da": 5.0}
    net = explicit_network([frac], "rectangle", xmax + 1e-3, ymax + 1e-3)
    assert install_fractures(sim, net) > 10
    return sim


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
def test_smooth_joints_one_and_two_threads_bit_identical(restore_threads):
    runs = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        sim = jointed_specimen()
        sim.run(STEPS)
        runs.append(sim)
    one, two = runs
    assert np.any(one.cracks["mode"] >= 3) and np.any(one.sj.ud > 0), "smooth joints broke and slid"
    assert_identical(one, two)


def test_same_input_twice_identical(restore_threads):
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    a = bonded_specimen(width=0.01, height=0.02, speed=0.5)
    b = bonded_specimen(width=0.01, height=0.02, speed=0.5)
    a.run(1000)
    b.run(1000)
    assert a.n_cracks > 0
    assert_identical(a, b)
    # splitting a run into chunks does not change it
    c = bonded_specimen(width=0.01, height=0.02, speed=0.5)
    for _ in range(4):
        c.run(250)
    assert_identical(a, c)


def test_kept_critical_steps_are_a_full_pass_between_calls():
    """The per-ball critical steps the step loop keeps from one call to the next (made at the first joint
    deletion, updated at each, dropped at each neighbour rebuild) are those of a full pass after every call,
    and a run in many calls is the run in one."""
    from rockdem.kernels.timestep import ball_critical_steps

    one = bonded_specimen(width=0.01, height=0.02, speed=0.5)
    one.run(STEPS)
    many = bonded_specimen(width=0.01, height=0.02, speed=0.5)
    kept = 0
    for _ in range(STEPS // 50):
        many.run(50)
        if many._ball_dt.size:
            full = np.empty(many.n)
            ball_critical_steps(many.balls, many.fj, many.lin, many.sj, many.wc, full)
            np.testing.assert_array_equal(many._ball_dt, full)
            np.testing.assert_array_equal(many._active_seen, many.fj.active)
            kept += 1
    assert np.count_nonzero(many.fj.active == 0) > 5, "joints were deleted"
    assert kept > 3, "the steps were kept across calls"
    assert_identical(one, many)


def test_checkpoint_continues_bit_identically(restore_threads):
    """System.state_dict / from_state_dict: a resumed run equals the uninterrupted one."""
    from rockdem import System

    a = bonded_specimen(width=0.01, height=0.02, speed=0.5)
    a.run(700)
    state = {k: v.copy() for k, v in a.state_dict().items()}
    a.run(300)
    b = System.from_state_dict(state)
    b.run(300)
    assert a.n_cracks > 0
    assert_identical(a, b)


def test_extra_neighbour_rebuilds_change_nothing():
    """With a fixed time step, rebuilding the contact lists at any time is invisible (shear forces carry over)."""
    from rockdem import System
    from rockdem.genesis.lattice import jittered_lattice, lattice_pairs

    def make():
        pos, rad = jittered_lattice(5e-3, 5e-3, 0.3e-3, 0.4e-3, seed=4)
        sim = System(pos, rad, 2600.0, lin_emod=5e9, lin_fric=0.5, damping=0.0, timestep=5e-8)
        sim.add_flat_joints(lattice_pairs(pos, rad, 0.15e-3)[::2], fj_emod=5e9, fj_kratio=2.0, fj_ten=2e6,
                            fj_coh=4e6, fj_nr=3)  # fmt: skip
        sim.add_wall((-1e-3, 0.2e-3), (6e-3, 0.2e-3), fric=0.5)
        rng = np.random.default_rng(1)
        sim.balls.vel[:] = rng.normal(0, 0.3, (sim.n, 2)) - 1000.0 * (pos - pos.mean(axis=0))
        sim.balls.omega[:] = rng.normal(0, 0.3, sim.n) / rad
        return sim

    a, b = make(), make()
    used_lin = used_wall = False
    for _ in range(60):
        a.run(20)  # chunks do not matter (test above); only b rebuilds in between
        used_lin |= bool(np.any(a.lin.out))
        used_wall |= bool(np.any(a.wc.out))
        b.run(20)
        b.rebuild()
    assert a.n_cracks > 10 and used_lin and used_wall
    assert_identical(a, b)


def test_checkpoint_with_smooth_joints_continues_bit_identically(restore_threads):
    from rockdem import System

    a = jointed_specimen()
    a.run(700)
    state = {k: v.copy() for k, v in a.state_dict().items()}
    assert "sj/un" in state and "sj_params/sj_kn" in state
    a.run(800)
    b = System.from_state_dict(state)
    b.run(800)
    assert np.any(a.cracks["mode"] >= 3)
    assert_identical(a, b)
    np.testing.assert_array_equal(a.sj_tag, b.sj_tag)
