"""Subnormal numbers in the step loop (rockdem.kernels.fpmode): flushed to zero on every thread of a step, and the
caller's own floating-point mode untouched after it."""

import numpy as np
import pytest

from rockdem import System
from rockdem.kernels import fpmode
from rockdem.kernels.jit import set_threads

TINY = np.finfo(np.float64).tiny  # the smallest normal float64; TINY / 4 is subnormal

pytestmark = pytest.mark.skipif(not fpmode.FLUSHES, reason="x86-64 and compiled kernels only (fpmode.FLUSHES)")


def free_balls(n):
    """n balls far apart (no contacts), each moving at a subnormal speed: nothing changes their velocity, so a
    step leaves it as it is unless the subnormal operand reads as 0."""
    sim = System(np.column_stack([np.arange(n) * 1.0, np.zeros(n)]), 1e-3, 2500.0, timestep=1e-6)
    sim.balls.vel[:, 0] = TINY / 4
    sim.balls.vel[:, 1] = -TINY / 8
    sim.balls.omega[:] = TINY / 2
    return sim


@pytest.mark.parametrize("threads", [1, 2])
def test_subnormal_velocities_are_flushed_on_every_thread(threads, restore_threads):
    """Every ball's share (the caller's and the worker's with 2 threads) computes in the flushed mode: the
    subnormal velocities and spins become exactly 0 after one step, the positions do not move."""
    set_threads(threads)
    sim = free_balls(64)
    x0 = sim.balls.pos.copy()
    sim.run(1)
    assert not sim.balls.vel.any() and not sim.balls.omega.any()
    assert np.array_equal(sim.balls.pos, x0)


def test_the_callers_mode_is_put_back():
    """Outside the step loop the arithmetic is the IEEE default again: half the smallest normal number is not 0."""
    assert fpmode.halved(TINY) > 0.0
    sim = free_balls(4)
    sim.run(3)
    assert not sim.balls.vel.any()
    assert fpmode.halved(TINY) == TINY / 2 and np.float64(TINY) / 2 > 0.0  # the kernel's thread and NumPy's
