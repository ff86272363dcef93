"""Genesis parameters: what a specimen is made of and how (docs/genesis.md).

A configuration starts as a *raw* nested dict whose values may carry units
(``"0.2mm"``, ``"10GPa"``): from a preset (:mod:`rockdem.genesis.presets`), a
TOML file, ``--set name=value`` overrides, or Python. :func:`validate` turns it
into a :class:`GenesisConfig` of SI floats, checking every field and naming it
in the error message. Raw layout::

    {"method": "pack" | "hex-lattice", "seed": int,
     "specimen": {"shape": "rectangle" | "disk", "width": ..., "height": ...},
     "genesis": {"porosity": ..., "pressure": ..., "gap": ..., ...},
     "phases": [{"name": ..., "rmin": ..., "rmax": ..., "density": ..., "fj_emod": ..., ...}, ...],
     "assignment": {"kind": "single" | "random" | "rods" | "function", ...}}
"""

import copy
import importlib
import math
from dataclasses import asdict, dataclass

import numpy as np

from ..model.params import FLAT_JOINT, INT64_MAX, REQUIRED, SEED, Material, Param, schema
from ..model.units import parse_quantity

METHODS = ("pack", "hex-lattice")
SHAPES = ("rectangle", "disk")
ASSIGNMENTS = ("single", "random", "rods", "function")
CONTACT_RULES = ("weaker", "min", "mean")
MIN_DIAMETERS = 5  # the smaller specimen side must span at least this many of the largest ball diameters

# The genesis schemas (rockdem.model.params.Param). Defaults marked "numerical" steer the solver only.
SPECIMEN_KEYS = schema(
    Param("shape", None, "rectangle", "rectangle (width x height) or disk (diameter = width)", choices=SHAPES),
    Param("width", "length", REQUIRED, "specimen width, or the disk diameter [m]", lo=0, lo_open=True),
    Param("height", "length", REQUIRED, "specimen height [m] (disks: ignored, = width)", lo=0, lo_open=True),
)
GENESIS_KEYS = schema(
    Param("porosity", "dimensionless", 0.10, "cloud porosity n_c [-]", lo=0, hi=1, lo_open=True, hi_open=True),
    Param("pressure", "pressure", 0.1e6, "material pressure P_m [Pa] reached by grain scaling", lo=0, lo_open=True),
    Param("pressure_tol", "dimensionless", 0.01, "relative tolerance on P_m [-]", lo=0, hi=0.5, lo_open=True,
          hi_open=True),
    Param("ratio_limit", "dimensionless", 8e-3, "equilibrium: mean unbalanced force / mean contact force [-]", lo=0,
          lo_open=True),
    Param("gap", "length", 0.2e-3, "installation gap g_i [m]: flat joints on every pair with gap <= g_i", lo=0),
    Param("contact_rule", None, "weaker", "parameters of joints between two phases", choices=CONTACT_RULES),
    Param("pack_emod", "pressure", None, "modulus of the frictionless packing contacts [Pa] (default: phase mean "
          "fj_emod)", lo=0, lo_open=True),
    Param("max_steps", "count", 400000, "numerical: most minimiser steps of the packing", lo=1, hi=INT64_MAX,
          integer=True),
    Param("relax_steps", "count", 20000, "numerical: most engine steps of the relaxation after bonding", lo=1,
          hi=INT64_MAX, integer=True),
    Param("rearrange_ratio", "dimensionless", 1e-2, "numerical: unbalanced-force ratio that ends the rearrangement",
          lo=0, lo_open=True),
    Param("unload", "dimensionless", 0.8, "numerical: largest pressure drop per grain-scaling step, fraction of p",
          lo=0, hi=1, lo_open=True, hi_open=True),
    Param("fire_dtmax", "dimensionless", 0.5, "numerical: minimiser step limit, in units of sqrt(m/k)", lo=0,
          lo_open=True),
)
PHASE_KEYS = schema(
    Param("name", None, None, "phase name"),
    Param("rmin", "length", REQUIRED, "smallest nominal ball radius [m]", lo=0, lo_open=True),
    Param("rmax", "length", REQUIRED, "largest nominal ball radius [m]", lo=0, lo_open=True),
    Param("density", "density", REQUIRED, "ball density rho [kg/m^3]", lo=0, lo_open=True),
    *FLAT_JOINT.values(),
)
ASSIGNMENT_KEYS = schema(
    Param("kind", None, "single", "how balls get their phase", choices=ASSIGNMENTS),
    Param("fractions", None, None, "random: area fraction of each phase (list, sums to 1)"),
    Param("phase", None, 1, "rods: the inclusion phase (name or index); the others' balls are phase 0"),
    Param("length", "length", None, "rods: length [m] (default 0.4 x width)", lo=0, lo_open=True),
    Param("width", "length", None, "rods: width [m] (default 3 mean ball diameters of phase 0)", lo=0, lo_open=True),
    Param("angle", "angle", 0.0, "rods: angle to the loading (y) axis [deg]; 0 = parallel to loading", lo=0, hi=90),
    Param("fraction", "dimensionless", 0.15, "rods: area fraction of the specimen covered by rods [-]", lo=0, hi=1,
          hi_open=True),
    Param("function", None, None, "function: 'module:name' (or a Python callable) f(x, y) -> phase index array"),
)
TOP_KEYS = ("method", "seed")


@dataclass
class Phase:
    """One material phase (SI units; fj_fa in degrees)."""

    name: str
    rmin: float
    rmax: float
    density: float
    fj: dict  # fj_* name -> float (fj_nr int)

    @property
    def mean_r2(self):
        """E[R^2] of radii uniform in [rmin, rmax] [m^2]."""
        a, b = self.rmin, self.rmax
        return (a * a + a * b + b * b) / 3.0

    def as_dict(self):
        return {"name": self.name, "rmin": self.rmin, "rmax": self.rmax, "density": self.density, **self.fj}


@dataclass
class Assignment:
    kind: str = "single"
    fractions: list = None
    phase: int = 1
    length: float = None
    width: float = None
    angle: float = 0.0
    fraction: float = 0.15
    function: object = None  # callable f(x, y) -> int array

    def as_dict(self):
        d = asdict(self)
        f = d.pop("function")
        if f is not None:
            name = f"{getattr(f, '__module__', '?')}:{getattr(f, '__qualname__', repr(f))}"
            d["function"] = f if isinstance(f, str) else name
        return {k: v for k, v in d.items() if v is not None}


@dataclass
class GenesisConfig:
    """A validated genesis configuration (SI units). See docs/genesis.md."""

    method: str
    shape: str
    width: float
    height: float
    phases: list
    assignment: Assignment
    porosity: float = 0.10
    pressure: float = 0.1e6
    pressure_tol: float = 0.01
    ratio_limit: float = 8e-3
    gap: float = 0.2e-3
    contact_rule: object = "weaker"
    pack_emod: float = None
    max_steps: int = 400000
    relax_steps: int = 20000
    rearrange_ratio: float = 1e-2
    unload: float = 0.8
    fire_dtmax: float = 0.5
    seed: int = 1
    preset: str = None

    @property
    def area(self):
        """Specimen area [m^2] (unit thickness: its volume in m^3)."""
        if self.shape == "disk":
            return math.pi * 0.25 * self.width * self.width
        return self.width * self.height

    def estimated_balls(self):
        """About how many balls genesis makes: (1 - n_c) A / (pi E[R^2]) per phase share (a hex lattice: A / (2 sqrt3 R^2))."""
        if self.method == "hex-lattice":
            r = self.phases[0].rmax
            return int(self.area / (2.0 * math.sqrt(3.0) * r * r))
        a = self.assignment
        shares = a.fractions if a.kind == "random" else [1.0] + [0.0] * (len(self.phases) - 1)
        if a.kind in ("rods", "function"):  # the balls' sizes follow the phases' areas: the smallest bounds it
            shares = [0.0] * len(self.phases)
            shares[int(np.argmin([p.mean_r2 for p in self.phases]))] = 1.0
        solid = (1.0 - self.porosity) * self.area
        return int(sum(f * solid / (math.pi * p.mean_r2) for f, p in zip(shares, self.phases)))

    @property
    def packing_modulus(self):
        """E* of the frictionless packing contacts [Pa]: ``pack_emod``, else the phases' fj_emod weighted
        by their area shares (random: the fractions; rods: the rods' area fraction; otherwise equal weights).

        *Decision*: the weights make a mixture with 0% of a phase pack exactly as the specimen of the other
        phase alone (the packing modulus only steers the packing; P_m is reached either way).
        """
        if self.pack_emod is not None:
            return self.pack_emod
        emod = np.array([p.fj["fj_emod"] for p in self.phases])
        a, n = self.assignment, len(self.phases)
        if a.kind == "random" and a.fractions is not None:
            w = np.asarray(a.fractions, float)
        elif a.kind == "rods":
            w = np.zeros(n)
            w[0], w[a.phase] = 1.0 - a.fraction, a.fraction
        else:
            w = np.ones(n)
        return float(np.sum(w * emod) / np.sum(w))

    def phase_index(self, ref, field_name="assignment.phase"):
        if isinstance(ref, str) and not ref.lstrip("-").isdigit():
            names = [p.name for p in self.phases]
            if ref not in names:
                raise ValueError(f"{field_name}: no phase named {ref!r} (phases: {names})")
            return names.index(ref)
        i = int(ref)
        if not 0 <= i < len(self.phases):
            raise ValueError(f"{field_name}: phase index {i} is outside [0, {len(self.phases)})")
        return i

    def to_dict(self):
        """JSON-ready generator parameters (SI units, fj_fa in degrees)."""
        rule = self.contact_rule
        return {
            "method": self.method,
            "preset": self.preset,
            "seed": self.seed,
            "specimen": {"shape": self.shape, "width": self.width, "height": self.height},
            "genesis": {
                k: (getattr(self, k) if k != "contact_rule" else (rule if isinstance(rule, str) else repr(rule)))
                for k in GENESIS_KEYS
            },
            "phases": [p.as_dict() for p in self.phases],
            "assignment": self.assignment.as_dict(),
        }


# ----------------------------------------------------------------- raw dicts
def empty_raw():
    return {"specimen": {}, "genesis": {}, "phases": [], "assignment": {}}


def merge_raw(base, top):
    """``base`` updated by ``top`` (tables key by key; a ``phases`` list replaces the base's)."""
    out = copy.deepcopy(base) if base else empty_raw()
    for k in ("specimen", "genesis", "assignment"):
        out.setdefault(k, {})
        out[k].update(copy.deepcopy(top.get(k, {}) or {}))
    if top.get("phases"):
        out["phases"] = copy.deepcopy(top["phases"])
    for k in TOP_KEYS:
        if k in top:
            out[k] = top[k]
    return out


def known_names():
    """Every name ``apply_set`` accepts (without the phase and assignment prefixes)."""
    return sorted(set(TOP_KEYS) | set(SPECIMEN_KEYS) | set(GENESIS_KEYS) | (set(PHASE_KEYS) - {"name"}) | {"diameter"})


def apply_set(raw, name, value):
    """Apply one ``--set name=value`` to a raw config (in place); returns ``raw``.

    ``name`` is a specimen or genesis key (``width``, ``porosity``, ``gap``, ...),
    ``seed`` or ``method``; a phase key (``rmin``, ``density``, ``fj_emod``, ...)
    sets it in every phase, ``PHASE.key`` (phase name or index) in one phase;
    ``assignment.key`` an assignment key. Unknown names raise ValueError.
    """
    raw.setdefault("specimen", {})
    raw.setdefault("genesis", {})
    raw.setdefault("assignment", {})
    raw.setdefault("phases", [])
    key = name.strip()
    if key in TOP_KEYS:
        raw[key] = value
    elif key == "diameter":
        raw["specimen"]["shape"] = "disk"
        raw["specimen"]["width"] = value
    elif key in SPECIMEN_KEYS:
        raw["specimen"][key] = value
    elif key in GENESIS_KEYS:
        raw["genesis"][key] = value
    elif key in PHASE_KEYS and key != "name":
        if not raw["phases"]:
            raw["phases"].append({"name": "rock"})
        for ph in raw["phases"]:
            ph[key] = value
    elif "." in key:
        head, sub = key.split(".", 1)
        if head == "assignment":
            if sub not in ASSIGNMENT_KEYS:
                raise ValueError(f"unknown parameter {name!r}: assignment keys are {sorted(ASSIGNMENT_KEYS)}")
            raw["assignment"][sub] = value
            return raw
        if sub not in PHASE_KEYS:
            raise ValueError(f"unknown parameter {name!r}: phase keys are {sorted(PHASE_KEYS)}")
        names = [str(p.get("name", i)) for i, p in enumerate(raw["phases"])]
        if head in names:
            raw["phases"][names.index(head)][sub] = value
        elif head.isdigit() and int(head) < len(raw["phases"]):
            raw["phases"][int(head)][sub] = value
        else:
            raise ValueError(f"unknown parameter {name!r}: no phase {head!r} (phases: {names})")
    else:
        raise ValueError(f"unknown parameter {name!r}; known: {', '.join(known_names())}, "
                         f"PHASE.key, assignment.key")  # fmt: skip
    return raw


# ---------------------------------------------------------------- validation
def _fmt_len(v):
    return f"{v * 1e3:.4g} mm"


def _resolve_function(f):
    if callable(f):
        return f
    if not isinstance(f, str) or ":" not in f:
        raise ValueError(f"assignment.function: {f!r} must be a callable or 'module:name'")
    mod, attr = f.split(":", 1)
    try:
        obj = importlib.import_module(mod)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"assignment.function: cannot import {f!r} ({exc})") from None
    if not callable(obj):
        raise ValueError(f"assignment.function: {f!r} is not callable")
    return obj


def _phase(raw_phase, i):
    if not isinstance(raw_phase, dict):
        raise ValueError(f"phases[{i}]: expected a table of phase parameters, got {raw_phase!r}")
    name = str(raw_phase.get("name", f"phase{i}"))
    unknown = sorted(set(raw_phase) - set(PHASE_KEYS))
    if unknown:
        raise ValueError(f"phase {name!r}: unknown parameter(s) {unknown}; known: {sorted(PHASE_KEYS)}")
    vals = {}
    for key in ("rmin", "rmax", "density"):
        if key not in raw_phase:
            raise ValueError(f"{key}: missing ({PHASE_KEYS[key].doc}) in phase {name!r}")
        try:
            vals[key] = PHASE_KEYS[key].parse(raw_phase[key])
        except ValueError as exc:
            raise ValueError(f"{exc} (phase {name!r})") from None
    if vals["rmin"] > vals["rmax"]:
        raise ValueError(f"rmin: {_fmt_len(vals['rmin'])} is larger than rmax {_fmt_len(vals['rmax'])} "
                         f"(phase {name!r})")  # fmt: skip
    try:
        given = Material({k: raw_phase[k] for k in FLAT_JOINT if k in raw_phase})
    except ValueError as exc:
        raise ValueError(f"{exc} (phase {name!r})") from None
    missing = [k for k, p in FLAT_JOINT.items() if p.required and k not in given]
    if missing:
        raise ValueError(f"missing flat-joint parameter {missing[0]} ({FLAT_JOINT[missing[0]].doc}) (phase {name!r})")
    fj = {k: given.get(k, p.default) for k, p in FLAT_JOINT.items()}
    return Phase(name=name, rmin=vals["rmin"], rmax=vals["rmax"], density=vals["density"], fj=fj)


def check_top(raw):
    """ValueError for a raw configuration that is not a table or has unknown top-level keys."""
    if not isinstance(raw, dict):
        raise ValueError(f"configuration: expected a table, got {type(raw).__name__}")
    unknown = sorted(set(raw) - {"specimen", "genesis", "phases", "assignment", "preset", "set", *TOP_KEYS})
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} at the top level; known tables: specimen, genesis, "
                         f"phases, assignment, set; keys: preset, method, seed")  # fmt: skip
    for table in ("specimen", "genesis", "assignment", "set"):
        if table in raw and not isinstance(raw[table], dict):
            raise ValueError(f"{table}: expected a table, got {raw[table]!r}")
    if "phases" in raw and not isinstance(raw["phases"], list):
        raise ValueError(f"phases: expected a list of tables ([[phases]]), got {raw['phases']!r}")


def parse_seed(seed):
    """A packing seed as an int in [0, 2^63 - 1] (ValueError otherwise); text and whole floats are read too."""
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        seed = int(seed)  # exact: no detour through a float
        if not 0 <= seed <= INT64_MAX:
            raise ValueError(f"seed: {seed} is outside [0, 2^63 - 1]")
        return seed
    try:
        return SEED.parse(seed)
    except ValueError:
        raise ValueError(f"seed: {seed!r} is not a whole number in [0, 2^63 - 1]") from None


def validate(raw, seed=None, preset=None):
    """Check a raw configuration and return a :class:`GenesisConfig` (ValueError naming the field)."""
    check_top(raw)
    for table, keys in (("specimen", SPECIMEN_KEYS), ("genesis", GENESIS_KEYS), ("assignment", ASSIGNMENT_KEYS)):
        sub = raw.get(table, {}) or {}
        if not isinstance(sub, dict):
            raise ValueError(f"{table}: expected a table, got {sub!r}")
        bad = sorted(set(sub) - set(keys))
        if bad:
            raise ValueError(f"unknown parameter(s) {bad} in [{table}]; known: {sorted(keys)}")
    method = str(raw.get("method", "pack"))
    if method not in METHODS:
        raise ValueError(f"method: {method!r} is not one of {list(METHODS)}")
    seed = parse_seed(raw.get("seed", SEED.default) if seed is None else seed)

    sp = raw.get("specimen", {}) or {}
    shape = SPECIMEN_KEYS["shape"].parse(str(sp.get("shape", "rectangle")))
    if "width" not in sp:
        raise ValueError("width: missing (specimen width or disk diameter)")
    width = SPECIMEN_KEYS["width"].parse(sp["width"])
    if shape == "disk":
        height = width
    else:
        if "height" not in sp:
            raise ValueError("height: missing (specimen height)")
        height = SPECIMEN_KEYS["height"].parse(sp["height"])

    gen = {}
    given = raw.get("genesis", {}) or {}
    for key, p in GENESIS_KEYS.items():
        v = given.get(key, p.default)
        if key == "contact_rule" and callable(v):
            gen[key] = v  # a Python rule(params_p, params_q) -> dict
        else:
            gen[key] = None if v is None else p.parse(v)

    raw_phases = raw.get("phases") or []
    if not raw_phases:
        raise ValueError("phases: no phase given (need radii, density and flat-joint parameters)")
    phases = [_phase(p, i) for i, p in enumerate(raw_phases)]
    names = [p.name for p in phases]
    if len(set(names)) != len(names):
        raise ValueError(f"phases: names must be unique, got {names}")

    dmax = 2.0 * max(p.rmax for p in phases)
    small = min(width, height)
    if small < MIN_DIAMETERS * dmax:
        side = "width" if width <= height else "height"
        raise ValueError(f"{side}: the specimen ({_fmt_len(small)}) is smaller than {MIN_DIAMETERS} ball diameters "
                         f"({_fmt_len(MIN_DIAMETERS * dmax)}); make it larger or the balls smaller")  # fmt: skip

    cfg = GenesisConfig(method=method, shape=shape, width=width, height=height, phases=phases,
                        assignment=Assignment(), seed=seed, preset=preset or raw.get("preset"), **gen)  # fmt: skip
    cfg.assignment = _assignment(raw.get("assignment", {}) or {}, cfg)
    return cfg


def _assignment(a, cfg):
    n = len(cfg.phases)
    kind = ASSIGNMENT_KEYS["kind"].parse(str(a.get("kind", "single" if n == 1 else "random")), "assignment.")
    out = Assignment(kind=kind)
    if kind == "single":
        if n != 1:
            raise ValueError(f"assignment.kind: 'single' needs exactly one phase, got {n} "
                             f"(use random, rods or function)")  # fmt: skip
    elif kind == "random":
        fr = a.get("fractions")
        if fr is None:
            raise ValueError("assignment.fractions: missing (area fraction of each phase)")
        if isinstance(fr, str):
            fr = [s for s in fr.replace(";", ",").split(",") if s.strip()]
        try:
            fr = [parse_quantity(f, "dimensionless", "assignment.fractions") if isinstance(f, str) else float(f)
                  for f in fr]  # fmt: skip
        except TypeError:
            raise ValueError(f"assignment.fractions: {a.get('fractions')!r} is not a list of numbers") from None
        if len(fr) != n:
            raise ValueError(f"assignment.fractions: {len(fr)} values for {n} phases")
        if any((not math.isfinite(f)) or f < 0 for f in fr) or abs(sum(fr) - 1.0) > 1e-6:
            raise ValueError(f"assignment.fractions: {fr} must be >= 0 and sum to 1")
        out.fractions = [float(f) for f in fr]
    elif kind == "rods":
        if n < 2:
            raise ValueError("assignment.kind: 'rods' needs two phases (matrix = phase 0, inclusion)")
        out.phase = cfg.phase_index(a.get("phase", 1))
        if out.phase == 0:
            raise ValueError("assignment.phase: the inclusion phase must not be phase 0 (the matrix)")
        p0 = cfg.phases[0]
        keys = ASSIGNMENT_KEYS
        length, width = a.get("length"), a.get("width")
        out.length = 0.4 * cfg.width if length is None else keys["length"].parse(length, "assignment.")
        out.width = 3.0 * (p0.rmin + p0.rmax) if width is None else keys["width"].parse(width, "assignment.")
        out.angle = keys["angle"].parse(a.get("angle", 0.0), "assignment.")
        out.fraction = keys["fraction"].parse(a.get("fraction", 0.15), "assignment.")
    else:
        if a.get("function") is None:
            raise ValueError("assignment.function: missing ('module:name' of f(x, y) -> phase index array)")
        out.function = _resolve_function(a["function"])
    return out
