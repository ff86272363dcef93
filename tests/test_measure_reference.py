"""The remaining jitted measurement sums (rockdem.kernels.measure) against NumPy twins."""

import numpy as np
import pytest
from test_measure import loaded  # noqa: F401  (the loaded-specimen fixture)

from rockdem.kernels.measure import best_fit_gradient, mean_displacement, sum_rows
from rockdem.measure.energy import strain_energy
from rockdem.measure.sample import sample_sums
from rockdem.measure.stress import circle_stress_slots


def test_best_fit_gradient_equals_least_squares():
    rng = np.random.default_rng(3)
    ref = rng.uniform(0, 0.01, (200, 2))
    cur = ref @ np.array([[1e-3, -2e-4], [5e-4, -3e-3]]).T + rng.normal(0, 1e-7, ref.shape) + 0.2
    ids = np.sort(rng.choice(200, 120, replace=False))
    X = np.column_stack([ref[ids], np.ones(ids.size)])
    coef = np.linalg.lstsq(X, cur[ids], rcond=None)[0]  # cur ~ G ref + c
    np.testing.assert_allclose(best_fit_gradient(ref, cur, ids), coef[:2].T, rtol=1e-9, atol=1e-15)
    assert np.isnan(best_fit_gradient(ref, cur, ids[:2])).all()  # too few balls: no fit


def test_mean_displacement_and_sum_rows():
    rng = np.random.default_rng(4)
    a, b = rng.normal(size=(50, 2)), rng.normal(size=(50, 2))
    ids = np.array([3, 7, 7, 20, 49])
    np.testing.assert_allclose(mean_displacement(a, b, ids), (b[ids] - a[ids]).mean(axis=0), rtol=1e-13)
    np.testing.assert_allclose(sum_rows(a, ids), a[ids].sum(axis=0), rtol=1e-13)
    assert np.all(mean_displacement(a, b, ids[:0]) == 0.0)


def _energy_twin(sim):
    """Vectorised twin of contact_strain_energy (same definitions, NumPy only)."""
    b, fj, lin, wc = sim.balls, sim.fj, sim.lin, sim.wc
    pos, r = b.pos, b.radius
    e = 0.0

    def normal_shear(a, bb, out):
        n = pos[bb] - pos[a]
        n /= np.linalg.norm(n, axis=1)[:, None]
        return np.sum(out[:, :2] * n, axis=1), -out[:, 0] * n[:, 1] + out[:, 1] * n[:, 0]

    live = np.any(fj.out != 0, axis=1)
    fn, fs = normal_shear(fj.a, fj.b, fj.out)
    act = (fj.active != 0) & live
    w = 2 * fj.rbar[act]
    kn, ks, kr = fj.kn[act] * w, fj.ks[act] * w, fj.kn[act] * w**3 / 12
    mc = 0.5 * (fj.out[act, 3] - fj.out[act, 2] + (r[fj.b[act]] - r[fj.a[act]]) * fs[act])
    e += np.sum(fn[act] ** 2 / (2 * kn) + mc**2 / (2 * kr) + np.where(ks > 0, fs[act] ** 2 / (2 * np.where(ks > 0, ks, 1)), 0))
    dead = (fj.active == 0) & live
    e += np.sum(fn[dead] ** 2 / (2 * fj.lkn[dead]))
    e += np.sum(np.where(fj.lks[dead] > 0, fs[dead] ** 2 / (2 * np.where(fj.lks[dead] > 0, fj.lks[dead], 1)), 0))
    ll = np.any(lin.out[:, :2] != 0, axis=1)
    fn, fs = normal_shear(lin.a[ll], lin.b[ll], lin.out[ll])
    e += np.sum(fn**2 / (2 * lin.kn[ll]) + np.where(lin.ks[ll] > 0, fs**2 / (2 * np.where(lin.ks[ll] > 0, lin.ks[ll], 1)), 0))
    e += np.sum(np.sum(wc.out[:, :2] ** 2, axis=1) / (2 * wc.kn))
    sj = sim.sj  # smooth joints: the force split on the joint's own normal and tangent
    fn_sj = np.sum(sj.out[:, :2] * sj.normal, axis=1)
    fs_sj = -sj.out[:, 0] * sj.normal[:, 1] + sj.out[:, 1] * sj.normal[:, 0]
    e += np.sum(fn_sj**2 / (2 * sj.kn * sj.area) + fs_sj**2 / (2 * sj.ks * sj.area))
    return e


def test_strain_energy_equals_numpy_twin(loaded):  # noqa: F811
    e = strain_energy(loaded)
    assert e > 0
    assert e == pytest.approx(_energy_twin(loaded), rel=1e-12)


@pytest.mark.parametrize("threads", [1, 2])
def test_sample_sums_are_the_serial_sums_bit_for_bit(loaded, threads, restore_threads):  # noqa: F811
    """A sample's sums side by side on two threads are each measure alone, bit for bit, on any thread count."""
    import numba

    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    p = loaded.balls.pos
    center = 0.5 * (p.min(axis=0) + p.max(axis=0))
    energy, stress, bonded = sample_sums(loaded, center, 0.002)
    assert energy == strain_energy(loaded) and energy > 0
    np.testing.assert_array_equal(stress, circle_stress_slots(loaded, center, 0.002))
    assert stress[1, 1] < 0
    assert bonded == int(loaded.fj.bonded.sum()) > 0
