"""Laboratory tests on a specimen: unconfined compression, direct tension, Brazilian, biaxial (docs/labtests.md).

    from rockdem.labtests import compression_test, tension_test, brazilian_test, biaxial_test
    job = compression_test(specimen, out="run.h5", speed="5mm/s", fj_ten="5MPa")
    job.summary()            # the dict `rockdem ucs --json` prints
    job.main.series_arrays() # the time series; job.main.result: macro properties, stages, ...

Modules: :mod:`.driver` (the loop), :mod:`.recorders` (sampling, snapshots,
checkpoints, progress, warnings, stop rules), :mod:`.analysis` (results of a record),
:mod:`.geometry`, :mod:`.compression`, :mod:`.tension`, :mod:`.brazilian`, :mod:`.biaxial`, :mod:`.job` (run files,
resume), :mod:`.params` (the TEST schema).
"""

from ..model.params import Material, load_material
from .biaxial import BiaxialTest
from .brazilian import BrazilianTest
from .compression import CompressionTest
from .job import FinishedJob, Job, load_job, resume, run_labtest
from .params import TEST, TestParams, split_parameters
from .tension import TensionTest


def _run(test, specimen, out, check_rate, material, progress, specimen_info, parameters):
    params, fj = split_parameters(parameters)
    mat = Material({**dict(material or {}), **fj})
    return run_labtest(test, specimen, TestParams(params), mat, out=out, check_rate=check_rate, progress=progress,
                       specimen_info=specimen_info)  # fmt: skip


def compression_test(specimen, *, out=None, check_rate=False, material=None, progress=None, specimen_info=None,
                     **parameters):  # fmt: skip
    """Unconfined compression; ``parameters``: test parameters and fj_* overrides (units allowed)."""
    return _run("ucs", specimen, out, check_rate, material, progress, specimen_info, parameters)


def tension_test(specimen, *, out=None, check_rate=False, material=None, progress=None, specimen_info=None,
                 **parameters):  # fmt: skip
    """Direct tension; ``parameters``: test parameters and fj_* overrides (units allowed)."""
    return _run("tension", specimen, out, check_rate, material, progress, specimen_info, parameters)


def brazilian_test(specimen, *, out=None, check_rate=False, material=None, progress=None, specimen_info=None,
                   **parameters):  # fmt: skip
    """Brazilian (diametral compression) test of a disk specimen; ``parameters`` as :func:`compression_test`."""
    return _run("brazilian", specimen, out, check_rate, material, progress, specimen_info, parameters)


def biaxial_test(specimen, confining, *, out=None, check_rate=False, material=None, progress=None,
                 specimen_info=None, **parameters):  # fmt: skip
    """Biaxial (confined) compression at ``confining`` stress sigma_3 (Pa or unit text, e.g. "5MPa")."""
    return _run("biaxial", specimen, out, check_rate, material, progress, specimen_info,
                {**parameters, "confining": confining})  # fmt: skip


__all__ = [
    "TEST",
    "BiaxialTest",
    "BrazilianTest",
    "CompressionTest",
    "FinishedJob",
    "Job",
    "Material",
    "TensionTest",
    "TestParams",
    "biaxial_test",
    "brazilian_test",
    "compression_test",
    "load_job",
    "load_material",
    "resume",
    "run_labtest",
    "split_parameters",
    "tension_test",
]
