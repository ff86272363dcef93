"""One study simulation: a lab test on the study's specimen with the task's material.

A run file left at a checkpoint by a killed worker (status "running") is resumed
from there (bit-identical to an uninterrupted run) instead of started again.
"""

from pathlib import Path

# Study runs checkpoint every this many steps, so a killed worker loses at most this much.
CHECKPOINT_EVERY = 20000


def simulate(task):
    """Run ``task`` (see rockdem.studies.tasks); returns the test's summary dict."""
    from ..io.runfile import RunFileError, read_summary
    from ..io.specimen_file import load_specimen
    from ..labtests import resume, run_labtest, split_parameters

    run_file = Path(task["run_file"])
    if run_file.exists():
        try:
            status = read_summary(run_file)[0]
        except (RunFileError, OSError, KeyError):
            status = None  # unreadable: start again (the file is replaced atomically)
        if status in ("running", "complete"):
            return resume(run_file).summary()
    test_params, fj = split_parameters(task["material"])
    test_params.setdefault("checkpoint_every", CHECKPOINT_EVERY)
    spec = load_specimen(task["specimen"])
    job = run_labtest(task["test"], spec, test_params, fj, out=run_file,
                      specimen_info={"specimen_path": str(task["specimen"])})  # fmt: skip
    return job.summary()
