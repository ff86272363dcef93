"""The step loop's thread count on shared cores: fewer threads while the run's threads do not get their cores.

A step is two parallel regions, each ending in a barrier (rockdem.kernels.loop), a few hundred
microseconds apart on a specimen of 1e4 balls. When another process shares the cores, the scheduler
takes one of the run's threads away for milliseconds at a time, and the others wait for it at the
barrier. On this project's 2-core machine (docs/performance.md, "Session 16"), beside one busy
process, the engine ran at 0.36-0.84e7 ball-steps/s on 2 threads and at 2.2e7 on 1. The results do not
depend on the thread count (tests/test_determinism.py), so System.run may use fewer threads than asked.

:class:`ThreadCap` reads each stretch of the step loop (one call of kernels.loop.run_steps) from its wall
and process CPU time: the run's threads got ``cpu / wall`` cores. A stretch of at least :data:`MIN_WALL_S`
run on all n > 1 threads asked for that got less than :data:`SHARED` x n cores caps the next stretches at
the cores it got (rounded, at least 1, fewer than n). The cap must pay: if the first capped stretch does not
run at least :data:`PAYS` times as fast (ball-steps per wall second) as the one that set it, the threads were
not short of cores but of work (a serial part, a small specimen on many cores), and the cap is lifted and not
set again for :data:`BACKOFF_MAX_S`. After a back-off of :data:`BACKOFF_S` one stretch tries the count asked
for again: if its threads get their cores the cap is lifted, if not the back-off doubles, up to
:data:`BACKOFF_MAX_S`. On this 2-core machine, idle, no stretch was capped (its 2 threads got 1.97-2.00
cores); on more cores the rule and its check are the same, but were not measured.

One cap is shared by a process's Systems (:data:`shared`, ``System.thread_cap``), as they share its cores.
Runs in several threads of one process at once are read together (the process's CPU time counts every thread),
so the cap does not act on them. Set ``ROCKDEM_FIXED_THREADS`` to anything but empty or 0 before rockdem is
imported to keep the thread count asked for whatever the cores do. The engine benchmark's rows count the
stretches that ran capped (``capped_stretches``: 0 on cores of their own), and benchmarks/shared_cores.py
measures the cap beside a busy process.
"""

import os
import time

SHARED = 0.7  # [-] a stretch whose threads got less than this share of their cores was run on shared cores
PAYS = 1.1  # [-] a cap is kept if its first stretch runs at least this many times as fast as the one that set it
MIN_WALL_S = 0.02  # [s] shorter stretches are not judged (a launch's fixed cost, the clocks' grain)
BACKOFF_S = 2.0  # [s] from a cap to the first try of the full count
BACKOFF_MAX_S = 64.0  # [s] the longest back-off, and how long a cap that did not pay is not set again
CHUNK_BALL_STEPS = 2_000_000  # balls x steps of one stretch of a long run: about 0.04-0.1 s on this machine


class ThreadCap:
    """The threads System.run uses for its next stretch, from what the earlier stretches got.

    ``clock``: seconds, monotonic (time.perf_counter; a test gives its own). ``enabled``: False keeps the
    count asked for (default: unless ``ROCKDEM_FIXED_THREADS`` is set to anything but 0 or empty, read here).
    ``capped_stretches``: the judged stretches run capped, for a benchmark to report.
    """

    def __init__(self, clock=time.perf_counter, enabled=None):
        if enabled is None:
            enabled = os.environ.get("ROCKDEM_FIXED_THREADS", "") in ("", "0")
        self.clock, self.enabled = clock, bool(enabled)
        self.cap = None  # threads, or None: not capped
        self.backoff = BACKOFF_S
        self.retry_at = 0.0  # [s] when a capped run tries the full count again
        self.quiet_until = -1.0  # [s] no cap before this (one that did not pay)
        self._set_by = None  # [ball-steps/s] the stretch that set the cap, until the first capped one is read
        self.capped_stretches = 0

    def threads(self, asked):
        """Threads for the next stretch when ``asked`` are asked for: ``asked`` unless capped and the back-off
        has not run out."""
        if not self.enabled or self.cap is None or self.cap >= asked or self.clock() >= self.retry_at:
            return asked
        return self.cap

    def chunk(self, asked, balls):
        """Most steps of one stretch of a long run: every stretch is read, so a long run is cut into stretches of
        about :data:`CHUNK_BALL_STEPS` ball-steps while more than one thread is asked for (otherwise no cut)."""
        if not self.enabled or asked <= 1:
            return None
        return max(1, CHUNK_BALL_STEPS // max(balls, 1))

    def observe(self, used, asked, wall, cpu, work):
        """One stretch run on ``used`` threads (of ``asked``) took ``wall`` and ``cpu`` seconds (the process's CPU
        time over that wall time, every thread's) for ``work`` ball-steps."""
        if not self.enabled or wall < MIN_WALL_S or asked <= 1:
            return
        now, rate = self.clock(), work / wall
        if used < asked:  # a capped stretch
            self.capped_stretches += 1
            if self._set_by is not None and rate < PAYS * self._set_by:  # fewer threads were not faster
                self.cap, self.backoff, self.quiet_until = None, BACKOFF_S, now + BACKOFF_MAX_S
            self._set_by = None
            return
        got = cpu / wall  # cores the stretch's threads got
        if got >= SHARED * used:  # the full count got its cores: no cap, and the back-off starts afresh
            self.cap, self.backoff = None, BACKOFF_S
            return
        if now < self.quiet_until:
            return
        if self.cap is not None and self.cap < asked:  # a try of the full count that failed
            self.backoff = min(2.0 * self.backoff, BACKOFF_MAX_S)
        self.cap = max(1, min(used - 1, round(got)))
        self.retry_at = now + self.backoff
        self._set_by = rate


shared = ThreadCap()  # the process's: every System.run reads the same cores
