"""Genesis benchmark: the time to make the thesis-parametric specimen (target < 60 s on 2 cores).

    python benchmarks/genesis.py                      # thesis-parametric, 2 threads, 1 repeat
    python benchmarks/genesis.py --preset small --threads 1,2 --repeats 3

Prints one JSON object per thread count: preset, seed, threads, balls, bonds,
porosity, coordination, bonds_per_ball, pressure_pa, pressure_error,
packing_steps, seconds (the fastest repeat, wall clock), cpu_seconds,
compile_seconds (the first, untimed call: JIT compilation or cache load), hash.
The same seed gives the same hash on every thread count.
"""

import argparse
import json
import time

import numba

from timing import machine_load

from rockdem.genesis import make_preset_specimen
from rockdem.kernels.jit import set_threads


def genesis_benchmark(preset="thesis-parametric", seed=1, threads=(2,), repeats=1):
    """Yield one result dict per thread count (see the module docstring)."""
    t0 = time.perf_counter()
    make_preset_specimen("small", seed=seed)  # compile / load the JIT cache; never timed
    compile_s = time.perf_counter() - t0
    for nt in threads:
        set_threads(nt)
        best, cpu, spec = float("inf"), None, None
        for _ in range(max(1, int(repeats))):
            snap = machine_load()
            t, c = time.perf_counter(), time.process_time()
            spec = make_preset_specimen(preset, seed=seed)
            sec = time.perf_counter() - t
            if sec < best:
                best, cpu, load = sec, time.process_time() - c, machine_load(snap, threads=numba.get_num_threads())
        st = spec.meta["stats"]
        yield {
            "preset": preset,
            "seed": seed,
            "threads": numba.get_num_threads(),
            "balls": st["balls"],
            "bonds": st["bonds"],
            "porosity": round(st["porosity"], 5),
            "coordination": round(st["coordination"], 4),
            "bonds_per_ball": round(st["bonds_per_ball"], 4),
            "pressure_pa": round(st["pressure_pa"], 1),
            "pressure_error": st["pressure_error"],
            "packing_steps": st["packing_steps"],
            "seconds": round(best, 3),
            "cpu_seconds": round(cpu, 3),
            "compile_seconds": round(compile_s, 3),
            "hash": spec.content_hash(),
            **load,
        }


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python benchmarks/genesis.py", description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="thesis-parametric")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", default="2", help="comma-separated Numba thread counts (default 2)")
    ap.add_argument("--repeats", type=int, default=1)
    a = ap.parse_args(argv)
    for row in genesis_benchmark(a.preset, a.seed, tuple(int(t) for t in a.threads.split(",")), a.repeats):
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
