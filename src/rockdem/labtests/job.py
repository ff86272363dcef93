"""A lab-test job: the test, optionally its half-speed rate check, its run file.

:func:`run_labtest` runs one test on a specimen and writes one run file
(:mod:`rockdem.io.runfile`); :func:`resume` finishes a run file left by a
killed job from its last checkpoint, bit-identically.

With ``check_rate`` the same test runs again at half the speed after the main
one (specimens-and-tests.md 2.5); the summary then gains
``<peak>_half_speed_pa`` and ``rate_change`` (relative change of the peak
stress, half speed minus full, over full).
"""

import math
import time
from datetime import UTC, datetime

from .._version import __version__
from .compression import CompressionTest
from .params import full_test_params, split_parameters
from .tension import TensionTest

TESTS = {"ucs": CompressionTest, "tension": TensionTest}
PEAK_KEY = {"ucs": "ucs_pa", "tension": "tensile_pa"}


def _clean(obj):
    """JSON-safe copy: NaN/inf -> None, numpy scalars -> Python."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


class Job:
    """One test (and its rate check) with its run file.

    Attributes: test ("ucs" | "tension"), main (the LabTest), rate (the half-speed
    LabTest or None), path (run file or None), phase (index of the running test),
    info (provenance: specimen path, hash, seed, code version, created).
    """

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
    def labels(self):
        return ["main", "rate_check"][: len(self.tests)]

    @property
    def complete(self):
        return all(t.result is not None for t in self.tests)

    def checkpoint(self):
        if self.path is None:
            return
        from ..io.runfile import write_run

        write_run(self.path, self, checkpoint=True)
        if self.on_checkpoint is not None:
            self.on_checkpoint(self)

    def run(self, progress=None, on_checkpoint=None, on_warning=None):
        """Run the unfinished tests in order, checkpointing; then write the complete run file."""
        self.on_checkpoint = on_checkpoint
        for i, t in enumerate(self.tests):
            self.phase = i
            t.on_warning = on_warning
            if t.result is None:
                t.run(checkpoint=self.checkpoint, progress=progress)
        if self.path is not None:
            from ..io.runfile import write_run

            write_run(self.path, self, checkpoint=False)
        return self.summary()

    def summary(self):
        """The result dict printed by ``rockdem ucs|tension --json`` (NaN as None)."""
        out = dict(self.main.result["summary"])
        if self.rate is not None and self.rate.result is not None:
            key = PEAK_KEY[self.test]
            full, half = out[key], self.rate.result["summary"][key]
            out[key.replace("_pa", "_half_speed_pa")] = half
            out["rate_change"] = (half - full) / full if full else math.nan
        return _clean(out)


def run_labtest(test, specimen, params=None, material=None, *, out=None, check_rate=False, specimen_info=None,
                progress=None, on_checkpoint=None, on_warning=None):  # fmt: skip
    """Run a compression ("ucs") or direct tension ("tension") test; returns the finished :class:`Job`.

    Args:
        specimen: a Specimen (unchanged by the test).
        params: test parameters {name: value} (rockdem.labtests.params.TEST_PARAMS; units allowed).
        material: flat-joint overrides {fj_*: value} for this run.
        out: run-file path (None: keep everything in memory, no checkpoints).
        check_rate: also run at half the speed and report the change of the peak.
        specimen_info: provenance stored in the run file (path, hash, seed, ...).
        progress: callable(dict) after every sample; on_checkpoint: callable(job)
            after every checkpoint written; on_warning: callable(str).
    """
    if test not in TESTS:
        raise ValueError(f"test: {test!r} is not one of {sorted(TESTS)}")
    p = full_test_params(params)
    tp, material = split_parameters(material)
    if tp:
        raise ValueError(f"material: {sorted(tp)} are test parameters, not flat-joint parameters")
    info = {
        "code_version": __version__,
        "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "specimen_hash": specimen.content_hash(),
        "seed": specimen.meta.get("seed") if isinstance(specimen.meta, dict) else None,
        **(specimen_info or {}),
    }
    cls = TESTS[test]
    main = cls(specimen, p, material, specimen_info=info)
    rate = None
    if check_rate:
        rate = cls(specimen, {**p, "speed": 0.5 * p["speed"]}, material, specimen_info=info)
    job = Job(test, main, rate, path=out, info=info)
    t0 = time.perf_counter()
    job.run(progress=progress, on_checkpoint=on_checkpoint, on_warning=on_warning)
    job.info["job_seconds"] = time.perf_counter() - t0
    return job


def resume(path, progress=None, on_checkpoint=None, on_warning=None):
    """Finish the job of run file ``path`` from its last checkpoint; returns the :class:`Job`.

    A run file that is already complete is read, not rerun (``job.main`` is then
    None and ``job.summary()`` comes from the file): see :func:`rockdem.io.runfile.read_summary`.
    """
    from ..io.runfile import load_job

    job = load_job(path)
    if job.complete:
        return job
    job.run(progress=progress, on_checkpoint=on_checkpoint, on_warning=on_warning)
    return job
