"""Helpers shared by the commands: errors as one-line messages, ``--set``, threads, progress, running a job.

Exit codes: 0 done; 1 the simulation failed (a blow-up, a genesis that did not converge);
2 bad input (nothing was run or written); 130 interrupted (Ctrl-C).
"""

import json
import math
import sys
import time
from pathlib import Path

import typer


def fail(message, code=2):
    """Print ``error: message`` on stderr and exit with ``code`` (no traceback)."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def parse_sets(items):
    """``["fj_emod=20GPa", ...]`` -> {"fj_emod": "20GPa"}; values keep their unit text (ValueError if malformed)."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--set expects name=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def emit_json(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


def use_threads(threads):
    """Apply ``--threads`` (None: all cores); ValueError for a bad count."""
    from ..kernels.jit import set_threads

    if threads is not None:
        set_threads(threads)


class ProgressLine:
    """One carriage-return status line on stderr: strain, stress, cracks, ETA (terminals only)."""

    def __init__(self, stream=None, every=0.25):
        self.stream = stream or sys.stderr
        self.every = every
        self.last = 0.0
        self.width = 0

    def __call__(self, info):
        now = time.monotonic()
        if now - self.last < self.every and not info["stopped"]:
            return
        self.last = now
        line = (f"{info['test']:7s} step {info['step']:>9,d}  strain {100 * info['strain']:.4f}%  "
                f"stress {info['stress'] / 1e6:8.3f} MPa  peak {max(info['peak'], 0) / 1e6:8.3f} MPa  "
                f"cracks {info['cracks']:>7,d}  {eta_text(info)}")  # fmt: skip
        pad = max(0, self.width - len(line))
        self.width = len(line)
        self.stream.write("\r" + line + " " * pad)
        self.stream.flush()

    def close(self):
        if self.width:
            self.stream.write("\n")
            self.stream.flush()
            self.width = 0


def eta_text(info):
    """Remaining time: after the peak from the stress drop still to go; before it, an upper bound from max_strain."""
    sec = info["seconds"]
    if info["stopped"]:
        return f"done in {hms(sec)}"
    if info["post_peak"] and info["peak"] > 0:
        drop = (info["peak"] - info["stress"]) / (info["peak"] * (1.0 - info["stop_fraction"]))
        since = sec - info["peak_seconds"]
        if 0.05 < drop < 1.0 and since > 0:
            return f"ETA {hms(since * (1.0 - drop) / drop)}"
        return "ETA --"
    if info["strain"] > 0:
        return f"ETA <= {hms(sec * (info['max_strain'] - info['strain']) / info['strain'])}"
    return "ETA --"


def hms(s):
    if not math.isfinite(s):
        return "--"
    s = round(s)
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def execute(run, out=None, show_progress=True):
    """Run ``run(progress, on_warning)`` with a progress line on a terminal; returns its result.

    A blow-up exits 1 with its message; Ctrl-C exits 130 saying whether ``out`` can be resumed.
    """
    from ..engine import SimulationBlowup

    progress = ProgressLine() if show_progress and sys.stderr.isatty() else None

    def warn(msg):
        if progress is not None:
            progress.close()
        typer.echo(f"warning: {msg}", err=True)

    try:
        return run(progress, warn)
    except SimulationBlowup as exc:
        if progress is not None:
            progress.close()
        fail(str(exc), code=1)
    except KeyboardInterrupt:
        if progress is not None:
            progress.close()
        if out is not None and Path(out).exists():
            typer.echo(f"interrupted: `rockdem resume {out}` continues from the last checkpoint", err=True)
        else:
            typer.echo("interrupted before the first checkpoint: nothing was written", err=True)
        raise typer.Exit(130)
    finally:
        if progress is not None:
            progress.close()


def preset_specimen(out, preset, seed):
    """Generate the preset specimen into OUT/specimen.h5 once (reused when a study or calibration resumes)."""
    from ..genesis import make_preset_specimen
    from ..io.specimen_file import save_specimen

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "specimen.h5"
    if not path.exists():
        save_specimen(make_preset_specimen(preset, seed=seed), path)
    return path
