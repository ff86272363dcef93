"""benchmarks/scaling.py's interleaved rows: each size against the size nearest 1e4 balls, round by round."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))

import scaling  # noqa: E402


def test_interleaved_rows_compare_each_round_with_the_1e4_row_of_the_same_round():
    # the machine is twice as fast in round 1: the bests alone would put 1e6 at 3.0/4.0, the rounds at 0.8 (median)
    result = {"balls": [1_004, 10_030, 1_000_266], "block_steps": [2000, 2000, 300],
              "rates": [[1.0e7, 2.0e7, 1.6e7], [2.0e7, 4.0e7, 3.0e7], [1.1e7, 2.0e7, 1.7e7]]}  # fmt: skip
    rows = scaling.interleaved_rows(result)
    assert [r["balls"] for r in rows] == result["balls"] and all(r["interleaved"] for r in rows)
    assert all(r["ref_balls"] == 10_030 and r["rounds"] == 3 for r in rows)
    big = rows[2]
    assert big["ball_steps_per_s"] == 30_000_000 and big["block_steps"] == 300
    assert big["of_ref"] == 0.8 and big["of_ref_range"] == [0.75, 0.85]
    assert rows[1]["of_ref"] == 1.0 and rows[0]["of_ref_range"] == [0.5, 0.55]
    assert "0.80 of the 10030-ball row (rounds 0.75-0.85, 3 rounds of 300 steps)" in scaling.interleaved_line(big)


def test_scaling_rejects_counts_below_one_before_any_work(capsys):
    with pytest.raises(SystemExit):
        scaling.main(["--steps", "0"])
    assert "--steps 0" in capsys.readouterr().err
