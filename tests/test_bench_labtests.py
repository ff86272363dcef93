"""The lab-test benchmark's share of the engine along a test (benchmarks/labtests.py): its arithmetic and its copies."""

import sys
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))

import labtests  # noqa: E402


def test_engine_seconds_along_is_the_trapezoid_rule_on_seconds_a_step():
    balls = 1000
    # a constant throughput: steps x balls / throughput, wherever the points are
    assert labtests.engine_seconds_along([(100, 2e7), (500, 2e7)], 800, balls) == pytest.approx(800 * balls / 2e7)
    # seconds a step growing linearly with the step (1e-4 s at 0 to 3e-4 s at 1,000): the trapezoid rule is exact
    pts = [(s, balls / (1e-4 + 2e-7 * s)) for s in (0, 250, 1000)]
    assert labtests.engine_seconds_along(pts, 1000, balls) == pytest.approx(1000 * 2e-4)
    # before the first point: the first point's cost; after the last: the last's; points past the end: clipped
    assert labtests.engine_seconds_along([(100, 1e7), (200, 5e6)], 300, 10) == pytest.approx(
        100 * 1e-6 + 100 * 1.5e-6 + 100 * 2e-6)
    assert labtests.engine_seconds_along([(100, 1e7), (400, 1e7)], 300, 10) == pytest.approx(300 * 1e-6)
    with pytest.raises(ValueError, match="no points"):
        labtests.engine_seconds_along([], 10, 10)


class _Sim:
    def __init__(self):
        self.step = 0
        self.x = np.zeros(3)

    def state_dict(self):  # copies, as System.state_dict
        return {"x": self.x.copy()}


def test_keep_states_copies_at_the_first_sample_then_every_so_many_steps():
    sim, seen = _Sim(), []
    keep = labtests.KeepStates(lambda: sim, every=100, then=lambda *a: seen.append(a))
    for step in (10, 60, 110, 150, 209, 260):
        sim.step = step
        sim.x[:] = step
        keep(step, "sample")
    assert [s for s, _ in keep.states] == [10, 110, 260]
    assert [float(st["x"][0]) for _, st in keep.states] == [10, 110, 260]
    assert seen == [(s, "sample") for s in (10, 60, 110, 150, 209, 260)], "every call handed on"
    assert keep.seconds > 0


def test_keep_states_times_the_engine_on_each_copy_at_once():
    """With ``rate`` each copy is timed when it is made (the test waits), not after the test: the step, the
    copy's own values and the time it took are those of that moment."""
    sim, seen = _Sim(), []

    def rate(state):
        seen.append(float(state["x"][0]))
        sim.x[:] = -1.0  # what the test's System does later must not reach a kept copy
        time.sleep(0.01)
        return 1e7 + float(state["x"][0]), 0.9

    keep = labtests.KeepStates(lambda: sim, every=100, rate=rate)
    for step in (10, 60, 110, 260):
        sim.step = step
        sim.x[:] = step
        keep(step)
        if step == 110:
            assert seen == [10, 110], "timed at once, not later"
    assert keep.rates == [[10, 1e7 + 10, 0.9], [110, 1e7 + 110, 0.9], [260, 1e7 + 260, 0.9]]
    assert keep.states == [], "timed copies are not kept"
    assert keep.seconds >= 0.03 and keep.cpu >= 0.0, "the timing's own time is counted"


def test_the_command_line_checks_its_thread_count_before_any_work(monkeypatch, capsys):
    monkeypatch.setattr(labtests, "labtest_benchmark", lambda *a, **k: pytest.fail("the benchmark started"))
    with pytest.raises(SystemExit) as e:
        labtests.main(["0"])
    assert e.value.code == 2 and "threads must be at least 1, not 0" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        labtests.main(["--help"])
    assert e.value.code == 0 and "stand-in" in capsys.readouterr().out
