"""Specimen statistics: porosity, coordination, bonds, fabric, radius histogram.

Definitions (unit thickness; A the specimen area W H, or pi D^2 / 4 for a disk):
- porosity n = 1 - sum(pi R^2) / A; bulk density = sum(rho pi R^2) / A [kg/m^3];
- a *contact* is a ball pair with surface gap <= 0 (to round-off: 1e-9 R); coordination = 2 C / N, the mean
  number of contacts per ball; bonds_per_ball = 2 F / N for F flat joints;
- ``few_contacts``: balls with fewer than 2 contacts (rattlers and loose edge balls);
- fabric anisotropy a = 2 (l1 - l2) of the contact-normal fabric tensor
  phi = <n n> (eigenvalues l1 >= l2; 0 for an isotropic fabric, Rothenburg & Bathurst
  1989: contact-normal density ~ 1 + a cos 2(theta - theta_a)), with its direction theta_a;
  ``fabric_anisotropy`` counts the contacts whose contact point lies in the
  measurement circles (the packing's interior, as for its pressure),
  ``fabric_anisotropy_all`` every contact (walls make the edge bands anisotropic).
  For N isotropic random normals a is about 1.77 / sqrt(N) (``fabric_contacts`` = N):
  small specimens show that much by chance.
"""

import math

import numpy as np

from ..kernels.neighbors import candidate_pairs


def touching_pairs(pos, radius, tol=None):
    """(C, 2) ball pairs (a < b) with surface gap <= ``tol`` [m] (default 1e-9 x the mean radius: round-off)."""
    tol = 1e-9 * float(np.mean(radius)) if tol is None else tol
    pos = np.ascontiguousarray(pos, float)
    radius = np.ascontiguousarray(radius, float)
    a, b, _ = candidate_pairs(pos, radius, max(tol, 0.0) + 1e-12)
    gap = np.hypot(*(pos[b] - pos[a]).T) - radius[a] - radius[b]
    keep = gap <= tol
    return np.column_stack([a[keep], b[keep]])


def fabric(pos, pairs):
    """(anisotropy a, direction theta_a [deg in [0, 180)]) of the contact normals of ``pairs``."""
    if pairs.shape[0] == 0:
        return 0.0, 0.0
    n = pos[pairs[:, 1]] - pos[pairs[:, 0]]
    n /= np.hypot(n[:, 0], n[:, 1])[:, None]
    phi = n.T @ n / n.shape[0]
    w, v = np.linalg.eigh(phi)
    ang = math.degrees(math.atan2(v[1, 1], v[0, 1])) % 180.0
    return float(2.0 * (w[1] - w[0])), float(ang)


def radius_histogram(radius, bins=10):
    """(counts (bins,), edges (bins+1,) [m]) over [min R, max R]."""
    lo, hi = float(radius.min()), float(radius.max())
    if hi <= lo:
        hi = lo * (1 + 1e-9) + 1e-15
    counts, edges = np.histogram(radius, bins=bins, range=(lo, hi))
    return counts.astype(np.int64), edges


def in_circles(pos, radius, pairs, circles):
    """Mask of ``pairs`` whose contact point lies in any of ``circles`` [(centre, radius)]."""
    a, b = pairs[:, 0], pairs[:, 1]
    br = pos[b] - pos[a]
    d = np.hypot(br[:, 0], br[:, 1])
    x = pos[a] + (radius[a] + 0.5 * (d - radius[a] - radius[b]))[:, None] * br / np.where(d > 0, d, 1.0)[:, None]
    inside = np.zeros(pairs.shape[0], bool)
    for c, rc in circles:
        inside |= np.sum((x - np.asarray(c)) ** 2, axis=1) <= rc * rc
    return inside


def specimen_stats(spec, area, circles=None):
    """Statistics of a Specimen (dict of plain numbers and lists; see the module docstring)."""
    pos, r, rho = spec.positions, spec.radius, spec.density
    n = spec.n_balls
    cp = touching_pairs(pos, r)
    deg = np.bincount(cp.ravel(), minlength=n)
    bdeg = np.bincount(spec.pairs.ravel(), minlength=n) if spec.n_bonds else np.zeros(n, np.int64)
    aniso_all, _ = fabric(pos, cp)
    inner = cp[in_circles(pos, r, cp, circles)] if circles else cp
    aniso, ang = fabric(pos, inner)
    counts, edges = radius_histogram(r)
    solid = float(np.sum(np.pi * r * r))
    return {
        "balls": n,
        "porosity": 1.0 - solid / area,
        "bulk_density": float(np.sum(rho * np.pi * r * r)) / area,
        "contacts": int(cp.shape[0]),
        "coordination": 2.0 * cp.shape[0] / n,
        "few_contacts": int(np.count_nonzero(deg < 2)),
        "bonds": spec.n_bonds,
        "bonds_per_ball": 2.0 * spec.n_bonds / n,
        "few_bonds": int(np.count_nonzero(bdeg < 2)),
        "fabric_anisotropy": aniso,
        "fabric_direction_deg": ang,
        "fabric_anisotropy_all": aniso_all,
        "fabric_contacts": int(inner.shape[0]),
        "radius_min": float(r.min()),
        "radius_max": float(r.max()),
        "radius_mean": float(r.mean()),
        "radius_hist_counts": counts.tolist(),
        "radius_hist_edges": edges.tolist(),
        "phase_counts": np.bincount(spec.phase, minlength=max(1, len(spec.phases))).tolist(),
        "phase_area_fractions": (np.bincount(spec.phase, weights=np.pi * r * r, minlength=max(1, len(spec.phases)))
                                 / solid).tolist(),  # fmt: skip
    }
