"""Honest timings: how busy the machine was while a benchmark ran.

A figure taken while other processes (or, on a virtual machine, other tenants of the host)
took the cores is slow for reasons that are not the program's. :func:`machine_load` records,
over a timed interval, the 1-minute load average, the CPU time the process got against the
wall time (``cpu_per_wall``: about the thread count when the threads had the cores to
themselves) and the share of the machine's time the hypervisor gave to others
(``steal_fraction``, from /proc/stat), and flags the figure ``busy`` when the process got
less than 85% of ``threads`` cores or more than 5% of the time was stolen.
"""

import os
import time


def _proc_stat():
    """(steal ticks, all ticks) of the machine, or (0, 0) where /proc/stat is not there."""
    try:
        with open("/proc/stat") as f:
            parts = f.readline().split()[1:]
    except OSError:
        return 0, 0
    ticks = [int(p) for p in parts]
    return (ticks[7] if len(ticks) > 7 else 0), sum(ticks)


def children_cpu():
    """CPU seconds of this process's finished (reaped) child processes, user and system."""
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _cpu(children):
    """CPU seconds of this process, plus those of its finished child processes if ``children``."""
    return time.process_time() + (children_cpu() if children else 0.0)


def machine_load(start=None, threads=1, children=False):
    """A snapshot (``start`` None) to pass back later, or the load over the interval since ``start``.

    The interval's result: {"load_1min", "cpu_per_wall", "steal_fraction", "busy"}. ``children``: count
    the CPU time of the child processes that finished in the interval (a benchmark that runs the CLI as
    a subprocess); give it to both calls.
    """
    steal, total = _proc_stat()
    snap = {"wall": time.perf_counter(), "cpu": _cpu(children), "steal": steal, "total": total}
    if start is None:
        return snap
    wall = snap["wall"] - start["wall"]
    cpu = snap["cpu"] - start["cpu"]
    dtotal = snap["total"] - start["total"]
    stolen = (snap["steal"] - start["steal"]) / dtotal if dtotal > 0 else 0.0
    per_wall = cpu / wall if wall > 0 else 0.0
    return {"load_1min": round(os.getloadavg()[0], 2), "cpu_per_wall": round(per_wall, 2),
            "steal_fraction": round(stolen, 3), "busy": bool(per_wall < 0.85 * threads or stolen > 0.05)}  # fmt: skip
