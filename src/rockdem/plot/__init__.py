"""Figures of a lab test from Python, each returned as a :class:`matplotlib.figure.Figure`.

    import rockdem as rd
    job = rd.compression_test(rd.make_specimen("small", seed=1), fj_coh="10MPa")
    fig = rd.plot.stress_strain(job)     # shown inline in a notebook; fig.savefig("ss.png") in a script
    rd.plot.specimen("ucs.h5", colour="fragment")

``run`` is a job (:func:`rockdem.compression_test`, :func:`rockdem.tension_test`), a run-file
path, or a :class:`~rockdem.io.records.RunRecord`. The figures are the report's
(:mod:`rockdem.plot.report`, one home for each: this module only picks them). Importing
this package loads no plotting library; the first figure does.

Modules: :mod:`.labtest` (figures from arrays), :mod:`.report` (the run report),
:mod:`.viewer` (the run viewer page), :mod:`.study` (study figures).
"""

import os


def run_data(run):
    """The report's data dict (:func:`rockdem.plot.report.report_data`) of a job, run-file path or RunRecord."""
    from ..io.records import RunRecord
    from .report import read_report_data, report_data

    if isinstance(run, (str, os.PathLike)):
        return read_report_data(run)
    if isinstance(run, RunRecord):
        return report_data(run)
    record = getattr(run, "record", None)
    if callable(record):  # a Job: its record in memory (snapshots included)
        return report_data(record(), getattr(run, "path", None))
    if getattr(run, "path", None) is not None:  # a FinishedJob: read again, with the snapshots
        return read_report_data(run.path)
    raise TypeError(f"expected a job, a run-file path or a RunRecord, got {type(run).__name__}")


def _figure(run, name):
    from .report import report_figure

    got = report_figure(run_data(run), name)
    if got is None:
        raise ValueError(f"the run has nothing to draw for {name!r} (no series or no snapshots)")
    return got[0]


def stress_strain(run):
    """Stress against axial strain [%] with the crack counts by mode and the crack-development stages."""
    return _figure(run, "stress_strain")


def specimen(run, colour="cracks"):
    """The specimen at the end: ``colour`` "cracks" (cracks by mode on grey balls), "fragment" or "radius"
    (radius: at the start)."""
    names = {"cracks": "specimen_cracks", "fragment": "fragments", "radius": "specimen_radius"}
    if colour not in names:
        raise ValueError(f"colour: {colour!r}; use one of {', '.join(names)}")
    return _figure(run, names[colour])


def principal_stress(run):
    """Per-ball principal stresses at the peak [MPa], compression positive."""
    return _figure(run, "principal_stress")


def rosette(run):
    """Polar histogram of the crack orientations, by mode."""
    return _figure(run, "rosette")


__all__ = ["principal_stress", "rosette", "run_data", "specimen", "stress_strain"]
