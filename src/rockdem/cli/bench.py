"""``rockdem bench``: run the repository's benchmarks (benchmarks/run.py; ``make bench`` does the same).

The benchmarks live in the source repository, not in the installed package; from an
installed rockdem without the repository this command says so.
"""

import runpy
import sys
from pathlib import Path

import typer

from .common import fail


def benchmarks_dir():
    """The repository's benchmarks/ folder (next to src/), or None."""
    here = Path(__file__).resolve()
    for parent in here.parents:
        cand = parent / "benchmarks" / "run.py"
        if cand.is_file():
            return cand.parent
    return None


def register(app):
    @app.command(context_settings={"allow_extra_args": True, "ignore_unknown_options": True})
    def bench(ctx: typer.Context):
        """Benchmarks: engine throughput, genesis, lab tests, study (options: see benchmarks/run.py --help)."""
        d = benchmarks_dir()
        if d is None:
            fail("the benchmarks are in the source repository (benchmarks/run.py); run `make bench` in a checkout")
        sys.argv = [str(d / "run.py"), *ctx.args]
        runpy.run_path(str(d / "run.py"), run_name="__main__")
