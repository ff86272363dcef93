"""Shear together with bending on one flat joint (docs/model.md 2.2, "Strength").

A joint is given a fixed relative rotation theta_0 (so its elements carry unequal
normal stresses sigma_e = -k_n theta_0 xi_e: tension on one side, compression on the
other) and is then sheared at a constant rate: both balls spin at the same prescribed
rate omega, which leaves theta_rel, u_n and the frame unchanged and gives every element
the same shear increment, delta_s = -omega (r_a + r_b) dt. Each element must break in
shear when its own tau_e = |F_s,e| / A_e exceeds tau_c,e = c - sigma_e tan(phi_b): the
most tensile element first, then the next, each at a step computed by hand below. Using
the joint's average normal stress (zero here) would break all four at once, at c.
"""

import math

import numpy as np
import pytest

from rockdem.state import MODE_SHEAR


def _hand_break_steps(kn, ks, le, nr, rbar, theta0, ds, coh, tanfa):
    """Element by element: sigma_e, tau_c,e and the step at which each element's shear first exceeds it."""
    out = []
    for e in range(nr):
        xi = -rbar + (e + 0.5) * le
        sigma = kn * (-theta0 * xi)  # u_n = 0: g_e = -theta xi
        tau_c = coh - sigma * tanfa
        f, n = 0.0, 0
        while True:  # the element's own shear force, one step's increment at a time
            n += 1
            f += -ks * le * ds
            if abs(f) / le > tau_c:
                break
        out.append({"element": e, "xi": xi, "sigma": sigma, "tau_c": tau_c, "step": n, "force": f})
    return out


@pytest.mark.parametrize("fa", [20.0, 30.0, 45.0])
def test_shear_with_bending_breaks_each_element_at_its_own_strength(pair_kit, fa):
    ten, coh = 3e6, 8e6
    sim = pair_kit.make_pair(angle_deg=35.0, fj_ten=ten, fj_coh=coh, fj_fa=fa, fj_nr=4)
    j = pair_kit.joint(sim)
    xi_out = -j.rbar + 0.5 * j.le  # the outermost element on the tension side (theta_0 > 0)
    theta0 = 0.5 * ten / (j.kn * -xi_out)  # its sigma: half the tensile strength
    sim.balls.theta[1] = theta0  # ball b (the joint was installed at theta = 0)
    dt = sim.dt
    f = pair_kit.frame(sim)
    rate = 3e3 / (j.ks * (f.ra + f.rb) * dt)  # about 3 kPa of element shear stress per step
    sim.fix_balls([0, 1], velocity=(0.0, 0.0), omega=rate)
    ds = -rate * (f.ra + f.rb) * dt
    hand = _hand_break_steps(j.kn, j.ks, j.le, j.nr, j.rbar, theta0, ds, coh, math.tan(math.radians(fa)))
    assert all(h["sigma"] < ten for h in hand), "no element may break in tension"
    # the elements' strengths differ: the most tensile is the weakest
    assert [h["element"] for h in sorted(hand, key=lambda h: h["tau_c"])] == [0, 1, 2, 3]
    last = hand[-1]["step"]
    sim.run(last + 5)
    cr = sim.cracks
    assert cr["mode"].tolist() == [MODE_SHEAR] * 4
    assert cr["element"].tolist() == [0, 1, 2, 3]
    # a break in the n-th step is recorded with the steps done before it (n - 1)
    assert cr["step"].tolist() == [h["step"] - 1 for h in hand]
    # the average normal stress is zero: all four would have broken together, at tau = c
    avg = _hand_break_steps(j.kn, j.ks, j.le, j.nr, j.rbar, 0.0, ds, coh, 0.0)[0]["step"]
    assert hand[0]["step"] < avg < hand[-1]["step"]


def test_joint_forces_match_the_hand_sums_before_the_first_break(pair_kit):
    """Before any break: F_s = N_r times one element's force, M_c = -K_r theta_0, F_n = 0 (u_n = 0)."""
    sim = pair_kit.make_pair(angle_deg=-20.0, fj_ten=3e6, fj_coh=8e6, fj_fa=30.0, fj_nr=4)
    j = pair_kit.joint(sim)
    theta0 = 0.5 * 3e6 / (j.kn * (j.rbar - 0.5 * j.le))
    sim.balls.theta[1] = theta0
    dt = sim.dt
    f = pair_kit.frame(sim)
    rate = 3e3 / (j.ks * (f.ra + f.rb) * dt)
    sim.fix_balls([0, 1], velocity=(0.0, 0.0), omega=rate)
    ds = -rate * (f.ra + f.rb) * dt
    steps = 50
    sim.run(steps)
    assert sim.n_cracks == 0
    r = pair_kit.resultants(sim, pair_kit.frame(sim))
    fs_hand = j.nr * steps * (-j.ks * j.le * ds)
    kr = j.kn * j.w**3 / 12.0
    np.testing.assert_allclose(r.fs, fs_hand, rtol=1e-9)
    np.testing.assert_allclose(r.mc, -kr * theta0, rtol=1e-9)
    assert abs(r.fn) <= 1e-9 * j.kn * j.w * j.rbar * theta0
