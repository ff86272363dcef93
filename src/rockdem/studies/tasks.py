"""One simulation of a study, run so that nothing is lost and nothing runs twice.

A task is a plain dict (it travels to worker processes and Dask workers)::

    {"id": "m007-s1-ucs", "kind": "labtest", "test": "ucs" | "tension", "material": {name: SI value},
     "specimen": path, "run_file": path, "result_file": path, "lock_file": path, "threads": Numba threads}
    {"id": "g1a2b3c4d5e6f", "kind": "genesis", "raw": genesis config, "specimen_file": path, ...}

:func:`run_task` holds an exclusive ``flock`` on the task's lock file while it
runs, so a task cannot run twice at once (a resumed driver waits for a run left
over from a killed one); the run file is written atomically by the lab test,
then the result JSON atomically, so a result file exists only for a finished
run; temporary files left by a killed writer are removed by the next run of the task. Errors of the simulation are recorded in the result (status "failed").
"""

import fcntl
import json
import os
import time
import traceback
from pathlib import Path

from ..io.atomic import atomic_write_text
from ..io.locks import remove_stale_temporaries


def read_result(path):
    """The result dict of a finished task, or None (missing or unreadable file)."""
    try:
        data = json.loads(Path(path).read_text())
    except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
        return None
    return data if isinstance(data, dict) and data.get("status") in ("ok", "failed") else None


def run_task(task):
    """Run one task (in a worker); returns its result dict (also written to result_file)."""
    lock_path = Path(task["lock_file"])
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "a+") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # waits for a run of the same task still going elsewhere
        for key in ("run_file", "specimen_file", "result_file"):  # temporaries a killed writer left (we hold the lock)
            if key in task:
                remove_stale_temporaries(task[key])
        done = read_result(task["result_file"])
        if done is not None:
            return done
        t0 = time.perf_counter()
        try:
            from ..kernels.jit import set_threads

            set_threads(int(task.get("threads", 1)))
            from .simulate import make_specimen_task, simulate

            work = make_specimen_task if task.get("kind") == "genesis" else simulate
            result = {"status": "ok", "properties": work(task)}
        except Exception as exc:  # a failing simulation must not stop the study
            result = {"status": "failed", "error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc()}
        base = Path(task["result_file"]).parent.parent
        result.update(id=task["id"], kind=task.get("kind", "labtest"), seconds=round(time.perf_counter() - t0, 3))
        if result["kind"] == "labtest":
            result.update(test=task["test"], material=task["material"], point=task.get("point"),
                          run_file=os.path.relpath(task["run_file"], base))  # fmt: skip
        else:
            result.update(specimen_file=os.path.relpath(task["specimen_file"], base))
        atomic_write_text(task["result_file"], json.dumps(result, indent=1))
        return result
