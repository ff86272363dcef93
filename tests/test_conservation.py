"""Conservation laws (docs/model.md section 6, tests 6 and 7).

Energy: with damping off and no breakage the flat-joint cluster is a
Hamiltonian system integrated by leapfrog. Velocities live at half steps, so
the kinetic energy at step k is estimated as (1/2) m v(k - 1/2) . v(k + 1/2)
(the estimate that leapfrog conserves exactly for linear forces), and the
strain energy is that of the joints at the positions x(k) the forces of step k
were computed from: (1/2) K_n u_n^2 + (1/2) K_b theta^2 + sum_e F_s,e^2 / (2 k_s A_e).

Momentum: every contact puts equal and opposite forces on its two balls, so
total linear momentum is constant to round-off. The moments are consistent with
the forces (M_a + M_b + (x_b - x_a) x F_b = (d - r_a - r_b) F_s = 0), so the
total angular momentum sum m x(k+1) x v(k+1/2) + I omega(k+1/2) is constant too.
"""

import numpy as np
import pytest
import reference as ref

from rockdem import System
from rockdem.genesis.lattice import jittered_lattice, lattice_pairs

STRONG = dict(fj_ten=1e15, fj_coh=1e15)


def cluster(seed, size=4e-3, gap=0.15e-3, every=1, **fj):
    pos, rad = jittered_lattice(size, size, 0.3e-3, 0.4e-3, seed=seed)
    pairs = lattice_pairs(pos, rad, gap)[::every]
    sim = System(pos - pos.mean(axis=0), rad, 2600.0, damping=0.0, lin_emod=5e9, lin_fric=0.5)
    params = dict(fj_emod=5e9, fj_kratio=2.0, fj_nr=3, fj_fric=0.4)
    params.update(fj)
    sim.add_flat_joints(pairs, **params)
    return sim


def kick(sim, rng, v_rms, flow=0.0):
    """Random velocities and spins (zero total momentum) plus an optional converging flow [1/s]."""
    b = sim.balls
    v = rng.normal(0.0, v_rms, (sim.n, 2))
    v -= (b.mass[:, None] * v).sum(axis=0) / b.mass.sum()
    b.vel[:] = v - flow * b.pos
    b.omega[:] = rng.normal(0.0, v_rms, sim.n) / b.radius


@pytest.mark.parametrize("seed,kratio,nr", [(3, 2.0, 3), (5, 1.2, 1), (7, 3.0, 4)])
def test_energy_constant_without_damping(seed, kratio, nr):
    sim = cluster(seed, fj_kratio=kratio, fj_nr=nr, **STRONG)
    assert sim.fj.a.size >= 1.5 * sim.n  # a connected, bonded cluster
    kick(sim, np.random.default_rng(seed), 0.05)
    b = sim.balls
    energies = []
    for k in range(201):  # one sample every 50 steps: 10^4 steps
        if k:
            sim.run(49)
        x, th, v_minus, w_minus = b.pos.copy(), b.theta.copy(), b.vel.copy(), b.omega.copy()
        sim.run(1)  # forces (and element shear forces) of the positions x
        ke = 0.5 * np.sum(b.mass * np.sum(v_minus * b.vel, axis=1)) + 0.5 * np.sum(b.inertia * w_minus * b.omega)
        pe = ref.flat_joint_energy(b._replace(pos=x, theta=th), sim.fj)
        energies.append((ke, pe))
        assert not np.any(sim.lin.out), "a linear contact touched: its energy would be missing"
    assert sim.step == 10001 and sim.n_cracks == 0
    ke, pe = np.array(energies).T
    total = ke + pe
    # the energy really sloshes between kinetic and strain energy
    assert pe.max() - pe.min() > 0.1 * total[0]
    np.testing.assert_allclose(total, total[0], rtol=1e-3)


def momenta(sim):
    b = sim.balls
    p = (b.mass[:, None] * b.vel).sum(axis=0)
    lz = b.mass * (b.pos[:, 0] * b.vel[:, 1] - b.pos[:, 1] * b.vel[:, 0])
    scale_p = np.sum(b.mass * np.hypot(b.vel[:, 0], b.vel[:, 1]))
    scale_l = np.sum(np.abs(lz)) + np.sum(b.inertia * np.abs(b.omega))
    return p, lz.sum() + np.sum(b.inertia * b.omega), scale_p, scale_l


@pytest.mark.parametrize("offset", [0.0, 0.05])
def test_momentum_conserved_through_breakage_and_collisions(offset):
    """Flat joints that break, deleted joints that touch again, linear contacts: no walls, no damping."""
    sim = cluster(4, size=5e-3, every=2, fj_ten=2e6, fj_coh=4e6)
    kick(sim, np.random.default_rng(2), 0.3, flow=1000.0)
    sim.balls.pos[:] += offset  # momentum conservation does not depend on the origin
    sim.balls.pos_build[:] = sim.balls.pos
    p0, l0, sp, sl = momenta(sim)
    used_linear = used_deleted = False
    for _ in range(300):
        sim.run(10)
        p, lz, _, _ = momenta(sim)
        np.testing.assert_allclose(p, p0, rtol=0, atol=1e-13 * sp)
        assert abs(lz - l0) <= 1e-12 * sl
        used_linear |= bool(np.any(sim.lin.out[:, :2]))
        used_deleted |= bool(np.any((sim.fj.active == 0) & np.any(sim.fj.out[:, :2] != 0, axis=1)))
    assert sim.n_cracks > 50 and used_linear and used_deleted  # every contact family took part


def test_kinetic_energy_is_half_m_v2_plus_half_i_omega2():
    """System.kinetic_energy (the lab tests' energy series) against its definition, ball by ball:
    sum (1/2) m |v|^2 + (1/2) I omega^2, with m = rho pi R^2 t and I = m R^2 / 2 (a disk, t = 1 m)."""
    rng = np.random.default_rng(3)
    r = np.array([1e-3, 2e-3, 0.5e-3])
    sim = System(np.array([[0.0, 0.0], [1e-2, 0.0], [0.0, 1e-2]]), r, 2500.0)
    v, w = rng.normal(0, 0.1, (3, 2)), rng.normal(0, 50.0, 3)
    sim.balls.vel[:] = v
    sim.balls.omega[:] = w
    m = 2500.0 * np.pi * r**2
    want = sum(0.5 * m[i] * (v[i] @ v[i]) + 0.5 * (0.5 * m[i] * r[i] ** 2) * w[i] ** 2 for i in range(3))
    assert sim.kinetic_energy() == pytest.approx(want, rel=1e-12)
    # bit for bit the sum it replaced (docs/performance.md, "The sample overhead"), on many balls
    n = 1000
    big = System(rng.random((n, 2)), rng.uniform(0.5e-3, 2e-3, n), 2500.0)
    b = big.balls
    b.vel[:] = rng.normal(0, 0.1, (n, 2))
    b.omega[:] = rng.normal(0, 50.0, n)
    old = float(0.5 * np.sum(b.mass * np.sum(b.vel**2, axis=1)) + 0.5 * np.sum(b.inertia * b.omega**2))
    assert big.kinetic_energy() == old
