"""The parametric study (docs/studies.md section 1): one packing, a grid of materials,
a compression and/or tension test per material, resumable.

Study directory layout::

    DIR/study.json         the study's definition (grid, tests, specimen hash, version)
    DIR/specimen.h5        the shared packing (copied or generated)
    DIR/runs/ID.h5         one run file per simulation (ID = m###-ucs | m###-tension)
    DIR/results/ID.json    one result per finished simulation (written last, atomically)
    DIR/locks/ID.lock      held while a simulation runs
    DIR/results.csv, DIR/results.parquet, DIR/figures/*.png, DIR/report.html

Restarting with the same ``-o DIR`` runs only what has no result file yet.
"""

import json
import shutil
import sys
import time
from pathlib import Path

from .._version import __version__
from ..io.atomic import atomic_write_text
from .grid import Grid
from .tasks import read_result

TESTS = ("ucs", "tension")


def parse_tests(text):
    tests = [t.strip() for t in text.split(",") if t.strip()]
    bad = [t for t in tests if t not in TESTS]
    if not tests or bad:
        raise ValueError(f"--tests: {text!r}; use a comma-separated subset of {','.join(TESTS)}")
    return tuple(dict.fromkeys(tests))


class Study:
    """A parametric study in ``out_dir`` (created or resumed)."""

    def __init__(self, out_dir, grid, tests, specimen_path):
        from ..io.specimen_file import load_specimen

        self.dir = Path(out_dir)
        self.grid = grid
        self.tests = tests
        self.dir.mkdir(parents=True, exist_ok=True)
        target = self.dir / "specimen.h5"
        src = Path(specimen_path)
        if src.resolve() != target.resolve():
            spec = load_specimen(src)  # validates before anything is written
            if target.exists():
                if load_specimen(target).content_hash() != spec.content_hash():
                    raise ValueError(f"{self.dir} already holds a study on another specimen; use a new -o")
            else:
                tmp = target.with_suffix(".h5.tmp")
                shutil.copyfile(src, tmp)
                tmp.replace(target)
        self.specimen_path = target
        self.specimen_hash = load_specimen(target).content_hash()
        self._write_definition()

    def _write_definition(self):
        definition = {"kind": "parametric", "grid": self.grid.to_dict(), "tests": list(self.tests),
                      "specimen": "specimen.h5", "specimen_hash": self.specimen_hash}  # fmt: skip
        path = self.dir / "study.json"
        if path.exists():
            old = json.loads(path.read_text())
            mine = {k: old.get(k) for k in definition}
            if json.loads(json.dumps(definition)) != mine:
                raise ValueError(f"{self.dir} holds a different study ({path}); use a new -o or the same grid/tests")
            return
        atomic_write_text(path, json.dumps({**definition, "version": __version__, "created": time.time()}, indent=1))

    def materials(self):
        return [(f"m{i:03d}", m) for i, m in enumerate(self.grid.materials())]

    def tasks(self):
        """All tasks of the study (done or not), in a fixed order."""
        out = []
        for mid, mat in self.materials():
            for test in self.tests:
                tid = f"{mid}-{test}"
                out.append({
                    "id": tid, "test": test, "material": mat, "specimen": str(self.specimen_path),
                    "run_file": str(self.dir / "runs" / f"{tid}.h5"),
                    "result_file": str(self.dir / "results" / f"{tid}.json"),
                    "lock_file": str(self.dir / "locks" / f"{tid}.lock"),
                })  # fmt: skip
        return out

    def pending(self):
        return [t for t in self.tasks() if read_result(t["result_file"]) is None]

    def run(self, executor, progress=None):
        """Run what is missing; returns {"done", "failed", "total", "ran", "seconds"}."""
        (self.dir / "runs").mkdir(exist_ok=True)
        (self.dir / "results").mkdir(exist_ok=True)
        total = len(self.tasks())
        todo = self.pending()
        done0 = total - len(todo)
        t0 = time.perf_counter()
        failed = sum(1 for t in self.tasks() if (read_result(t["result_file"]) or {}).get("status") == "failed")
        ran = 0
        if progress:
            progress(done0, total, failed, None)
        for result in executor.run(todo) if todo else ():
            ran += 1
            if result.get("status") == "failed":
                failed += 1
            if progress:
                el = time.perf_counter() - t0
                eta = el / ran * (len(todo) - ran)
                progress(done0 + ran, total, failed, eta, result)
        return {"total": total, "done": done0 + ran, "ran": ran, "failed": failed,
                "seconds": round(time.perf_counter() - t0, 2)}  # fmt: skip

    def results(self):
        """{task id: result dict} of the finished tasks."""
        out = {}
        for t in self.tasks():
            r = read_result(t["result_file"])
            if r is not None:
                out[t["id"]] = r
        return out


def print_progress(done, total, failed, eta, result=None, stream=sys.stderr):
    """One status line per finished run: runs done / total, ETA, failures."""
    pct = 100.0 * done / total if total else 100.0
    eta_s = "?" if eta is None else time.strftime("%H:%M:%S", time.gmtime(eta))
    last = ""
    if result is not None:
        last = f" last {result.get('id')} {result.get('status')}"
        if result.get("status") == "failed":
            last += f": {result.get('error', '')[:120]}"
    print(f"[{done}/{total}] {pct:5.1f}% ETA {eta_s} failures {failed}{last}", file=stream, flush=True)


def load_study(out_dir):
    """Reopen an existing study directory (for reports)."""
    path = Path(out_dir) / "study.json"
    if not path.exists():
        raise ValueError(f"{out_dir} is not a study directory (no study.json)")
    d = json.loads(path.read_text())
    grid = Grid.__new__(Grid)
    grid.axes, grid.fixed = d["grid"]["axes"], d["grid"]["fixed"]
    study = Study.__new__(Study)
    study.dir, study.grid, study.tests = Path(out_dir), grid, tuple(d["tests"])
    study.specimen_path, study.specimen_hash = Path(out_dir) / d["specimen"], d["specimen_hash"]
    return study
