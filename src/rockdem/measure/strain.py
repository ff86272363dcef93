"""Strains of a running test (docs/model.md 7.1, 2.4).

Measurement-circle strain: the strain rate is the best-fit velocity gradient
of the balls in the circle, L = (sum dv dX^T)(sum dX dX^T)^-1 (dv, dX: ball
velocities and centres relative to their means); the strain is its time
integral. Integrating L with the reference (initial) configuration in the fit
matrix is exact in closed form: the ball displacements are the time integrals
of the velocities (x(t + dt) = x(t) + v dt), so the integral of the velocity
fit is the same least-squares fit of the displacements u = x - X. We use that
(:meth:`CircleStrain.strain`) rather than summing sampled rates, which would
alias the vibrations between samples; :meth:`CircleStrain.rate` gives the
instantaneous L for the record. The ball set is fixed at the start.

Side-ball lateral strain (the cross-check): the mean x displacement of the
balls on the right free side minus that on the left, over the distance
between the two sets' mean initial x (a uniform strain e_xx moves them apart
by exactly e_xx times that distance).

Sign: mechanics convention, extension positive, small strain sym(G).
"""

import numpy as np

from ..kernels.measure import best_fit_gradient as _fit
from ..kernels.measure import mean_displacement as _mean_displacement


def _ids(ids):
    return np.ascontiguousarray(ids, dtype=np.int64)


def best_fit_gradient(ref, cur, ids):
    """Least-squares gradient G (2, 2) with cur - mean ~ G (ref - mean) over balls ``ids``.

    ref, cur: (N, 2) arrays (cur a displacement or a velocity field). NaN when
    fewer than 3 balls or they are collinear.
    """
    return _fit(np.ascontiguousarray(ref, float), np.ascontiguousarray(cur, float), _ids(ids))


def mean_displacement(ref, cur, ids):
    """Mean of cur - ref over the balls ``ids`` (2,) [m] (fixed order)."""
    return _mean_displacement(np.ascontiguousarray(ref, float), np.ascontiguousarray(cur, float), _ids(ids))


def balls_in_circle(pos, center, radius):
    """Ids of the balls whose centres lie in the circle (center [m], radius [m])."""
    d2 = np.sum((np.asarray(pos, float) - np.asarray(center, float)) ** 2, axis=1)
    return np.flatnonzero(d2 <= radius * radius).astype(np.int64)


def side_balls(pos, radius, band=None, exclude=None):
    """(left ids, right ids): balls whose outline lies within ``band`` of the specimen's sides.

    band [m] defaults to the mean ball diameter; ``exclude`` (ids) are left out
    (e.g. grip balls, which cannot move sideways).
    """
    pos = np.asarray(pos, float)
    radius = np.asarray(radius, float)
    band = 2.0 * float(radius.mean()) if band is None else float(band)
    lo = float((pos[:, 0] - radius).min())
    hi = float((pos[:, 0] + radius).max())
    ok = np.ones(pos.shape[0], bool)
    if exclude is not None:
        ok[np.asarray(exclude, np.int64)] = False
    left = np.flatnonzero(ok & (pos[:, 0] - radius <= lo + band)).astype(np.int64)
    right = np.flatnonzero(ok & (pos[:, 0] + radius >= hi - band)).astype(np.int64)
    return left, right


class CircleStrain:
    """Strain of the balls inside a measurement circle, fixed at the reference state.

    Args:
        ref: (N, 2) reference ball centres [m] (the start of the test).
        center: circle centre [m]; radius: circle radius [m].
    """

    def __init__(self, ref, center, radius, ids=None):
        self.ref = np.array(ref, float)
        self.center = np.asarray(center, float).copy()
        self.radius = float(radius)
        self.ids = balls_in_circle(self.ref, center, radius) if ids is None else _ids(ids)

    def strain(self, pos):
        """Small strain sym(G) (2, 2), G the best-fit displacement gradient; extension positive."""
        u = np.ascontiguousarray(pos, float) - self.ref
        g = _fit(self.ref, u, self.ids)
        return 0.5 * (g + g.T)

    def rate(self, pos, vel):
        """Strain rate sym(L) (2, 2) [1/s], L the best-fit velocity gradient in the current configuration."""
        g = _fit(np.ascontiguousarray(pos, float), np.ascontiguousarray(vel, float), self.ids)
        return 0.5 * (g + g.T)


class SideStrain:
    """Lateral strain e_xx from the mean x displacement of the side balls (extension positive)."""

    def __init__(self, ref, left, right):
        self.ref = np.array(ref, float)
        self.left = _ids(left)
        self.right = _ids(right)
        if self.left.size == 0 or self.right.size == 0:
            raise ValueError("side strain: no balls on one of the free sides")
        self.span = float(self.ref[self.right, 0].mean() - self.ref[self.left, 0].mean())

    def strain(self, pos):
        pos = np.ascontiguousarray(pos, float)
        dl = _mean_displacement(self.ref, pos, self.left)[0]
        dr = _mean_displacement(self.ref, pos, self.right)[0]
        return (dr - dl) / self.span
