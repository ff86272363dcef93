"""Macro properties of a stress-strain curve (docs/model.md section 8).

Works on plain arrays, so the same code reads simulated curves and lab data.
Conventions (rock mechanics): axial stress and axial strain **compression
positive** (for a tension test pass the tensile stress and the extension,
both positive); the lateral strain in the same convention, so a specimen that
bulges has a negative lateral strain and nu = -d eps_lat / d eps_ax > 0.

Definitions (every number is read from the curve it names):

- UCS (or sigma_t): the peak stress; ``peak_index`` its sample; ``strain_at_peak``.
- Young's modulus E (tangent at 50% of the peak, ISRM): least-squares slope of
  stress on strain over the pre-peak samples whose stress lies in the window
  [0.4, 0.6] x peak. With fewer than 3 such samples (a coarse curve) the chord
  between the first up-crossings of 0.4 and 0.6 x peak (linear interpolation)
  is used instead (``young_method`` says which).
- Secant modulus E50: 0.5 peak over the strain at the first up-crossing of
  0.5 peak, both measured from the first point of the curve.
- Poisson's ratio: -(slope of lateral on axial strain) over the same samples
  (or the same chord).
- Elastic modulus and Poisson's ratio before crack initiation (``young_elastic``,
  ``poisson_elastic``): least-squares slopes over the pre-peak samples whose stress is at
  least ``ELASTIC_FLOOR`` (0.1) x peak and whose strain is below the first crack's (so
  only the uncracked, elastic part of the curve counts), at most up to 0.6 x peak;
  NaN with fewer than 3 such samples. The ISRM values above mix elasticity with the
  dilation of a cracking specimen when the 40-60% window is past crack initiation; these
  do not. ``elastic_indices``: the samples used.
- sigma_ci: the stress at the first crack, interpolated on the curve at the
  first crack's strain (``crack_strain``), or at the first sample where the
  cumulative ``crack_count`` is positive.
- sigma_cd: where the curve leaves the linear fit: the first pre-peak sample
  after the window from which on the stress stays below the fitted line by
  more than ``cd_tolerance`` x peak up to the peak (``sigma_cd_linear``). Where
  a lateral strain is given and the volumetric strain eps_a + d eps_l
  (d = ``lateral_dims``: 1 for 2D area strain, 2 for cylinders) reaches its
  maximum strictly before the peak (and falls by more than ``cv_tolerance``
  of that maximum up to the peak), that reversal is sigma_cd
  (``sigma_cd_volumetric``, ``sigma_cd_method`` = "volumetric"); else
  "linear".
"""

from dataclasses import asdict, dataclass, field

import numpy as np

WINDOW = (0.4, 0.6)
ELASTIC_FLOOR = 0.1  # the elastic fit starts at this fraction of the peak (start-up and seating below)
NU_2D_BOUND = 1.0  # isotropic plane-stress elasticity needs -1 < nu < 1 (2D bulk and shear moduli > 0)


def _curve(name, values, n=None):
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ValueError(f"{name}: expected {n} values (as the stress), got {arr.size}")
    bad = ~np.isfinite(arr)
    if bad.any():
        raise ValueError(f"{name}: value {arr[bad][0]!r} at index {int(np.argmax(bad))} is not finite")
    return arr


def linear_fit(x, y):
    """Least-squares (slope, intercept) of y on x (NaN for fewer than 2 distinct x)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if x.size < 2:
        return np.nan, np.nan
    mx, my = x.mean(), y.mean()
    sxx = float(np.sum((x - mx) ** 2))
    if sxx == 0.0:
        return np.nan, np.nan
    slope = float(np.sum((x - mx) * (y - my))) / sxx
    return slope, float(my - slope * mx)


def first_crossing(x, y, level, stop=None):
    """x where y first reaches ``level`` going up (linear interpolation), within y[:stop+1]; NaN if never."""
    y = np.asarray(y, float)
    x = np.asarray(x, float)
    end = y.size if stop is None else stop + 1
    hit = np.flatnonzero(y[:end] >= level)
    if hit.size == 0:
        return np.nan
    j = int(hit[0])
    if j == 0:
        return float(x[0])
    y0, y1 = y[j - 1], y[j]
    f = (level - y0) / (y1 - y0) if y1 != y0 else 1.0
    return float(x[j - 1] + f * (x[j] - x[j - 1]))


def window_indices(stress, peak_index, peak, window=WINDOW):
    """Pre-peak sample indices with stress in [window[0], window[1]] x peak."""
    s = np.asarray(stress, float)[: peak_index + 1]
    return np.flatnonzero((s >= window[0] * peak) & (s <= window[1] * peak))


@dataclass
class MacroProperties:
    """Results of :func:`macro_properties` (SI; NaN where not defined). See the module docstring."""

    peak: float
    peak_index: int
    strain_at_peak: float
    young: float
    young_intercept: float
    young_method: str
    young_secant: float
    poisson: float
    window: tuple
    window_indices: list = field(default_factory=list)
    sigma_ci: float = np.nan
    strain_ci: float = np.nan
    sigma_cd: float = np.nan
    strain_cd: float = np.nan
    sigma_cd_method: str = "none"
    sigma_cd_linear: float = np.nan
    strain_cd_linear: float = np.nan
    sigma_cd_volumetric: float = np.nan
    strain_cd_volumetric: float = np.nan
    young_elastic: float = np.nan
    poisson_elastic: float = np.nan
    elastic_indices: list = field(default_factory=list)

    @property
    def ucs(self):
        return self.peak

    def to_dict(self):
        d = asdict(self)
        d["window"] = list(self.window)
        d["window_indices"] = [int(i) for i in self.window_indices]
        d["elastic_indices"] = [int(i) for i in self.elastic_indices]
        return d


def macro_properties(strain_axial, stress_axial, strain_lateral=None, *, crack_strain=None, crack_count=None,
                     window=WINDOW, window_index=None, cd_tolerance=0.02, cv_tolerance=0.01, lateral_dims=1):  # fmt: skip
    """Macro properties of one stress-strain curve (see the module docstring).

    Args:
        strain_axial, stress_axial: (n,) the curve, loading direction positive.
        strain_lateral: (n,) lateral strain, same convention (bulging negative), optional.
        crack_strain: strains at which cracks happened (the smallest is used), optional.
        crack_count: (n,) cumulative crack count per sample, optional (used if no crack_strain).
        window: the stress window as fractions of the peak (default 0.4-0.6).
        window_index: sample indices to fit instead of the window (e.g. the window
            chosen on another curve of the same test).
        cd_tolerance: sigma_cd departure from the line, fraction of the peak.
        cv_tolerance: minimum relative fall of the volumetric strain after its maximum.
        lateral_dims: 1 (2D: area strain eps_a + eps_l) or 2 (cylinder: eps_a + 2 eps_l).
    """
    stress = _curve("stress_axial", stress_axial)
    if stress.size < 2:
        raise ValueError("stress_axial: a curve needs at least 2 samples")
    strain = _curve("strain_axial", strain_axial, stress.size)
    lateral = None if strain_lateral is None else _curve("strain_lateral", strain_lateral, stress.size)
    lo, hi = float(window[0]), float(window[1])
    if not (0.0 <= lo < hi <= 1.0):
        raise ValueError(f"window: {window!r} must satisfy 0 <= low < high <= 1")
    ip = int(np.argmax(stress))
    peak = float(stress[ip])
    s0, e0 = float(stress[0]), float(strain[0])

    if window_index is None:
        idx = window_indices(stress, ip, peak, (lo, hi))
    else:
        idx = np.asarray(window_index, np.int64)
        idx = idx[(idx >= 0) & (idx < stress.size)]
    young = intercept = poisson = np.nan
    method = "none"
    if idx.size >= 3:
        young, intercept = linear_fit(strain[idx], stress[idx])
        method = "regression"
        if lateral is not None:
            slope, _ = linear_fit(strain[idx], lateral[idx])
            poisson = -slope
    elif peak > s0:
        ea = first_crossing(strain, stress, lo * peak, ip)
        eb = first_crossing(strain, stress, hi * peak, ip)
        if np.isfinite(ea) and np.isfinite(eb) and eb > ea:
            young = (hi - lo) * peak / (eb - ea)
            intercept = lo * peak - young * ea
            method = "chord"
            if lateral is not None:
                la, lb = np.interp([ea, eb], strain[: ip + 1], lateral[: ip + 1])
                poisson = -(lb - la) / (eb - ea)
    e50 = first_crossing(strain, stress, 0.5 * peak, ip)
    secant = (0.5 * peak - s0) / (e50 - e0) if np.isfinite(e50) and e50 > e0 else np.nan

    out = MacroProperties(peak=peak, peak_index=ip, strain_at_peak=float(strain[ip]), young=float(young),
                          young_intercept=float(intercept), young_method=method, young_secant=float(secant),
                          poisson=float(poisson), window=(lo, hi), window_indices=idx.tolist())  # fmt: skip

    # crack initiation
    eci = np.nan
    if crack_strain is not None and np.size(crack_strain):
        eci = float(np.min(np.asarray(crack_strain, float)))
    elif crack_count is not None:
        cc = _curve("crack_count", crack_count, stress.size)
        hit = np.flatnonzero(cc > 0)
        if hit.size:
            eci = float(strain[hit[0]])
    if np.isfinite(eci):
        out.strain_ci = eci
        out.sigma_ci = value_at(strain, stress, eci)

    # elastic part: before the first crack, above the start-up
    pre = np.arange(ip + 1)
    keep = (stress[pre] >= ELASTIC_FLOOR * peak) & (stress[pre] <= hi * peak)
    if np.isfinite(eci):
        keep &= strain[pre] < eci
    eidx = pre[keep] if peak > 0 else pre[:0]
    out.elastic_indices = eidx.tolist()
    if eidx.size >= 3:
        out.young_elastic = float(linear_fit(strain[eidx], stress[eidx])[0])
        if lateral is not None:
            out.poisson_elastic = float(-linear_fit(strain[eidx], lateral[eidx])[0])

    # crack damage: departure from the line
    if np.isfinite(young) and idx.size:
        resid = (young * strain + intercept) - stress
        end = int(idx.max()) + 1
        tail = np.arange(end, ip + 1)
        if tail.size:
            ok = resid[tail] <= cd_tolerance * peak
            if ok.any():
                last_ok = int(tail[np.flatnonzero(ok)[-1]])
                j = last_ok + 1
            else:
                j = end
            if j <= ip:
                out.sigma_cd_linear = float(stress[j])
                out.strain_cd_linear = float(strain[j])
    if lateral is not None and ip > 0:
        ev = strain + lateral_dims * lateral
        r = int(np.argmax(ev[: ip + 1]))
        vmax = float(ev[r])
        if r < ip and vmax > 0 and float(ev[ip]) < vmax * (1.0 - cv_tolerance):
            out.sigma_cd_volumetric = float(stress[r])
            out.strain_cd_volumetric = float(strain[r])
    if np.isfinite(out.sigma_cd_volumetric):
        out.sigma_cd, out.strain_cd, out.sigma_cd_method = (
            out.sigma_cd_volumetric,
            out.strain_cd_volumetric,
            "volumetric",
        )
    elif np.isfinite(out.sigma_cd_linear):
        out.sigma_cd, out.strain_cd, out.sigma_cd_method = out.sigma_cd_linear, out.strain_cd_linear, "linear"
    return out


def value_at(x, y, level):
    """y where x first reaches ``level`` (linear interpolation); y[-1] if never, y[0] if at once."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    hit = np.flatnonzero(x >= level)
    if hit.size == 0:
        return float(y[-1])
    j = int(hit[0])
    if j == 0 or x[j] == x[j - 1]:
        return float(y[j])
    f = (level - x[j - 1]) / (x[j] - x[j - 1])
    return float(y[j - 1] + f * (y[j] - y[j - 1]))
