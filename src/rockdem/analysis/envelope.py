"""Strength envelopes from biaxial (confined) tests: Mohr-Coulomb and Hoek-Brown fits (docs/model.md 7.3).

Pure functions on plain numbers, so a study calls them with its results and lab data go through
the same code. Input: points (sigma_3, sigma_1) [Pa], compression positive, sigma_1 the peak
axial stress at confinement sigma_3 (several points per confinement allowed, e.g. one per
packing seed). At least three different confinements are needed; fewer raise ValueError.

- **Mohr-Coulomb** (:func:`mohr_coulomb_fit`): least squares of sigma_1 = C_0 + q sigma_3 over
  all points; q = (1 + sin phi) / (1 - sin phi), so phi = asin((q - 1) / (q + 1)), and
  c = C_0 (1 - sin phi) / (2 cos phi) = C_0 / (2 sqrt q); in the tau-sigma plane the envelope
  is tau = c + sigma_n tan phi, tangent to every Mohr circle of a point on the line.
- **Hoek-Brown, intact rock** (:func:`hoek_brown_fit`; Hoek & Brown 1980, s = 1, a = 0.5):
  sigma_1 = sigma_3 + sigma_ci (m_i sigma_3 / sigma_ci + 1)^0.5. Start: Hoek's linear
  regression of y = (sigma_1 - sigma_3)^2 on sigma_3 (slope m_i sigma_ci, intercept
  sigma_ci^2); then least squares on sigma_1 itself (scipy.optimize.least_squares,
  m_i > 0, sigma_ci > 0). Its tau-sigma envelope (:meth:`HoekBrownFit.tau_sigma`) is Balmer's
  (1952): with k = d sigma_1 / d sigma_3 = 1 + m_i / (2 (m_i sigma_3 / sigma_ci + 1)^0.5),
  sigma_n = sigma_3 + (sigma_1 - sigma_3) / (k + 1), tau = (sigma_n - sigma_3) sqrt(k).

Residuals are sigma_1 measured minus fitted [Pa]; ``rms`` their root mean square, ``r2`` the
coefficient of determination of sigma_1. A fit says whether it is valid: Mohr-Coulomb needs
q > 1 (a positive friction angle: strength that rises with confinement), Hoek-Brown a
positive m_i and sigma_ci.
"""

import math
from dataclasses import dataclass, field

import numpy as np

MIN_CONFINEMENTS = 3


def _points(points, seeds=None):
    """(sigma_3, sigma_1, seeds) arrays from (n, 2) points, checked."""
    arr = np.asarray(points, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"points: expected (sigma_3, sigma_1) pairs, got an array of shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("points: every sigma_3 and sigma_1 must be finite")
    s3, s1 = arr[:, 0], arr[:, 1]
    bad = np.flatnonzero(s1 < s3)
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"points: sigma_1 {s1[i]:.4g} Pa is below sigma_3 {s3[i]:.4g} Pa at point {i} (sigma_1 is the "
                         "major principal stress)")  # fmt: skip
    n_conf = np.unique(s3).size
    if n_conf < MIN_CONFINEMENTS:
        raise ValueError(f"a strength envelope needs at least {MIN_CONFINEMENTS} different confinements (sigma_3), got "
                         f"{n_conf}")  # fmt: skip
    if seeds is not None:
        seeds = list(seeds)
        if len(seeds) != s3.size:
            raise ValueError(f"seeds: {len(seeds)} given for {s3.size} points")
    return s3, s1, seeds


def _r2(y, resid):
    ss = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum(resid**2)) / ss if ss > 0 else math.nan


@dataclass
class MohrCoulombFit:
    """A Mohr-Coulomb fit (SI; angles in degrees): sigma_1 = c0 + q sigma_3; phi, cohesion c."""

    c0: float
    q: float
    phi_deg: float
    cohesion: float
    sigma3: np.ndarray
    sigma1: np.ndarray
    residuals: np.ndarray
    rms: float
    r2: float
    n_confinements: int
    seeds: list = None
    valid: bool = True
    not_valid_because: str = ""

    def sigma1_at(self, sigma3):
        """The fitted sigma_1 [Pa] at ``sigma3`` [Pa]."""
        return self.c0 + self.q * np.asarray(sigma3, float)

    def tau_at(self, sigma_n):
        """The envelope's shear strength tau = c + sigma_n tan(phi) [Pa]."""
        return self.cohesion + np.asarray(sigma_n, float) * math.tan(math.radians(self.phi_deg))

    def to_dict(self):
        """JSON-ready: numbers, lists, the validity."""
        return {"c0_pa": self.c0, "q": self.q, "phi_deg": self.phi_deg, "cohesion_pa": self.cohesion,
                "sigma3_pa": self.sigma3.tolist(), "sigma1_pa": self.sigma1.tolist(),
                "residuals_pa": self.residuals.tolist(), "rms_pa": self.rms, "r2": self.r2,
                "n_confinements": self.n_confinements, "seeds": self.seeds, "valid": self.valid,
                "not_valid_because": self.not_valid_because}  # fmt: skip


@dataclass
class HoekBrownFit:
    """A Hoek-Brown intact-rock fit (SI): sigma_1 = sigma_3 + sigma_ci (m_i sigma_3 / sigma_ci + 1)^0.5."""

    m_i: float
    sigma_ci: float
    sigma3: np.ndarray
    sigma1: np.ndarray
    residuals: np.ndarray
    rms: float
    r2: float
    n_confinements: int
    linear_start: tuple = field(default=(math.nan, math.nan))  # (m_i, sigma_ci) of Hoek's linear regression
    seeds: list = None
    valid: bool = True
    not_valid_because: str = ""

    def sigma1_at(self, sigma3):
        """The fitted sigma_1 [Pa] at ``sigma3`` [Pa] (NaN below the tensile limit -sigma_ci / m_i)."""
        s3 = np.asarray(sigma3, float)
        arg = self.m_i * s3 / self.sigma_ci + 1.0
        return s3 + self.sigma_ci * np.sqrt(np.where(arg >= 0, arg, np.nan))

    def tau_sigma(self, sigma3):
        """Balmer's envelope: (sigma_n, tau) [Pa] of the points of contact with the circles at ``sigma3``."""
        s3 = np.asarray(sigma3, float)
        root = np.sqrt(self.m_i * s3 / self.sigma_ci + 1.0)
        k = 1.0 + self.m_i / (2.0 * root)
        sn = s3 + (self.sigma1_at(s3) - s3) / (k + 1.0)
        return sn, (sn - s3) * np.sqrt(k)

    def to_dict(self):
        return {"m_i": self.m_i, "sigma_ci_pa": self.sigma_ci, "sigma3_pa": self.sigma3.tolist(),
                "sigma1_pa": self.sigma1.tolist(), "residuals_pa": self.residuals.tolist(), "rms_pa": self.rms,
                "r2": self.r2, "n_confinements": self.n_confinements, "linear_start": list(self.linear_start),
                "seeds": self.seeds, "valid": self.valid, "not_valid_because": self.not_valid_because}  # fmt: skip


def implied_ucs(cohesion, friction_angle_deg):
    """The UCS [Pa] of a Mohr-Coulomb envelope, its intercept C_0 = 2 c cos(phi) / (1 - sin(phi))."""
    phi = math.radians(friction_angle_deg)
    return 2.0 * cohesion * math.cos(phi) / (1.0 - math.sin(phi))


def mohr_coulomb_fit(points, seeds=None):
    """The Mohr-Coulomb fit of ``points`` (sigma_3, sigma_1) [Pa]; ``seeds``: one label per point (kept)."""
    s3, s1, seeds = _points(points, seeds)
    q, c0 = np.polyfit(s3, s1, 1)
    q, c0 = float(q), float(c0)
    resid = s1 - (c0 + q * s3)
    valid, why = True, ""
    if q > 0:
        phi = math.degrees(math.asin((q - 1.0) / (q + 1.0)))
        cohesion = c0 / (2.0 * math.sqrt(q))
    else:
        phi = cohesion = math.nan
    if not q > 1.0:
        valid, why = False, f"slope q = {q:.4g} <= 1: the strength does not rise with confinement (phi <= 0)"
    elif c0 < 0:
        valid, why = False, f"negative intercept C_0 = {c0:.4g} Pa (no cohesion)"
    return MohrCoulombFit(c0=c0, q=q, phi_deg=phi, cohesion=cohesion, sigma3=s3, sigma1=s1, residuals=resid,
                          rms=float(np.sqrt(np.mean(resid**2))), r2=_r2(s1, resid), n_confinements=np.unique(s3).size,
                          seeds=seeds, valid=valid, not_valid_because=why)  # fmt: skip


def hoek_brown_fit(points, seeds=None):
    """The Hoek-Brown intact-rock fit of ``points`` (sigma_3, sigma_1) [Pa] (module docstring)."""
    from scipy.optimize import least_squares

    s3, s1, seeds = _points(points, seeds)
    slope, intercept = np.polyfit(s3, (s1 - s3) ** 2, 1)
    sci0 = math.sqrt(intercept) if intercept > 0 else float(np.mean(s1 - s3))
    mi0 = slope / sci0 if slope > 0 else 1.0
    scale = float(np.max(np.abs(s1)))

    def resid(x):
        mi, sci = x[0], x[1] * scale
        arg = np.maximum(mi * s3 / sci + 1.0, 0.0)
        return (s3 + sci * np.sqrt(arg) - s1) / scale

    start = [max(mi0, 1e-6), max(sci0, 1e-6 * scale) / scale]
    sol = least_squares(resid, start, bounds=([1e-9, 1e-9], [np.inf, np.inf]), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    mi, sci = float(sol.x[0]), float(sol.x[1] * scale)
    fit = HoekBrownFit(m_i=mi, sigma_ci=sci, sigma3=s3, sigma1=s1, residuals=np.zeros_like(s1), rms=math.nan,
                       r2=math.nan, n_confinements=np.unique(s3).size, linear_start=(float(mi0), float(sci0)),
                       seeds=seeds)  # fmt: skip
    fit.residuals = s1 - fit.sigma1_at(s3)
    fit.rms = float(np.sqrt(np.mean(fit.residuals**2)))
    fit.r2 = _r2(s1, fit.residuals)
    if not (mi > 1e-6 and sci > 0 and sol.success):
        fit.valid, fit.not_valid_because = False, f"no positive m_i and sigma_ci fit the points (m_i = {mi:.3g})"
    return fit


def mohr_circles(sigma3, sigma1):
    """(centres, radii) [Pa] of the Mohr circles of (sigma_3, sigma_1): ((s1 + s3) / 2, (s1 - s3) / 2)."""
    s3, s1 = np.asarray(sigma3, float), np.asarray(sigma1, float)
    return 0.5 * (s1 + s3), 0.5 * (s1 - s3)


def envelope_fits(points, seeds=None):
    """Both fits as JSON-ready dicts, and sigma_1 per confinement (mean, spread, count):
    {"mohr_coulomb", "hoek_brown", "by_confinement": [{"sigma3_pa", "sigma1_mean_pa", "sigma1_std_pa", "n"}]}."""
    mc = mohr_coulomb_fit(points, seeds)
    hb = hoek_brown_fit(points, seeds)
    rows = []
    for v in np.unique(mc.sigma3):
        sel = mc.sigma1[mc.sigma3 == v]
        rows.append({"sigma3_pa": float(v), "sigma1_mean_pa": float(sel.mean()),
                     "sigma1_std_pa": float(sel.std(ddof=1)) if sel.size > 1 else 0.0, "n": int(sel.size)})  # fmt: skip
    return {"mohr_coulomb": mc.to_dict(), "hoek_brown": hb.to_dict(), "by_confinement": rows}
