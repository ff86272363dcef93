"""Strength-envelope fits (rockdem.analysis.envelope, docs/model.md 7.3) on synthetic data of known parameters.

- Mohr-Coulomb: points on sigma_1 = C_0 + q sigma_3 with C_0 = 2 c cos(phi) / (1 - sin phi),
  q = (1 + sin phi) / (1 - sin phi) give back c and phi; the envelope tau = c + sigma tan(phi)
  is tangent to every Mohr circle (its distance from a circle's centre equals the radius);
  noisy points (several seeds per confinement) give the least-squares line.
- Hoek-Brown: points on sigma_1 = sigma_3 + sigma_ci (m_i sigma_3 / sigma_ci + 1)^0.5 give back
  m_i and sigma_ci; Balmer's envelope point of each sigma_3 lies on that point's Mohr circle and
  is where the circle touches the envelope (the circles of nearby sigma_3 stay below it).
- Fewer than three confinements, sigma_1 < sigma_3, non-finite points: refused.
"""

import math

import numpy as np
import pytest

from rockdem.analysis.envelope import envelope_fits, hoek_brown_fit, mohr_circles, mohr_coulomb_fit
from rockdem.plot.envelope import envelope_figure

S3 = np.array([0.0, 2.0, 5.0, 10.0, 20.0]) * 1e6


def mc_points(c, phi_deg, s3=S3):
    sp = math.sin(math.radians(phi_deg))
    c0 = 2 * c * math.cos(math.radians(phi_deg)) / (1 - sp)
    return np.column_stack([s3, c0 + (1 + sp) / (1 - sp) * s3])


def hb_points(mi, sci, s3=S3):
    return np.column_stack([s3, s3 + sci * np.sqrt(mi * s3 / sci + 1)])


@pytest.mark.parametrize("c, phi", [(5e6, 30.0), (12e6, 45.0), (1e6, 10.0)])
def test_mohr_coulomb_recovers_c_and_phi(c, phi):
    fit = mohr_coulomb_fit(mc_points(c, phi))
    assert fit.valid and fit.cohesion == pytest.approx(c, rel=1e-9) and fit.phi_deg == pytest.approx(phi, rel=1e-9)
    assert fit.rms < 1e-6 * c and fit.r2 == pytest.approx(1.0) and fit.n_confinements == 5
    # tangent to every circle
    centres, radii = mohr_circles(fit.sigma3, fit.sigma1)
    t = math.tan(math.radians(fit.phi_deg))
    np.testing.assert_allclose((fit.cohesion + centres * t) / math.sqrt(1 + t * t), radii, rtol=1e-9)
    np.testing.assert_allclose(fit.sigma1_at(fit.sigma3), fit.sigma1, rtol=1e-12)


def test_mohr_coulomb_least_squares_over_seeds():
    rng = np.random.default_rng(3)
    s3 = np.repeat(S3, 3)
    pts = mc_points(8e6, 35.0, s3)
    pts[:, 1] += rng.normal(0, 1e6, s3.size)
    fit = mohr_coulomb_fit(pts, seeds=[1, 2, 3] * 5)
    q, c0 = np.polyfit(pts[:, 0], pts[:, 1], 1)
    assert fit.q == pytest.approx(q, rel=1e-12) and fit.c0 == pytest.approx(c0, rel=1e-12)
    np.testing.assert_allclose(fit.residuals, pts[:, 1] - (c0 + q * pts[:, 0]), atol=1e-6)
    assert fit.seeds == [1, 2, 3] * 5 and fit.n_confinements == 5
    assert fit.phi_deg == pytest.approx(35.0, abs=2.0)
    out = envelope_fits(pts, seeds=[1, 2, 3] * 5)
    rows = out["by_confinement"]
    assert [r["n"] for r in rows] == [3] * 5
    assert rows[2]["sigma1_mean_pa"] == pytest.approx(pts[6:9, 1].mean())
    assert out["mohr_coulomb"]["phi_deg"] == fit.phi_deg and "m_i" in out["hoek_brown"]


def test_mohr_coulomb_without_friction_is_not_valid():
    pts = np.column_stack([S3, 40e6 + 0.0 * S3 + S3])  # q = 1: phi = 0
    fit = mohr_coulomb_fit(pts)
    assert not fit.valid and "phi" in fit.not_valid_because and fit.phi_deg == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("mi, sci", [(10.0, 50e6), (25.0, 150e6), (5.0, 20e6)])
def test_hoek_brown_recovers_mi_and_sigma_ci(mi, sci):
    fit = hoek_brown_fit(hb_points(mi, sci))
    assert fit.valid and fit.m_i == pytest.approx(mi, rel=1e-6) and fit.sigma_ci == pytest.approx(sci, rel=1e-6)
    assert fit.rms < 1e-6 * sci
    # Hoek's linear start is exact on exact data
    assert fit.linear_start[0] == pytest.approx(mi, rel=1e-6) and fit.linear_start[1] == pytest.approx(sci, rel=1e-6)
    # Balmer: the envelope point lies on the circle, and the envelope touches (stays above) nearby circles
    sn, tau = fit.tau_sigma(fit.sigma3)
    centres, radii = mohr_circles(fit.sigma3, fit.sigma1)
    np.testing.assert_allclose(np.hypot(sn - centres, tau), radii, rtol=1e-9)
    s3 = np.linspace(1e6, 20e6, 40)
    sn, tau = fit.tau_sigma(s3)
    c, r = mohr_circles(s3, fit.sigma1_at(s3))
    for i in range(1, s3.size - 1):
        for j in (i - 1, i + 1):  # the neighbouring circles do not reach past the envelope point
            assert np.hypot(sn[i] - c[j], tau[i]) >= r[j] * (1 - 1e-9)


def test_hoek_brown_least_squares_with_noise():
    rng = np.random.default_rng(5)
    pts = hb_points(12.0, 60e6, np.repeat(S3, 4))
    pts[:, 1] += rng.normal(0, 1.5e6, pts.shape[0])
    fit = hoek_brown_fit(pts)
    # a perturbed parameter never fits better (least squares on sigma_1)
    def sse(mi, sci):
        return float(np.sum((pts[:, 0] + sci * np.sqrt(mi * pts[:, 0] / sci + 1) - pts[:, 1]) ** 2))

    best = sse(fit.m_i, fit.sigma_ci)
    assert best == pytest.approx(float(np.sum(fit.residuals**2)), rel=1e-9)
    for dm, ds in ((1.01, 1), (0.99, 1), (1, 1.01), (1, 0.99)):
        assert sse(fit.m_i * dm, fit.sigma_ci * ds) > best
    assert fit.m_i == pytest.approx(12.0, rel=0.3) and fit.sigma_ci == pytest.approx(60e6, rel=0.1)


def test_bad_points():
    with pytest.raises(ValueError, match="at least 3 different confinements"):
        mohr_coulomb_fit([(0, 30e6), (5e6, 50e6), (5e6, 51e6)])
    with pytest.raises(ValueError, match="at least 3"):
        hoek_brown_fit([(0, 30e6), (5e6, 50e6)])
    with pytest.raises(ValueError, match="below sigma_3"):
        mohr_coulomb_fit([(0, 30e6), (5e6, 50e6), (10e6, 5e6)])
    with pytest.raises(ValueError, match="finite"):
        mohr_coulomb_fit([(0, 30e6), (5e6, np.nan), (10e6, 80e6)])
    with pytest.raises(ValueError, match="pairs"):
        mohr_coulomb_fit([0, 1, 2])
    with pytest.raises(ValueError, match="seeds"):
        mohr_coulomb_fit(mc_points(5e6, 30.0), seeds=[1, 2])


def test_envelope_figure(tmp_path):
    pts = hb_points(12.0, 60e6)
    mc, hb = mohr_coulomb_fit(pts), hoek_brown_fit(pts)
    p = envelope_figure(tmp_path / "env.png", mc, hb, title="synthetic")
    assert p.exists() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert envelope_figure(tmp_path / "mc.png", mc).exists()  # one fit alone
