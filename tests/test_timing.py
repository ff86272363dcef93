"""The benchmarks' honest-timing flags (benchmarks/timing.py): what makes a figure ``busy``."""

import json
import sys
import time
import types
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))

import timing  # noqa: E402


@pytest.fixture
def fresh_reference(tmp_path, monkeypatch):
    """An empty cache directory (no probe recorded for this machine) and no probe seen in this process."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delitem(timing._probe, "history", raising=False)
    return tmp_path / "rockdem" / "speed_probe.json"


def test_speed_is_the_machines_reference_over_the_slowest_end(fresh_reference):
    assert timing.machine_speed(0.010, 0.011) == (0.91, False)  # its own reference: within SLOWED
    assert json.loads(fresh_reference.read_text()) == {timing._machine_key(): [0.010]}
    speed, slowed = timing.machine_speed(0.012, 0.020)  # the machine ran at half its speed at one end
    assert speed == 0.5 and slowed
    timing._probe.pop("history")  # a new process: the file keeps the machine's history
    assert timing.machine_speed(0.0109, 0.0112) == (0.89, False)
    assert timing.machine_speed(0.0119, 0.0118) == (0.84, True)  # 1 / 0.84 > SLOWED
    assert timing.machine_speed(0.008, 0.008) == (1.0, False)  # a faster probe is the new reference


def test_one_lucky_probe_does_not_make_the_next_figures_slowed(fresh_reference):
    for _ in range(20):
        timing.machine_speed(0.010, 0.0102)
    assert timing.machine_speed(0.004, 0.004) == (2.5, False)  # a lucky interval is not the reference...
    assert timing.machine_speed(0.0105, 0.0106) == (0.94, False)  # ...so the usual speed is still ~1
    for _ in range(timing.HISTORY):
        timing.machine_speed(0.020, 0.020)  # the machine is slower for good: its history follows
    assert timing.machine_speed(0.020, 0.021) == (0.95, False)
    assert len(json.loads(fresh_reference.read_text())[timing._machine_key()]) == timing.HISTORY


def test_an_interval_slowed_at_its_end_is_busy(fresh_reference, monkeypatch):
    probes = iter([0.010, 0.018])  # the snapshot's probe, then the one at the interval's end
    timing.machine_speed(0.010, 0.010)
    monkeypatch.setattr(timing, "speed_probe", lambda repeats=timing.PROBE_REPEATS: next(probes))
    start = timing.machine_load()
    load = timing.machine_load(start, threads=1)  # ends with 0.018: 0.56 of the reference
    assert load["speed"] == 0.56 and load["slowed"] and load["busy"]
    monkeypatch.undo()
    assert 0 < timing.speed_probe(2) < 1.0  # the real probe: a few ms


def test_a_long_interval_slowed_in_its_middle_is_slowed(fresh_reference, monkeypatch):
    """Its two ends read the machine at full speed; the probes during it (SpeedDuring) read it at half."""
    timing.machine_speed(0.010, 0.010)  # the reference: 0.010 s
    assert timing.speed_over((0.010, 0.010)) == {"speed": 1.0, "slowed": False}  # the ends alone
    probes = iter([0.010, 0.020, 0.020, 0.020, 0.010])  # start, three during, end
    monkeypatch.setattr(timing, "speed_probe", lambda repeats=timing.PROBE_REPEATS: next(probes))
    start = timing.machine_load()
    reports = []
    during = timing.SpeedDuring(every=0.0, then=reports.append)
    for k in range(3):
        during({"step": k})
    load = timing.machine_load(start, during=during)
    assert reports == [{"step": 0}, {"step": 1}, {"step": 2}]  # handed on, every call
    assert load["probes"] == 5 and load["speed_min"] == 0.5
    assert load["speed"] == 0.7 and load["slowed"] and load["busy"]  # (1 + 0.5 + 0.5 + 0.5 + 1) / 5


def test_probes_during_an_interval_are_spaced_and_taken_off_its_time(fresh_reference, monkeypatch):
    def idle_probe(repeats=timing.PROBE_REPEATS):
        time.sleep(0.1)  # wall time without CPU time
        return 0.010

    def busy_probe(repeats=timing.PROBE_REPEATS):
        c0 = time.process_time()
        while time.process_time() - c0 < 0.05:  # CPU time of its own
            pass
        return 0.010

    monkeypatch.setattr(timing, "speed_probe", idle_probe)
    reports = []
    during = timing.SpeedDuring(every=3600.0, then=reports.append)
    for k in range(5):
        during(k)
    assert during.probes == [] and during.seconds == 0.0  # none due yet
    assert reports == [0, 1, 2, 3, 4]  # every call handed on, probed or not

    during = timing.SpeedDuring(every=0.0)
    start = timing.machine_load()
    w0, c0 = time.perf_counter(), time.process_time()
    while time.process_time() - c0 < 0.2:  # the work: 0.2 s of one core (more wall time on a loaded machine)
        pass
    own = (time.process_time() - c0) / (time.perf_counter() - w0)
    for _ in range(5):
        during()
    assert during.probes == [0.010] * 5 and during.seconds >= 0.5
    load = timing.machine_load(start, during=during)
    assert abs(load["cpu_per_wall"] - own) < 0.15  # the work's own; with the probes' 0.5 s idle in it, about a third

    monkeypatch.setattr(timing, "speed_probe", busy_probe)
    during = timing.SpeedDuring(every=0.0)
    start = timing.machine_load()
    time.sleep(0.2)  # the work: idle
    for _ in range(4):
        during()
    assert during.cpu >= 0.2
    load = timing.machine_load(start, during=during)
    assert load["cpu_per_wall"] < 0.1  # the probes' CPU time is not the work's (with it: 0.2 s over 0.2 s)


def test_other_parts_of_an_interval_are_taken_off_its_time_with_the_probes(fresh_reference, monkeypatch):
    """``off``: a benchmark's own timing inside the interval (labtests' KeepStates) counts neither as the work's
    wall time nor as its CPU time, like the probes."""
    monkeypatch.setattr(timing, "speed_probe", lambda repeats=timing.PROBE_REPEATS: 0.010)
    during = timing.SpeedDuring(every=3600.0)  # no probe during it
    start = timing.machine_load()
    time.sleep(0.2)  # the work: idle
    w0, c0 = time.perf_counter(), time.process_time()
    while time.process_time() - c0 < 0.2:  # the part that is not the work: busy
        pass
    part = types.SimpleNamespace(seconds=time.perf_counter() - w0, cpu=time.process_time() - c0)
    assert timing.machine_load(start, during=during)["cpu_per_wall"] > 0.3  # with it: about half
    assert timing.machine_load(start, during=during, off=(part,))["cpu_per_wall"] < 0.1


@pytest.mark.skipif(__import__("numba").config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
def test_the_probe_asks_for_its_own_thread_count_and_gives_the_callers_back(restore_threads):
    """The probe's kernel is launched with PROBE_THREADS threads whatever the benchmark's own count (a 1-thread
    engine row probes the same work as a 2-thread one, against one reference), and the caller's count is set
    back, also when the probe fails."""
    import numba

    want = min(timing.PROBE_THREADS, numba.config.NUMBA_NUM_THREADS)  # 2 here: the engine's two cores
    numba.set_num_threads(1)
    timing.speed_probe(1)  # the real kernel made
    kernel = timing._probe["triad"]
    seen = []

    def spy(x, y, z, nt, sweeps):
        seen.append((nt, numba.get_num_threads()))
        return 0.0

    def broken(*args):
        raise RuntimeError("probe failed")

    try:
        timing._probe["triad"] = spy
        timing.speed_probe(2)
        assert seen == [(want, want)] * 3  # the warm-up sweep and the 2 timed runs
        assert numba.get_num_threads() == 1
        timing._probe["triad"] = broken
        with pytest.raises(RuntimeError):
            timing.speed_probe(1)
        assert numba.get_num_threads() == 1
    finally:
        timing._probe["triad"] = kernel
