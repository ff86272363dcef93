"""benchmarks/ab_engine.py's verdict: the best of each side and each round's own pair."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))

import ab_engine  # noqa: E402


def _rows(pairs):
    """Rows of rounds whose (A, B) rates are ``pairs`` (per CPU second: half the rate)."""
    return [{"round": r, "side": side, "ball_steps_per_s": v, "ball_steps_per_cpu_s": v / 2}
            for r, pair in enumerate(pairs) for side, v in zip("AB", pair, strict=True)]  # fmt: skip


def test_summarize_compares_the_bests_and_each_rounds_pair():
    # the machine slows in round 1: B's best comes from a fast round, A's from another
    s = ab_engine.summarize(_rows([(2.0e7, 2.4e7), (1.0e7, 1.1e7), (2.2e7, 2.6e7)]))
    assert (s["best_A"], s["best_B"]) == (22_000_000, 26_000_000)
    assert s["B_over_A"] == pytest.approx(26 / 22, abs=1e-4) and s["cpu_B_over_A"] == s["B_over_A"]
    assert s["round_ratios"] == [1.2, 1.1, pytest.approx(26 / 22, abs=1e-4)]
    assert s["median_round_ratio"] == pytest.approx(26 / 22, abs=1e-4)
    assert s["round_ratio_range"] == [1.1, 1.2] and s["consistent"]


def test_summarize_says_when_the_rounds_disagree():
    # the bests say B is faster, but one round has A ahead: the verdict is not consistent
    s = ab_engine.summarize(_rows([(2.0e7, 3.0e7), (2.5e7, 2.0e7), (2.0e7, 2.1e7)]))
    assert s["B_over_A"] == pytest.approx(1.2) and s["round_ratios"] == [1.5, 0.8, 1.05]
    assert s["median_round_ratio"] == 1.05 and not s["consistent"]
    # a round with one side only (an interrupted run) has no ratio
    s = ab_engine.summarize(_rows([(2.0e7, 2.2e7)]) + [{"round": 1, "side": "A", "ball_steps_per_s": 3e7,
                                                        "ball_steps_per_cpu_s": 1.5e7}])  # fmt: skip
    assert s["round_ratios"] == [1.1] and s["best_A"] == 30_000_000
