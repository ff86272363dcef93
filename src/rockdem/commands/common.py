"""Helpers shared by the commands: errors as clean messages, ``--set name=value``."""

import json
import sys

import typer


def fail(message, code=2):
    """Print ``error: message`` on stderr and exit with ``code`` (no traceback)."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def parse_sets(items):
    """``["fj_emod=20GPa", ...]`` -> {"fj_emod": "20GPa"}; values keep their unit text."""
    out = {}
    for item in items or []:
        if "=" not in item:
            fail(f"--set expects name=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def emit_json(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


def register(app):  # no commands here
    pass
