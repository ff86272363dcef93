"""The ``rockdem`` command line (README.md; docs/labtests.md, docs/genesis.md, docs/studies.md).

One module per command group; each adds its commands to :data:`app` in ``register(app)``.
Helpers shared by the commands (errors, ``--set``, threads, progress, running a job)
are in :mod:`.common`.
"""

import typer

from . import bench, calibrate, demo, labtests, report, specimen, study, vtk

app = typer.Typer(add_completion=False, no_args_is_help=True, help="2D flat-joint DEM simulator of rock lab tests.")


@app.callback()
def _root():
    """rockdem: flat-joint bonded-particle simulations of rock laboratory tests."""


for _module in (specimen, labtests, study, calibrate, report, vtk, demo, bench):
    _module.register(app)


def main():
    app()


__all__ = ["app", "main"]
