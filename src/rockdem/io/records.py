"""Plain records of a lab-test run: what a test hands to the run file, and what readers get back.

The lab tests (:mod:`rockdem.labtests`) build these; :mod:`rockdem.io.runfile` writes and
reads them; the report, the VTK export and ``rockdem resume`` read them. They hold
arrays, numbers and JSON-ready dicts only (layout and units: docs/run-file.md), so
``io`` needs nothing from the tests.
"""

from dataclasses import dataclass, field


@dataclass
class TestRecord:
    """One test of a run (the main test, or its half-speed rate check).

    Attributes:
        test: "ucs" | "tension" | "brazilian" | "biaxial".
        series: {column: (n,) or (n, 2, 2) array}, one row per sample (/series).
        units: {column: unit text}.
        cracks: {field: (K,) array} crack records (/cracks), with ``strain_test``.
        geometry: {name: array or number} (/geometry; arrays become datasets).
        state: the driver's JSON-ready state (stop reason, peak, warnings, ...).
        parameters: test parameters in SI; material: the flat-joint overrides of the run.
        snapshots: [{"attrs": {label, step, time, sample}, name: array, ...}] in the
            order taken (/snapshots).
        analysis: None while running; then {"macro", "macro_circle": dicts, "stages":
            [dict], "fragments": {"sizes", "labels", "count"}, "rosette": {name: array},
            "checks": dict, "crack_counts_check": bool, "summary": dict}.
        checkpoint: None, or {"sim": {name: array}, "driver": {name: array},
            "scalars": JSON-ready dict, "class": name} to continue bit-identically.
    """

    test: str
    series: dict
    units: dict
    cracks: dict
    geometry: dict
    state: dict
    parameters: dict
    material: dict
    snapshots: list = field(default_factory=list)
    analysis: dict = None
    checkpoint: dict = None

    def snapshot(self, label):
        """The snapshot with this label (KeyError if there is none)."""
        for s in self.snapshots:
            if s["attrs"]["label"] == label:
                return s
        raise KeyError(label)

    @property
    def labels(self):
        return [s["attrs"]["label"] for s in self.snapshots]


@dataclass
class RunRecord:
    """A run file's content.

    Attributes:
        test: "ucs" | "tension" | "brazilian" | "biaxial"; status: "running" (a checkpoint) | "complete".
        info: provenance (specimen path and hash, seed, code version, created, times).
        summary: the result printed by ``--json`` (complete runs), else None.
        warnings: every warning of the run's tests (text).
        specimen: {"radius", "density", "bond_a", "bond_b", "bond_rbar", "bond_nr"[, "phase"]:
            arrays; "n_balls", "n_bonds", "width", "height", "h0": numbers}.
        flat_joint: {fj_*: (F,) array} the per-joint parameters used.
        main: the test; rate_check: the half-speed test or None.
        phase: index of the test a checkpoint was written in (0 main, 1 rate check).
    """

    test: str
    status: str
    info: dict
    summary: dict
    warnings: list
    specimen: dict
    flat_joint: dict
    main: TestRecord
    rate_check: TestRecord = None
    phase: int = 0

    @property
    def complete(self):
        return self.status == "complete"

    @property
    def tests(self):
        return [t for t in (self.main, self.rate_check) if t is not None]
