"""Subnormal numbers in the step loop (rockdem.kernels.fpmode): flushed to zero on every thread of a step, and every
thread's own floating-point mode (the caller's and the workers') put back after it."""

import numpy as np
import pytest
from numba import njit, prange

from rockdem import System
from rockdem.kernels import fpmode
from rockdem.kernels.jit import get_threads, set_threads

TINY = np.finfo(np.float64).tiny  # the smallest normal float64; TINY / 4 is subnormal

pytestmark = pytest.mark.skipif(not fpmode.FLUSHES, reason="x86-64 and compiled kernels only (fpmode.FLUSHES)")


@njit
def halved(x):
    """x / 2 on the calling thread, in its current mode (half the smallest normal number is 0 when flushed)."""
    return x * 0.5


@njit(parallel=True)
def halved_on_every_thread(x, nt):
    """x / 2 computed once on each of ``nt`` threads (one iteration each)."""
    out = np.empty(nt)
    for t in prange(nt):
        out[t] = x * 0.5
    return out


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
    """The gather: every ball's share (the caller's, and the worker's with 2 threads) computes in the flushed
    mode, so the subnormal velocities and spins become exactly 0 after one step; the positions do not move."""
    set_threads(threads)
    sim = free_balls(64)
    x0 = sim.balls.pos.copy()
    sim.run(1)
    assert not sim.balls.vel.any() and not sim.balls.omega.any()
    assert np.array_equal(sim.balls.pos, x0)


@pytest.mark.parametrize("threads", [1, 2])
def test_a_subnormal_slip_gives_no_shear_force(threads, restore_threads):
    """The force loop: a linear contact whose relative tangential velocity is subnormal. Unflushed, its shear
    increment k_s v dt is a tiny number that is not 0 (about 1e-309 N); flushed, the slip reads as 0 and the
    shear force stays exactly 0 (with 2 threads the one contact is the second thread's share)."""
    set_threads(threads)
    r = 1e-3
    sim = System([[0.0, 0.0], [2 * r - 1e-9, 0.0]], r, 2500.0, lin_emod=1e9, lin_kratio=2.0, lin_fric=0.5,
                 timestep=1e-8)  # fmt: skip
    sim.balls.vel[1, 1] = TINY / 4  # b slides along t = (0, 1)
    sim.run(1)
    assert sim.lin.a.size == 1 and sim.lin.out[0, 0] != 0.0  # the contact is closed and pushes
    assert sim.lin.fs[0] == 0.0


def test_every_threads_mode_is_put_back(restore_threads):
    """After a run, the caller and every worker thread compute in the IEEE default again: half the smallest
    normal number is not 0 (on the calling thread, in NumPy, and on each of the pool's threads)."""
    set_threads(2)
    assert halved(TINY) > 0.0
    sim = free_balls(64)
    sim.run(3)
    assert not sim.balls.vel.any()
    assert halved(TINY) == TINY / 2 and np.float64(TINY) / 2 > 0.0
    nt = get_threads()
    assert np.all(halved_on_every_thread(TINY, nt) == TINY / 2)


def test_workers_a_run_starts_keep_the_default_mode():
    """A thread starts in its creator's mode: in a fresh process whose first parallel region is a run's, the
    workers must still be made in the caller's (IEEE) mode, not the flushed one (fpmode.start_threads)."""
    import subprocess
    import sys
    from pathlib import Path

    script = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from test_fpmode import TINY, free_balls, halved_on_every_thread\n"
        "from rockdem.kernels.jit import set_threads\n"
        "set_threads(1)\n"
        "sim = free_balls(64)\n"
        "sim.rebuild()\n"  # on one thread: no worker is made here, whatever the neighbour build runs in parallel
        "nt = set_threads(2)\n"
        "sim.run(3)\n"  # the process's first parallel region with workers
        "assert not sim.balls.vel.any()\n"
        "print(nt, (halved_on_every_thread(TINY, nt) == TINY / 2).all())\n"
    )
    out = subprocess.run([sys.executable, "-c", script, str(Path(__file__).parent)], capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    nt, ok = out.stdout.split()
    assert ok == "True", f"a worker of the {nt} threads stayed flushed"
