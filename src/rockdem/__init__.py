"""rockdem: 2D bonded-particle (flat-joint) DEM simulator of rock laboratory tests.

The common path, from one import::

    import rockdem as rd
    spec = rd.make_specimen("small", seed=1)            # a genesis preset (docs/genesis.md)
    job = rd.compression_test(spec, fj_coh="10MPa")     # or rd.tension_test; units in the text
    props = job.properties()                            # {"ucs_pa": ..., "young_pa": ..., ...} (SI)
    job.to_dataframe()                                  # the same as a one-row pandas DataFrame
    fig = rd.plot.stress_strain(job)                    # a matplotlib Figure (inline in a notebook)

Everything but the engine is imported on first use (``rd.make_specimen``, ``rd.plot``, ...),
so ``import rockdem`` stays light.
"""

import importlib
import os

# OpenMP (GNU) threads spin at each barrier before sleeping. The default spin is so long
# that 2 threads run 10x slower than 1 when another process shares the cores; a short
# spin keeps the idle-machine speed (measured: 2.2e7 vs 1.2e7 ball-steps/s with the
# default and 0.9e7 with OMP_WAIT_POLICY=PASSIVE on 2 idle cores). Beside another process
# even the short spin leaves 2 threads slower than 1, so System.run also caps its threads
# while they do not get their cores (rockdem.threadcap). Either variable can be set by the user.
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "30000")

from ._version import __version__
from .engine import SimulationBlowup, System
from .model.params import FLAT_JOINT, Material

# name: (module, attribute or None for the module itself), imported on first use
_LAZY = {
    "make_specimen": ("rockdem.genesis", "make_specimen"),
    "load_specimen": ("rockdem.io.specimen_file", "load_specimen"),
    "save_specimen": ("rockdem.io.specimen_file", "save_specimen"),
    "compression_test": ("rockdem.labtests", "compression_test"),
    "tension_test": ("rockdem.labtests", "tension_test"),
    "load_job": ("rockdem.labtests", "load_job"),
    "read_run": ("rockdem.io.runfile", "read_run"),
    "write_run_report": ("rockdem.plot.report", "write_run_report"),
    "export_vtk": ("rockdem.io.vtk", "export_run"),
    "plot": ("rockdem.plot", None),
}


def __getattr__(name):
    if name in _LAZY:
        module, attr = _LAZY[name]
        mod = importlib.import_module(module)
        value = mod if attr is None else getattr(mod, attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rockdem' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["FLAT_JOINT", "Material", "SimulationBlowup", "System", "__version__", *_LAZY]
