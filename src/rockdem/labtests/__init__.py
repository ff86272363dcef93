"""Laboratory tests on a specimen: unconfined compression and direct tension.

    from rockdem.labtests import compression_test, tension_test
    job = compression_test(specimen, out="run.h5", speed="5mm/s", fj_ten="5MPa")
    job.summary()            # the dict `rockdem ucs --json` prints
    job.main.series_arrays() # the time series; job.main.result: macro properties, stages, ...

See :mod:`rockdem.labtests.base` (the loop), :mod:`.compression`, :mod:`.tension`,
:mod:`.params` (parameter names and defaults) and docs/labtests.md.
"""

from .compression import CompressionTest
from .job import Job, resume, run_labtest
from .params import TEST_PARAMS, full_test_params, load_material, split_parameters
from .tension import TensionTest


def _split(kwargs):
    test, fj = split_parameters(kwargs)
    return test, fj


def compression_test(specimen, *, out=None, check_rate=False, material=None, progress=None, specimen_info=None,
                     **parameters):  # fmt: skip
    """Unconfined compression; ``parameters``: test parameters and fj_* overrides (units allowed)."""
    test, fj = _split(parameters)
    return run_labtest("ucs", specimen, test, {**(material or {}), **fj}, out=out, check_rate=check_rate,
                       progress=progress, specimen_info=specimen_info)  # fmt: skip


def tension_test(specimen, *, out=None, check_rate=False, material=None, progress=None, specimen_info=None,
                 **parameters):  # fmt: skip
    """Direct tension; ``parameters``: test parameters and fj_* overrides (units allowed)."""
    test, fj = _split(parameters)
    return run_labtest("tension", specimen, test, {**(material or {}), **fj}, out=out, check_rate=check_rate,
                       progress=progress, specimen_info=specimen_info)  # fmt: skip


__all__ = [
    "TEST_PARAMS",
    "CompressionTest",
    "Job",
    "TensionTest",
    "compression_test",
    "full_test_params",
    "load_material",
    "resume",
    "run_labtest",
    "split_parameters",
    "tension_test",
]  # fmt: skip
