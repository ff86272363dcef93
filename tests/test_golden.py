"""Golden values: fixed inputs give bit-identical outputs (forces, crack records, macro properties).

tests/golden/golden.json holds the digests recorded from the code before a refactor
(tests/golden/cases.py, one thread). A refactor that is meant to keep the physics must
leave every recorded value equal (new outputs, e.g. a new summary key, may be added); a
change that alters round-off on purpose must say so and re-record the file
(``python tests/golden/cases.py --write``) in the same commit.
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
    diff = _differences(GOLDEN[name], got)
    assert not diff, f"{name}: not bit-identical: {diff[:8]}"


def _differences(want, got, path=""):
    """Paths where ``got`` lacks or changes a recorded value (extra keys in ``got`` are allowed)."""
    if isinstance(want, dict):
        if not isinstance(got, dict):
            return [path or "/"]
        out = []
        for k, v in want.items():
            out += [f"{path}/{k} (missing)"] if k not in got else _differences(v, got[k], f"{path}/{k}")
        return out
    if isinstance(want, list) and isinstance(got, list) and len(want) == len(got):
        return [d for i, (a, b) in enumerate(zip(want, got)) for d in _differences(a, b, f"{path}[{i}]")]
    return [] if want == got else [path]
