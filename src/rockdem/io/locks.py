"""Exclusive locks on output files, so two processes never write the same result.

:func:`output_lock` holds an ``flock`` on ``.NAME.lock`` next to the target while a job
writes it. With the lock held, temporary files a killed writer left behind
(``.NAME.*.tmp``, :mod:`rockdem.io.atomic`) are removed: no live process is writing them.
Non-blocking by default (a second ``rockdem resume`` of the same run file is refused at
once); studies wait instead (``blocking=True``), since the other holder is a worker
finishing the same task.
"""

import fcntl
import os
from contextlib import contextmanager
from pathlib import Path


class LockedError(ValueError):
    """Another process holds the lock of this output."""


def lock_path(target):
    target = Path(target)
    return target.with_name(f".{target.name}.lock")


def remove_stale_temporaries(target):
    """Delete ``.NAME.*.tmp`` files of ``target``'s atomic writes (call with the lock held)."""
    target = Path(target)
    for tmp in target.parent.glob(f".{target.name}.*.tmp"):
        tmp.unlink(missing_ok=True)


@contextmanager
def output_lock(target, blocking=False, keep=False):
    """Hold the exclusive lock of ``target`` (None: no lock) and clean its stale temporaries.

    Raises :class:`LockedError` when another process holds it (``blocking`` False). The lock
    file is removed on release unless ``keep`` (shared lock files of study tasks stay).
    """
    if target is None:
        yield
        return
    path = lock_path(target)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
        except BlockingIOError:
            raise LockedError(f"{str(target)!r} is being written by another process (lock {path.name}); "
                              "wait for it to finish") from None  # fmt: skip
        remove_stale_temporaries(target)
        yield
        if not keep:
            path.unlink(missing_ok=True)
    finally:
        os.close(fd)
