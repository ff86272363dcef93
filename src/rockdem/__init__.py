"""rockdem: 2D bonded-particle (flat-joint) DEM simulator of rock laboratory tests."""

import os

# OpenMP (GNU) threads spin at each barrier before sleeping. The default spin is so long
# that 2 threads run 10x slower than 1 when another process shares the cores; a short
# spin keeps the idle-machine speed (measured: 2.2e7 vs 1.2e7 ball-steps/s with the
# default and 0.9e7 with OMP_WAIT_POLICY=PASSIVE on 2 idle cores). On a machine shared
# with other jobs, OMP_WAIT_POLICY=PASSIVE is best. Either can be set by the user.
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "30000")

from ._version import __version__
from .engine import SimulationBlowup, System
from .model.params import FLAT_JOINT, Material

__all__ = ["FLAT_JOINT", "Material", "SimulationBlowup", "System", "__version__"]
