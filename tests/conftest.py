"""Shared helpers of the engine tests: bonded ball pairs and reading a joint's state.

Everything here is plain NumPy on top of the public System API. The helpers are
handed to tests as fixtures (``pair_kit``), and tests/reference.py (imported as
``reference``) holds the NumPy twins of the kernels.
"""

import math
import os
import sys
from pathlib import Path
from types import SimpleNamespace

import numba
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))  # `import reference` from any test module

# The thread count a test asks for is the one it gets (rockdem.threadcap would cap it on cores shared with other
# jobs, and a test of 1 against 2 threads would then compare 1 with 1); set before rockdem is imported, and
# inherited by the commands the tests run. tests/test_threadcap.py gives its Systems caps of their own.
os.environ.setdefault("ROCKDEM_FIXED_THREADS", "1")

from rockdem import System  # noqa: E402

# A rock-like flat-joint material; strengths are overridden where a test needs it.
MATERIAL = dict(fj_emod=5e9, fj_kratio=2.0, fj_ten=3e6, fj_coh=8e6, fj_fa=30.0, fj_fric=0.4, fj_nr=4)


def make_pair(ra=1.0e-3, rb=0.7e-3, angle_deg=30.0, density=2600.0, damping=0.0, lin_emod=3e9, **params):
    """Two touching balls (a = 0 at the origin, b = 1 along ``angle_deg``) with one flat joint.

    ``params`` override MATERIAL. Both balls start with velocity prescribed to zero
    and rotation fixed, so a test moves them only through fix_balls or positions.
    """
    n = np.array([math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))])
    pos = np.array([[0.0, 0.0], (ra + rb) * n])
    sim = System(pos, [ra, rb], density, lin_emod=lin_emod, lin_kratio=2.0, lin_fric=0.5, damping=damping)
    sim.add_flat_joints([[0, 1]], **{**MATERIAL, **params})
    sim.fix_balls([0, 1], velocity=(0.0, 0.0), omega=0.0)
    return sim


def joint(sim, c=0):
    """Constants of flat joint ``c`` from the user's inputs (parameters and radii), docs/model.md 2.2.

    Computed here, not read from sim.fj, so that the tests check the engine's own numbers:
    k_n = E* / (R_a + R_b) [Pa/m], k_s = k_n / kappa*, Rbar = lambda min(R_a, R_b), l = 2 Rbar / N_r,
    w = 2 Rbar (the interface area per unit thickness).
    """
    p = {k: v[c] for k, v in sim.fj_params.items()}
    ra, rb = sim.balls.radius[sim.fj.a[c]], sim.balls.radius[sim.fj.b[c]]
    kn = p["fj_emod"] / (ra + rb)
    rbar = p["fj_rmul"] * min(ra, rb)
    nr = int(p["fj_nr"])
    return SimpleNamespace(
        kn=kn, ks=kn / p["fj_kratio"], rbar=rbar, nr=nr, le=2 * rbar / nr, w=2 * rbar, ten=p["fj_ten"],
        coh=p["fj_coh"], tanfa=math.tan(math.radians(p["fj_fa"])), fric=p["fj_fric"],
    )  # fmt: skip


def frame(sim, c=0):
    """Current contact frame of flat-joint slot ``c``: n, t, d, r_a, r_b, u_n, theta_rel (docs/model.md 2.2)."""
    fj, b = sim.fj, sim.balls
    ia, ib = fj.a[c], fj.b[c]
    br = b.pos[ib] - b.pos[ia]
    d = float(np.hypot(*br))
    n = br / d
    t = np.array([-n[1], n[0]])
    gc = d - b.radius[ia] - b.radius[ib]
    return SimpleNamespace(
        n=n,
        t=t,
        d=d,
        ra=b.radius[ia] + 0.5 * gc,
        rb=b.radius[ib] + 0.5 * gc,
        un=gc - fj.gc0[c],
        th=(b.theta[ib] - b.theta[ia]) - fj.dth0[c],
    )


def resultants(sim, f, c=0):
    """(F_n tension positive, F_s on b along t, M_a, M_b, M_c) of slot ``c`` from sim.fj.out in frame ``f``.

    out holds the force on b = -F_n n + F_s t and the moments on a and b;
    M_c = M_b + r_b F_s (docs/model.md 2.2, "Resultants").
    """
    out = sim.fj.out[c]
    fb = out[:2]
    fn = -float(fb @ f.n)
    fs = float(fb @ f.t)
    return SimpleNamespace(fn=fn, fs=fs, ma=float(out[2]), mb=float(out[3]), mc=float(out[3]) + f.rb * fs)


def place_b(sim, un, c=0):
    """Move ball b of slot ``c`` along the current normal so that u_n = ``un`` [m]."""
    fj, b = sim.fj, sim.balls
    ia, ib = fj.a[c], fj.b[c]
    f = frame(sim, c)
    d0 = b.radius[ia] + b.radius[ib] + fj.gc0[c]
    b.pos[ib] = b.pos[ia] + (d0 + un) * f.n


def step_recorded(sim):
    """One step; returns (frame before the step, resultants the step computed from it)."""
    f = frame(sim)
    sim.run(1)
    return f, resultants(sim, f)


@pytest.fixture
def pair_kit():
    """Helpers for the one-joint tests (see this module)."""
    return SimpleNamespace(
        MATERIAL=MATERIAL, make_pair=make_pair, joint=joint, frame=frame, resultants=resultants, place_b=place_b,
        step=step_recorded,
    )  # fmt: skip


@pytest.fixture
def restore_threads():
    """Give the test a free hand with numba.set_num_threads and restore the count afterwards."""
    n = numba.get_num_threads()
    yield n
    numba.set_num_threads(n)


@pytest.fixture(scope="module")
def one_thread():
    """Pin Numba to one thread for a module: small systems run faster serially (results do not change)."""
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)


# fast (not quasi-static) loading: the tests using these runs are about files, not mechanics
SMALL_RUN_PARAMS = dict(speed="50mm/s", sample_every=50, snapshot_every=400)


@pytest.fixture(scope="session")
def small_runs(tmp_path_factory):
    """Run files of one compression and one tension test on a ~160-ball specimen: {"ucs": path, "tension": path}."""
    from labtest_specimens import flat_specimen

    from rockdem.labtests import run_labtest

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    d = tmp_path_factory.mktemp("runs")
    spec = flat_specimen(0.006, 0.012)
    out = {}
    for test in ("ucs", "tension"):
        out[test] = d / f"{test}.h5"
        run_labtest(test, spec, SMALL_RUN_PARAMS, {"fj_ten": "3MPa"}, out=out[test])
    numba.set_num_threads(n)
    return out
