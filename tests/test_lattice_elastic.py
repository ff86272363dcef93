"""Elastic constants of a bonded triangular lattice (docs/model.md section 6, test 5).

A regular triangular (hexagonal) lattice of equal disks with spacing d = 2R, every
neighbour pair joined by a spring of axial stiffness K_n and shear stiffness K_s
[N/m], is, for a homogeneous strain, an isotropic plane-stress sheet (thickness t) with

    E  = 2 sqrt(3) K_n (K_n + K_s) / ((3 K_n + K_s) t)
    nu = (K_n - K_s) / (3 K_n + K_s)

(Griffiths & Mustoe 2001, "Modelling of elastic continua using a grillage of
structural elements based on discrete element concepts", IJNME 50:1759-1775,
who give the inverse: K_n = E t / (sqrt(3) (1 - nu)), K_s = E t (1 - 3 nu) /
(sqrt(3) (1 - nu^2)). Limits: K_s = 0 is the central-force lattice, E = 2 K_n /
(sqrt(3) t), nu = 1/3; K_s = K_n gives nu = 0, E = sqrt(3) K_n / t.)
test_lattice_formulas derives these from the bond sums.

For a flat joint K_n = k_n 2Rbar t = E* 2Rbar / (2R) t and K_s = K_n / kappa*; the
bending stiffness does not enter because the balls do not rotate under a
homogeneous strain (each ball is a centre of symmetry of its neighbours).

The simulation: the two outer rings of balls move with the affine velocity of a
strain ramp, the interior follows under local damping and settles; the stress is
measured from the contact forces of the interior balls, the strain from a fit to
their displacements.
"""

import numpy as np
import pytest

from rockdem import System
from rockdem.genesis.lattice import hex_lattice, lattice_pairs

SQ3 = np.sqrt(3.0)


def lattice_formulas(kn, ks, t=1.0):
    return 2 * SQ3 * kn * (kn + ks) / ((3 * kn + ks) * t), (kn - ks) / (3 * kn + ks)


def bond_sum_stress(eps, kn, ks, d):
    """Stress (tension positive) of the lattice under a homogeneous strain, summed over the 3 bond directions.

    Bond a -> b along n, length d: relative displacement d eps n; the bond pulls b back with
    K_n d (n.eps.n) n + K_s d (t.eps.n) t; per ball (cell area sqrt(3)/2 d^2, t = 1) three bonds.
    """
    area = SQ3 / 2 * d * d
    s = np.zeros((2, 2))
    for ang in (0.0, np.pi / 3, 2 * np.pi / 3):
        n = np.array([np.cos(ang), np.sin(ang)])
        t = np.array([-n[1], n[0]])
        pull = kn * d * (n @ eps @ n) * n + ks * d * (t @ eps @ n) * t
        s += np.outer(pull, d * n)
    s /= area
    return 0.5 * (s + s.T)


@pytest.mark.parametrize("kappa", [0.8, 1.0, 2.5, 1e9])
def test_lattice_formulas(kappa):
    """The closed forms equal the bond-sum stiffness (C11 = E/(1-nu^2), C12 = nu C11, C66 = E/(2(1+nu)))."""
    kn = 7.0e9
    ks = kn / kappa
    e, nu = lattice_formulas(kn, ks)
    c11, c12 = e / (1 - nu**2), nu * e / (1 - nu**2)
    for d in (1e-3, 3.3e-3):
        s = bond_sum_stress(np.diag([1.0, 0.0]), kn, ks, d)
        assert s[0, 0] == pytest.approx(c11, rel=1e-12) and s[1, 1] == pytest.approx(c12, rel=1e-12, abs=1e-3)
        s = bond_sum_stress(np.diag([0.0, 1.0]), kn, ks, d)
        assert s[1, 1] == pytest.approx(c11, rel=1e-12) and s[0, 0] == pytest.approx(c12, rel=1e-12, abs=1e-3)
        s = bond_sum_stress(np.array([[0.0, 0.5], [0.5, 0.0]]), kn, ks, d)  # engineering shear strain 1
        assert s[0, 1] == pytest.approx(e / (2 * (1 + nu)), rel=1e-12)
        # an arbitrary direction: isotropy
        rot = np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
        s = bond_sum_stress(rot @ np.diag([1.0, 0.0]) @ rot.T, kn, ks, d)
        np.testing.assert_allclose(rot.T @ s @ rot, [[c11, 0], [0, c12]], rtol=1e-12, atol=1e-6 * c11)
    # Griffiths & Mustoe's inverse
    assert kn == pytest.approx(e / (SQ3 * (1 - nu)), rel=1e-12)
    assert ks == pytest.approx(e * (1 - 3 * nu) / (SQ3 * (1 - nu**2)), rel=1e-9, abs=1e-6 * kn)


R = 0.5e-3
NX = NY = 16


def lattice_run(kappa, eps, emod=10e9, rmul=1.0, nramp=300, nhold=700):
    """Impose strain ``eps`` (2x2) on the outer rings, relax; returns (stress, fitted strain, sim)."""
    x0 = hex_lattice(NX, NY, R)
    centre = x0.mean(axis=0)
    rel = x0 - centre
    half = np.abs(rel).max(axis=0)
    ring = (np.abs(rel[:, 0]) > half[0] - 2.5 * R) | (np.abs(rel[:, 1]) > half[1] - 2.5 * R)
    sim = System(x0, R, 2600.0, lin_emod=emod, damping=0.7)
    sim.add_flat_joints(
        lattice_pairs(x0, R, 1e-6 * R), fj_emod=emod, fj_kratio=kappa, fj_ten=1e15, fj_coh=1e15, fj_nr=2,
        fj_rmul=rmul,
    )  # fmt: skip
    dt = sim.dt
    # the shear springs are incremental: the strain must be applied by motion, not by moving positions
    sim.fix_balls(np.flatnonzero(ring), velocity=rel[ring] @ eps.T / (nramp * dt))
    sim.run(nramp)
    sim.fix_balls(np.flatnonzero(ring), velocity=(0.0, 0.0))
    sim.run(nhold)
    assert sim.n_cracks == 0 and np.abs(sim.balls.pos[ring] - (x0[ring] + rel[ring] @ eps.T)).max() < 1e-12

    # strain: least-squares displacement gradient of the interior balls
    inner = ~ring
    u = sim.balls.pos[inner] - x0[inner]
    grad = np.linalg.lstsq(np.column_stack([rel[inner], np.ones(inner.sum())]), u, rcond=None)[0][:2].T
    strain = 0.5 * (grad + grad.T)
    # stress: Love-Weber sum over the hexagonal cells of the balls within 0.6 of the half-size, tension
    # positive; each contact is shared by its two balls (weight 1/2 per ball in the set)
    inside = np.sum(rel**2, axis=1) <= (0.6 * half.min()) ** 2
    assert not (inside & ring).any()
    c = sim.contacts()
    weight = 0.5 * (inside[c["a"]].astype(float) + inside[c["b"]])
    force_on_b = np.column_stack([c["fx"], c["fy"]])
    s = -(force_on_b * weight[:, None]).T @ c["branch"] / (inside.sum() * SQ3 / 2 * (2 * R) ** 2)
    return 0.5 * (s + s.T), strain, sim


@pytest.mark.parametrize("kappa", [1.5, 2.5, 4.0])
def test_lattice_young_and_poisson(kappa):
    e_fj = 10e9
    kn_bond = e_fj / (2 * R) * 2 * R  # k_n 2Rbar t [N/m] (fj_rmul = 1)
    e_th, nu_th = lattice_formulas(kn_bond, kn_bond / kappa)
    e0 = 1e-4
    sx, ex, sim = lattice_run(kappa, np.diag([e0, 0.0]))
    sy, ey, _ = lattice_run(kappa, np.diag([0.0, e0]))
    ss, es, _ = lattice_run(kappa, np.array([[0.0, e0], [e0, 0.0]]))
    # the interior settled on the imposed homogeneous strain
    for got, want in ((ex, np.diag([e0, 0.0])), (ey, np.diag([0.0, e0])), (es, [[0, e0], [e0, 0]])):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-4 * e0)
    assert sx[0, 0] > 0, "stretching gives tension (tension positive)"
    # plane-stress isotropic stiffness from the two uniaxial strains
    c11 = 0.5 * (sx[0, 0] / ex[0, 0] + sy[1, 1] / ey[1, 1])
    c12 = 0.5 * (sx[1, 1] / ex[0, 0] + sy[0, 0] / ey[1, 1])
    nu = c12 / c11
    e = c11 * (1 - nu**2)
    assert e == pytest.approx(e_th, rel=0.02)
    assert nu == pytest.approx(nu_th, rel=0.02)
    # isotropy: the shear modulus is E / (2 (1 + nu))
    g = ss[0, 1] / (2 * es[0, 1])
    assert g == pytest.approx(e_th / (2 * (1 + nu_th)), rel=0.02)
    assert abs(ss[0, 0]) < 0.01 * abs(ss[0, 1]) and abs(sx[0, 1]) < 0.01 * sx[0, 0]
    assert np.abs(sim.balls.theta).max() < 1e-3 * e0, "the balls hardly rotate"


def test_lattice_radius_multiplier_scales_stiffness():
    """With fj_rmul = lambda the bond stiffness is lambda K_n (same kappa*): E scales by lambda, nu does not."""
    e0 = 1e-4
    sx1, ex1, _ = lattice_run(2.0, np.diag([e0, 0.0]))
    sx2, ex2, _ = lattice_run(2.0, np.diag([e0, 0.0]), rmul=0.6)
    np.testing.assert_allclose(sx2 / ex2[0, 0], 0.6 * sx1 / ex1[0, 0], rtol=0.02, atol=0.001 * sx1[0, 0] / e0)
