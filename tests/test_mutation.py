"""The mutation check (tests/mutation/run.py, list in tests/mutation/mutations.py): deliberate bugs
that the suite must notice.

The full check is slow (every mutation runs its tests on a copy of the repository, the kernel
ones from a fresh Numba cache): ``make mutation``, or ``pytest -m slow tests/test_mutation.py``.
The default run (``make test``) only checks that the list still applies to the sources.
"""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("mutation_run", HERE / "mutation" / "run.py")
mutation_run = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mutation_run)


def test_every_mutation_applies_to_the_sources():
    """Each text to replace occurs exactly once, and each listed test exists (a stale list would test nothing)."""
    muts = mutation_run.MUTATIONS
    assert [p for m in muts for p in mutation_run.check_edits(mutation_run.ROOT, m)] == []
    names = [m.name for m in muts]
    assert len(set(names)) == len(names) and len(names) >= 25


@pytest.mark.slow
@pytest.mark.timeout(7200)
def test_the_suite_catches_every_mutation():
    r = subprocess.run([sys.executable, str(HERE / "mutation" / "run.py")], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
