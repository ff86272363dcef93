"""rockdem: 2D bonded-particle (flat-joint) DEM simulator of rock laboratory tests."""

from ._version import __version__
from .engine import SimulationBlowup, System
from .model.params import FLAT_JOINT_PARAMS

__all__ = ["System", "SimulationBlowup", "FLAT_JOINT_PARAMS", "__version__"]
