"""A lab-test job: the test, optionally its half-speed rate check, its run file.

:func:`run_labtest` runs one test on a specimen and writes one run file
(:mod:`rockdem.io.runfile`); :func:`resume` finishes a run file left by a killed job
from its last checkpoint, bit-identically.

With ``check_rate`` the same test runs again at half the speed after the main one
(docs/model.md 7.5); the summary then gains ``<peak>_half_speed_pa`` and
``rate_change`` (relative change of the peak stress, half speed minus full, over full).
"""

import math
import time
from datetime import UTC, datetime

from .._version import __version__
from ..engine import SimulationBlowup
from ..io.jsontext import json_safe
from ..io.locks import output_lock
from ..io.records import RunRecord
from ..io.runfile import RunFileError, read_run, write_run
from ..model.params import Material
from .biaxial import BiaxialTest
from .brazilian import BrazilianTest
from .compression import CompressionTest
from .params import TestParams
from .tension import TensionTest

TESTS = {"ucs": CompressionTest, "tension": TensionTest, "brazilian": BrazilianTest, "biaxial": BiaxialTest}
PEAK_KEY = {"ucs": "ucs_pa", "tension": "tensile_pa", "brazilian": "brazilian_pa", "biaxial": "peak_deviatoric_pa"}


def with_rate_change(test, summary, half):
    """``summary`` plus the half-speed peak and ``rate_change`` = (half - full) / full."""
    out = dict(summary)
    key = PEAK_KEY[test]
    full, h = out[key], half[key]
    out[key.replace("_pa", "_half_speed_pa")] = h
    out["rate_change"] = (h - full) / full if full else math.nan
    return out


class Job:
    """One test (and its rate check) with its run file.

    Attributes: test ("ucs" | "tension" | "brazilian" | "biaxial"), main (the LabTest), rate (the half-speed
    LabTest or None), path (run file or None), phase (index of the running test),
    info (provenance: specimen path, hash, seed, code version, created).
    """

    complete_on_disk = False

    def __init__(self, test, main, rate=None, path=None, info=None):
        self.test = test
        self.main = main
        self.rate = rate
        self.path = path
        self.info = dict(info or {})
        self.phase = 0
        self.on_checkpoint = None

    @property
    def tests(self):
        return [t for t in (self.main, self.rate) if t is not None]

    @property
    def complete(self):
        return all(t.result is not None for t in self.tests)

    def record(self, checkpoint=False, status=None):
        """The run as a plain :class:`~rockdem.io.records.RunRecord` (``status``: override, e.g. "failed")."""
        m = self.main
        sim = m.sim
        specimen = {"radius": sim.balls.radius, "density": sim.density, "bond_a": sim.fj.a, "bond_b": sim.fj.b,
                    "bond_rbar": sim.fj.rbar, "bond_nr": sim.fj.nr, "n_balls": sim.n, "n_bonds": int(sim.fj.a.size)}
        if sim.sj.a.size:  # a jointed specimen: the smooth joints' pairs and planes (snapshots' smooth_joint_force)
            specimen.update(smooth_a=sim.sj.a, smooth_b=sim.sj.b, smooth_normal=sim.sj.normal,
                            n_smooth=int(sim.sj.a.size))  # fmt: skip
        for k in ("width", "height", "h0"):
            specimen[k] = float(m.geom.get(k, math.nan))
        if "ball_phase" in m.geom:
            specimen["phase"] = m.geom["ball_phase"]
        if "fracture_segments" in m.geom:
            specimen["fracture_segments"] = m.geom["fracture_segments"]
            specimen["fracture_set"] = m.geom["fracture_set"]
        done = self.complete and not checkpoint
        return RunRecord(
            test=self.test, status=status or ("complete" if done else "running"), info=json_safe(self.info),
            summary=self.summary() if self.complete else None,
            warnings=[w["message"] for t in self.tests for w in t.state.warnings], specimen=specimen,
            flat_joint=dict(sim.fj_params), main=m.record(snapshots=True, checkpoint=checkpoint),
            rate_check=self.rate.record(snapshots=False, checkpoint=checkpoint) if self.rate is not None else None,
            phase=self.phase,
        )  # fmt: skip

    def checkpoint(self):
        if self.path is None:
            return
        write_run(self.path, self.record(checkpoint=True))
        if self.on_checkpoint is not None:
            self.on_checkpoint(self)

    def run(self, progress=None, on_checkpoint=None, on_warning=None):
        """Run the unfinished tests in order, checkpointing; then write the complete run file.

        The run file is locked meanwhile (a second process on it gets LockedError). A blow-up
        writes the run file with status "failed" (the record up to it, its error) and is raised.
        """
        self.on_checkpoint = on_checkpoint
        with output_lock(self.path):
            for i, t in enumerate(self.tests):
                self.phase = i
                t.on_warning = on_warning
                if t.result is None:
                    try:
                        t.run(checkpoint=self.checkpoint, progress=progress)
                    except SimulationBlowup:
                        self._write_failed(t)
                        raise
            if self.path is not None:
                write_run(self.path, self.record())
        return self.summary()

    def _write_failed(self, t):
        """The run file of a test that blew up: its record up to the blow-up, status "failed"."""
        if self.path is None:
            return
        t.take_snapshot("end")
        try:
            t.finish()
        except ValueError:  # too little of a curve to analyse
            t.result = None
        self.info["error"] = t.state.error
        write_run(self.path, self.record(status="failed"))

    def summary(self):
        """The result dict printed by ``rockdem ucs|tension|brazilian|biaxial --json`` (NaN as None)."""
        out = self.main.result["summary"]
        if self.rate is not None and self.rate.result is not None:
            out = with_rate_change(self.test, out, self.rate.result["summary"])
        return json_safe(out)

    def properties(self):
        """The macro properties as a dict (SI: Pa, strains as fractions; as :meth:`summary`)."""
        return properties_of(self)

    def to_dataframe(self):
        """The properties as a one-row pandas DataFrame (column ``test`` first); needs pandas."""
        return dataframe_of(self)


class FinishedJob:
    """A complete run file opened by :func:`resume`: nothing to run; ``summary()`` from the file."""

    complete = True
    complete_on_disk = True

    def __init__(self, path, record):
        self.path = path
        self.test = record.test
        self.record = record

    def summary(self):
        return dict(self.record.summary)

    def properties(self):
        """The macro properties as a dict (SI), from the run file."""
        return properties_of(self)

    def to_dataframe(self):
        """The properties as a one-row pandas DataFrame (column ``test`` first); needs pandas."""
        return dataframe_of(self)


def properties_of(job):
    """A finished job's macro properties: its summary (SI units: Pa, fractions; docs/labtests.md)."""
    if not job.complete:
        raise RuntimeError("the job is not finished: no properties yet (resume it first)")
    return dict(job.summary())


def dataframe_of(job):
    """A finished job's properties as a one-row pandas DataFrame."""
    try:
        import pandas as pd
    except ImportError as exc:
        raise ImportError("to_dataframe needs pandas (pip install pandas); properties() gives a dict") from exc
    return pd.DataFrame([{"test": job.test, **properties_of(job)}])


def make_job(test, specimen, params=None, material=None, *, out=None, check_rate=False, specimen_info=None,
             force=False):  # fmt: skip
    """The :class:`Job` of a lab test (a key of :data:`TESTS`: "ucs", "tension", "brazilian", "biaxial"),
    checked, not run.

    Args: as :func:`run_labtest`. Raises ValueError for bad parameters and, unless ``force``,
    for a test that is not worth starting (:meth:`LabTest.feasibility`: a loading far from
    quasi-static, a test that could not finish), with what to change in the message.
    """
    if test not in TESTS:
        raise ValueError(f"test: {test!r} is not one of {sorted(TESTS)}")
    p = TestParams.of(params or {})
    material = Material.of(material or {})
    info = {
        "code_version": __version__,
        "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "specimen_hash": specimen.content_hash(),
        "seed": specimen.meta.get("seed") if isinstance(specimen.meta, dict) else None,
        **(specimen_info or {}),
    }
    cls = TESTS[test]
    main = cls(specimen, p, material, specimen_info=info)
    rate = cls(specimen, p.replace(speed=0.5 * p["speed"]), material, specimen_info=info) if check_rate else None
    if not force:
        problems = [msg for t in (main, rate) if t is not None for msg in t.feasibility()]
        if problems:
            raise ValueError("; ".join(dict.fromkeys(problems)) + " (or force it: --force)")
    return Job(test, main, rate, path=out, info=info)


def run_labtest(test, specimen, params=None, material=None, *, out=None, check_rate=False, specimen_info=None,
                progress=None, on_checkpoint=None, on_warning=None, force=False):  # fmt: skip
    """Run a lab test ("ucs", "tension", "brazilian", "biaxial"); returns the finished :class:`Job`.

    Args:
        specimen: a Specimen (unchanged by the test).
        params: test parameters ({name: value} with units allowed, or TestParams).
        material: flat-joint overrides ({fj_*: value} or a Material) for this run.
        out: run-file path (None: keep everything in memory, no checkpoints).
        check_rate: also run at half the speed and report the change of the peak.
        specimen_info: provenance stored in the run file (path, hash, seed, ...).
        progress: callable(dict) after every sample; on_checkpoint: callable(job)
            after every checkpoint written; on_warning: callable(str).
        force: start a test :func:`make_job` would refuse (far from quasi-static, too long).
    """
    job = make_job(test, specimen, params, material, out=out, check_rate=check_rate, specimen_info=specimen_info,
                   force=force)  # fmt: skip
    t0 = time.perf_counter()
    job.run(progress=progress, on_checkpoint=on_checkpoint, on_warning=on_warning)
    job.info["job_seconds"] = time.perf_counter() - t0
    return job


def load_job(path):
    """The job saved in run file ``path``: a :class:`Job` at its checkpoint, or a :class:`FinishedJob`."""
    rec = read_run(path, snapshots=False, checkpoint=True)
    if rec.status == "failed":
        raise RunFileError(f"run file {str(path)!r} is of a run that failed ({rec.info.get('error', 'no message')}); "
                           "it cannot be resumed")  # fmt: skip
    if rec.complete:
        if rec.summary is None:
            raise RunFileError(f"run file {str(path)!r} is damaged: it is complete but has no summary")
        return FinishedJob(path, rec)
    if rec.main.checkpoint is None:
        raise RunFileError(f"run file {str(path)!r} is not complete and has no checkpoint to resume from "
                           "(run with checkpoint_every > 0)")  # fmt: skip
    cls = TESTS[rec.test]
    main = cls.from_checkpoint(rec.main.checkpoint)
    rate = cls.from_checkpoint(rec.rate_check.checkpoint) if rec.rate_check is not None else None
    job = Job(rec.test, main, rate, path=path, info=rec.info)
    job.phase = rec.phase
    return job


def resume(path, progress=None, on_checkpoint=None, on_warning=None):
    """Finish the job of run file ``path`` from its last checkpoint; returns the job.

    A run file that is already complete is read, not rerun (a :class:`FinishedJob`).
    """
    job = load_job(path)
    if job.complete:
        return job
    job.run(progress=progress, on_checkpoint=on_checkpoint, on_warning=on_warning)
    return job
