"""The ``rockdem`` command line. Each command group lives in rockdem.commands.*."""

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, help="2D flat-joint DEM simulator of rock lab tests.")


@app.callback()
def _root():
    """rockdem: flat-joint bonded-particle simulations of rock laboratory tests."""


def _register():
    import importlib
    import pkgutil

    from . import commands

    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(app)


_register()


def main():
    app()


if __name__ == "__main__":
    main()
