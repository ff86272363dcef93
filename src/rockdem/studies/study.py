"""A study in a directory: specimens made once, lab tests on them, resumable (docs/studies.md section 6).

Layout::

    DIR/study.json           the definition (rockdem.studies.design.StudyDesign), version
    DIR/specimen.h5          the shared packing (a study on one saved specimen), or
    DIR/specimens/ID.h5      one specimen per distinct genesis point (ID = a hash of its configuration), and
                             its disk for the Brazilian tests (rockdem.studies.design)
    DIR/runs/ID.h5           one run file per simulation (ID = m###[-s#]-ucs | ...-tension)
    DIR/results/ID.json      one result per finished task (written last, atomically)
    DIR/locks/ID.lock        held while a task runs
    DIR/results.csv, DIR/summary.csv, DIR/figures/*.png, DIR/report.html

The specimens are tasks too (made by the same workers, before the lab tests that need them).
Restarting with the same ``-o DIR`` runs only what has no result file yet.
"""

import json
import shutil
import sys
import time
from pathlib import Path

from .._version import __version__
from ..io.atomic import atomic_write_text
from .design import StudyDesign
from .tasks import read_result


class Study:
    """A study in ``out_dir`` (created, or resumed when it holds the same definition).

    ``specimen_path``: the saved specimen of a study on one packing (copied into the directory).
    """

    def __init__(self, out_dir, design, specimen_path=None):
        from ..io.specimen_file import load_specimen

        self.dir = Path(out_dir)
        self.design = design
        if (design.base is None) == (specimen_path is None):
            raise ValueError("a study runs on one saved specimen or on a genesis configuration (one of them)")
        self.dir.mkdir(parents=True, exist_ok=True)
        self.specimen_hash = None
        if specimen_path is not None:
            target = self.dir / "specimen.h5"
            src = Path(specimen_path)
            spec = load_specimen(src)  # validates before anything is written
            _check_shape(spec, design.tests)
            if target.exists() and src.resolve() != target.resolve():
                if load_specimen(target).content_hash() != spec.content_hash():
                    raise ValueError(f"{self.dir} already holds a study on another specimen; use a new -o")
            elif not target.exists():
                tmp = target.with_suffix(".h5.tmp")
                shutil.copyfile(src, tmp)
                tmp.replace(target)
            self.specimen_hash = spec.content_hash()
        self._write_definition()

    @property
    def tests(self):
        return self.design.tests

    def _write_definition(self):
        definition = {**self.design.to_dict(), "specimen_hash": self.specimen_hash}
        path = self.dir / "study.json"
        if path.exists():
            old = json.loads(path.read_text())
            if json.loads(json.dumps(definition)) != {k: old.get(k) for k in definition}:
                raise ValueError(f"{self.dir} holds a different study ({path}); use a new -o or the same definition")
            return
        atomic_write_text(path, json.dumps({**definition, "version": __version__, "created": time.time()}, indent=1))

    # ------------------------------------------------------------ tasks
    def specimen_file(self, sid):
        return self.dir / "specimen.h5" if sid == "specimen" else self.dir / "specimens" / f"{sid}.h5"

    def _task(self, tid, kind, **kw):
        return {"id": tid, "kind": kind, "result_file": str(self.dir / "results" / f"{tid}.json"),
                "lock_file": str(self.dir / "locks" / f"{tid}.lock"), **kw}  # fmt: skip

    def genesis_tasks(self):
        """One task per distinct specimen to make (none for a study on one saved specimen)."""
        out, seen = [], set()
        d = self.design
        preset = d.base if isinstance(d.base, str) else None
        for p in d.points():
            for sid, raw, pre in ((p.specimen, d.genesis_raw, preset), (p.disk_specimen, d.disk_raw, d.disk_preset)):
                if sid is None or sid in seen or sid == "specimen":
                    continue
                seen.add(sid)
                out.append(self._task(sid, "genesis", raw=raw(p.genesis, p.seed), preset=pre,
                                      specimen_file=str(self.specimen_file(sid))))  # fmt: skip
        return out

    def lab_tasks(self):
        """One task per point and test, in a fixed order."""
        out = []
        for p in self.design.points():
            for test in self.tests:
                tid = f"{p.id}-{test}"
                sid = p.disk_specimen if test == "brazilian" and p.disk_specimen else p.specimen
                out.append(self._task(tid, "labtest", test=test, material={**p.fj, **p.test}, point=p.id,
                                      specimen=str(self.specimen_file(sid)),
                                      run_file=str(self.dir / "runs" / f"{tid}.h5")))  # fmt: skip
        return out

    def tasks(self):
        return self.genesis_tasks() + self.lab_tasks()

    def pending(self, tasks=None):
        return [t for t in (tasks if tasks is not None else self.tasks()) if read_result(t["result_file"]) is None]

    def run(self, executor, progress=None):
        """Make the missing specimens, then run the missing tests; returns {"total", "done", "ran", "failed", "seconds"}.

        A lab test whose specimen could not be made is recorded as failed (with the genesis error).
        """
        for sub in ("runs", "results", "specimens"):
            (self.dir / sub).mkdir(exist_ok=True)
        t0 = time.perf_counter()
        all_tasks = self.tasks()
        total = len(all_tasks)
        failed = sum(1 for t in all_tasks if (read_result(t["result_file"]) or {}).get("status") == "failed")
        done = total - len(self.pending(all_tasks))
        if progress:
            progress(done, total, failed, None)
        ran = 0
        bad_specimens = {}
        for phase in (self.genesis_tasks(), self.lab_tasks()):
            todo = self.pending(phase)
            if phase and phase[0]["kind"] == "labtest":
                bad_specimens = {t["id"]: r.get("error") for t in self.genesis_tasks()
                                 if (r := read_result(t["result_file"])) and r["status"] == "failed"}  # fmt: skip
                todo, skipped = _split_skipped(todo, bad_specimens)
                for t in skipped:
                    _record_skipped(t, bad_specimens)
                    ran, failed, done = ran + 1, failed + 1, done + 1
            for result in executor.run(todo) if todo else ():
                ran, done = ran + 1, done + 1
                failed += result.get("status") == "failed"
                if progress:
                    el = time.perf_counter() - t0
                    progress(done, total, failed, el / ran * (total - done), result)
        return {"total": total, "done": done, "ran": ran, "failed": failed,
                "seconds": round(time.perf_counter() - t0, 2)}  # fmt: skip

    def results(self):
        """{task id: result dict} of the finished lab tests."""
        out = {}
        for t in self.lab_tasks():
            r = read_result(t["result_file"])
            if r is not None:
                out[t["id"]] = r
        return out


def _check_shape(spec, tests):
    """ValueError when a test cannot run on the one saved specimen of a study (a Brazilian test needs a disk,
    the others a rectangle)."""
    from ..labtests.job import TESTS as LAB

    for test in tests:
        try:
            LAB[test].check_specimen(spec)
        except ValueError as exc:
            raise ValueError(f"--tests {test}: {exc}; a study on one saved specimen runs every test on it (with "
                             "--preset P the study makes the Brazilian tests' disk itself)") from None


def _split_skipped(todo, bad_specimens):
    keep, skip = [], []
    for t in todo:
        sid = Path(t["specimen"]).stem
        (skip if sid in bad_specimens else keep).append(t)
    return keep, skip


def _record_skipped(task, bad):
    sid = Path(task["specimen"]).stem
    result = {"status": "failed", "id": task["id"], "test": task["test"], "material": task["material"],
              "error": f"its specimen {sid} could not be made: {bad[sid]}", "seconds": 0.0}  # fmt: skip
    atomic_write_text(task["result_file"], json.dumps(result, indent=1))


def print_progress(done, total, failed, eta, result=None, stream=sys.stderr):
    """One status line per finished task: tasks done / total, ETA, failures."""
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
    if "kind" not in d:  # a study of rockdem 0.1 (parametric, one specimen)
        d = {"kind": "parametric", "grid": {**d["grid"], "seeds": None}, "tests": d["tests"], "base": None,
             "seeds": [None], "specimen_hash": d.get("specimen_hash")}  # fmt: skip
    study = Study.__new__(Study)
    study.dir, study.design = Path(out_dir), StudyDesign.from_dict(d)
    study.specimen_hash = d.get("specimen_hash")
    return study
