"""Where a study's tasks run: a local process pool (default) or Dask distributed.

Both yield results as tasks finish. Workers x Numba threads never exceed the
cores of a machine. The JIT cache is warmed in the driver first (:mod:`.warmup`) so
workers load compiled kernels instead of compiling them all at once.
"""

import ctypes
import multiprocessing as mp
import os
import signal
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from .tasks import read_result, run_task


def failed_result(task, error):
    """The result of a task whose worker failed (not written: a resumed study tries the task again)."""
    return {"status": "failed", "id": task["id"], "kind": task.get("kind", "labtest"), "error": error,
            **{k: task[k] for k in ("test", "material", "point") if k in task}}  # fmt: skip


def cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def plan_workers(workers=None, n_cores=None):
    """(workers, Numba threads per worker) with workers x threads <= cores."""
    n_cores = n_cores or cores()
    workers = n_cores if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"--workers: {workers} must be >= 1")
    return workers, max(1, n_cores // workers)


def _die_with_parent():
    """Worker initialiser: be killed when the driver dies (Linux), so no orphan keeps running."""
    try:
        ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass


class LocalExecutor:
    """A pool of worker processes (spawned, not forked: Numba's threads don't survive fork)."""

    name = "local"

    def __init__(self, workers=None, max_worker_deaths=2):
        self.workers, self.threads = plan_workers(workers)
        self.max_worker_deaths = max_worker_deaths

    def run(self, tasks):
        """Yield result dicts as tasks finish; a task whose worker dies is retried, then failed."""
        pending = {t["id"]: t for t in tasks}
        deaths = {}
        while pending:
            ctx = mp.get_context("spawn")
            with ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_die_with_parent) as pool:
                futures = {pool.submit(run_task, {**t, "threads": self.threads}): tid for tid, t in pending.items()}
                broken = False
                while futures and not broken:
                    done, _ = wait(futures, return_when=FIRST_COMPLETED)
                    for fut in done:
                        tid = futures.pop(fut)
                        try:
                            result = fut.result()
                        except BrokenProcessPool:
                            broken = True
                            continue
                        pending.pop(tid, None)
                        yield result
                if broken:
                    for fut in futures:
                        fut.cancel()
            if broken:
                # Tasks finished by other workers wrote their results; the rest start again.
                for tid in list(pending):
                    res = read_result(pending[tid]["result_file"])
                    if res is not None:
                        pending.pop(tid)
                        yield res
                        continue
                    deaths[tid] = deaths.get(tid, 0) + 1
                if deaths and max(deaths.values()) > self.max_worker_deaths:
                    worst = max(deaths, key=deaths.get)
                    yield failed_result(pending[worst], "worker process died repeatedly")
                    pending.pop(worst)


class DaskExecutor:
    """Tasks on a Dask cluster: a scheduler address, or a LocalCluster of ``workers`` processes.

    The study directory must be on a file system all workers share.
    """

    name = "dask"

    def __init__(self, workers=None, scheduler=None, timeout=10):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise ValueError("--executor dask needs the dask extra: pip install 'rockdem[dask]'") from None
        self.cluster = None
        if scheduler:
            try:
                self.client = Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError) as e:
                raise ValueError(f"--scheduler {scheduler!r} does not answer: {e}") from None
            info = self.client.scheduler_info()
            self.threads = 1
            nthreads = [w.get("nthreads", 1) for w in info.get("workers", {}).values()]
            self.workers = len(nthreads)
        else:
            self.workers, self.threads = plan_workers(workers)
            self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                        dashboard_address=None)  # fmt: skip
            self.client = Client(self.cluster)

    def run(self, tasks):
        from dask.distributed import as_completed

        futures = [self.client.submit(run_task, {**t, "threads": self.threads}, key=f"rockdem-{t['id']}", pure=False)
                   for t in tasks]  # fmt: skip
        by_key = {f.key: t for f, t in zip(futures, tasks)}
        for fut in as_completed(futures):
            try:
                yield fut.result()
            except Exception as e:  # KilledWorker etc.: the simulation itself never raises
                yield failed_result(by_key[fut.key], f"{type(e).__name__}: {e}")

    def close(self):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def make_executor(kind, workers=None, scheduler=None):
    if kind == "local":
        if scheduler:
            raise ValueError("--scheduler needs --executor dask")
        return LocalExecutor(workers)
    if kind == "dask":
        return DaskExecutor(workers, scheduler)
    raise ValueError(f"--executor: unknown executor {kind!r} (use local or dask)")
