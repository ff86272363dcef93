"""Flat-joint and contact parameters: names, units, defaults, validation.

Names follow PFC's (physics.md 2.2). At this boundary angles are in degrees;
the kernels get radians (tan of the friction angle).
"""

import numpy as np

from .units import parse_quantity

# name: (dimension, default or None if required, description)
FLAT_JOINT_PARAMS = {
    "fj_emod": ("pressure", None, "effective modulus E* [Pa]"),
    "fj_kratio": ("dimensionless", None, "normal-to-shear stiffness ratio kappa* [-]"),
    "fj_ten": ("pressure", None, "tensile strength sigma_c [Pa]"),
    "fj_coh": ("pressure", None, "cohesion c [Pa]"),
    "fj_fa": ("angle", 30.0, "friction angle phi_b [deg]"),
    "fj_fric": ("dimensionless", 0.5, "friction coefficient after breakage [-]"),
    "fj_nr": ("count", 4, "elements per interface [-]"),
    "fj_rmul": ("dimensionless", 1.0, "radius multiplier lambda [-]"),
}

_POSITIVE = {"fj_emod", "fj_kratio", "fj_rmul"}
_NONNEGATIVE = {"fj_ten", "fj_coh", "fj_fric"}


def _finite_array(name, value, n, dimension):
    if isinstance(value, str):
        value = parse_quantity(value, dimension, name)
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or {n} values, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        raise ValueError(f"{name}: value {float(arr[bad][0])!r} is not finite")
    return arr


def positive_array(name, value, n, dimension="dimensionless", allow_zero=False):
    """``value`` (scalar or n values) as a float array; ValueError naming ``name`` if not > 0."""
    arr = _finite_array(name, value, n, dimension)
    bad = arr < 0 if allow_zero else arr <= 0
    if bad.any():
        word = "negative" if allow_zero else "zero or negative"
        raise ValueError(f"{name}: {word} value {float(arr[bad][0])!r} (must be {'>= 0' if allow_zero else '> 0'})")
    return arr


def validate_flat_joint_params(params, n, require_all=True):
    """Check names, units and ranges; return {name: array of n} (fj_nr int64).

    ``params`` maps names to scalars, unit strings or arrays of n. Missing
    required names raise unless ``require_all`` is False (then they are absent).
    """
    unknown = sorted(set(params) - set(FLAT_JOINT_PARAMS))
    if unknown:
        raise ValueError(f"unknown flat-joint parameter(s) {unknown}; known: {sorted(FLAT_JOINT_PARAMS)}")
    out = {}
    for name, (dim, default, _) in FLAT_JOINT_PARAMS.items():
        if name in params:
            value = params[name]
        elif default is not None and require_all:
            value = default
        elif require_all:
            raise ValueError(f"missing flat-joint parameter {name} ({FLAT_JOINT_PARAMS[name][2]})")
        else:
            continue
        if name in _POSITIVE:
            arr = positive_array(name, value, n, dim)
        elif name in _NONNEGATIVE:
            arr = positive_array(name, value, n, dim, allow_zero=True)
        elif name == "fj_fa":
            arr = _finite_array(name, value, n, dim)
            bad = (arr < 0) | (arr >= 90)
            if bad.any():
                raise ValueError(f"fj_fa: {float(arr[bad][0])!r} degrees is outside [0, 90)")
        else:  # fj_nr
            arr = _finite_array(name, value, n, dim)
            if (arr < 1).any() or (arr != np.round(arr)).any():
                bad = arr[(arr < 1) | (arr != np.round(arr))][0]
                raise ValueError(f"fj_nr: {float(bad)!r} is not an integer >= 1")
            arr = arr.astype(np.int64)
        out[name] = arr
    return out
