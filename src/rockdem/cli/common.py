"""Helpers shared by the commands: errors as one-line messages, ``--set``, threads, progress, running a job.

Exit codes: 0 done; 1 the simulation failed (a blow-up, a genesis that did not converge);
2 bad input (nothing was run or written); 130 interrupted (Ctrl-C).
"""

import json
import math
import shutil
import sys
import tempfile
import time
from contextlib import contextmanager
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


def _writable_dir(folder, what):
    if not folder.exists():
        raise ValueError(f"{what}: folder {str(folder)!r} does not exist")
    if not folder.is_dir():
        raise ValueError(f"{what}: {str(folder)!r} is not a folder")
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise ValueError(f"{what}: cannot write in {str(folder)!r} ({exc.strerror or exc})") from None


def check_output_file(path, what="-o"):
    """``path`` as a file that can be written: not a folder, in an existing writable folder (ValueError)."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{what}: {str(path)!r} is a directory, not a file")
    _writable_dir(path.parent if str(path.parent) else Path("."), what)
    return path


def check_output_dir(path, what="-o", may_exist=True):
    """``path`` as a folder that can be made or (``may_exist``) reused (ValueError otherwise)."""
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise ValueError(f"{what}: {str(path)!r} exists and is not a directory")
        if not may_exist:
            raise ValueError(f"{what}: {str(path)!r} already exists")
        _writable_dir(path, what)
    else:
        _writable_dir(path.parent if str(path.parent) else Path("."), what)
    return path


@contextmanager
def new_output_dir(path):
    """Create folder ``path`` if needed; if this call created it and fails, remove it again (nothing half-made)."""
    path = Path(path)
    created = not path.exists()
    path.mkdir(parents=True, exist_ok=True)
    try:
        yield path
    except BaseException as exc:
        if created and not (isinstance(exc, typer.Exit) and exc.exit_code == 0):
            shutil.rmtree(path, ignore_errors=True)
        raise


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

    A blow-up exits 1 with its message; an output locked by another process exits 2; Ctrl-C
    exits 130 saying whether ``out`` can be resumed.
    """
    from ..engine import SimulationBlowup

    progress = ProgressLine() if show_progress and sys.stderr.isatty() else None

    def warn(msg):
        if progress is not None:
            progress.close()
        typer.echo(f"warning: {msg}", err=True)

    from ..io.locks import LockedError

    try:
        return run(progress, warn)
    except SimulationBlowup as exc:
        if progress is not None:
            progress.close()
        fail(str(exc), code=1)
    except LockedError as exc:
        fail(str(exc))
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
