"""Subnormal numbers flushed to zero while the step loop runs (x86-64: the MXCSR's FTZ and DAZ bits).

*Why* (docs/performance.md, "What limits the largest case"). A specimen from genesis is in exact
equilibrium: its joints are installed at the gaps they have, so most balls start with exactly zero
force. When the platens start, the disturbance spreads about one contact per step, and ahead of its
front the values decay through the subnormal range (below 2.2e-308) before they reach zero. x86 processors
compute with subnormal operands or results in microcode, some hundred times slower than normal
numbers: on the 1e6-ball scaling specimen 1% of the velocities and 1% of the contact forces were
subnormal during its first thousand steps, and the step ran at two thirds of its speed.

*What it changes.* With FTZ (flush to zero: a subnormal result becomes 0) and DAZ (denormals are
zero: a subnormal operand reads as 0), a value that would be below 2.2e-308 (a force in N, a
velocity in m/s, a moment in N m) is 0: nothing any output can show (a position of 1 mm has a
spacing of 2e-19 m). Results stay bit-identical whenever no subnormal number arises, and where one is
flushed it is below the rounding of everything it is added to: every golden value and every series of
the thesis specimen's compression and tension benchmarks came out the same, bit for bit (2026-12-15).
Reassociation and NaN handling are untouched (no ``fastmath``).

*Where.* Each thread's mode is its own, so the mode is set wherever the loop's work runs:
System._run sets it on its own thread around each call of :func:`run_steps
<rockdem.kernels.loop.run_steps>` (the serial parts of a step run there) and puts the caller's mode
back after it, also when the call raises; the step's two parallel regions (the contact forces and
the gather) set it at the start of every thread's share and put that thread's mode back at the end. A new
thread starts in its creator's mode, so System._run first starts the worker threads it will use
(:func:`start_threads`) in the caller's own mode: a worker the loop's first parallel region made
would otherwise be born flushed and keep that as its own. The one other parallel pass the loop may
make, the critical steps after a deletion (:mod:`.timestep`), reads masses, inertias and contact
stiffnesses only, never subnormal. Every thread of a step thus computes the state in the same mode,
whatever the thread count, and nothing outside the step loop (the caller's NumPy code, other
libraries' threads) sees a changed mode. On other processors, and with
``NUMBA_DISABLE_JIT=1``, :func:`flush_subnormals` and :func:`restore_mode` do nothing (the arithmetic
is the IEEE default there, as before).
"""

import os
import platform
import threading

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from .jit import njit, pjit, prange

X86 = platform.machine().lower() in ("x86_64", "amd64")
FLUSHES = X86 and not numba.config.DISABLE_JIT  # NUMBA_DISABLE_JIT: plain Python, which cannot set the mode
FTZ_DAZ = np.uint64(0x8040)  # MXCSR bit 15 flush to zero, bit 6 denormals are zero


def _mxcsr_call(builder, name, slot):
    fnty = ir.FunctionType(ir.VoidType(), [ir.IntType(8).as_pointer()])
    fn = cgutils.get_or_insert_function(builder.module, fnty, name)
    builder.call(fn, [builder.bitcast(slot, ir.IntType(8).as_pointer())])


@intrinsic
def _read_mxcsr(typingctx):
    """The calling thread's MXCSR (llvm.x86.sse.stmxcsr)."""

    def codegen(context, builder, sig, args):
        slot = cgutils.alloca_once(builder, ir.IntType(32))
        _mxcsr_call(builder, "llvm.x86.sse.stmxcsr", slot)
        return builder.zext(builder.load(slot), ir.IntType(64))

    return types.uint64(), codegen


@intrinsic
def _write_mxcsr(typingctx, value):
    """Set the calling thread's MXCSR (llvm.x86.sse.ldmxcsr)."""

    def codegen(context, builder, sig, args):
        slot = cgutils.alloca_once(builder, ir.IntType(32))
        builder.store(builder.trunc(args[0], ir.IntType(32)), slot)
        _mxcsr_call(builder, "llvm.x86.sse.ldmxcsr", slot)
        return context.get_dummy_value()

    return types.void(types.uint64), codegen


if FLUSHES:

    @njit
    def flush_subnormals():
        """Set FTZ and DAZ on the calling thread; returns its previous mode (for :func:`restore_mode`)."""
        old = _read_mxcsr()
        _write_mxcsr(old | FTZ_DAZ)
        return old

    @njit
    def restore_mode(old):
        """Put back the calling thread's mode from :func:`flush_subnormals`."""
        _write_mxcsr(old)

else:  # other processors, and plain Python: the IEEE default

    @njit
    def flush_subnormals():
        return np.uint64(0)

    @njit
    def restore_mode(old):
        pass


_started = {}  # (process, calling thread): the most threads a parallel region was started with from it


def start_threads(nthreads):
    """Make sure the calling thread's pool has ``nthreads`` threads, started in its mode now (call it before
    :func:`flush_subnormals`): a thread inherits its creator's mode when it is made. OpenMP keeps one pool per
    calling thread, and a forked process starts without one, so the count is kept per process and thread.
    A no-op after the first call for that many threads."""
    key = (os.getpid(), threading.get_ident())
    if nthreads > _started.get(key, 1):
        _one_region(nthreads)
        _started[key] = nthreads


@pjit
def _one_region(nthreads):
    """A parallel region of ``nthreads`` iterations: the pool's threads for it are made now."""
    out = np.zeros(nthreads)
    for t in prange(nthreads):
        out[t] = t
    return out
