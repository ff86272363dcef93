"""Small helpers shared by the test modules."""

from typer.testing import CliRunner

from rockdem.cli import app


def invoke(*args):
    """Run ``rockdem ARGS`` in-process (arguments converted to text); returns the CliRunner result."""
    return CliRunner().invoke(app, [str(a) for a in args])
