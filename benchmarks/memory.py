"""Where the memory goes: the peak resident memory of each stage of making, loading and running a specimen.

    python benchmarks/memory.py make N spec.h5      # genesis of about N balls (as scaling.py), saved
    python benchmarks/memory.py run spec.h5         # load it, build the System, 2 platens, run
    [--steps 300] [--json] [--tracemalloc] [--keep-specimen] [--warm-io]

Each stage is timed and metered: ``start`` and ``end`` (the resident memory when it starts and
ends), ``peak`` (the highest resident memory while it ran: Linux's VmHWM, reset at each stage
through /proc/self/clear_refs) and, with ``--tracemalloc``, ``numpy_peak`` (the largest
NumPy allocation total above the stage's start, as tracemalloc sees it: NumPy reports its
arrays to tracemalloc, Numba's own allocations are not seen). All are bytes per ball above
the **baseline**: the process after its imports and the JIT warm-up, before the specimen is
made or read. Stages nest (a stage's peak includes its inner stages'); the wrapped functions
are those named in the rows. The last line gives the process's peak (ru_maxrss) in total and
above the baseline. ``--warm-io``: the baseline is taken after the warm-up specimen has also
been saved, loaded, moved into its System and run (``run``; ``make``: saved and loaded) and
what it freed has been given back (glibc's ``malloc_trim``, so the specimen cannot reuse it),
so that what a process pays once whatever the size (the HDF5 library's code pages, first-call
caches) is in the baseline and not counted per ball: at 1e3 balls those one-time costs are
most of the increment. Linux (glibc) only.
"""

import argparse
import contextlib
import ctypes
import functools
import gc
import json
import math
import resource
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))


def _status(key):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    return 0


def rss():
    """Resident memory now [bytes]."""
    return _status("VmRSS")


def hwm():
    """Peak resident memory since the last :func:`reset_hwm` [bytes]."""
    return _status("VmHWM")


def reset_hwm():
    """Start a new peak: VmHWM (and ru_maxrss) fall to the resident memory now."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")


class Meter:
    """Nested stages, each with its start, end and peak resident memory (and NumPy's, with tracemalloc)."""

    def __init__(self, use_tracemalloc=False):
        self.rows, self.open, self.n = [], [], 1
        self.tm = use_tracemalloc
        self.process_peak = 0
        if self.tm:
            tracemalloc.start()
        self.base = rss()
        self.base_total = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        reset_hwm()

    def _fold(self):
        h = hwm()
        self.process_peak = max(self.process_peak, h)
        tm = tracemalloc.get_traced_memory()[1] if self.tm else 0
        for s in self.open:
            s["peak"] = max(s["peak"], h)
            s["tm_peak"] = max(s["tm_peak"], tm)

    @contextlib.contextmanager
    def stage(self, name):
        self._fold()
        reset_hwm()
        if self.tm:
            tracemalloc.reset_peak()
        row = {"stage": name, "depth": len(self.open), "start": rss(), "peak": 0, "tm_peak": 0,
               "tm_start": tracemalloc.get_traced_memory()[0] if self.tm else 0, "t0": time.perf_counter()}  # fmt: skip
        self.rows.append(row)
        self.open.append(row)
        try:
            yield row
        finally:
            self._fold()
            self.open.pop()
            row["end"] = rss()
            row["seconds"] = round(time.perf_counter() - row.pop("t0"), 3)
            reset_hwm()
            if self.tm:
                tracemalloc.reset_peak()

    def wrap(self, owner, attr, name=None):
        """Meter every call of ``owner.attr`` (a module function or a class method) as a stage."""
        fn = getattr(owner, attr, None)
        if fn is None:  # (not in this version of the code)
            return
        label = name or attr

        @functools.wraps(fn)
        def metered(*args, **kw):
            with self.stage(label):
                return fn(*args, **kw)

        setattr(owner, attr, metered)

    def report(self, n):
        """Rows in bytes per ball above the baseline; calls of one stage at one depth are merged (peak: max)."""
        self._fold()
        merged = {}
        for r in self.rows:
            key = (r["depth"], r["stage"])
            m = merged.setdefault(key, {"stage": r["stage"], "depth": r["depth"], "calls": 0, "seconds": 0.0,
                                        "start": r["start"], "peak": 0, "numpy_peak": 0})  # fmt: skip
            m["calls"] += 1
            m["seconds"] = round(m["seconds"] + r["seconds"], 3)
            m["peak"] = max(m["peak"], r["peak"])
            m["end"] = r["end"]
            m["numpy_peak"] = max(m["numpy_peak"], r["tm_peak"] - r["tm_start"])
        rows = []
        for m in merged.values():
            for k in ("start", "peak", "end"):
                m[k] = round((m[k] - self.base) / n)
            m["numpy_peak"] = round(m["numpy_peak"] / n) if self.tm else None
            rows.append(m)
        total = max(self.process_peak, self.base_total)
        return rows, {"balls": n, "baseline_bytes": self.base, "peak_total_bytes_per_ball": round(total / n),
                      "peak_above_baseline_bytes_per_ball": round((self.process_peak - self.base) / n)}  # fmt: skip


def _genesis_stages(meter):
    from rockdem import engine
    from rockdem.genesis import cloud, pack
    from rockdem.io import specimen_file
    from rockdem.specimen import Specimen

    meter.wrap(cloud, "make_cloud")
    meter.wrap(pack, "relax_packing")
    meter.wrap(pack, "circle_pressure")
    meter.wrap(pack, "engine_check")
    meter.wrap(pack, "_bonded_system")
    meter.wrap(pack, "lattice_pairs")
    meter.wrap(pack, "joint_params")
    meter.wrap(pack, "_relax")
    meter.wrap(pack, "specimen_stats")
    meter.wrap(Specimen, "from_system", "Specimen.from_system")
    meter.wrap(Specimen, "content_hash", "Specimen.content_hash")
    meter.wrap(specimen_file, "save_specimen")
    _engine_stages(meter, engine)


def _engine_stages(meter, engine):
    meter.wrap(engine.System, "__init__", "System.__init__")
    meter.wrap(engine.System, "add_flat_joints", "System.add_flat_joints")
    meter.wrap(engine.System, "rebuild", "System.rebuild")
    meter.wrap(engine.System, "_run", "System._run (steps)")


def make(n, path, meter):
    """Genesis of about ``n`` balls (scaling.py's specimen) into ``path``, metered."""
    from rockdem.genesis import make_specimen
    from rockdem.io.specimen_file import save_specimen
    from scaling import CLOUD_AREA_PER_BALL

    w = math.sqrt(n * CLOUD_AREA_PER_BALL / 2.0)
    with meter.stage("make_specimen"):
        spec = make_specimen("small", seed=1, overrides={"width": w, "height": 2.0 * w,
                                                         "max_steps": 4000000, "relax_steps": 200000})  # fmt: skip
    with meter.stage("save_specimen (outer)"):
        save_specimen(spec, path)
    return spec.n_balls


def run(path, steps, meter, keep_specimen=False):
    """Load ``path``, build the System, add two platens and run ``steps`` steps twice, metered."""
    from scaling import run_specimen

    from rockdem.io import specimen_file
    from rockdem.specimen import Specimen

    meter.wrap(Specimen, "content_hash", "Specimen.content_hash")
    meter.wrap(Specimen, "with_params", "Specimen.with_params")
    meter.wrap(Specimen, "to_system", "Specimen.to_system")
    meter.wrap(Specimen, "into_system", "Specimen.into_system")
    meter.wrap(specimen_file, "load_specimen")
    from rockdem import engine

    _engine_stages(meter, engine)
    with meter.stage("run_specimen (scaling.py)"):
        sim = run_specimen(path, steps, 1, stage=meter.stage, keep_specimen=keep_specimen)[0]
    return sim.n


def _warm_io(spec, run_it, steps):
    """The warm-up specimen saved and loaded again (and, with ``run_it``, run as ``run`` runs a specimen)."""
    from scaling import run_specimen

    from rockdem.io.specimen_file import load_specimen, save_specimen

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "warm.h5"
        save_specimen(spec, path)
        if run_it:
            run_specimen(path, steps, 1)
        else:
            load_specimen(path)
    gc.collect()
    ctypes.CDLL(None).malloc_trim(0)  # what the warm-up freed leaves the heap: the specimen cannot reuse it


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/memory.py", description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("make", "run"))
    ap.add_argument("args", nargs="+")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--tracemalloc", action="store_true")
    ap.add_argument("--warm-io", action="store_true", help="the baseline after a round trip of the warm-up "
                    "specimen (save, load and, for run, System and steps): one-time costs are not counted per ball")
    ap.add_argument("--keep-specimen", action="store_true", help="run: Specimen.to_system, the specimen kept "
                    "(as a lab test keeps it), instead of Specimen.into_system")
    a = ap.parse_args(argv)

    from rockdem.genesis import make_specimen
    from rockdem.kernels.jit import set_threads
    from rockdem.studies.warmup import warm_jit_cache
    from timing import speed_probe

    set_threads(a.threads)
    warm_jit_cache()
    warm = make_specimen("small", seed=1, overrides={"width": 0.02, "height": 0.04})  # JIT warm-up of genesis
    if a.warm_io:
        _warm_io(warm, a.what == "run", a.steps)
    del warm
    speed_probe(1)  # the timed blocks' speed probe (timing.py): its 12 MB of tables are in the baseline
    meter = Meter(a.tracemalloc)
    if a.what == "make":
        _genesis_stages(meter)
        n = make(int(float(a.args[0])), a.args[1], meter)
    else:
        n = run(a.args[0], a.steps, meter, a.keep_specimen)
    rows, total = meter.report(n)
    for r in rows:
        if a.json:
            print(json.dumps({"benchmark": "memory", "what": a.what, **r}))
        else:
            tm = f"  numpy {r['numpy_peak']:6d}" if r["numpy_peak"] is not None else ""
            print(f"{'  ' * r['depth']}{r['stage']:<{40 - 2 * r['depth']}} x{r['calls']:<4d} {r['seconds']:8.2f} s  "
                  f"start {r['start']:6d}  peak {r['peak']:6d}  end {r['end']:6d} B/ball{tm}")  # fmt: skip
    print(json.dumps({"benchmark": "memory", "what": a.what, **total}) if a.json else
          f"{a.what}: {n} balls; baseline {total['baseline_bytes'] / 1e6:.0f} MB; process peak "
          f"{total['peak_total_bytes_per_ball']} B/ball in total, {total['peak_above_baseline_bytes_per_ball']} "
          f"B/ball above the baseline")  # fmt: skip


if __name__ == "__main__":
    main()
