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

*The machine's own speed* (``speed``, ``slowed``; since 2026-12-15). A virtual machine can run slower
with none of that showing: on this one, with no other process, no stolen time and cpu/wall 2.0, the
engine ran 2.0e7 ball-steps/s instead of 3.5e7 in one benchmark invocation and a compression test took
120 s instead of 93 (the host's other tenants share caches, memory and clock). So each interval also
times a fixed probe (:func:`speed_probe`: a triad streamed through 12 MB of tables on
:data:`PROBE_THREADS` threads at once, 1.35 ms here, the best of 10) when it starts and when it ends,
outside the interval, and compares the slower of the two with what this machine usually gives at its best
(the 10th percentile of the fastest probes of its last 50 intervals, kept in
``$XDG_CACHE_HOME/rockdem/speed_probe.json`` per processor model and count and per probe): ``speed`` is
that ratio (1.0: as fast as it usually is at best), and a speed below 1 / :data:`SLOWED` flags the figure
``slowed``, and ``busy`` with it. A slowdown that starts and ends within a long interval is missed by the
two ends, so a long interval (a lab test) also probes during it, between its steps (:class:`SpeedDuring`,
since 2026-12-23), and its ``speed`` is then the mean over all its probes (:func:`speed_over`). The first
probe on a new machine is its own reference.

*Why this probe* (since 2026-12-24; docs/performance.md, "Session 15"). Until then the probe was a serial
chain of multiply-adds reading an 8 MB table at random, on one thread. Timed beside the engine (blocks of
the thesis specimen on 2 threads, each from one saved state) for 6 minutes in which the engine ran at
0.45-1.0 of its usual best, the chain's speed followed the engine's with a correlation of 0.75 and this
triad's with 0.98 (1,358 rounds); of the rounds in which the engine ran below 0.8 of it (53%), the triad
left 4.5% unflagged and the chain 32%, and neither flagged a round in which the engine ran above 0.95. A
loop of arithmetic on both threads did worse than the chain (an earlier run: it read 0.84-1.0 while the
engine ran at 0.53-1.0). The triad runs here at about 37 GB/s on the two threads (19 on one) with tables
of 0.8 to 12 MB, in the L2s or the L3, and at 26 GB/s from memory (50 MB): it is held by the cores' work
on loads and stores, which the engine is mostly made of, not by the caches. It reads a slowdown somewhat
deeper than the engine feels it (0.4 where the engine runs at 0.5), on the side of flagging.
"""

import json
import os
import statistics
import time


OTHER_CORES = 0.25  # [cores]: more than this used by other processes while a figure was taken flags it busy
SLOWED = 1.15  # a probe this many times slower than the machine's fastest flags the figure slowed (and busy)
_PROBE_N = 1 << 19  # entries of each of the probe's 3 tables (12 MB of float64: beyond the L2s, within the L3)
# the probe's threads: the engine's two cores at once (fewer where Numba has fewer, NUMBA_NUM_THREADS; such a
# process probes other work, under its own key and history)
PROBE_THREADS = 2
_PROBE_SWEEPS = 4  # triads over the tables per probe run
PROBE_REPEATS = 10  # a probe is the fastest of this many runs
HISTORY = 50  # intervals whose fastest probe the reference is drawn from
_probe = {}  # the jitted kernel and its tables, made at the first probe; "history": this process's probes [s]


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


def _probe_kernel():
    from numba import njit, prange

    @njit(cache=False, nogil=True, parallel=True)
    def triad(x, y, z, nt, sweeps):
        n = x.shape[0]
        for t in prange(nt):  # thread t streams its own contiguous share of the three tables
            lo = n * t // nt
            hi = n * (t + 1) // nt
            for _ in range(sweeps):
                for i in range(lo, hi):
                    x[i] = y[i] + 0.5 * z[i]
        return x[0]

    return triad


def _probe_threads():
    import numba

    return min(PROBE_THREADS, numba.config.NUMBA_NUM_THREADS)


def speed_probe(repeats=PROBE_REPEATS):
    """Seconds of a fixed workload, the fastest of ``repeats`` (1.35 ms each on this machine at full speed): a triad
    x = y + z / 2 over 3 tables of :data:`_PROBE_N` float64 (12 MB, within the L3), :data:`_PROBE_SWEEPS` times, on
    :data:`PROBE_THREADS` threads whatever the caller's Numba thread count (set back after). A parallel kernel:
    call it from one Python thread at a time."""
    import numba
    import numpy as np

    if "triad" not in _probe:
        rng = np.random.default_rng(0)
        _probe["tables"] = (np.zeros(_PROBE_N), rng.random(_PROBE_N), rng.random(_PROBE_N))
        _probe["triad"] = _probe_kernel()
    nt = _probe_threads()
    caller = numba.get_num_threads()
    numba.set_num_threads(nt)
    try:
        _probe["triad"](*_probe["tables"], nt, 1)  # compiled at the first probe; the tables into the caches
        best = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            _probe["triad"](*_probe["tables"], nt, _PROBE_SWEEPS)
            best = min(best, time.perf_counter() - t0)
    finally:
        numba.set_num_threads(caller)
    return best


def _machine_key():
    """This machine (processor model and count) and the probe's own make, so another probe starts afresh."""
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            model = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), model)
    except OSError:
        pass
    return (f"{model} x{os.cpu_count()}; probe triad 3 x {_PROBE_N} x{_PROBE_SWEEPS} on {_probe_threads()} threads, "
            f"best of {PROBE_REPEATS} v2")


def _reference(probe):
    """This machine's reference probe [s]: the 10th percentile of its last :data:`HISTORY` intervals' fastest
    probes, ``probe`` included (kept in the cache file, written atomically; where it cannot be read or
    written, this process's own). A percentile, not the minimum: one lucky probe does not make every
    later figure look slowed."""
    from pathlib import Path

    mine = _probe.setdefault("history", [])
    mine.append(probe)
    del mine[:-HISTORY]
    hist = mine
    path = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "rockdem" / "speed_probe.json"
    key = _machine_key()
    try:
        known = json.loads(path.read_text()) if path.exists() else {}
        hist = ([float(x) for x in known.get(key, [])] + [probe])[-HISTORY:]
        known[key] = hist
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(known, indent=1))
        os.replace(tmp, path)
    except (OSError, ValueError, TypeError, AttributeError):
        hist = mine
    return sorted(hist)[len(hist) // 10]


def is_slowed(speed):
    """Whether a ``speed`` (reference over probe) is below 1 / :data:`SLOWED`: the figure is flagged slowed."""
    return bool(speed < 1.0 / SLOWED)


def machine_speed(*probes):
    """(speed, slowed) from the :func:`speed_probe` seconds at an interval's ends: this machine's reference
    probe over the slowest of them, and whether that is below 1 / :data:`SLOWED`."""
    speed = _reference(min(probes)) / max(probes)
    return round(speed, 2), is_slowed(speed)


def speed_over(ends, during=()):
    """The machine's speed over an interval from the :func:`speed_probe` seconds at its two ``ends`` and, for a
    long interval, ``during`` it (:class:`SpeedDuring`): {"speed", "slowed"} and, with probes during it,
    "speed_min" and "probes".

    Without probes during it, ``speed`` is :func:`machine_speed` (the slower end: a short interval is as slow
    as its slowest moment seen). With them, they and the two ends are evenly spread over the interval, so
    ``speed`` is their mean of (reference / probe): the share of its full speed the machine gave over the whole
    interval; ``speed_min`` the slowest moment; ``slowed`` reads the mean. One reference for all of them, and
    one history entry (the interval's fastest probe).
    """
    if not during:
        speed, slowed = machine_speed(*ends)
        return {"speed": speed, "slowed": slowed}
    probes = [*ends, *during]
    ref = _reference(min(probes))
    mean = sum(ref / p for p in probes) / len(probes)
    return {"speed": round(mean, 2), "slowed": is_slowed(mean), "speed_min": round(ref / max(probes), 2),
            "probes": len(probes)}  # fmt: skip


class SpeedDuring:
    """Speed probes during a long interval, taken where the work calls it between its own steps.

    A lab test calls it at every sample (``progress=SpeedDuring()``); it times :func:`speed_probe` when at
    least ``every`` seconds have passed since its last probe (or since it was made), and keeps the probes
    (``probes`` [s]) and the wall and CPU time they took (``seconds``, ``cpu``), which :func:`machine_load` takes
    off the interval's (as does the caller off its own timing). The work's own threads are idle while it probes
    (the step loop has returned), so the probe does not compete with them; it costs about 15 ms every ``every``
    seconds (0.15% at 10 s), and its 12 MB of tables pass through the caches. An interval shorter than
    ``every`` gets no probe during it. ``then``: a callable every call's arguments are handed on to (a progress
    report).
    """

    def __init__(self, every=10.0, then=None):
        self.every, self.then = every, then
        self.probes, self.seconds, self.cpu = [], 0.0, 0.0
        self._next = time.perf_counter() + every

    def __call__(self, *args):
        if self.then is not None:
            self.then(*args)
        t0 = time.perf_counter()
        if t0 < self._next:
            return
        c0 = time.process_time()
        self.probes.append(speed_probe())
        t1 = time.perf_counter()
        self.seconds += t1 - t0
        self.cpu += time.process_time() - c0
        self._next = t1 + self.every


def machine_load(start=None, threads=1, children=False, during=None, off=()):
    """A snapshot (``start`` None) to pass back later, or the load over the interval since ``start``.

    The interval's result: {"load_1min", "cpu_per_wall", "other_cores", "steal_fraction", "speed", "slowed",
    "busy"} (the module docstring), and "speed_min", "probes" where ``during`` probed it (:func:`speed_over`).
    Take the snapshot before the timed interval starts and the result after it ends: each times the speed probe
    first (a few tens of ms, outside the interval).
    ``threads``: the threads the work may use (kept for the callers; the busy rule reads the machine, not
    the process). ``children``: count the CPU time of the child processes that finished in the interval
    (a benchmark that runs the CLI as a subprocess) as this process's; give it to both calls. ``during``: the
    :class:`SpeedDuring` that probed a long interval (its probes join the speed, :func:`speed_over`; their wall and
    CPU time are taken off the interval's). ``off``: other parts of the interval that are not the work, each with
    its ``seconds`` and ``cpu`` (a benchmark's own timings inside it, benchmarks/labtests.py KeepStates), taken
    off as the probes' are. /proc/stat counts in ticks (10 ms) per CPU, so ``other_cores`` is
    good to about (CPUs x 10 ms) / wall: 0.02 cores over a second, 2 cores over 10 ms; the busy rule adds that
    to :data:`OTHER_CORES`.
    """
    probe = speed_probe() if start is None else None
    steal, busy, total = _proc_stat()
    snap = {"wall": time.perf_counter(), "cpu": _cpu(children), "steal": steal, "busy": busy, "total": total,
            "probe": probe}  # fmt: skip
    if start is None:
        return snap
    parts = ([during] if during is not None else []) + list(off)
    probe_wall = sum(p.seconds for p in parts)  # [s]
    probe_cpu = sum(p.cpu for p in parts)  # [s]
    wall = snap["wall"] - start["wall"] - probe_wall
    cpu = snap["cpu"] - start["cpu"] - probe_cpu
    dtotal = snap["total"] - start["total"]
    stolen = (snap["steal"] - start["steal"]) / dtotal if dtotal > 0 else 0.0
    per_wall = cpu / wall if wall > 0 else 0.0
    tick = 1.0 / os.sysconf("SC_CLK_TCK")  # [s]
    machine_cpu = (snap["busy"] - start["busy"]) * tick  # [s] every process's CPU time
    others = max(0.0, machine_cpu - cpu - probe_cpu) / wall if wall > 0 and dtotal > 0 else 0.0
    # each CPU's count may be off by a tick at either end: over a short interval that is a large share of a core
    slack = (os.cpu_count() or 1) * tick / wall if wall > 0 else float("inf")
    speed = speed_over((start["probe"], speed_probe()), during.probes if during is not None else ())
    return {"load_1min": round(os.getloadavg()[0], 2), "cpu_per_wall": round(per_wall, 2),
            "other_cores": round(others, 2), "steal_fraction": round(stolen, 3), **speed,
            "busy": bool(others > OTHER_CORES + slack or stolen > 0.05 or speed["slowed"])}  # fmt: skip


def round_order(r, m):
    """The order of ``m`` sides or sizes in round ``r``: as given in even rounds, reversed in odd ones, so that a
    drift of the machine's speed over the rounds favours none of them."""
    return list(range(m)) if r % 2 == 0 else list(range(m))[::-1]


def ratio_spread(ratios, digits):
    """(median, [min, max]) of per-round ratios, rounded to ``digits``."""
    ratios = [float(x) for x in ratios]
    return round(statistics.median(ratios), digits), [round(min(ratios), digits), round(max(ratios), digits)]
