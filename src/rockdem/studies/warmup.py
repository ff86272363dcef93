"""Warm the JIT cache before worker processes start, with a tiny system of its own.

Workers then load the compiled kernels from Numba's cache instead of all compiling them
at once. A compression and a tension test of 100 steps on a ~40-ball lattice specimen
touch every kernel a study simulation uses (engine, measurements, crack records).
"""


def warm_jit_cache():
    """Compile (or load) every kernel a lab test uses (about a second when cached)."""
    from ..genesis.lattice import flat_lattice_specimen
    from ..labtests.job import run_labtest

    spec = flat_lattice_specimen(0.004, 0.008)
    for test in ("ucs", "tension"):
        run_labtest(test, spec, {"max_steps": 100, "sample_every": 50})
