"""Parameters of a lab test: names, units, defaults, validation.

Test parameters (the same names as the study grids, rockdem.studies.grid):

| name | unit | default | meaning |
|---|---|---|---|
| speed | m/s | 5e-3 | speed of each platen (compression) or grip (tension) |
| stop_fraction | - | 0.9 | stop when the post-peak stress falls to this fraction of the peak, in (0, 1) |
| max_strain | - | 0.02 | stop at this axial strain anyway |
| max_steps | - | 0 | stop after this many steps anyway (0: no limit) |
| grip_fraction | - | 0.05 | grip thickness t_g / H (tension), in (0, 0.5) |
| circle_fraction | - | 0.8 | measurement circle diameter / W, in (0, 1] |
| sample_every | steps | 100 | steps between samples (and stop checks, crack-record context) |
| checkpoint_every | steps | 0 | steps between checkpoints in the run file (0: none) |
| snapshot_every | steps | 0 | steps between extra snapshots (0: start, peak, end only) |
| quasi_static_limit | - | 1.1e-8 | step strain rate above which the run warns |

Flat-joint parameters (fj_*, rockdem.model.params.FLAT_JOINT_PARAMS) given with
a run override the specimen's for that run.
"""

import math
import tomllib
from pathlib import Path

from ..model.params import FLAT_JOINT_PARAMS, validate_flat_joint_params
from ..model.units import parse_quantity

# name: (dimension, default, check, description)
TEST_PARAMS = {
    "speed": ("speed", 5e-3, lambda v: v > 0, "loading speed of each platen or grip [m/s], > 0"),
    "stop_fraction": ("dimensionless", 0.9, lambda v: 0 < v < 1, "post-peak stop fraction, in (0, 1)"),
    "max_strain": ("dimensionless", 0.02, lambda v: v > 0, "axial strain at which the test stops anyway, > 0"),
    "max_steps": ("count", 0, lambda v: v >= 0, "steps after which the test stops anyway (0: no limit)"),
    "grip_fraction": ("dimensionless", 0.05, lambda v: 0 < v < 0.5, "grip thickness / H (tension), in (0, 0.5)"),
    "circle_fraction": ("dimensionless", 0.8, lambda v: 0 < v <= 1, "measurement circle diameter / W, in (0, 1]"),
    "sample_every": ("count", 100, lambda v: v >= 1, "steps between samples, >= 1"),
    "checkpoint_every": ("count", 0, lambda v: v >= 0, "steps between checkpoints (0: none)"),
    "snapshot_every": ("count", 0, lambda v: v >= 0, "steps between extra snapshots (0: none)"),
    "quasi_static_limit": ("dimensionless", 1.1e-8, lambda v: v > 0, "step strain rate that triggers a warning"),
}
_INTEGER = {"max_steps", "sample_every", "checkpoint_every", "snapshot_every"}


def known_parameters():
    return sorted(TEST_PARAMS) + sorted(FLAT_JOINT_PARAMS)


def test_param(name, value):
    """One test parameter in SI, validated (ValueError naming it)."""
    dim, _, ok, desc = TEST_PARAMS[name]
    v = parse_quantity(value, dim, name)
    if not math.isfinite(v) or not ok(v):
        raise ValueError(f"{name}: {value!r} is invalid ({desc})")
    if name in _INTEGER:
        if v != round(v):
            raise ValueError(f"{name}: {value!r} is not an integer ({desc})")
        return int(v)
    return float(v)


def split_parameters(values):
    """{name: value (number or unit text)} -> (test params {name: SI}, flat-joint overrides {name: SI}).

    Unknown names raise ValueError listing the known ones.
    """
    values = dict(values or {})
    unknown = sorted(k for k in values if k not in TEST_PARAMS and k not in FLAT_JOINT_PARAMS)
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown}; known: {known_parameters()}")
    test = {k: test_param(k, v) for k, v in values.items() if k in TEST_PARAMS}
    fj_in = {k: v for k, v in values.items() if k in FLAT_JOINT_PARAMS}
    checked = validate_flat_joint_params(fj_in, 1, require_all=False)
    fj = {k: (int(checked[k][0]) if k == "fj_nr" else float(checked[k][0])) for k in fj_in}
    return test, fj


def full_test_params(values=None):
    """All test parameters: defaults updated by ``values`` (already SI or unit text)."""
    out = {k: (int(v[1]) if k in _INTEGER else float(v[1])) for k, v in TEST_PARAMS.items()}
    for k, v in (values or {}).items():
        if k not in TEST_PARAMS:
            raise ValueError(f"unknown test parameter {k!r}; known: {sorted(TEST_PARAMS)}")
        out[k] = test_param(k, v)
    return out


def load_material(path):
    """Flat-joint values from a TOML file: top-level fj_* keys, or in a [material] / [flat_joint] table.

    Values are numbers (SI; fj_fa in degrees) or text with units ("20GPa").
    Returns {name: SI value}; unknown names or bad values raise ValueError.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"material file {str(path)!r} does not exist") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"material file {str(path)!r} is not valid TOML: {exc}") from None
    table = data
    for key in ("material", "flat_joint"):
        if isinstance(data.get(key), dict):
            table = {**{k: v for k, v in data.items() if not isinstance(v, dict)}, **data[key]}
            break
    table = {k: v for k, v in table.items() if not isinstance(v, dict)}
    meta = {"name", "description", "source", "units", "note"}
    unknown = sorted(k for k in table if k not in FLAT_JOINT_PARAMS and k not in meta)
    if unknown:
        raise ValueError(f"material file {str(path)!r}: unknown parameter(s) {unknown}; "
                         f"known: {sorted(FLAT_JOINT_PARAMS)}")  # fmt: skip
    values = {k: v for k, v in table.items() if k in FLAT_JOINT_PARAMS}
    try:
        _, fj = split_parameters(values)
    except ValueError as exc:
        raise ValueError(f"material file {str(path)!r}: {exc}") from None
    return fj
