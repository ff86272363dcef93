"""rockdem: 2D bonded-particle (flat-joint) DEM simulator of rock laboratory tests."""

import os

# OpenMP threads that spin at barriers collapse when another process shares the cores
# (measured: 2 threads 10x slower than 1 on a loaded 2-core machine); sleeping waits
# cost little when the machine is idle. Set before Numba starts its thread pool.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from ._version import __version__
from .engine import SimulationBlowup, System
from .model.params import FLAT_JOINT_PARAMS

__all__ = ["System", "SimulationBlowup", "FLAT_JOINT_PARAMS", "__version__"]
