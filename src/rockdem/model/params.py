"""Parameters: one schema type for material, lab-test and genesis parameters (docs/model.md 2.2).

A :class:`Param` states a parameter's name, unit family (``dimension``), default, allowed
range and meaning; :meth:`Param.parse` turns a number (SI) or a text with a unit
(``"0.2mm"``, ``"10GPa"``, ``"30deg"``) into an SI value, or raises a one-line
ValueError that names the parameter and says what is allowed. Schemas are dicts of
Params: :data:`FLAT_JOINT` (fj_*, here), :data:`SMOOTH_JOINT` (sj_*, here, docs/model.md 2.3),
``rockdem.labtests.params.TEST`` and the genesis tables of ``rockdem.genesis.config``.

:class:`Values` is a validated, read-only mapping over one schema. It is built once,
where input enters (the command line, a TOML file, a Python call), and trusted
downstream: :meth:`Values.of` returns an instance unchanged. :class:`Material` holds
flat-joint values (fj_fa in degrees; the kernels get tan(phi_b)).
"""

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .units import parse_quantity

REQUIRED = object()  # default of a parameter that must be given
INT64_MAX = 2**63 - 1


def _fmt(v):
    return f"{v:g}" if isinstance(v, float) else str(v)


@dataclass(frozen=True)
class Param:
    """One parameter: name, unit family, default, allowed range, meaning.

    ``dimension``: a key of :data:`rockdem.model.units.UNITS` ("length", "pressure",
    "angle", "speed", "density", "time", "dimensionless", "count") or None for a text
    choice (``choices``). Range: lo <= v <= hi, strict where ``lo_open`` / ``hi_open``.
    ``integer``: the SI value must be a whole number (returned as int).
    """

    name: str
    dimension: str | None
    default: object = REQUIRED
    doc: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False
    choices: tuple | None = None

    @property
    def required(self):
        return self.default is REQUIRED

    def allowed(self):
        """The allowed range as text, e.g. ``(0, 1)`` or ``>= 1``."""
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        lo, hi = self.lo, self.hi
        if lo is not None and hi is not None:
            return f"{'(' if self.lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if self.hi_open else ']'}"
        if lo is not None:
            return f"{'>' if self.lo_open else '>='} {_fmt(lo)}"
        if hi is not None:
            return f"{'<' if self.hi_open else '<='} {_fmt(hi)}"
        return "any finite value"

    def _bad(self, value, why, where):
        return ValueError(f"{where}{self.name}: {value!r} {why} ({self.doc}; allowed: {self.allowed()})")

    def check(self, v, value=None, where=""):
        """Range check of an SI value ``v`` (``value``: what the user typed, for the message)."""
        shown = v if value is None else value
        if not math.isfinite(v):
            raise self._bad(shown, "is not finite", where)
        if self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo):
            raise self._bad(shown, "is too small", where)
        if self.hi is not None and (v >= self.hi if self.hi_open else v > self.hi):
            raise self._bad(shown, "is too large", where)
        if self.integer and v != round(v):
            raise self._bad(shown, "is not a whole number", where)
        return v

    def parse(self, value, where=""):
        """``value`` (number or unit text) in SI, checked; an int for integer parameters.

        None is accepted for a parameter whose default is None (its default rule applies).
        """
        if value is None and self.default is None:
            return None
        if self.choices is not None:
            if value not in self.choices:
                raise self._bad(value, "is not allowed", where)
            return value
        v = parse_quantity(value, self.dimension, f"{where}{self.name}")
        self.check(v, value, where)
        return int(v) if self.integer else float(v)

    def parse_array(self, value, n, where=""):
        """A scalar (or unit text) broadcast to n values, or n values; checked; float64 (int64 if integer)."""
        if isinstance(value, str):
            value = parse_quantity(value, self.dimension, f"{where}{self.name}")
        arr = np.asarray(value, dtype=np.float64)
        if arr.ndim == 0:
            if n == 0:  # nothing to broadcast to: the value is still checked
                self.check(float(arr), where=where)
            arr = np.full(n, float(arr))
        if arr.shape != (n,):
            raise ValueError(f"{where}{self.name}: expected a scalar or {n} values, got shape {arr.shape}")
        if arr.size:
            lo_bad = (arr <= self.lo if self.lo_open else arr < self.lo) if self.lo is not None else False
            hi_bad = (arr >= self.hi if self.hi_open else arr > self.hi) if self.hi is not None else False
            bad = ~np.isfinite(arr) | lo_bad | hi_bad
            if self.integer:
                bad |= arr != np.round(arr)
            if np.any(bad):
                self.check(float(arr[np.flatnonzero(bad)[0]]), where=where)
        return arr.astype(np.int64) if self.integer else arr


def compact(arr):
    """``arr`` (1-D) as a read-only view of a single value when all its values are equal, else unchanged.

    A material's per-joint parameters are mostly one value repeated: the view costs 8 bytes
    instead of 8 per joint (docs/model.md 2.2: the parameters may still differ per contact).
    """
    a = np.asarray(arr)
    if a.ndim != 1 or a.size < 2 or a.strides == (0,) or not np.all(a == a[0]):
        return arr
    return np.broadcast_to(a[:1].copy(), a.shape)


def schema(*params):
    """{name: Param} of the given parameters."""
    return {p.name: p for p in params}


def unknown_names(schema_, names, extra=()):
    """ValueError listing the names that are not in the schema (or ``extra``)."""
    bad = sorted(k for k in names if k not in schema_ and k not in extra)
    if bad:
        return ValueError(f"unknown parameter(s) {bad}; known: {sorted(schema_)}")
    return None


class Values(Mapping):
    """Validated SI values of one schema (read-only). Subclasses set ``SCHEMA`` and ``DEFAULTS``.

    ``Values(raw)`` parses and checks every value of ``raw`` (unknown names raise); with
    ``DEFAULTS`` True missing names take their defaults (a missing required one raises).
    """

    SCHEMA = {}
    DEFAULTS = False
    WHERE = ""

    def __init__(self, raw=None, **kw):
        raw = {**dict(raw or {}), **kw}
        err = unknown_names(self.SCHEMA, raw)
        if err:
            raise err
        data = {}
        for name, p in self.SCHEMA.items():
            if name in raw:
                data[name] = p.parse(raw[name], self.WHERE)
            elif self.DEFAULTS:
                if p.required:
                    raise ValueError(f"{self.WHERE}{name}: missing ({p.doc})")
                data[name] = p.default
        self._data = data

    @classmethod
    def of(cls, values):
        """``values`` as this type: an instance is returned unchanged (already validated)."""
        return values if isinstance(values, cls) else cls(values)

    def __getitem__(self, k):
        return self._data[k]

    def __iter__(self):
        return iter(self._data)

    def __len__(self):
        return len(self._data)

    def replace(self, **changes):
        """A copy with some values changed (only the changes are parsed and checked)."""
        err = unknown_names(self.SCHEMA, changes)
        if err:
            raise err
        new = object.__new__(type(self))
        new._data = {**self._data, **{k: self.SCHEMA[k].parse(v, self.WHERE) for k, v in changes.items()}}
        return new

    def __repr__(self):
        return f"{type(self).__name__}({self._data!r})"


# ------------------------------------------------------------------ flat joints
FLAT_JOINT = schema(
    # above 1e13 Pa (ten times diamond's modulus) the contact forces of position round-off alone break bonds
    Param("fj_emod", "pressure", REQUIRED, "effective modulus E* [Pa]", lo=0, hi=1e13, lo_open=True),
    Param("fj_kratio", "dimensionless", REQUIRED, "normal-to-shear stiffness ratio kappa* [-]", lo=0, lo_open=True),
    Param("fj_ten", "pressure", REQUIRED, "tensile strength sigma_c [Pa]", lo=0),
    Param("fj_coh", "pressure", REQUIRED, "cohesion c [Pa]", lo=0),
    Param("fj_fa", "angle", 30.0, "friction angle phi_b [deg]", lo=0, hi=90, hi_open=True),
    Param("fj_fric", "dimensionless", 0.5, "friction coefficient after breakage [-]", lo=0),
    Param("fj_nr", "count", 4, "elements per interface [-]", lo=1, hi=64, integer=True),
    Param("fj_rmul", "dimensionless", 1.0, "radius multiplier lambda [-]", lo=0, lo_open=True),
)


class Material(Values):
    """Flat-joint values {fj_*: SI value} (fj_fa in degrees, fj_nr int); any subset of FLAT_JOINT."""

    SCHEMA = FLAT_JOINT


def flat_joint_arrays(params, n, require_all=True):
    """Per-contact flat-joint parameters: {name: (n,) array} (fj_nr int64), checked; a parameter with
    one value for every contact is a read-only view of that value (:func:`compact`).

    ``params`` maps names to scalars, unit strings or arrays of n; a :class:`Material`
    is already checked and only broadcast. Missing required names raise unless
    ``require_all`` is False (then they are absent); with ``require_all`` missing
    optional names take their defaults.
    """
    err = unknown_names(FLAT_JOINT, params)
    if err:
        raise ValueError(f"flat joints: {err}")
    trusted = isinstance(params, Material)
    out = {}
    for name, p in FLAT_JOINT.items():
        if name in params and trusted:
            out[name] = np.full(n, params[name], np.int64 if p.integer else np.float64)
        elif name in params:
            out[name] = p.parse_array(params[name], n)
        elif require_all:
            if p.required:
                raise ValueError(f"missing flat-joint parameter {name} ({p.doc})")
            out[name] = p.parse_array(p.default, n)
        if name in out:
            out[name] = compact(out[name])
    return out


# ------------------------------------------------------------------ smooth joints
SMOOTH_JOINT = schema(
    Param("sj_kn", "stress_per_length", REQUIRED, "smooth-joint normal stiffness k_n [Pa/m]", lo=0, lo_open=True),
    Param("sj_ks", "stress_per_length", REQUIRED, "smooth-joint shear stiffness k_s [Pa/m]", lo=0, lo_open=True),
    Param("sj_bonded", "count", 0, "1: bonded when installed, 0: unbonded [-]", lo=0, hi=1, integer=True),
    Param("sj_ten", "pressure", 0.0, "smooth-joint tensile strength [Pa] (bonded; required then)", lo=0),
    Param("sj_coh", "pressure", 0.0, "smooth-joint cohesion [Pa] (bonded; required then)", lo=0),
    Param("sj_fa", "angle", 30.0, "smooth-joint friction angle of the bonded strength [deg]", lo=0, hi=90,
          hi_open=True),
    Param("sj_fric", "dimensionless", 0.5, "smooth-joint friction coefficient, unbonded [-]", lo=0),
    Param("sj_da", "angle", 0.0, "smooth-joint dilation angle, unbonded [deg]", lo=0, hi=90, hi_open=True),
    Param("sj_rmul", "dimensionless", 1.0, "smooth-joint radius multiplier lambda [-]", lo=0, lo_open=True),
)
SJ_BONDED_NEEDS = ("sj_ten", "sj_coh")  # a bonded smooth joint must be given its strengths


def as_flag(value):
    """``value`` with booleans and their texts (true/false, yes/no, on/off) as 1/0; anything else unchanged."""
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, str) and value.strip().lower() in ("true", "false", "yes", "no", "on", "off"):
        return int(value.strip().lower() in ("true", "yes", "on"))
    return value


def _smooth_joint_checked(raw, parse, default, require, unknown_prefix, missing):
    """The checks :func:`smooth_joint_values` and :func:`smooth_joint_arrays` share: unknown names raise
    (``unknown_prefix``); each given name is ``parse(param, value)``; with ``require`` a missing name takes
    ``default(param)`` and a missing required one, or sj_ten / sj_coh of a bonded joint, raises
    ``missing(name, why)``."""
    raw = {k: as_flag(v) if k == "sj_bonded" else v for k, v in dict(raw).items()}
    err = unknown_names(SMOOTH_JOINT, raw)
    if err:
        raise ValueError(f"{unknown_prefix}: {err}")
    out = {}
    for name, p in SMOOTH_JOINT.items():
        if name in raw:
            out[name] = parse(p, raw[name])
        elif require:
            if p.required:
                raise ValueError(missing(name, p.doc))
            out[name] = default(p)
    if require and np.any(np.asarray(out["sj_bonded"]) == 1):
        need = [k for k in SJ_BONDED_NEEDS if k not in raw]
        if need:
            raise ValueError(missing(need[0], "a bonded smooth joint needs sj_ten and sj_coh"))
    return out


def smooth_joint_values(raw, where="", require=True):
    """Validated smooth-joint values {sj_*: SI value} from ``raw`` (sj_bonded as 0/1, angles in degrees).

    With ``require`` missing names take their defaults and a missing sj_kn or sj_ks raises; a
    bonded joint (sj_bonded = 1) must be given sj_ten and sj_coh. Unknown names raise.
    """
    return _smooth_joint_checked(raw, lambda p, v: p.parse(v, where), lambda p: p.default, require,
                                 f"{where}smooth joint", lambda name, why: f"{where}{name}: missing ({why})")


def smooth_joint_arrays(params, n, require_all=True):
    """Per-contact smooth-joint parameters: {name: (n,) array} (sj_bonded int64), checked; one value for
    every contact is a read-only view of that value (:func:`compact`).

    ``params`` maps names to scalars, unit strings or arrays of n. With ``require_all`` missing
    optional names take their defaults, and sj_kn, sj_ks (and sj_ten, sj_coh where bonded) must be given.
    """
    out = _smooth_joint_checked(params, lambda p, v: p.parse_array(v, n), lambda p: p.parse_array(p.default, n),
                                require_all, "smooth joints",
                                lambda name, why: f"missing smooth-joint parameter {name} ({why})")
    return {k: compact(v) for k, v in out.items()}


def positive_array(name, value, n, dimension="dimensionless", allow_zero=False):
    """``value`` (scalar or n values) as a float array, > 0 (>= 0 with ``allow_zero``); ValueError naming it."""
    p = Param(name, dimension, doc=name, lo=0.0, lo_open=not allow_zero)
    return p.parse_array(value, n)


SEED = Param("seed", "count", 1, "packing seed, a whole number", lo=0, hi=INT64_MAX, integer=True)


def load_material(path):
    """Flat-joint values from a TOML file: top-level fj_* keys, or a [material] / [flat_joint] table.

    Values are numbers (SI; fj_fa in degrees) or text with units ("20GPa"); ``name``,
    ``description``, ``source``, ``units`` and ``note`` are ignored. Returns a
    :class:`Material`; a missing file, bad TOML, unknown names or bad values raise
    ValueError naming the file.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"material file {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise ValueError(f"material file {str(path)!r} is a directory") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"material file {str(path)!r} is not valid TOML: {exc}") from None
    table = data
    for key in ("material", "flat_joint"):
        if isinstance(data.get(key), dict):
            table = {**{k: v for k, v in data.items() if not isinstance(v, dict)}, **data[key]}
            break
    table = {k: v for k, v in table.items() if not isinstance(v, dict)}
    meta = {"name", "description", "source", "units", "note"}
    try:
        return Material({k: v for k, v in table.items() if k not in meta})
    except ValueError as exc:
        raise ValueError(f"material file {str(path)!r}: {exc}") from None
