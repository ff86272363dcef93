"""Analysis of test curves and damage: macro properties, crack stages, fragments, rosettes.

Every function works on plain arrays (simulated curves or lab data).
"""

from .damage import crack_counts, crack_stages, rosette
from .fragments import Fragments, fragments, system_fragments
from .macro import MacroProperties, linear_fit, macro_properties

__all__ = [
           "Fragments",
           "MacroProperties",
           "crack_counts",
           "crack_stages",
           "fragments",
           "linear_fit",
           "macro_properties",
           "rosette",
           "system_fragments",
]  # fmt: skip
