"""The README's examples cannot rot: its Python example runs, and every ``rockdem ...`` line in it is
a command whose options and arguments the command line accepts."""

import re
import runpy
import shlex
from pathlib import Path

import pytest
import typer.main

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks(lang):
    """The README's fenced code blocks whose info string is ``lang`` ("" for plain blocks)."""
    blocks, current, info = [], None, None
    for line in README.read_text().splitlines():
        if line.startswith("```"):
            if current is None:
                current, info = [], line[3:].strip()
            else:
                if info == lang:
                    blocks.append("\n".join(current) + "\n")
                current = None
        elif current is not None:
            current.append(line)
    return blocks


def _command_lines():
    lines = []
    for block in _blocks(""):
        for line in block.splitlines():
            line = line.split("#", 1)[0].strip()
            if line.startswith("rockdem "):
                lines.append(line)
    return lines


def test_the_readme_has_its_examples():
    assert len(_blocks("python")) == 1 and len(_command_lines()) >= 10


@pytest.mark.parametrize("line", _command_lines())
def test_a_readme_command_line_parses(line):
    """Resolve the sub-command and parse its arguments exactly as `rockdem` would, without running it."""
    from rockdem.cli import app

    cmd = typer.main.get_command(app)
    args = shlex.split(line)[1:]
    ctx = cmd.context_class(cmd, info_name="rockdem")
    while hasattr(cmd, "resolve_command"):  # a group (typer ships its own click: duck typing)
        name, sub, args = cmd.resolve_command(ctx, args)
        assert sub is not None, f"{line}: no command {name!r}"
        cmd, parent = sub, ctx
        ctx = sub.context_class(sub, parent=parent, info_name=name)
    cmd.make_context(cmd.name, list(args), parent=parent)  # raises a UsageError on a wrong option or argument


def test_the_readme_python_example_runs_and_prints_a_valid_ucs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    script = tmp_path / "readme_example.py"
    script.write_text(_blocks("python")[0])
    runpy.run_path(str(script), run_name="__main__")
    out = capsys.readouterr().out
    m = re.search(r"UCS ([\d.]+) MPa, E ([\d.]+) GPa, nu ([\d.]+)", out)
    assert m, out
    ucs, young, nu = map(float, m.groups())
    # the flat-joint material's strength and stiffness are of the order of its micro parameters
    # (UCS of a few fj_coh, E of the order of fj_emod) and nu is a 2D Poisson's ratio (< 1)
    assert 5 < ucs < 100 and 5 < young < 60 and 0 < nu < 1
    assert "UCS valid: True - stopped by post_peak" in out
    assert (tmp_path / "stress_strain.png").stat().st_size > 10_000
