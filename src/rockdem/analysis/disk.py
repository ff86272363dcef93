"""The elastic disk under diametral load: the analytic references of the Brazilian test (docs/model.md 7.3).

Disk of diameter D = 2R, thickness t, centre at the origin, loaded along y; plane stress,
stresses **tension positive** (the mechanics convention of the measurement circles).

- :func:`point_load_stress`: two opposite point loads P at (0, +-R) (Frocht 1948;
  Timoshenko & Goodier, Theory of Elasticity, section 41), with r_1^2 = x^2 + (R - y)^2,
  r_2^2 = x^2 + (R + y)^2:

      sigma_xx = -(2P / pi t) [(R - y) x^2 / r_1^4 + (R + y) x^2 / r_2^4 - 1/D]
      sigma_yy = -(2P / pi t) [(R - y)^3 / r_1^4 + (R + y)^3 / r_2^4 - 1/D]
      sigma_xy =  (2P / pi t) [(R - y)^2 x / r_1^4 - (R + y)^2 x / r_2^4]

  At the centre sigma_xx = 2P / (pi D t) (tension) and sigma_yy = -6P / (pi D t); along the
  loaded diameter sigma_xx is 2P / (pi D t) everywhere.
- :func:`arc_load_stress`: the load spread as a uniform radial pressure over an arc of
  half-angle alpha at each end (Hondros 1959), as the superposition of point-load pairs
  rotated by phi in [-alpha, alpha] (Gauss-Legendre in phi); P is the load's resultant
  along y (what a platen measures), so the pressure is p = P / (2 R t sin alpha).
- :func:`centre_factor`: sigma_xx at the centre over 2P / (pi D t) for that arc load,
  (sin 2 alpha - alpha) / sin alpha = 1 - 7/6 alpha^2 + ... (Hondros writes the same with
  P = 2 p R alpha t, giving (sin 2 alpha - alpha) / alpha; equal to O(alpha^4)).
- :func:`circle_mean`: the average of a stress field over a circle (what a measurement circle
  of a continuum would read); for point loads the mean sigma_xx over a central circle of
  radius rho R is exactly 2P / (pi D t) (1 - rho^2).
- :func:`diameter_shortening`: the shortening of the loaded diameter between (0, -a) and
  (0, a), the integral of eps_yy = (sigma_yy - nu sigma_xx) / E; for point loads
  Delta = (2P / (pi E t)) [2 ln((R + a)/(R - a)) - (1 - nu) 2a / D].
"""

import math

import numpy as np


def point_load_stress(x, y, force, diameter, thickness=1.0):
    """(sigma_xx, sigma_yy, sigma_xy) [Pa] at (x, y) [m] of a disk under point loads ``force`` [N] at (0, +-R)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    r = 0.5 * diameter
    r1 = (x * x + (r - y) ** 2) ** 2
    r2 = (x * x + (r + y) ** 2) ** 2
    c = 2.0 * force / (math.pi * thickness)
    sxx = -c * ((r - y) * x * x / r1 + (r + y) * x * x / r2 - 1.0 / diameter)
    syy = -c * ((r - y) ** 3 / r1 + (r + y) ** 3 / r2 - 1.0 / diameter)
    sxy = c * ((r - y) ** 2 * x / r1 - (r + y) ** 2 * x / r2)
    return sxx, syy, sxy


def arc_load_stress(x, y, force, diameter, half_angle, thickness=1.0, nodes=48):
    """(sigma_xx, sigma_yy, sigma_xy) [Pa] for a radial pressure over arcs of ``half_angle`` [rad] at (0, +-R).

    ``force``: the resultant along y [N]. ``half_angle`` 0 gives :func:`point_load_stress`.
    """
    if half_angle <= 0.0:
        return point_load_stress(x, y, force, diameter, thickness)
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    g, w = np.polynomial.legendre.leggauss(nodes)
    phis = half_angle * g
    weights = half_angle * w * force / (2.0 * math.sin(half_angle))  # p R t dphi per node, summed: the pair loads
    sxx = np.zeros(np.broadcast(x, y).shape)
    syy = np.zeros_like(sxx)
    sxy = np.zeros_like(sxx)
    for phi, q in zip(phis, weights, strict=True):
        c, s = math.cos(phi), math.sin(phi)
        # the pair along the direction at phi from y: rotate the point into the pair's frame, then back
        xr, yr = c * x - s * y, s * x + c * y
        a, b, d = point_load_stress(xr, yr, q, diameter, thickness)
        sxx += c * c * a + s * s * b + 2 * c * s * d
        syy += s * s * a + c * c * b - 2 * c * s * d
        sxy += -c * s * a + c * s * b + (c * c - s * s) * d
    return sxx, syy, sxy


def centre_factor(half_angle):
    """sigma_xx at the centre over 2P / (pi D t) for the arc load of ``half_angle`` [rad] (1 for point loads)."""
    a = float(half_angle)
    return 1.0 if a <= 0.0 else (math.sin(2 * a) - a) / math.sin(a)


def circle_mean(field, centre, radius, n=96):
    """The mean over a circle (``centre`` (x, y), ``radius`` [m]) of ``field(x, y) -> tuple of arrays``
    (area-weighted midpoint rule in r and theta); returns a tuple of floats."""
    r = (np.arange(n) + 0.5) / n * radius
    th = (np.arange(2 * n) + 0.5) / (2 * n) * 2 * math.pi
    rr, tt = np.meshgrid(r, th)
    vals = field(centre[0] + rr * np.cos(tt), centre[1] + rr * np.sin(tt))
    return tuple(float(np.sum(v * rr) / np.sum(rr)) for v in vals)


def diameter_shortening(force, diameter, half_length, young, poisson, half_angle=0.0, thickness=1.0, n=2001):
    """Shortening [m] of the loaded diameter between (0, -a) and (0, a), a = ``half_length`` < R.

    The integral of eps_yy = (sigma_yy - nu sigma_xx) / E over y (plane stress), for the arc
    load (``half_angle`` [rad]; 0: point loads, where it has the closed form of the module
    docstring). Positive when the points approach.
    """
    y = np.linspace(-half_length, half_length, n)
    sxx, syy, _ = arc_load_stress(np.zeros_like(y), y, force, diameter, half_angle, thickness)
    eyy = (syy - poisson * sxx) / young
    return -float(np.sum(0.5 * (eyy[1:] + eyy[:-1]) * np.diff(y)))
