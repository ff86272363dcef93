"""Honest timings: how busy the machine was while a benchmark ran.

A figure taken while other processes (or, on a virtual machine, other tenants of the host)
took the cores is slow for reasons that are not the program's. :func:`machine_load` records,
over a timed interval, the 1-minute load average, the CPU time the process got against the
wall time (``cpu_per_wall``: about the thread count when the threads had the cores to
themselves), the cores the rest of the machine used meanwhile (``other_cores``: the machine's
busy time in /proc/stat less this process's CPU time, over the wall time) and the share of the
machine's time the hypervisor gave to others (``steal_fraction``), and flags the figure ``busy``
when other processes used more than :data:`OTHER_CORES` cores or more than 5% of the time was
stolen.

*Why not the process's own CPU time* (the rule before 2026-12-15: busy below 85% of ``threads``
cores): a benchmark whose work is partly serial (genesis: the packing's neighbour rebuilds) gets
fewer cores than its threads on an idle machine, and was flagged busy when it was not.
"""

import os
import time


OTHER_CORES = 0.25  # [cores]: more than this used by other processes while a figure was taken flags it busy


def _proc_stat():
    """(steal, busy, all) ticks of the machine, or (0, 0, 0) where /proc/stat is not there.

    The first line's fields: user nice system idle iowait irq softirq steal (guest time is already in
    user); busy = all - idle - iowait - steal.
    """
    try:
        with open("/proc/stat") as f:
            parts = f.readline().split()[1:9]
    except OSError:
        return 0, 0, 0
    ticks = [int(p) for p in parts] + [0] * (8 - len(parts))
    total = sum(ticks)
    return ticks[7], total - ticks[3] - ticks[4] - ticks[7], total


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

    The interval's result: {"load_1min", "cpu_per_wall", "other_cores", "steal_fraction", "busy"}.
    ``threads``: the threads the work may use (kept for the callers; the busy rule reads the machine, not
    the process). ``children``: count the CPU time of the child processes that finished in the interval
    (a benchmark that runs the CLI as a subprocess) as this process's; give it to both calls. /proc/stat
    counts in ticks (10 ms) per CPU, so ``other_cores`` is good to about (CPUs x 10 ms) / wall: 0.02 cores
    over a second, 2 cores over 10 ms; the busy rule adds that to :data:`OTHER_CORES`.
    """
    steal, busy, total = _proc_stat()
    snap = {"wall": time.perf_counter(), "cpu": _cpu(children), "steal": steal, "busy": busy, "total": total}
    if start is None:
        return snap
    wall = snap["wall"] - start["wall"]
    cpu = snap["cpu"] - start["cpu"]
    dtotal = snap["total"] - start["total"]
    stolen = (snap["steal"] - start["steal"]) / dtotal if dtotal > 0 else 0.0
    per_wall = cpu / wall if wall > 0 else 0.0
    tick = 1.0 / os.sysconf("SC_CLK_TCK")  # [s]
    machine_cpu = (snap["busy"] - start["busy"]) * tick  # [s] every process's CPU time
    others = max(0.0, machine_cpu - cpu) / wall if wall > 0 and dtotal > 0 else 0.0
    # each CPU's count may be off by a tick at either end: over a short interval that is a large share of a core
    slack = (os.cpu_count() or 1) * tick / wall if wall > 0 else float("inf")
    return {"load_1min": round(os.getloadavg()[0], 2), "cpu_per_wall": round(per_wall, 2),
            "other_cores": round(others, 2), "steal_fraction": round(stolen, 3),
            "busy": bool(others > OTHER_CORES + slack or stolen > 0.05)}  # fmt: skip
