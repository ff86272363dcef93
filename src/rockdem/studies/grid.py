"""Study grids (docs/studies.md section 6): parameters to vary, full factorial, in a fixed order.

A grid maps names to lists of values; a study runs every combination (the last name varies
fastest), each on ``seeds`` packings. Three kinds of names:

- flat-joint parameters (``fj_*``, rockdem.model.params.FLAT_JOINT): a material override for
  the lab tests (every joint of the specimen takes it);
- test parameters (rockdem.labtests.params.TEST: ``speed``, ``stop_fraction``, ...);
- genesis keys (anything ``rockdem specimen --set`` accepts: ``width``, ``gap``, ``porosity``,
  ``rmin``, ``PHASE.fj_coh``, ``assignment.angle``, ``assignment.fractions``, ...): each distinct
  combination makes its own specimen. ``seed`` lists are the packing replicates.

Values accept units. A grid file is TOML::

    [study]                    # optional: what the grid runs on (rockdem.studies.design)
    preset = "thesis-calibration"
    tests = ["ucs"]
    seeds = [1, 2, 3]

    [grid]
    "assignment.angle" = [0, 30, 60, 90]
    fj_coh = ["10MPa", "20MPa"]

    [fixed]                    # values shared by every point
    stop_fraction = 0.7
"""

import itertools
import math
import tomllib
from pathlib import Path

from ..genesis.config import known_names
from ..labtests.params import TEST
from ..model.params import FLAT_JOINT, SEED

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
MAX_MATERIALS = 10_000  # a grid larger than this is refused unless forced (216 simulations take hours)


def kind_of(name):
    """"material" (fj_*), "test" (a test parameter), "seed" or "genesis" (a genesis key); ValueError otherwise."""
    if name in FLAT_JOINT:
        return "material"
    if name in TEST:
        return "test"
    if name == "seed":
        return "seed"
    if name in known_names() or ("." in name and not name.startswith("fj_")):
        return "genesis"  # the phase / assignment part is checked against the study's configuration
    known = sorted(FLAT_JOINT) + sorted(TEST) + ["seed"] + known_names()
    raise ValueError(f"unknown parameter {name!r} in the grid; known: {', '.join(known)}, PHASE.key, assignment.key")


def parse_value(name, value):
    """One grid value: SI for material and test parameters (validated); genesis values as given
    (the study checks them by making the specimen configurations)."""
    kind = kind_of(name)
    if kind == "material":
        return FLAT_JOINT[name].parse(value)
    if kind == "test":
        return TEST[name].parse(value)
    if kind == "seed":
        return SEED.parse(value)
    return value


def parse_seeds(values, where="seeds"):
    """A list of packing seeds (whole numbers >= 0, no repeats)."""
    if isinstance(values, str):
        values = [v for v in values.replace(";", ",").split(",") if v.strip()]
    if not isinstance(values, (list, tuple)) or not values:
        raise ValueError(f"{where}: expected a list of seeds, got {values!r}")
    seeds = [SEED.parse(v.strip() if isinstance(v, str) else v, f"{where}: ") for v in values]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"{where}: {seeds} repeats a seed (each replicate needs its own packing)")
    return seeds


class Grid:
    """A validated full-factorial grid: ``axes`` {name: [values]} plus ``fixed`` {name: value}.

    Material and test values are in SI; genesis values are kept as given. ``seed`` is not an
    axis here: a ``seed`` list becomes :attr:`seeds` (None: no replicate list given).
    """

    def __init__(self, axes, fixed=None, force=False):
        if not isinstance(axes, dict) or not axes:
            raise ValueError("grid: no parameters to vary")
        for name, values in axes.items():
            if not isinstance(values, (list, tuple)):
                raise ValueError(f"grid: {name} must be a list of values, got {values!r}")
            if len(values) == 0:
                raise ValueError(f"grid: {name} has an empty list of values")
        self.seeds = parse_seeds(axes["seed"], "grid: seed") if "seed" in axes else None
        axes = {k: v for k, v in axes.items() if k != "seed"}
        size = math.prod(len(v) for v in axes.values())
        if size > MAX_MATERIALS and not force:
            raise ValueError(f"grid: {size:.3g} combinations (more than {MAX_MATERIALS}); vary fewer values, "
                             "or force it: --force")  # fmt: skip
        self.axes = {}
        for name, values in axes.items():
            vals = [parse_value(name, v) for v in values]
            if len({repr(v) for v in vals}) != len(vals):
                raise ValueError(f"grid: {name} lists a value twice: {values!r}")
            self.axes[name] = vals
        self.fixed = {name: parse_value(name, v) for name, v in (fixed or {}).items()}
        if "seed" in self.fixed:
            raise ValueError("grid: give the packing seeds as a list (seed = [1, 2, 3] in [grid], or --seeds)")
        both = set(self.axes) & set(self.fixed)
        if both:
            raise ValueError(f"grid: {sorted(both)} both varied and fixed")

    @classmethod
    def from_toml(cls, path, force=False):
        """(Grid, the [study] table or {}) from a grid file."""
        data = read_toml(path, "grid file")
        unknown = set(data) - {"grid", "fixed", "study"}
        if unknown or "grid" not in data:
            raise ValueError(f"grid file {str(path)!r}: expected a [grid] table and optionally [fixed] and [study], "
                             f"got {sorted(data)}")  # fmt: skip
        return cls(data["grid"], data.get("fixed"), force=force), data.get("study", {})

    def __len__(self):
        return math.prod(len(v) for v in self.axes.values())

    def names(self, kind):
        """The varied and fixed names of one kind."""
        return [k for k in (*self.axes, *self.fixed) if kind_of(k) == kind]

    def points(self):
        """One {name: value} dict per combination (fixed values included), in a fixed order."""
        names = list(self.axes)
        return [{**self.fixed, **dict(zip(names, combo))} for combo in itertools.product(*self.axes.values())]

    def to_dict(self):
        return {"axes": self.axes, "fixed": self.fixed, "seeds": self.seeds}

    @classmethod
    def from_dict(cls, d):
        g = cls.__new__(cls)
        g.axes, g.fixed, g.seeds = dict(d["axes"]), dict(d["fixed"]), d.get("seeds")
        return g


def read_toml(path, what):
    """The TOML table in ``path`` (ValueError naming the file when missing or malformed)."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{what} {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise ValueError(f"{what} {str(path)!r} is a directory") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{what} {str(path)!r} is not valid TOML: {e}") from None
