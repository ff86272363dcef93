"""Helpers shared by the commands: errors as one-line messages, ``--set``, threads, progress, running a job.

Exit codes: 0 done; 1 the simulation failed (a blow-up, a genesis that did not converge);
2 bad input (nothing was run or written); 130 interrupted (Ctrl-C).
"""

import json
import shutil
import sys
import tempfile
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
    """A live status line on stderr (rich): test, strain, stress, peak, cracks, elapsed and remaining time.

    Before the peak the end of a test cannot be known: the bar pulses and no time is promised.
    After it, the progress is the largest stress drop so far as a share of the drop that stops
    the test (peak x (1 - stop_fraction)), and rich estimates the time left from its recent
    speed (a moving estimate, so it does not jump with every wiggle of the stress).
    """

    def __init__(self, stream=None, every=0.25):
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        console = Console(file=stream or sys.stderr, stderr=stream is None)
        # within 80 columns: "ucs ━━━━━━ strain 0.1000% 25.312 MPa (peak 27.101) 1,234 cracks 0:01:02 0:00:31"
        # (elapsed, then left)
        self.progress = Progress(TextColumn("{task.description}"), BarColumn(bar_width=6),
                                 TextColumn("{task.fields[status]}"), TimeElapsedColumn(), TimeRemainingColumn(),
                                 console=console, refresh_per_second=max(1.0, 1.0 / max(every, 1e-3)),
                                 speed_estimate_period=60.0)  # fmt: skip
        self.task = None
        self.test = None
        self.drop = 0.0

    def __call__(self, info):
        status = (f"strain {100 * info['strain']:.4f}% {info['stress'] / 1e6:.3f} MPa (peak "
                  f"{max(info['peak'], 0) / 1e6:.3f}) {info['cracks']:,d} cracks")  # fmt: skip
        if info["test"] != self.test:  # a new test (the rate check after the main one): a new drop
            self.test, self.drop = info["test"], 0.0
        if self.task is None:
            self.progress.start()
            self.task = self.progress.add_task(info["test"], total=None, status=status)
        total, done = None, 0.0
        if info["stopped"]:
            total, done = 1.0, 1.0
        elif info["post_peak"] and info["peak"] > 0:
            drop = (info["peak"] - info["stress"]) / (info["peak"] * (1.0 - info["stop_fraction"]))
            self.drop = max(self.drop, min(max(drop, 0.0), 1.0))
            total, done = 1.0, self.drop
        self.progress.update(self.task, total=total, completed=done, status=status)

    def close(self):
        if self.task is not None:
            self.progress.stop()
            self.progress.remove_task(self.task)
            self.task = None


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
