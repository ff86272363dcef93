"""The benchmarks' honest-timing flags (benchmarks/timing.py): what makes a figure ``busy``."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))

import timing  # noqa: E402


@pytest.fixture
def fresh_reference(tmp_path, monkeypatch):
    """An empty cache directory (no speed recorded for this machine) and no probe seen in this process."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delitem(timing._probe, "best", raising=False)
    return tmp_path / "rockdem" / "speed_probe.json"


def test_speed_is_the_fastest_probe_over_the_slowest_end(fresh_reference):
    assert timing.machine_speed(0.010, 0.011) == (0.91, False)  # its own reference: within SLOWED
    assert json.loads(fresh_reference.read_text()) == {timing._machine_key(): 0.010}
    speed, slowed = timing.machine_speed(0.012, 0.020)  # the machine ran at half its speed at one end
    assert speed == 0.5 and slowed
    timing._probe.pop("best")  # a new process: the file keeps the machine's fastest
    assert timing.machine_speed(0.0109, 0.0112) == (0.89, False)
    assert timing.machine_speed(0.0119, 0.0118) == (0.84, True)  # 1 / 0.84 > SLOWED
    assert timing.machine_speed(0.008, 0.008) == (1.0, False)  # a faster probe is the new reference
    assert json.loads(fresh_reference.read_text())[timing._machine_key()] == 0.008


def test_an_interval_reports_the_speed_and_an_idle_one_is_not_busy(fresh_reference):
    start = timing.machine_load()
    assert 0 < start["probe"] < 1.0
    x = sum(i * i for i in range(200_000))  # a little work of this process only
    load = timing.machine_load(start, threads=1)
    assert x > 0 and {"speed", "slowed", "busy", "other_cores"} <= load.keys()
    assert 0 < load["speed"] <= 1.0
    assert load["busy"] or not load["slowed"]  # a slowed figure is a busy one
