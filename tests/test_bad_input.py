"""Bad input and failure (issue 2): a clear error that names the offending field and value.

Inputs are validated once, at the API boundary (System, add_wall,
add_flat_joints, set_flat_joint_params, run); a run that becomes unstable
stops with rockdem.SimulationBlowup naming the step and the ball.
"""

import re

import numpy as np
import pytest

from rockdem import SimulationBlowup, System

POS = [[0.0, 0.0], [2e-3, 0.0]]
MAT = dict(fj_emod=5e9, fj_kratio=2.0, fj_ten=3e6, fj_coh=8e6)


def raises(match_field, match_value, fn, exc=ValueError):
    with pytest.raises(exc) as info:
        fn()
    msg = str(info.value)
    assert match_field in msg, msg
    if match_value is not None:
        assert re.search(match_value, msg), msg
    return msg


@pytest.mark.parametrize(
    "field,kwargs,value",
    [
        ("radius", dict(radius=0.0), r"\b0\.0\b"),
        ("radius", dict(radius=-1e-3), r"-0\.001"),
        ("radius", dict(radius=[1e-3, -2e-3]), r"-0\.002"),
        ("radius", dict(radius=[1e-3, np.nan]), r"nan"),
        ("density", dict(density=0.0), r"\b0\.0\b"),
        ("density", dict(density=[2500.0, -2600.0]), r"-2600"),
        ("density", dict(density=np.inf), r"inf"),
        ("lin_emod", dict(lin_emod=0.0), r"\b0\.0\b"),
        ("lin_emod", dict(lin_emod=-3e9), r"-3000000000"),
        ("lin_kratio", dict(lin_kratio=0.0), r"\b0\.0\b"),
        ("lin_fric", dict(lin_fric=-0.1), r"-0\.1"),
        ("damping", dict(damping=1.0), r"1\.0"),
        ("damping", dict(damping=-0.2), r"-0\.2"),
        ("safety", dict(safety=0.0), r"\b0\.0\b"),
        ("timestep", dict(timestep=-1e-6), r"-1e-06"),
        ("timestep", dict(timestep=0.0), r"\b0\.0\b"),
        ("skin", dict(skin=-1e-4), r"-0\.0001"),
        ("radius", dict(radius="1 GPa"), r"GPa"),  # a unit of the wrong dimension
        ("radius", dict(radius=[1e-3] * 3), r"\(3,\)"),  # wrong length
    ],
)
def test_system_rejects(field, kwargs, value):
    args = dict(positions=POS, radius=1e-3, density=2500.0)
    args.update(kwargs)
    raises(field, value, lambda: System(args.pop("positions"), args.pop("radius"), args.pop("density"), **args))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_positions_not_finite(bad):
    msg = raises("positions", r"row 1", lambda: System([[0.0, 0.0], [bad, 1e-3]], 1e-3, 2500.0))
    assert str(bad) in msg


def test_positions_wrong_shape():
    raises("positions", r"\(3,\)", lambda: System(np.zeros(3), 1e-3, 2500.0))
    raises("positions", "at least one", lambda: System(np.zeros((0, 2)), 1e-3, 2500.0))


@pytest.mark.parametrize(
    "field,value,pattern",
    [
        ("fj_emod", 0.0, r"\b0\.0\b"),
        ("fj_emod", -5e9, r"-5000000000"),
        ("fj_emod", "5 mm", r"mm"),
        ("fj_emod", np.nan, r"nan"),
        ("fj_kratio", 0.0, r"\b0\.0\b"),
        ("fj_kratio", -2.0, r"-2\.0"),
        ("fj_nr", 0, r"\b0"),
        ("fj_nr", -3, r"-3"),
        ("fj_nr", 2.5, r"2\.5"),
        ("fj_ten", -1.0, r"-1\.0"),
        ("fj_coh", -1.0, r"-1\.0"),
        ("fj_fa", 90.0, r"90"),
        ("fj_fa", -5.0, r"-5"),
        ("fj_fric", -0.5, r"-0\.5"),
        ("fj_rmul", 0.0, r"\b0\.0\b"),
    ],
)
def test_flat_joint_params_rejected(field, value, pattern):
    sim = System(POS, 1e-3, 2500.0)
    raises(field, pattern, lambda: sim.add_flat_joints([[0, 1]], **{**MAT, field: value}))
    assert sim.fj.a.size == 0, "nothing installed"
    sim.add_flat_joints([[0, 1]], **MAT)
    raises(field, pattern, lambda: sim.set_flat_joint_params(**{field: value}))


def test_unknown_parameter_names():
    sim = System(POS, 1e-3, 2500.0)
    raises("fj_tension", None, lambda: sim.add_flat_joints([[0, 1]], **MAT, fj_tension=3e6))
    sim.add_flat_joints([[0, 1]], **MAT)
    raises("fj_emodulus", None, lambda: sim.set_flat_joint_params(fj_emodulus=3e9))
    # System's own keywords are checked by Python itself (a TypeError that names the keyword)
    raises("lin_emodulus", None, lambda: System(POS, 1e-3, 2500.0, lin_emodulus=1e9), exc=TypeError)


def test_missing_required_parameter():
    sim = System(POS, 1e-3, 2500.0)
    raises("fj_kratio", None, lambda: sim.add_flat_joints([[0, 1]], fj_emod=5e9, fj_ten=1e6, fj_coh=1e6))


def test_parameter_per_joint_wrong_length():
    sim = System(POS, 1e-3, 2500.0)
    raises("fj_ten", r"\(3,\)", lambda: sim.add_flat_joints([[0, 1]], **{**MAT, "fj_ten": [1e6, 2e6, 3e6]}))


def test_bad_pairs():
    sim = System(POS, 1e-3, 2500.0)
    raises("pairs", r"\[0, 2\]", lambda: sim.add_flat_joints([[0, 2]], **MAT))
    raises("pairs", r"\[1, 1\]", lambda: sim.add_flat_joints([[1, 1]], **MAT))
    raises("pairs", r"\[0, 1\]", lambda: sim.add_flat_joints([[0, 1], [1, 0]], **MAT))
    sim.add_flat_joints([[0, 1]], **MAT)
    raises("pairs", r"\[0, 1\]", lambda: sim.add_flat_joints([[1, 0]], **MAT))


def test_bad_walls_and_run():
    sim = System(POS, 1e-3, 2500.0)
    raises("wall ends", "nan", lambda: sim.add_wall((0.0, np.nan), (1.0, 0.0)))
    raises("wall emod", r"-1\.0", lambda: sim.add_wall((0.0, -1.0), (1.0, -1.0), emod=-1.0))
    raises("wall velocity", "inf", lambda: sim.add_wall((0.0, -1.0), (1.0, -1.0), velocity=(np.inf, 0.0)))
    raises("nsteps", "-5", lambda: sim.run(-5))


def test_timestep_cannot_be_computed():
    """Automatic time step with no contact at all: nothing to compute it from."""
    sim = System([[0.0, 0.0], [1.0, 0.0]], 1e-3, 2500.0)
    raises("timestep", "cannot be computed", lambda: sim.run(1))
    raises("timestep", "cannot be computed", lambda: sim.dt)
    # a fixed step is fine: free flight
    free = System([[0.0, 0.0], [1.0, 0.0]], 1e-3, 2500.0, timestep=1e-6)
    free.balls.vel[0] = (1.0, 0.0)
    free.run(10)
    assert free.balls.pos[0, 0] == pytest.approx(1e-5, rel=1e-12)


def bonded_pair(**kw):
    sim = System(POS, 1e-3, 2500.0, damping=0.0, **kw)
    sim.add_flat_joints([[0, 1]], **{**MAT, "fj_ten": 1e15, "fj_coh": 1e15}, fj_nr=2)  # never breaks
    return sim


def blowup_message(sim, nsteps):
    with pytest.raises(SimulationBlowup) as info:
        sim.run(nsteps)
    msg = str(info.value)
    m = re.search(r"step (\d+)", msg)
    assert m, msg
    assert int(m.group(1)) == sim.step, "the message names the step the run stopped at"
    m = re.search(r"ball (\d+)", msg)
    assert m, msg
    return int(m.group(1)), msg


def test_huge_fixed_timestep_blows_up():
    auto = bonded_pair()
    dt_crit = auto.dt / 0.8
    sim = bonded_pair(timestep=5 * dt_crit)  # far beyond the stability limit
    sim.fix_balls([0], velocity=(0.0, 0.0))
    sim.balls.vel[1] = (1e-3, 0.0)  # a small disturbance grows exponentially
    ball, msg = blowup_message(sim, 10_000)
    assert ball == 1, msg
    assert 1 < sim.step < 10_000
    # the run stopped at once: the state is that of the step named
    b = sim.balls
    assert not (np.hypot(*b.vel[1]) * sim.dt <= 0.25 * b.radius[1]) or not np.isfinite(b.omega[1])


def test_non_finite_force_blows_up():
    sim = bonded_pair()
    sim.run(5)
    sim.balls.ext_force[0] = (np.nan, 0.0)
    ball, msg = blowup_message(sim, 100)
    assert ball == 0 and sim.step == 6, msg
    assert "nan" in msg


def test_fast_free_ball_is_a_blowup_but_prescribed_motion_is_not():
    sim = bonded_pair()
    dt = sim.dt
    sim.balls.vel[1] = (0.5 * 1e-3 / dt, 0.0)  # half a radius per step
    ball, _ = blowup_message(sim, 10)
    assert ball == 1 and sim.step == 1
    ok = bonded_pair()
    ok.fix_balls([0], velocity=(0.0, 0.0))
    ok.fix_balls([1], velocity=(0.5 * 1e-3 / dt, 0.0))
    ok.run(3)  # the user's prescribed velocity is not a numerical instability
    assert ok.step == 3
