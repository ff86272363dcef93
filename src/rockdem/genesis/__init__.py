"""Making specimens: packings, grain scaling, bonding, phases (docs/genesis.md).

    from rockdem.genesis import make_specimen
    spec = make_specimen("thesis-parametric", seed=1)

Modules: :mod:`.config` (parameters, validation), :mod:`.presets` (named
specimens), :mod:`.cloud` (vessel, cloud, ball orderings), :mod:`.fire` (static
equilibrium of the packing), :mod:`.pack` (the procedure), :mod:`.phases`
(assignment and the contact rule), :mod:`.stats`, :mod:`.lattice` (regular lattices).
"""

from .config import GenesisConfig, apply_set, validate
from .pack import GenesisError, as_config, make_preset_specimen, make_specimen
from .presets import PRESETS, preset_config, preset_names

__all__ = [
    "PRESETS",
    "GenesisConfig",
    "GenesisError",
    "apply_set",
    "as_config",
    "make_preset_specimen",
    "make_specimen",
    "preset_config",
    "preset_names",
    "validate",
]
