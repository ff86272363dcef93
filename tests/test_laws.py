"""The scalar contact laws of rockdem.kernels.laws against docs/model.md 2.2 (analytic facts).

- coulomb_cap: |F_s| <= cap with the sign kept;
- unbonded_element: the integral of sigma = k_n min(g, 0) over the element, checked
  by numerical quadrature and by additivity (elements tile an interface);
- bonded_breaks: tension first (sigma > fj_ten), then shear (tau > c - sigma tan(phi_b)).
"""

import math

import numpy as np
import pytest

from rockdem.kernels.laws import bonded_breaks, coulomb_cap, unbonded_element


def test_coulomb_cap():
    assert coulomb_cap(5.0, 3.0) == 3.0
    assert coulomb_cap(-5.0, 3.0) == -3.0
    assert coulomb_cap(2.0, 3.0) == 2.0
    assert coulomb_cap(-2.0, 3.0) == -2.0
    assert coulomb_cap(7.0, 0.0) == 0.0 and coulomb_cap(-7.0, 0.0) == 0.0


def quadrature(kn, ge, th, le):
    """F and M of sigma = k_n min(g, 0) over [-le/2, le/2] by Gauss-Legendre quadrature.

    The integrand is a polynomial on each side of the zero crossing of g, so a 4-point rule
    on each side is exact up to round-off.
    """
    h = 0.5 * le
    cuts = [-h, h]
    if th != 0 and -h < ge / th < h:
        cuts.insert(1, ge / th)
    x, w = np.polynomial.legendre.leggauss(4)
    f = m = 0.0
    for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
        eta = 0.5 * (hi - lo) * x + 0.5 * (hi + lo)
        sig = kn * np.minimum(ge - th * eta, 0.0)
        f += 0.5 * (hi - lo) * np.sum(w * sig)
        m += 0.5 * (hi - lo) * np.sum(w * sig * eta)
    return f, m


@pytest.mark.parametrize(
    "ge,th",
    [
        (-1e-6, 0.0),  # uniformly closed
        (1e-6, 0.0),  # uniformly open
        (0.0, 0.0),  # just touching: carries nothing
        (-1e-6, 1e-3),  # closed, tilted
        (-1e-6, -1e-3),
        (0.0, 2e-3),  # half closed (the eta > 0 half)
        (0.0, -2e-3),  # the eta < 0 half
        (1e-7, 1e-3),  # mostly open
        (-1e-7, -1e-3),  # mostly closed
        (5e-7, 1e-3),  # open: the zero crossing is at the element's end
        (1e-6, 1e-4),  # open everywhere
    ],
)
def test_unbonded_element_is_the_compression_integral(ge, th):
    kn, le = 3e12, 1e-3
    fn, me = unbonded_element(kn, ge, th, le)
    f, m = quadrature(kn, ge, th, le)
    scale = kn * le * (abs(ge) + abs(th) * le)
    assert fn == pytest.approx(f, rel=1e-10, abs=1e-14 * scale)
    assert me == pytest.approx(m, rel=1e-10, abs=1e-14 * scale * le)
    assert fn <= 0.0, "an unbonded element never pulls"
    if th > 0 and fn < 0:
        assert me < 0  # the closed part lies at eta > 0: compression there turns b clockwise
    if ge >= 0 and th == 0:
        assert fn == 0.0 and me == 0.0


def test_unbonded_element_random_against_quadrature():
    rng = np.random.default_rng(3)
    kn, le = 2e12, 0.6e-3
    for _ in range(300):
        ge = rng.normal() * 1e-6
        th = rng.normal() * 4e-3
        fn, me = unbonded_element(kn, ge, th, le)
        f, m = quadrature(kn, ge, th, le)
        scale = kn * le * (abs(ge) + abs(th) * le)
        assert fn == pytest.approx(f, rel=1e-9, abs=1e-13 * scale)
        assert me == pytest.approx(m, rel=1e-9, abs=1e-13 * scale * le)


@pytest.mark.parametrize("nr", [1, 2, 5])
def test_unbonded_elements_tile_the_interface(nr):
    """sum_e F_n,e and sum_e (F_n,e xi_e + M_e) equal the integrals over the whole interface."""
    rng = np.random.default_rng(nr)
    kn, rbar = 4e12, 0.5e-3
    le = 2 * rbar / nr
    xi = -rbar + (np.arange(nr) + 0.5) * le
    for _ in range(50):
        un, th = rng.normal() * 1e-7, rng.normal() * 1e-3
        parts = [unbonded_element(kn, un - th * x, th, le) for x in xi]
        fn = sum(p[0] for p in parts)
        mc = sum(p[0] * x + p[1] for p, x in zip(parts, xi, strict=True))
        f, m = quadrature(kn, un, th, 2 * rbar)
        scale = kn * rbar * (abs(un) + abs(th) * rbar)
        assert fn == pytest.approx(f, rel=1e-9, abs=1e-13 * scale)
        assert mc == pytest.approx(m, rel=1e-9, abs=1e-13 * scale * rbar)


def test_fully_closed_unbonded_element_equals_bonded_element():
    """Where the whole element is in compression the unbonded law equals the bonded one."""
    kn, le, ge, th = 3e12, 0.4e-3, -2e-6, 1e-3
    fn, me = unbonded_element(kn, ge, th, le)
    assert fn == pytest.approx(kn * le * ge, rel=1e-12)
    assert me == pytest.approx(-kn * th * le**3 / 12, rel=1e-12)


def test_bonded_breaks_tension_then_shear():
    ten, coh, fa = 3e6, 8e6, 30.0
    tanfa = math.tan(math.radians(fa))
    assert bonded_breaks(ten * (1 + 1e-12), 0.0, ten, coh, tanfa) == 1
    assert bonded_breaks(ten, 0.0, ten, coh, tanfa) == 0  # strictly above the strength
    # tension wins over shear when both are exceeded
    assert bonded_breaks(2 * ten, 10 * coh, ten, coh, tanfa) == 1
    for sig in (-20e6, -1e6, 0.0, 1e6, ten):
        tau_c = coh - sig * tanfa  # compression (sig < 0) raises the shear strength
        assert bonded_breaks(sig, tau_c * (1 - 1e-12), ten, coh, tanfa) == 0
        assert bonded_breaks(sig, tau_c * (1 + 1e-12), ten, coh, tanfa) == 2
    # phi_b = 0: the shear strength is the cohesion whatever the normal stress
    assert bonded_breaks(-50e6, coh * (1 + 1e-12), ten, coh, 0.0) == 2
    # no strength at all: any tension breaks it, pure compression with friction holds
    assert bonded_breaks(1.0, 0.0, 0.0, 0.0, tanfa) == 1
    assert bonded_breaks(-1.0, 0.0, 0.0, 0.0, tanfa) == 0
