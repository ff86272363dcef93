"""The step loop's thread count on shared cores: fewer threads while the run's threads do not get their cores.

A step is two parallel regions, each ending in a barrier (rockdem.kernels.loop), a few hundred
microseconds apart on a specimen of 1e4 balls. When another process shares the cores, the scheduler
takes one of the run's threads away for milliseconds at a time, and the others wait for it at the
barrier. On this project's 2-core machine (docs/performance.md, "Shared cores"), beside one busy
process, the engine ran at 8.4e6 ball-steps/s on 2 threads and at 2.2e7 on 1. The results do not
depend on the thread count (tests/test_determinism.py), so System.run may use fewer threads than asked.

:class:`ThreadCap` reads each stretch of the step loop (one call of kernels.loop.run_steps) from its wall
and process CPU time: the run's threads got ``cpu / wall`` cores. A stretch of at least :data:`MIN_WALL_S`
run on n > 1 threads that got less than :data:`SHARED` x n cores caps the next stretches at the cores it
got (rounded, at least 1, fewer than n). After a back-off of :data:`BACKOFF_S` one stretch tries the count
asked for again. If its threads get their cores, the cap is lifted. If they do not, the back-off doubles,
up to :data:`BACKOFF_MAX_S`. On cores of its own a run never drops: its threads got 1.97-2.00 cores on 2.

Set ``ROCKDEM_FIXED_THREADS=1`` in the environment to keep the thread count asked for whatever the cores
do. The engine benchmark's rows count the stretches that ran capped (``capped_stretches``: 0 on cores of
their own), and benchmarks/shared_cores.py measures the cap beside a busy process.
"""

import os
import time

SHARED = 0.7  # [-] a stretch whose threads got less than this share of their cores was run on shared cores
MIN_WALL_S = 0.02  # [s] shorter stretches are not judged (a launch's fixed cost, the clocks' grain)
BACKOFF_S = 2.0  # [s] from a cap to the first try of the full count
BACKOFF_MAX_S = 64.0  # [s] the longest back-off
CHUNK_BALL_STEPS = 2_000_000  # balls x steps of one stretch of a long run: about 0.04-0.1 s on this machine


class ThreadCap:
    """The threads System.run uses for its next stretch, from what the earlier stretches got.

    ``clock``: seconds, monotonic (time.perf_counter; a test gives its own). ``enabled``: False keeps the
    count asked for (default: unless ``ROCKDEM_FIXED_THREADS`` is set to anything but 0 or empty).
    ``capped_stretches``, ``stretches``: counts, for a benchmark to report.
    """

    def __init__(self, clock=time.perf_counter, enabled=None):
        if enabled is None:
            enabled = os.environ.get("ROCKDEM_FIXED_THREADS", "") in ("", "0")
        self.clock, self.enabled = clock, bool(enabled)
        self.cap = None  # threads, or None: not capped
        self.backoff = BACKOFF_S
        self.retry_at = 0.0
        self.stretches = self.capped_stretches = 0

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

    def observe(self, used, asked, wall, cpu):
        """One stretch run on ``used`` threads (of ``asked``) took ``wall`` and ``cpu`` seconds (the process's CPU
        time over that wall time, every thread's)."""
        if not self.enabled or wall < MIN_WALL_S:
            return
        self.stretches += 1
        self.capped_stretches += used < asked
        if used <= 1:
            return
        got = cpu / wall  # cores the stretch's threads got
        now = self.clock()
        if got >= SHARED * used:
            if used >= asked:  # the full count got its cores: lifted, and the back-off starts afresh
                self.cap, self.backoff = None, BACKOFF_S
            return
        trial = self.cap is not None and used >= asked  # a try of the full count that failed
        self.cap = max(1, min(used - 1, round(got)))
        if trial:
            self.backoff = min(2.0 * self.backoff, BACKOFF_MAX_S)
        self.retry_at = now + self.backoff


shared = ThreadCap()  # the process's: every System.run reads the same cores
