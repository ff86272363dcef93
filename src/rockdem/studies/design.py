"""What a study runs: a base specimen (a saved file, or a genesis config), a grid, seeds, tests.

A :class:`StudyDesign` expands into *points*: one per grid combination and packing seed. Each
point has a material id (``m003``: the combination, the same for every seed), its seed, the
genesis overrides that make its specimen, the flat-joint overrides and the test parameters of
its lab tests. Points whose genesis part and seed agree share one specimen (``specimen_id``:
a hash of the validated genesis configuration). A study with Brazilian tests on a genesis
configuration makes a second specimen per point for them, a disk (``disk_specimen``): the preset
``P-disk`` where there is one (thesis-calibration -> thesis-calibration-disk, the mortar's
cylinders), else the base configuration made as a disk of diameter its width, with the point's
genesis overrides and seed (as ``rockdem calibrate --brazilian --preset P`` makes it). Everything is validated by
:meth:`StudyDesign.check` before any work: every distinct specimen configuration is built
(names, ranges, rods that must fit, sizes), the seeds must not repeat.
"""

import copy
import hashlib
import json
from dataclasses import dataclass, field

from ..genesis.config import apply_set, check_top, merge_raw, validate
from ..genesis.pack import size_problem
from ..genesis.phases import position_rule
from ..genesis.presets import preset_names, preset_raw
from .grid import Grid, kind_of

TESTS = ("ucs", "tension", "brazilian", "biaxial")


def parse_tests(text):
    tests = [t.strip() for t in (text.split(",") if isinstance(text, str) else text) if str(t).strip()]
    bad = [t for t in tests if t not in TESTS]
    if not tests or bad:
        raise ValueError(f"--tests: {text!r}; use a comma-separated subset of {','.join(TESTS)}")
    return tuple(dict.fromkeys(tests))


def base_raw(base):
    """The raw genesis configuration of ``base``: a preset name or a raw table (a copy)."""
    if isinstance(base, str):
        if base not in preset_names():
            raise ValueError(f"--preset: unknown preset {base!r}; known: {', '.join(preset_names())}")
        return preset_raw(base)
    check_top(base)
    raw = copy.deepcopy(base)
    if raw.get("preset"):
        raw = merge_raw(preset_raw(raw.pop("preset")), raw)
    return raw


@dataclass
class Point:
    """One simulation group of a study: a material (grid combination) on one packing."""

    material: str
    seed: object
    genesis: dict
    fj: dict
    test: dict
    specimen: str = None  # specimen id (hash), or "specimen" for a study on one saved file
    disk_specimen: str = None  # the Brazilian test's disk (specimen id), when the study runs Brazilian tests
    values: dict = field(default_factory=dict)  # the grid values of the point (as in the table)

    @property
    def id(self):
        return self.material if self.seed is None else f"{self.material}-s{self.seed}"


@dataclass
class StudyDesign:
    """A study's definition (JSON-ready through :meth:`to_dict`).

    Attributes:
        kind: "parametric" | "heterogeneous" | "lineation" | "envelope" | "grid" (labels the report;
            "envelope" adds the strength-envelope fit, rockdem.studies.envelope).
        grid: the :class:`~rockdem.studies.grid.Grid`.
        tests: the lab tests of each point ("ucs", "tension", "brazilian", "biaxial").
        base: the genesis configuration specimens are made from (a preset name or a raw
            table), or None for a study on one saved specimen.
        seeds: the packing seeds (replicates); [None] for a study on one saved specimen.
        x: the grid name the report plots against (None: the standard parametric figures).
    """

    kind: str
    grid: Grid
    tests: tuple
    base: object = None
    seeds: list = field(default_factory=lambda: [None])
    x: str = None

    def __post_init__(self):
        self.tests = parse_tests(self.tests)
        if self.grid.seeds is not None:
            if self.seeds not in ([None], None) and list(self.seeds) != self.grid.seeds:
                raise ValueError("give the seeds once: in the grid or with --seeds")
            self.seeds = self.grid.seeds
        if self.base is None:
            genesis = self.grid.names("genesis")
            if genesis:
                raise ValueError(f"grid: {genesis} change the specimen, but the study runs on one saved specimen "
                                 "(--specimen); give a --preset or a [study] preset instead")  # fmt: skip
            if self.seeds not in ([None], None):
                raise ValueError("--seeds: replicate packings need a genesis configuration (--preset), not one "
                                 "saved specimen")  # fmt: skip
            self.seeds = [None]
        elif self.seeds in ([None], None):
            self.seeds = [1]

    # ------------------------------------------------------------ points
    def genesis_raw(self, overrides, seed):
        raw = base_raw(self.base)
        for k, v in overrides.items():
            apply_set(raw, k, v)
        raw["seed"] = seed
        return raw

    def genesis_config(self, overrides, seed):
        """The validated :class:`~rockdem.genesis.config.GenesisConfig` of a point's specimen."""
        preset = self.base if isinstance(self.base, str) else None
        return validate(merge_raw(None, self.genesis_raw(overrides, seed)), preset=preset)

    @property
    def disk_preset(self):
        """The preset of the Brazilian tests' disk: ``P-disk`` where there is one, else the base preset P (made as a
        disk); None for a base that is not a preset name."""
        if not isinstance(self.base, str):
            return None
        return f"{self.base}-disk" if f"{self.base}-disk" in preset_names() else self.base

    def disk_raw(self, overrides, seed):
        """The raw configuration of a point's Brazilian disk (module docstring)."""
        disk = self.disk_preset
        raw = base_raw(disk if disk is not None else self.base)
        if raw.get("specimen", {}).get("shape", "rectangle") != "disk":
            raw.setdefault("specimen", {})["shape"] = "disk"  # diameter = the base's width
        for k, v in overrides.items():
            apply_set(raw, k, v)
        raw["seed"] = seed
        return raw

    def disk_config(self, overrides, seed):
        return validate(merge_raw(None, self.disk_raw(overrides, seed)), preset=self.disk_preset)

    @property
    def needs_disk(self):
        """Whether the points get a separate disk specimen (Brazilian tests on a genesis configuration whose own
        specimen is not a disk)."""
        if "brazilian" not in self.tests or self.base is None:
            return False
        return base_raw(self.base).get("specimen", {}).get("shape", "rectangle") != "disk"

    def points(self):
        """Every point, material by material, seed by seed."""
        out = []
        disk = self.needs_disk
        for i, values in enumerate(self.grid.points()):
            gen = {k: v for k, v in values.items() if kind_of(k) == "genesis"}
            fj = {k: v for k, v in values.items() if kind_of(k) == "material"}
            test = {k: v for k, v in values.items() if kind_of(k) == "test"}
            for seed in self.seeds:
                p = Point(material=f"m{i:03d}", seed=seed, genesis=gen, fj=fj, test=test, values=values)
                p.specimen = "specimen" if self.base is None else specimen_id(self.genesis_config(gen, seed))
                if disk:
                    p.disk_specimen = specimen_id(self.disk_config(gen, seed))
                out.append(p)
        return out

    def check(self, force=False):
        """Validate every specimen configuration before any work (ValueError naming the key)."""
        if self.base is None:
            return
        seen = set()
        configs = [self.genesis_config] + ([self.disk_config] if self.needs_disk else [])
        for values in self.grid.points():
            gen = {k: v for k, v in values.items() if kind_of(k) == "genesis"}
            for seed in self.seeds:
                key = json.dumps([gen, seed], sort_keys=True, default=str)
                if key in seen:
                    continue
                seen.add(key)
                for make in configs:
                    try:
                        cfg = make(gen, seed)
                        position_rule(cfg, cfg.seed)  # rods that cannot be placed fail here, not in a worker
                    except ValueError as exc:
                        where = ", ".join(f"{k} = {v!r}" for k, v in gen.items())
                        disk = " (the Brazilian disk)" if make != self.genesis_config else ""
                        raise ValueError(f"{exc}{disk}{f' (at {where})' if where else ''}") from None
                    problem = "" if force else size_problem(cfg)
                    if problem:
                        raise ValueError(problem + " (or force it: --force)")

    # ------------------------------------------------------------ files
    def to_dict(self):
        return {"kind": self.kind, "grid": self.grid.to_dict(), "tests": list(self.tests), "base": self.base,
                "seeds": self.seeds, "x": self.x}  # fmt: skip

    @classmethod
    def from_dict(cls, d):
        self = cls.__new__(cls)
        self.kind, self.grid, self.tests = d["kind"], Grid.from_dict(d["grid"]), tuple(d["tests"])
        self.base, self.seeds, self.x = d.get("base"), list(d.get("seeds") or [None]), d.get("x")
        return self


def specimen_id(cfg):
    """A name for the specimen of a genesis configuration: 'g' + 12 hex digits of its parameters' hash."""
    text = json.dumps(cfg.to_dict(), sort_keys=True, default=repr)
    return "g" + hashlib.sha256(text.encode()).hexdigest()[:12]


def grid_design(path, seeds=None, force=False):
    """(StudyDesign, saved specimen or None) of a grid file with a [study] table.

    [study] keys: ``preset`` (a genesis preset) or ``config`` (a genesis TOML file, relative to
    the grid file) or ``specimen`` (a saved specimen: no genesis keys or seeds then); ``tests``
    (default ["ucs"]); ``seeds``; ``x`` (the grid name the report plots against).
    """
    from pathlib import Path

    from .grid import read_toml

    grid, study = Grid.from_toml(path, force=force)
    unknown = sorted(set(study) - {"preset", "config", "specimen", "tests", "seeds", "x", "kind"})
    if unknown:
        raise ValueError(f"grid file {str(path)!r}: unknown [study] key(s) {unknown}; known: preset, config, "
                         "specimen, tests, seeds, x")  # fmt: skip
    given = [k for k in ("preset", "config", "specimen") if k in study]
    if len(given) != 1:
        raise ValueError(f"grid file {str(path)!r}: [study] needs one of preset, config or specimen (got {given})")
    here = Path(path).parent
    base = specimen = None
    if "preset" in study:
        base = str(study["preset"])
        base_raw(base)  # unknown preset: fail now
    elif "config" in study:
        base = read_toml(here / study["config"], "genesis config")
    else:
        specimen = here / study["specimen"]
    if seeds is not None and (study.get("seeds") is not None or grid.seeds is not None):
        raise ValueError("give the seeds once: in the grid file or with --seeds")
    s = seeds if seeds is not None else (study.get("seeds") or grid.seeds)
    from .grid import parse_seeds

    s = parse_seeds(s, "[study] seeds") if s is not None else None
    x = study.get("x") or next(iter(grid.axes), None) if grid.names("genesis") else study.get("x")
    design = StudyDesign(str(study.get("kind", "grid")), grid, study.get("tests", ["ucs"]), base=base,
                         seeds=s or ([1] if base is not None else [None]), x=x)  # fmt: skip
    return design, specimen
