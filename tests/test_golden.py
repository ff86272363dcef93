"""Golden values: fixed inputs give bit-identical outputs (forces, crack records, macro properties).

tests/golden/golden.json holds the digests recorded from the code before a refactor
(tests/golden/cases.py, one thread). A refactor that is meant to keep the physics must
leave every value equal; a change that alters round-off on purpose must say so and
re-record the file (``python tests/golden/cases.py --write``) in the same commit.
"""

import json
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent / "golden"
sys.path.insert(0, str(HERE))

import cases  # noqa: E402

GOLDEN = json.loads((HERE / "golden.json").read_text())


@pytest.mark.parametrize("name", sorted(cases.CASES))
def test_golden_case_bit_identical(name, restore_threads):
    got = cases.compute([name])[name]
    want = GOLDEN[name]
    assert sorted(got) == sorted(want), f"{name}: the recorded keys differ"
    diff = [k for k in want if got[k] != want[k]]
    assert not diff, f"{name}: not bit-identical: {diff[:8]}"
