"""The step loop's thread cap on shared cores (rockdem.threadcap): when it caps, when it tries again, and that a
capped or cut run is the same run, bit for bit."""

import numba
import numpy as np
import pytest

from rockdem import System, threadcap
from rockdem.kernels import loop
from rockdem.threadcap import BACKOFF_MAX_S, BACKOFF_S, CHUNK_BALL_STEPS, MIN_WALL_S, PAYS, ThreadCap

WORK = 1e6  # ball-steps of a stretch


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_threads_that_got_their_cores_are_kept():
    cap = ThreadCap(Clock(), enabled=True)
    cap.observe(2, 2, wall=0.1, cpu=0.197, work=WORK)  # 1.97 cores on 2 (the project machine, idle)
    assert cap.threads(2) == 2 and cap.cap is None


def test_threads_that_shared_their_cores_are_capped_then_tried_again_with_a_doubling_back_off():
    clock = Clock()
    cap = ThreadCap(clock, enabled=True)
    cap.observe(2, 2, wall=0.1, cpu=0.102, work=WORK)  # beside a busy process: the 2 threads got one core
    assert cap.threads(2) == 1
    cap.observe(1, 2, wall=0.1, cpu=0.1, work=3 * WORK)  # and 1 thread ran three times as fast: the cap pays
    assert cap.threads(2) == 1
    clock.t += BACKOFF_S - 0.01
    assert cap.threads(2) == 1, "not before the back-off runs out"
    clock.t += 0.02
    assert cap.threads(2) == 2, "then one stretch tries the count asked for"
    cap.observe(2, 2, wall=0.1, cpu=0.1, work=WORK)  # still shared
    assert cap.threads(2) == 1 and cap.backoff == 2 * BACKOFF_S
    for _ in range(20):  # shared for good: the back-off stops growing
        clock.t = cap.retry_at
        cap.observe(cap.threads(2), 2, wall=0.1, cpu=0.1, work=WORK if cap.threads(2) == 2 else 3 * WORK)
    assert cap.backoff == BACKOFF_MAX_S
    clock.t = cap.retry_at
    cap.observe(cap.threads(2), 2, wall=0.1, cpu=0.199, work=WORK)  # the other process is gone
    assert cap.cap is None and cap.backoff == BACKOFF_S and cap.threads(2) == 2


def test_the_cap_is_the_cores_the_threads_got():
    cap = ThreadCap(Clock(), enabled=True)
    cap.observe(4, 4, wall=1.0, cpu=2.6, work=WORK)  # 2.6 of 4 cores: below 0.7 x 4
    assert cap.threads(4) == 3
    cap.observe(4, 4, wall=1.0, cpu=1.2, work=WORK)  # 1.2 cores: 1 thread
    assert cap.threads(4) == 1 and cap.threads(1) == 1 and cap.threads(8) == 1


def test_a_cap_that_does_not_pay_is_lifted_and_not_set_again_for_a_while():
    """Threads short of work, not of cores (a serial part, a small specimen on many cores), also get fewer cores
    than their count; fewer threads are then no faster, and the cap goes."""
    clock = Clock()
    cap = ThreadCap(clock, enabled=True)
    cap.observe(4, 4, wall=0.1, cpu=0.2, work=WORK)  # 2 of 4 cores
    assert cap.threads(4) == 2
    cap.observe(2, 4, wall=0.1, cpu=0.2, work=0.99 * PAYS * WORK)  # not PAYS times as fast
    assert cap.cap is None and cap.threads(4) == 4
    clock.t += BACKOFF_MAX_S - 1.0
    cap.observe(4, 4, wall=0.1, cpu=0.2, work=WORK)
    assert cap.threads(4) == 4, "not capped again so soon"
    clock.t += 2.0
    cap.observe(4, 4, wall=0.1, cpu=0.2, work=WORK)
    assert cap.threads(4) == 2, "then tried again"


def test_short_stretches_one_thread_and_a_disabled_cap_change_nothing():
    cap = ThreadCap(Clock(), enabled=True)
    cap.observe(2, 2, wall=0.9 * MIN_WALL_S, cpu=0.0, work=WORK)  # too short to judge
    cap.observe(1, 1, wall=1.0, cpu=0.3, work=WORK)  # one thread cannot wait for another
    assert cap.cap is None and cap.threads(2) == 2
    off = ThreadCap(Clock(), enabled=False)
    off.observe(2, 2, wall=1.0, cpu=1.0, work=WORK)
    assert off.threads(2) == 2 and off.chunk(2, 1000) is None


def test_long_runs_are_cut_in_stretches_only_where_threads_can_be_capped():
    cap = ThreadCap(Clock(), enabled=True)
    assert cap.chunk(1, 10_000) is None
    assert cap.chunk(2, 10_000) == CHUNK_BALL_STEPS // 10_000
    assert cap.chunk(2, 10 * CHUNK_BALL_STEPS) == 1


@pytest.mark.parametrize("value, enabled", [("", True), ("0", True), ("1", False), ("yes", False)])
def test_the_environment_fixes_the_thread_count(monkeypatch, value, enabled):
    monkeypatch.setenv("ROCKDEM_FIXED_THREADS", value)
    assert ThreadCap().enabled is enabled


def test_a_capped_run_cut_in_stretches_is_the_same_run_on_one_thread_per_stretch(monkeypatch, request):
    """System.run on shared cores: each stretch runs on the capped count (the parallel regions' own count, put back
    after), a long run is cut in stretches, and the state is the one of a run on the cores' own, bit for bit."""
    from helpers import platen_lattice_system

    base = platen_lattice_system(width=0.008, height=0.016, speed=0.5)
    base.run(1500)  # elements break in the next steps: intact joints leave the fast law on the way
    state = {k: v.copy() for k, v in base.state_dict().items()}
    seen = []
    real = loop.run_steps

    def spy(nsteps, *args):
        seen.append((nsteps, args[16], numba.get_num_threads()))  # steps, nthreads, the regions' count
        return real(nsteps, *args)

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one Numba thread: nothing to cap, no run is cut")
    prev = numba.get_num_threads()
    numba.set_num_threads(2)  # whatever an earlier test left: the cap acts on more than one thread
    request.addfinalizer(lambda: numba.set_num_threads(prev))
    monkeypatch.setattr(loop, "run_steps", spy)
    chunk = 40  # steps a stretch (the specimen's balls are too few to cut 400 steps at the default)
    monkeypatch.setattr(threadcap, "CHUNK_BALL_STEPS", chunk * base.n)
    runs = []
    for capped in (False, True):
        s = System.from_state_dict({k: v.copy() for k, v in state.items()})
        clock = Clock()
        s.thread_cap = ThreadCap(clock, enabled=capped)
        if capped:
            s.thread_cap.cap, s.thread_cap.retry_at = 1, clock.t + 1e9  # capped at 1 since an earlier stretch
        seen.clear()
        threads_before = numba.get_num_threads()
        s.run(400)
        assert numba.get_num_threads() == threads_before
        runs.append((s, list(seen)))
    (free, free_calls), (capped, capped_calls) = runs
    assert threads_before == 2
    assert all(nt == 2 and regions == 2 for _, nt, regions in free_calls)
    assert all(nt == 1 and regions == 1 for _, nt, regions in capped_calls)
    assert len(free_calls) <= 3 < 400 // chunk <= len(capped_calls), "one call (and its rebuilds) against stretches"
    assert max(n for n, _, _ in capped_calls) <= chunk
    assert capped.istate[1] > state["istate"][1], "elements broke on the way"
    for name in ("fse", "intact", "fs1", "bonded", "active", "out"):
        np.testing.assert_array_equal(getattr(capped.fj, name), getattr(free.fj, name), err_msg=name)
    for name in ("pos", "vel", "omega", "theta"):
        np.testing.assert_array_equal(getattr(capped.balls, name), getattr(free.balls, name), err_msg=name)
    np.testing.assert_array_equal(capped.cracks["step"], free.cracks["step"])
    rows = capped.fj.intact != 0
    elements = np.arange(capped.fj.fse.shape[1]) < capped.fj.nr[rows][:, None]
    assert rows.sum() > 100 and np.all((capped.fj.fse[rows] == capped.fj.fs1[rows][:, None]) | ~elements), (
        "fse is whole after a run cut in stretches (spread in its last stretch)"
    )
