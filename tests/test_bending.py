"""Bending of one flat joint (docs/model.md section 6, test 3, and "Resultants").

Two equal balls with fixed centres spin in opposite directions (a at -w, b at
+w), so the relative rotation theta_rel = theta_b - theta_a grows by 2 w dt per
step while the contact points do not slide (omega_a r_a + omega_b r_b = 0).

While every element is bonded the interface is a beam section of width 2Rbar:
M_c = -k_n t (2Rbar)^3 / 12 * theta_rel (M_c < 0 resists a counter-clockwise
rotation of b), F_n = 0. The opening is g(xi) = u_n - theta_rel xi, so for
theta_rel > 0 the elements at xi < 0 open: the outermost one (xi_0 = -Rbar + l/2)
reaches fj_ten first, at theta = fj_ten / (k_n |xi_0|), then the next, and the
elements in compression never break.
"""

import math

import numpy as np
import pytest

from rockdem.state import MODE_TENSION


def counter_spin(sim, w):
    sim.fix_balls([0], velocity=(0.0, 0.0), omega=-w)
    sim.fix_balls([1], velocity=(0.0, 0.0), omega=w)


def element_centres(j):
    return -j.rbar + (np.arange(j.nr) + 0.5) * j.le, j.le


def partial_resultants(j, th, bonded):
    """F_n, M_c of an interface at u_n = 0 with only ``bonded`` elements carrying load.

    The broken elements here are all on the open side (g > 0): they carry nothing.
    """
    xi, le = element_centres(j)
    kn = j.kn
    fne = kn * le * (-th * xi)
    me = -kn * th * le**3 / 12.0
    fn = np.sum(np.where(bonded, fne, 0.0))
    mc = np.sum(np.where(bonded, fne * xi + me, 0.0))
    return fn, mc


@pytest.mark.parametrize("angle", [0.0, 30.0, 245.0])
@pytest.mark.parametrize("nr,rmul", [(1, 1.0), (3, 0.7), (4, 1.0), (5, 0.9)])
@pytest.mark.parametrize("sense", [1, -1])
def test_bending_stiffness_while_bonded(pair_kit, angle, nr, rmul, sense):
    """M_c = -k_n t (2Rbar)^3/12 theta, the sign resisting the rotation; no net normal or shear force."""
    r = 1e-3
    sim = pair_kit.make_pair(ra=r, rb=r, angle_deg=angle, fj_nr=nr, fj_rmul=rmul, fj_ten=1e12, fj_coh=1e12)
    j = pair_kit.joint(sim)
    assert j.rbar == pytest.approx(rmul * r, rel=1e-15)
    kb = j.kn * j.w**3 / 12.0
    th_end = 1e-4
    counter_spin(sim, sense * th_end / (2 * 50 * sim.dt))
    for k in range(51):
        f, res = pair_kit.step(sim)
        assert f.th == pytest.approx(sense * 2 * k * th_end / 100, rel=1e-12, abs=1e-20)
        scale = kb * th_end
        assert res.mb == pytest.approx(-kb * f.th, rel=1e-9, abs=1e-12 * scale)
        assert res.ma == pytest.approx(kb * f.th, rel=1e-9, abs=1e-12 * scale)  # M_a = -M_c
        if k:
            assert np.sign(res.mb) == -sense, "the bending moment on b must oppose its rotation"
        assert abs(res.fn) <= 1e-12 * scale / j.rbar
        assert abs(res.fs) <= 1e-12 * scale / j.rbar
    assert sim.n_cracks == 0


def test_parallel_bond_identity():
    """sum_e l xi_e^2 + N_r l^3/12 = (2Rbar)^3/12: the element bending terms complete the beam section."""
    for nr in range(1, 9):
        rbar = 0.37e-3
        le = 2 * rbar / nr
        xi = -rbar + (np.arange(nr) + 0.5) * le
        assert np.sum(le * xi**2) + nr * le**3 / 12 == pytest.approx((2 * rbar) ** 3 / 12, rel=1e-14)


@pytest.mark.parametrize("nr", [4, 6])
@pytest.mark.parametrize("sense", [1, -1])
def test_outer_element_breaks_first_then_the_next(pair_kit, nr, sense):
    r = 1e-3
    angle = 30.0
    sim = pair_kit.make_pair(ra=r, rb=r, angle_deg=angle, fj_nr=nr, fj_coh=1e12)
    j = pair_kit.joint(sim)
    xi, le = element_centres(j)
    kn, ten = j.kn, j.ten
    # elements in the order they open (theta > 0: xi < 0 first, outermost first)
    order = np.argsort(sense * xi)
    opening = order[: nr // 2]
    th_break = ten / (kn * np.abs(xi[opening]))  # |theta| at which each opening element breaks
    steps_per = 150.37
    dth = th_break[0] / steps_per
    counter_spin(sim, sense * dth / (2 * sim.dt))
    n_steps = int(th_break[-1] / dth) + 20
    bonded = np.ones(nr, bool)
    broken_at = []
    for k in range(n_steps):
        f, res = pair_kit.step(sim)
        th = f.th
        assert th == pytest.approx(sense * k * dth, rel=1e-9, abs=1e-20)
        before = sim.n_cracks
        # which elements should break in this step (bonded law, sigma = k_n g_e > fj_ten)
        newly = bonded & (kn * (-th * xi) > ten)
        bonded &= ~newly
        assert sim.fj.bonded[0, :nr].astype(bool).tolist() == bonded.tolist(), f"step {k}"
        if newly.any():
            broken_at.append((k, np.flatnonzero(newly).tolist()))
        fn, mc = partial_resultants(j, th, bonded)
        scale = kn * j.w**3 / 12 * abs(th) + 1e-30
        assert res.mc == pytest.approx(mc, rel=1e-9, abs=1e-12 * scale), f"step {k}"
        assert res.fn == pytest.approx(fn, rel=1e-9, abs=1e-12 * scale / j.rbar)
        assert abs(res.fs) <= 1e-12 * scale / j.rbar
        assert sim.n_cracks == before
    # one element at a time, outermost first, each exactly where the analytic rotation says
    assert [e for _, es in broken_at for e in es] == opening.tolist()
    assert all(len(es) == 1 for _, es in broken_at)
    for (k, _), thb in zip(broken_at, th_break, strict=True):
        assert (k - 1) * dth <= thb < k * dth
    # partial damage: the compressed half stays bonded
    assert bonded.sum() == nr - nr // 2
    # crack records: one per element, with its index, centroid, orientation and length
    cr = sim.cracks
    assert cr["element"].tolist() == opening.tolist()
    assert cr["step"].tolist() == [k for k, _ in broken_at]
    assert np.all(cr["mode"] == MODE_TENSION) and np.all(cr["contact"] == 0)
    n = np.array([math.cos(math.radians(angle)), math.sin(math.radians(angle))])
    t = np.array([-n[1], n[0]])
    xc = r * n  # contact point of two touching equal balls, a at the origin
    np.testing.assert_allclose(cr["x"], xc[0] + xi[opening] * t[0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(cr["y"], xc[1] + xi[opening] * t[1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(cr["angle_deg"], (angle + 90.0) % 180.0, atol=1e-9)
    np.testing.assert_allclose(cr["length"], le, rtol=1e-15)
    assert sim.fj.active[0] == 1
