"""rockdem.heap: glibc's mmap threshold is fixed for specimens of LARGE balls or more; values never change.

Each check runs in a fresh interpreter: the threshold belongs to the process, and the test
process may already have fixed it (any test with a large System does).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rockdem import heap

GLIBC = sys.platform.startswith("linux") and subprocess.run(
    [sys.executable, "-c", "import ctypes; ctypes.CDLL(None).mallopt"], capture_output=True
).returncode == 0
needs_glibc = pytest.mark.skipif(not GLIBC, reason="mallopt is glibc's (not this C library)")


def _child(code, *args):
    """Run ``code`` in a fresh interpreter with ``args`` (sys.argv[1:]); its last line of output, as JSON."""
    r = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


@needs_glibc
def test_system_fixes_the_threshold_from_large_balls_on():
    got = _child(
        """
import json, numpy as np
from rockdem import System, heap
def grid(n):
    k = int(np.ceil(np.sqrt(n)))
    i = np.arange(n)
    return np.c_[i % k, i // k] * 2.0e-3, np.full(n, 1.0e-3)
out = [heap.threshold()]
for n in (500, heap.LARGE - 1, heap.LARGE):
    pos, r = grid(n)
    System(pos, r, 2600.0)
    out.append(heap.threshold())
out.append(heap.map_large_arrays(4096))  # only ever lowered
out.append(heap.map_large_arrays())
print(json.dumps(out))
"""
    )
    assert got == [None, None, None, heap.THRESHOLD, 4096, 4096]
    assert np.zeros(heap.LARGE).nbytes >= heap.THRESHOLD  # from LARGE balls on, a per-ball float64 array is mapped


@needs_glibc
def test_a_freed_temporary_leaves_the_process():
    """glibc's moving threshold keeps a freed 2 MB block resident (the 2nd of its size); a fixed one unmaps it."""
    code = """
import json, sys, numpy as np
from rockdem import heap
def rss():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096
if sys.argv[1] == "fixed":
    heap.for_balls(heap.LARGE)
m = 2_000_000 // 8
a = np.ones(m); del a  # a first block: mapped; glibc then raises its moving threshold to its size
before = rss()
b = np.ones(m)  # touched: resident
held = rss() - before
del b
print(json.dumps({"held": held, "kept": rss() - before}))
"""
    fixed, moving = _child(code, "fixed"), _child(code, "moving")
    assert fixed["held"] > 1.5e6 and moving["held"] > 1.5e6
    assert fixed["kept"] < 0.25e6  # unmapped when freed
    assert moving["kept"] > 1.5e6  # (the behaviour the module removes: the check can tell the two apart)


RUN = """
import hashlib, json, sys
import numpy as np
from rockdem import heap
if sys.argv[1] in ("fixed", "fixed-plain"):
    heap.map_large_arrays(4096)  # a small system's arrays are mapped too
if sys.argv[1] == "fixed-plain":
    heap.STAGGER_FROM = 1 << 62  # every array where the allocator puts it
sys.path.insert(0, sys.argv[2])
from helpers import platen_lattice_system
from rockdem.kernels.jit import set_threads
set_threads(1)
w = float(sys.argv[3]) if len(sys.argv) > 3 else 0.01
sim = platen_lattice_system(width=w, height=2 * w, speed=2.0)
sim.run(400)
h = hashlib.sha256()
for k, v in sorted(sim.state_dict().items()):
    h.update(k.encode() + np.ascontiguousarray(v).tobytes())
fj = sim.fj
made = [fj.kn, fj.ks, fj.ten, fj.coh, fj.tanfa, fj.fric, fj.rbar, fj.le, fj.nr, fj.lkn, fj.lks, fj.lmu, fj.out]
print(json.dumps({"threshold": heap.threshold(), "cracks": int(sim.n_cracks), "digest": h.hexdigest(),
                  "joint_bytes": int(fj.kn.nbytes), "in_page": [int(a.ctypes.data % heap.PAGE) for a in made]}))
"""


@needs_glibc
def test_mapped_arrays_give_bit_identical_results():
    runs = {mode: _child(RUN, mode, str(Path(__file__).parent)) for mode in ("fixed", "moving")}
    assert runs["fixed"]["threshold"] == 4096 and runs["moving"]["threshold"] is None
    assert runs["fixed"]["digest"] == runs["moving"]["digest"]


def test_staggered_zeros_are_zeros_at_successive_lines():
    small = heap.zeros(10)
    assert small.dtype == np.float64 and not small.any()
    arrays = [heap.zeros((heap.STAGGER_FROM // 32, 4)) for _ in range(64)]
    for a in arrays:
        assert a.shape == (heap.STAGGER_FROM // 32, 4) and a.dtype == np.float64 and a.flags.c_contiguous
        assert not a.any() and a.ctypes.data % heap.LINE == 0
    lines = [a.ctypes.data % heap.PAGE // heap.LINE for a in arrays]
    assert 0 not in lines  # (where a mapped block starts)
    assert len(set(lines)) == 63  # every other line of a page, in turn
    big = np.arange(9000.0)
    assert np.array_equal(heap.copy(big), big) and heap.copy(big).ctypes.data % heap.LINE == 0


@needs_glibc
def test_mapped_joint_arrays_are_staggered_and_give_the_same_results():
    """A System of 10^4 joints with every array mapped (page-aligned blocks): its joint arrays start at
    different lines of their pages (not all in one cache set), and the run is bit for bit the run of
    the same arrays from the heap and of mapped arrays left where the allocator puts them."""
    modes = ("fixed", "moving", "fixed-plain")
    runs = {mode: _child(RUN, mode, str(Path(__file__).parent), "0.035") for mode in modes}
    fixed, plain = runs["fixed"], runs["fixed-plain"]
    assert fixed["joint_bytes"] >= heap.STAGGER_FROM and fixed["cracks"] > 0
    assert len(set(fixed["in_page"])) == len(fixed["in_page"])
    assert len(set(plain["in_page"])) == 1  # (unstaggered, every mapped array at one place in its page)
    assert fixed["digest"] == runs["moving"]["digest"] == plain["digest"]
