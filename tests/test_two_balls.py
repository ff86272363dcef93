"""Two bonded balls pulled apart and sheared (docs/model.md section 6, tests 1 and 2).

The joint's interface is 2 Rbar long (Rbar = fj_rmul * min(R_a, R_b)), t = 1 m,
with stress stiffness k_n = fj_emod / (R_a + R_b) and k_s = k_n / fj_kratio:
- pulled apart it is a spring of stiffness k_n 2Rbar t that breaks in tension,
  all elements together, at F = fj_ten 2Rbar t;
- sheared it breaks at tau_c = c - sigma tan(phi_b), sigma tension positive.

The balls' motion is prescribed (System.fix_balls) or set directly, so every
kinematic quantity is known exactly. Shear is applied by spinning both balls
clockwise at the same rate: the contact points then slide past each other at
omega (r_a + r_b) while the centres stay put (no change of gap or of the
contact frame, no relative rotation), which keeps the test free of geometric
nonlinearity.
"""

import math

import numpy as np
import pytest

from rockdem.state import MODE_SHEAR, MODE_TENSION

RTOL = 1e-9  # docs/model.md 6.1


def joint_constants(pair_kit, sim):
    j = pair_kit.joint(sim)
    return j.kn, j.ks, j.rbar, j.nr, j.w  # w = 2 Rbar (times t = 1 m: the interface area)


def test_stiffness_and_geometry_from_parameters(pair_kit):
    """k_n = E*/(R_a + R_b), k_s = k_n / kappa*, Rbar = lambda min(R_a, R_b), l = 2Rbar/N_r."""
    sim = pair_kit.make_pair(ra=1.0e-3, rb=0.7e-3, fj_rmul=0.8, fj_nr=5, fj_emod=5e9, fj_kratio=2.5)
    fj = sim.fj
    assert fj.kn[0] == pytest.approx(5e9 / 1.7e-3, rel=1e-15)
    assert fj.ks[0] == pytest.approx(5e9 / 1.7e-3 / 2.5, rel=1e-15)
    assert fj.rbar[0] == pytest.approx(0.8 * 0.7e-3, rel=1e-15)
    assert fj.le[0] == pytest.approx(2 * 0.8 * 0.7e-3 / 5, rel=1e-15)
    assert fj.gc0[0] == pytest.approx(0.0, abs=1e-18)


@pytest.mark.parametrize("angle", [0.0, 30.0, 137.0])
def test_pull_apart_linear_then_breaks_in_tension(pair_kit, angle):
    """Slow pull: F_n = k_n 2Rbar t u_n up to the break; all N_r elements break in one step at fj_ten."""
    sim = pair_kit.make_pair(ra=1.0e-3, rb=0.7e-3, angle_deg=angle, fj_rmul=0.8, fj_nr=5)
    kn, _, rbar, nr, w = joint_constants(pair_kit, sim)
    ten = pair_kit.joint(sim).ten
    stiff = kn * w
    u_c = ten / kn  # the displacement at which sigma = fj_ten
    f_c = ten * w
    n0 = pair_kit.frame(sim).n
    dt = sim.dt
    v = u_c / (700.37 * dt)  # the break falls between steps 700 and 701
    sim.fix_balls([1], velocity=v * n0)

    un, fn, fs, ma, mb, ncr = [], [], [], [], [], []
    for _ in range(720):
        f, r = pair_kit.step(sim)
        un.append(f.un), fn.append(r.fn), fs.append(r.fs), ma.append(r.ma), mb.append(r.mb)
        ncr.append(sim.n_cracks)
    un, fn, fs, ma, mb, ncr = map(np.array, (un, fn, fs, ma, mb, ncr))
    kb = int(np.argmax(ncr > 0))  # first step with cracks
    assert ncr[kb] == nr and kb == 701

    pre = slice(0, kb)
    # prescribed motion: u_n after k steps is k v dt
    np.testing.assert_allclose(un[pre], np.arange(kb) * v * dt, rtol=0, atol=RTOL * u_c)
    # linear rise with stiffness k_n 2Rbar t (tension positive); no shear, no moment
    np.testing.assert_allclose(fn[pre], stiff * un[pre], rtol=0, atol=RTOL * f_c)
    late = un[pre] > 0.1 * u_c
    np.testing.assert_allclose(fn[pre][late] / un[pre][late], stiff, rtol=RTOL)
    assert np.all(np.abs(fs[pre]) <= RTOL * f_c)
    assert np.all(np.abs(ma[pre]) <= RTOL * f_c * rbar) and np.all(np.abs(mb[pre]) <= RTOL * f_c * rbar)
    # the break: the last force before it is the spring force at that displacement, below the
    # strength by less than one step's displacement, and the break displacement is the analytic one
    assert un[kb - 1] <= u_c < un[kb]
    assert un[kb] - un[kb - 1] == pytest.approx(v * dt, rel=1e-6)
    assert fn[kb - 1] == pytest.approx(stiff * un[kb - 1], rel=RTOL)
    assert 0.0 <= f_c - fn[kb - 1] <= stiff * v * dt * (1 + RTOL)
    # after the break: no tension, the open joint is deleted
    assert np.all(fn[kb:] == 0.0) and np.all(fs[kb:] == 0.0)
    assert sim.fj.active[0] == 0
    cr = sim.cracks
    assert np.all(cr["mode"] == MODE_TENSION)
    assert np.all(cr["step"] == kb)
    assert list(cr["element"]) == list(range(nr))
    assert np.all(cr["contact"] == 0) and np.all(cr["ball_a"] == 0) and np.all(cr["ball_b"] == 1)


@pytest.mark.parametrize("nr,rmul,ra,rb", [(1, 1.0, 1e-3, 1e-3), (4, 1.0, 1e-3, 0.6e-3), (7, 0.5, 0.8e-3, 1.1e-3)])
def test_tensile_strength_to_1e9(pair_kit, nr, rmul, ra, rb):
    """Displacement set just below / just above fj_ten / k_n: holds at F = fj_ten 2Rbar (1 - 1e-10), breaks above."""
    eps = 1e-10
    for side in (-1, 1):
        sim = pair_kit.make_pair(ra=ra, rb=rb, angle_deg=-63.0, fj_rmul=rmul, fj_nr=nr)
        kn, _, rbar, nr_, w = joint_constants(pair_kit, sim)
        assert rbar == pytest.approx(rmul * min(ra, rb), rel=1e-15)
        ten = pair_kit.joint(sim).ten
        pair_kit.place_b(sim, ten / kn * (1 + side * eps))
        f, r = pair_kit.step(sim)
        if side < 0:
            assert sim.n_cracks == 0
            # 1e-11 << eps: the force just below the break is fj_ten 2Rbar t to far better than 1e-9
            assert r.fn == pytest.approx(ten * w * (1 - eps), rel=1e-11)
            assert r.fn == pytest.approx(kn * w * f.un, rel=1e-12)
        else:
            assert sim.n_cracks == nr_, "all elements break together"
            assert np.all(sim.cracks["mode"] == MODE_TENSION)
            assert r.fn == 0.0 and r.fs == 0.0  # unbonded at once: no tension
            assert sim.fj.active[0] == 0


def test_compression_is_elastic_and_never_breaks_in_tension(pair_kit):
    sim = pair_kit.make_pair(fj_nr=3)
    kn, _, _, _, w = joint_constants(pair_kit, sim)
    pair_kit.place_b(sim, -50 * pair_kit.joint(sim).ten / kn)
    f, r = pair_kit.step(sim)
    assert sim.n_cracks == 0
    assert r.fn < 0 and r.fn == pytest.approx(kn * w * f.un, rel=1e-12)
    # force on b pushes b away from a
    assert sim.fj.out[0, :2] @ f.n > 0


SIGMAS = [0.0, -6e6, 1.5e6]  # normal stress on the joint, tension positive (fj_ten = 3 MPa)
ANGLES = [0.0, 15.0, 35.0, 60.0]


def _preload(pair_kit, sigma, fa, **kw):
    """A pair with normal stress sigma on the joint (centres fixed), not yet sheared."""
    sim = pair_kit.make_pair(ra=1.0e-3, rb=0.7e-3, angle_deg=20.0, fj_fa=fa, **kw)
    j = pair_kit.joint(sim)
    w = j.w
    pair_kit.place_b(sim, sigma / j.kn)
    f, r = pair_kit.step(sim)
    assert sim.n_cracks == 0
    assert r.fn / w == pytest.approx(sigma, rel=1e-9, abs=1e-3)
    return sim, f


def _spin(sim, w_rad):
    """Both balls spin at -w_rad (clockwise), centres fixed: shear slip w_rad (r_a + r_b) per second, no bending."""
    sim.fix_balls([0, 1], velocity=(0.0, 0.0), omega=-w_rad)


@pytest.mark.parametrize("fa", ANGLES)
@pytest.mark.parametrize("sigma", SIGMAS)
def test_shear_strength_coulomb_to_1e9(pair_kit, sigma, fa):
    """One step of slip to just below / just above tau_c = c - sigma tan(phi_b)."""
    eps = 1e-10
    for side in (-1, 1):
        sim, f = _preload(pair_kit, sigma, fa)
        _, ks, _, nr, w = joint_constants(pair_kit, sim)
        tau_c = pair_kit.joint(sim).coh - sigma * math.tan(math.radians(fa))
        slip = tau_c / ks * (1 + side * eps)
        _spin(sim, slip / (f.d * sim.dt))
        f, r = pair_kit.step(sim)
        if side < 0:
            assert sim.n_cracks == 0
            # shear force on b resists the slip of b's contact point (+t): F_s = -k_s 2Rbar t slip
            assert r.fs == pytest.approx(-tau_c * w * (1 - eps), rel=1e-12)
            # moments of the shear force about the centres: M_a = -r_a F_s, M_b = -r_b F_s (M_c = 0)
            assert r.ma == pytest.approx(-f.ra * r.fs, rel=1e-9)
            assert r.mb == pytest.approx(-f.rb * r.fs, rel=1e-9)
        else:
            assert sim.n_cracks == nr, "all elements break together"
            assert np.all(sim.cracks["mode"] == MODE_SHEAR)
            # unbonded at once: |F_s| <= mu max(0, -F_n)
            mu = pair_kit.joint(sim).fric
            assert abs(r.fs) <= mu * max(0.0, -r.fn) * (1 + 1e-12) + 1e-12 * tau_c * w
            if sigma < 0:
                assert r.fs == pytest.approx(-mu * abs(r.fn), rel=1e-12)
                assert r.fn == pytest.approx(sigma * w, rel=1e-9)
                assert sim.fj.active[0] == 1  # closed: still a flat joint (unbonded)
            if sigma > 0:
                assert r.fn == 0.0 and r.fs == 0.0
                assert sim.fj.active[0] == 0  # open and fully broken: deleted


@pytest.mark.parametrize("fa,sigma", [(0.0, 0.0), (35.0, -6e6), (60.0, 1.5e6)])
def test_shear_ramp_linear_then_breaks(pair_kit, fa, sigma):
    """Steady slip: F_s = -k_s 2Rbar t * slip up to the Coulomb strength; the break lies within one step."""
    sim, f = _preload(pair_kit, sigma, fa, fj_nr=3)
    _, ks, _, nr, w = joint_constants(pair_kit, sim)
    tau_c = pair_kit.joint(sim).coh - sigma * math.tan(math.radians(fa))
    s_c = tau_c / ks
    dt = sim.dt  # (changes once the joint is deleted)
    rate = s_c / (400.61 * dt)  # slip per second
    _spin(sim, rate / f.d)
    fs, ncr = [], []
    for _ in range(420):
        f, r = pair_kit.step(sim)
        fs.append(r.fs)
        ncr.append(sim.n_cracks)
    fs, ncr = np.array(fs), np.array(ncr)
    kb = int(np.argmax(ncr > 0))
    assert kb == 400 and ncr[kb] == nr
    slip = (np.arange(kb) + 1) * rate * dt
    np.testing.assert_allclose(fs[:kb], -ks * w * slip, rtol=1e-12, atol=1e-12 * tau_c * w)
    assert abs(fs[kb - 1]) / w <= tau_c < ks * slip[-1] + ks * rate * dt
    assert np.all(sim.cracks["mode"] == MODE_SHEAR) and np.all(sim.cracks["step"] == kb + 1)


def test_shear_force_follows_the_rotating_contact_frame(pair_kit):
    """A loaded joint turned rigidly by 90 degrees carries the same forces in its own frame (docs/model.md 2)."""
    sim, f0 = _preload(pair_kit, -2e6, 30.0)
    _, ks, _, _, w = joint_constants(pair_kit, sim)
    # a little shear slip (well below the strength), then stop
    slip = 0.3 * pair_kit.joint(sim).coh / ks
    _spin(sim, slip / (f0.d * sim.dt))
    pair_kit.step(sim)
    _spin(sim, 0.0)
    f0, r0 = pair_kit.step(sim)
    assert r0.fs == pytest.approx(-ks * w * slip, rel=1e-9)
    force0 = sim.fj.out[0, :2].copy()
    # turn b about a by 90 degrees in 300 steps; both balls spin so that the contact points do not slide
    n = 300
    dphi = 0.5 * math.pi / n
    rot = np.array([[math.cos(dphi), -math.sin(dphi)], [math.sin(dphi), math.cos(dphi)]])
    dt = sim.dt
    start = sim.balls.pos[1].copy()
    for k in range(n):
        f = pair_kit.frame(sim)
        target = np.linalg.matrix_power(rot, k + 1) @ start
        v = (target - sim.balls.pos[1]) / dt
        omega = float(v @ f.t) / f.d  # omega (r_a + r_b) = (v_b - v_a) . t: no slip
        sim.fix_balls([0], velocity=(0.0, 0.0), omega=omega)
        sim.fix_balls([1], velocity=v, omega=omega)
        pair_kit.step(sim)
    sim.fix_balls([0, 1], velocity=(0.0, 0.0), omega=0.0)
    f, r = pair_kit.step(sim)
    assert f.n == pytest.approx([-f0.n[1], f0.n[0]], abs=1e-9)
    assert f.un == pytest.approx(f0.un, rel=1e-6) and f.th == pytest.approx(0.0, abs=1e-15)
    assert r.fn == pytest.approx(r0.fn, rel=1e-6)
    assert r.fs == pytest.approx(r0.fs, rel=1e-9)
    np.testing.assert_allclose(sim.fj.out[0, :2], [-force0[1], force0[0]], rtol=1e-6, atol=1e-9 * np.abs(force0).max())
    assert sim.n_cracks == 0
