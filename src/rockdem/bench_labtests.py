"""End-to-end lab-test benchmark (issue 4): compression to 90% post-peak and direct tension.

    from rockdem.bench_labtests import labtest_benchmark, standin_specimen
    labtest_benchmark(standin_specimen())   # or any Specimen, e.g. load_specimen("thesis.h5")

Material: fj_emod 20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa (fj_fa 30 deg,
fj_fric 0.5, fj_nr 4 from the specimen or the defaults). Returns steps and
seconds per test (the JIT cache is warmed first and not timed).

``standin_specimen`` is the engine benchmark's jittered-lattice packing
(rockdem.bench.bonded_specimen, ~11,500 disks in 50 x 100 mm) with its top and
bottom rows moved onto two lines, as a vessel leaves them (ragged ends would
add a long seating phase), until genesis specimens are used instead.
"""

import json
import time

import numba
import numpy as np

from .engine import System
from .genesis.lattice import jittered_lattice, lattice_pairs
from .specimen import Specimen

MATERIAL = {"fj_emod": 20e9, "fj_kratio": 2.0, "fj_ten": 4e6, "fj_coh": 10e6}
FULL_MATERIAL = {**MATERIAL, "fj_fa": 30.0, "fj_fric": 0.5, "fj_nr": 4}


def flat_lattice_specimen(width=0.05, height=0.10, rmin=0.3e-3, rmax=0.4e-3, seed=0, gap=0.2e-3,
                          material=FULL_MATERIAL, density=2400.0):  # fmt: skip
    """A jittered triangular lattice of disks with flat top and bottom, bonded on every gap <= ``gap``.

    The width is the lattice period (nx x spacing), the height the outline's.
    """
    pos, r = jittered_lattice(width, height, rmin, rmax, seed=seed)
    rmean2 = (rmin**2 + rmin * rmax + rmax**2) / 3.0  # the spacing jittered_lattice uses
    spacing = np.sqrt(width * height / (0.9 * width * height / (np.pi * rmean2) * np.sqrt(3.0) / 2.0))
    pitch = spacing * np.sqrt(3.0) / 2.0
    top = pos[:, 1] >= pos[:, 1].max() - 0.5 * pitch
    bot = pos[:, 1] <= pos[:, 1].min() + 0.5 * pitch
    ytop = float(np.min(pos[top, 1] + r[top]))
    ybot = float(np.max(pos[bot, 1] - r[bot]))
    pos[top, 1] = ytop - r[top]
    pos[bot, 1] = ybot + r[bot]
    sim = System(pos, r, density, lin_emod=material["fj_emod"], lin_kratio=material["fj_kratio"],
                 lin_fric=material.get("fj_fric", 0.5))  # fmt: skip
    sim.add_flat_joints(lattice_pairs(pos, r, gap), **material)
    nx = round((width - 0.5 * spacing) / spacing)
    return Specimen.from_system(sim, width=float(nx * spacing), height=float(ytop - ybot),
                                meta={"seed": seed, "kind": "flat-lattice stand-in"})  # fmt: skip


def standin_specimen(seed=0):
    """The full-size stand-in: 50 x 100 mm, radii 0.3-0.4 mm (as rockdem.bench.bonded_specimen)."""
    return flat_lattice_specimen(seed=seed)


def labtest_benchmark(specimen, speed=5e-3, threads=None, stop_fraction=0.9, tests=("ucs", "tension"),
                      progress=None):  # fmt: skip
    """Run the benchmark tests on ``specimen``; returns a dict with steps, seconds and results per test."""
    from .labtests.job import run_labtest

    if threads is not None:
        numba.set_num_threads(int(threads))
    warm = flat_lattice_specimen(0.004, 0.008)
    for test in tests:  # compile or load the JIT cache outside the timing
        run_labtest(test, warm, {"max_steps": 200}, MATERIAL)
    out = {"balls": specimen.n_balls, "bonds": specimen.n_bonds, "threads": numba.get_num_threads(), "speed": speed}
    for test in tests:
        t0 = time.perf_counter()
        job = run_labtest(test, specimen, {"speed": speed, "stop_fraction": stop_fraction}, MATERIAL,
                          progress=progress)  # fmt: skip
        sec = time.perf_counter() - t0
        s = job.summary()
        out[test] = {**s, "wall_seconds": round(sec, 2), "steps_per_s": round(s["steps"] / sec, 1),
                     "stop_reason": job.main.state["stop_reason"]}  # fmt: skip
    return out


def main():
    import sys

    threads = int(sys.argv[1]) if len(sys.argv) > 1 else None
    print(json.dumps(labtest_benchmark(standin_specimen(), threads=threads)), flush=True)


if __name__ == "__main__":
    main()
