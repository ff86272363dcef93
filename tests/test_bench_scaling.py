"""benchmarks/scaling.py's interleaved rows: each size against the size nearest 1e4 balls, round by round."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))

import scaling  # noqa: E402


def test_interleaved_rows_compare_each_round_with_the_1e4_row_of_the_same_round():
    # the machine is twice as fast in round 1: the bests alone would put 1e6 at 3.0/4.0, the rounds at 0.8 (median)
    result = {"balls": [1_004, 10_030, 1_000_266], "block_steps": [2000, 2000, 300],
              "rates": [[1.0e7, 2.0e7, 1.6e7], [2.0e7, 4.0e7, 3.0e7], [1.1e7, 2.0e7, 1.7e7]],
              "speeds": [[1.0] * 3] * 3}  # fmt: skip
    rows = scaling.interleaved_rows(result)
    assert [r["balls"] for r in rows] == result["balls"] and all(r["interleaved"] for r in rows)
    assert all(r["ref_balls"] == 10_030 and r["rounds"] == 3 for r in rows)
    big = rows[2]
    assert big["ball_steps_per_s"] == 30_000_000 and big["block_steps"] == 300
    assert big["of_ref"] == 0.8 and big["of_ref_range"] == [0.75, 0.85] and big["of_ref_best"] == 0.75
    assert rows[1]["of_ref"] == 1.0 and rows[0]["of_ref_range"] == [0.5, 0.55]
    assert "0.80 of the 10030-ball row (rounds 0.75-0.85, 3 rounds of 300 steps" in scaling.interleaved_line(big)


def test_the_reference_is_the_size_nearest_1e4_on_a_log_scale():
    # 30,000 is nearer than 3,000 on a log scale (a factor 3 against 3.3), farther on a linear one
    rows = scaling.interleaved_rows({"balls": [3_000, 30_000], "block_steps": [2000, 2000],
                                     "rates": [[2.0e7, 4.0e7]], "speeds": [[1.0, 1.0]]})  # fmt: skip
    assert [r["ref_balls"] for r in rows] == [30_000, 30_000] and rows[0]["of_ref"] == 0.5


def test_blocks_and_rounds():
    # steps x 1e5 / n, capped at 2,000, never below steps; the order reversed in odd rounds
    assert [scaling.block_steps(n, 300) for n in (1_000_000, 100_000, 30_000, 10_000, 1_000)] == [300, 300, 1000,
                                                                                                 2000, 2000]
    assert scaling.block_steps(1_000, 5000) == 5000
    assert scaling.round_order(0, 3) == [0, 1, 2] and scaling.round_order(1, 3) == [2, 1, 0]


@pytest.mark.parametrize("args", [["--steps", "0"], ["--repeats", "0"], ["--rounds", "-1"]])
def test_scaling_rejects_bad_counts_before_any_work(args, capsys, monkeypatch):
    def no_work(*a, **k):
        raise AssertionError("the benchmark started")

    monkeypatch.setattr(scaling, "scaling", no_work)
    with pytest.raises(SystemExit):
        scaling.main(args)
    assert " ".join(args) in capsys.readouterr().err


def test_the_bench_runner_hands_its_rounds_to_the_scaling_section(capsys, monkeypatch):
    import run as bench_run

    seen = []

    def fake(sizes, **k):
        seen.append((sizes, k))
        result = {"balls": [10_030], "block_steps": [2000], "rates": [[5e7]], "speeds": [[1.0]]}
        load = {"load_1min": 1.5, "cpu_per_wall": 1.9, "busy": False, "speed": 0.9, "slowed": False}
        return iter(scaling.interleaved_rows({**result, "load": load}))

    monkeypatch.setattr(scaling, "scaling", fake)
    bench_run.main(["--only", "scaling", "--sizes", "1e3,1e4", "--rounds", "2"])
    assert seen == [((1e3, 1e4), {"rounds": 2})]
    out = capsys.readouterr().out
    assert "scaling, interleaved:" in out and out.count("load 1.50") == 1, "the load printed once"
    with pytest.raises(SystemExit):
        bench_run.main(["--only", "scaling", "--rounds", "-1"])
    assert "--rounds: -1 must be 0 or more" in capsys.readouterr().err and len(seen) == 1


def test_the_ratio_at_full_speed_takes_only_the_rounds_in_which_neither_block_was_slowed():
    # round 1: the 1e4 block slowed (speed 0.6), which lifts 1e6's ratio to 0.9; the other rounds read 0.6 and 0.7
    result = {"balls": [10_030, 1_000_266], "block_steps": [2000, 300],
              "rates": [[5.0e7, 3.0e7], [3.4e7, 3.06e7], [5.0e7, 3.5e7]],
              "speeds": [[1.0, 0.98], [0.6, 0.97], [0.95, 0.9]]}  # fmt: skip
    big = scaling.interleaved_rows(result)[1]
    assert big["of_ref"] == 0.7 and big["of_ref_unslowed"] == 0.65 and big["unslowed_rounds"] == 2
    assert big["speed_range"] == [0.9, 0.98]
    assert "rounds not slowed 2 at 0.65" in scaling.interleaved_line(big)
    result["speeds"] = [[0.5, 1.0]] * 3
    big = scaling.interleaved_rows(result)[1]
    assert big["of_ref_unslowed"] is None and big["unslowed_rounds"] == 0
    line = scaling.interleaved_line(big)
    assert "rounds not slowed 0;" in line and " at " not in line.split("rounds not slowed")[1]
