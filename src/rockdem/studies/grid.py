"""Parameter grids for parametric studies (docs/studies.md section 1).

A grid maps parameter names to lists of values; the study runs the full
factorial, in a fixed order (the last name varies fastest). A grid file is
TOML::

    [grid]
    fj_emod = ["10GPa", "20GPa"]
    fj_kratio = [1, 2, 3]
    speed = ["5mm/s"]          # test parameters may vary too

    [fixed]                    # optional: values shared by every material
    fj_fa = "30deg"

Names are flat-joint parameters (rockdem.model.params.FLAT_JOINT) or test
parameters (rockdem.labtests.params.TEST). Values accept units.
"""

import itertools
import math
import tomllib
from pathlib import Path

from ..labtests.params import TEST
from ..model.params import FLAT_JOINT

# Thesis Table 3.1: 4 x 3 x 3 x 3 = 108 materials.
THESIS_GRID = {
    "fj_emod": ["10GPa", "20GPa", "30GPa", "40GPa"],
    "fj_kratio": [1, 2, 3],
    "fj_coh": ["5MPa", "10MPa", "15MPa"],
    "fj_ten": ["2MPa", "4MPa", "6MPa"],
}
QUICK_GRID = {
    "fj_emod": ["10GPa", "30GPa"],
    "fj_kratio": [1, 3],
    "fj_coh": ["5MPa", "15MPa"],
    "fj_ten": ["2MPa", "6MPa"],
}


def _si(name, value):
    """One value of parameter ``name`` in SI (degrees for fj_fa), validated."""
    for table in (FLAT_JOINT, TEST):
        if name in table:
            return table[name].parse(value)
    known = sorted(FLAT_JOINT) + sorted(TEST)
    raise ValueError(f"unknown parameter {name!r} in the grid; known: {known}")


MAX_MATERIALS = 10_000  # a grid larger than this is refused unless forced (216 simulations take hours)


class Grid:
    """A validated full-factorial grid: ``axes`` {name: [SI values]} plus ``fixed`` {name: SI value}."""

    def __init__(self, axes, fixed=None, force=False):
        if not axes:
            raise ValueError("grid: no parameters to vary")
        if isinstance(axes, dict) and all(isinstance(v, (list, tuple)) for v in axes.values()):
            size = math.prod(len(v) for v in axes.values())
            if size > MAX_MATERIALS and not force:
                raise ValueError(f"grid: {size:.3g} combinations (more than {MAX_MATERIALS}); vary fewer values, "
                                 "or force it: --force")  # fmt: skip
        self.axes = {}
        for name, values in axes.items():
            if not isinstance(values, (list, tuple)):
                raise ValueError(f"grid: {name} must be a list of values, got {values!r}")
            if len(values) == 0:
                raise ValueError(f"grid: {name} has an empty list of values")
            si = [_si(name, v) for v in values]
            if len(set(si)) != len(si):
                raise ValueError(f"grid: {name} lists a value twice: {values!r}")
            self.axes[name] = si
        self.fixed = {name: _si(name, v) for name, v in (fixed or {}).items()}
        both = set(self.axes) & set(self.fixed)
        if both:
            raise ValueError(f"grid: {sorted(both)} both varied and fixed")

    @classmethod
    def from_toml(cls, path, force=False):
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise ValueError(f"grid file {str(path)!r} does not exist") from None
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"grid file {str(path)!r} is not valid TOML: {e}") from None
        unknown = set(data) - {"grid", "fixed"}
        if unknown or "grid" not in data:
            raise ValueError(f"grid file {str(path)!r}: expected a [grid] table and optionally [fixed], got {sorted(data)}")
        return cls(data["grid"], data.get("fixed"), force=force)

    def __len__(self):
        n = 1
        for v in self.axes.values():
            n *= len(v)
        return n

    def materials(self):
        """List of {name: SI value} dicts, one per grid point, in a fixed order."""
        names = list(self.axes)
        return [{**self.fixed, **dict(zip(names, combo))} for combo in itertools.product(*self.axes.values())]

    def to_dict(self):
        return {"axes": self.axes, "fixed": self.fixed}


