"""Stresses read from the engine's contact slots: circles, balls, principal values.

Sign: mechanics convention, **tension positive** (as :mod:`rockdem.measure.circle`);
lab-test outputs report compression positive where a user expects it and say so.

- :func:`circle_stress_slots`: the measurement-circle average
  sigma_ij = -(1/V) sum_c F_i L_j (docs/model.md 7.4) over the contacts
  whose contact point lies inside, V = pi r^2 t; the same numbers as
  :func:`rockdem.measure.circle.circle_stress` but read straight from the slots
  (no neighbour rebuild, fixed summation order, fast enough for every sample).
- :func:`circle_stress_from_sum`: that average from its sum (as :func:`rockdem.measure.sample.sample_sums` gives it);
- :func:`ball_stress`: per-ball stress (section 4), sum over the ball's contacts
  of (contact point - centre) (x) force on the ball, over the ball's volume
  pi R^2 t; symmetrised. Ball-wall contacts count (frictionless walls).
- :func:`ball_stress_from_slots`: the same from a snapshot's saved slots;
- :func:`force_sum`: the total force on a set of balls (a grip);
- :func:`principal_stresses`: eigenvalues and the direction of the larger one;
- :func:`unbalanced_ratio`: the static-equilibrium measure (PFC's mean ratio).
"""

import math

import numpy as np

from ..kernels.measure import ball_stress_sums, circle_force_branch_sum, sum_rows


def circle_stress_slots(sim, center, radius):
    """2x2 average stress [Pa] in the circle, tension positive, from the last step's contact forces."""
    b, fj, lin, sj = sim.balls, sim.fj, sim.lin, sim.sj
    if lin is None:
        return np.zeros((2, 2))
    s = circle_force_branch_sum(b.pos, b.radius, fj.a, fj.b, fj.out, lin.a, lin.b, lin.out, sj.a, sj.b, sj.out,
                                float(center[0]), float(center[1]), float(radius))  # fmt: skip
    return circle_stress_from_sum(s, radius)


def circle_stress_from_sum(s, radius):
    """The circle's 2x2 average stress [Pa], tension positive: -sym(s) / (pi r^2), from s = sum_c F_i L_j [N m]
    (rockdem.kernels.measure.circle_force_branch_sum) over a circle of radius ``radius`` [m]."""
    s = -s / (np.pi * radius * radius)
    return 0.5 * (s + s.T)


def ball_stress(sim):
    """(N, 2, 2) stress of each ball [Pa], tension positive, from the last step's contact forces."""
    b, fj, lin, sj, wc = sim.balls, sim.fj, sim.lin, sim.sj, sim.wc
    if lin is None:
        return np.zeros((sim.n, 2, 2))
    wball = wc.ball if wc is not None else np.zeros(0, np.int64)
    wout = wc.out if wc is not None else np.zeros((0, 3))
    return ball_stress_from_slots(b.pos, b.radius, fj.a, fj.b, fj.out, lin.a, lin.b, lin.out, wball, wout, sj.a, sj.b,
                                  sj.out)  # fmt: skip


def ball_stress_from_slots(pos, radius, fa, fb, fout, la, lb, lout, wball, wout, sa=None, sb=None, sout=None):
    """(N, 2, 2) per-ball stress [Pa], tension positive, from saved contact slots (a snapshot).

    fa, fb, fout: flat-joint pairs and slots (force on b, moments); la, lb, lout: linear
    pairs and slots; wball, wout: ball-wall contacts (force on the ball); sa, sb, sout:
    smooth-joint pairs and slots (none if not given).
    """
    if sout is None:
        sa, sb, sout = np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 4))
    s = ball_stress_sums(pos.shape[0], pos, radius, fa, fb, fout, la, lb, lout, sa, sb, sout, wball, wout)
    s /= (np.pi * radius**2)[:, None, None]
    return 0.5 * (s + np.swapaxes(s, 1, 2))


def force_sum(force, ids):
    """Sum of ``force`` (N, 2) [N] over the balls ``ids`` (fixed order), (2,) [N]."""
    return sum_rows(force, np.ascontiguousarray(ids, dtype=np.int64))


def principal_stresses(tensor):
    """Principal values of symmetric 2x2 tensors (..., 2, 2).

    Returns (s_max, s_min, angle_deg): s_max >= s_min (tension positive, so
    s_min is the most compressive), angle of the s_max direction from the x
    axis in [0, 180).
    """
    t = np.asarray(tensor, float)
    sxx, syy, sxy = t[..., 0, 0], t[..., 1, 1], 0.5 * (t[..., 0, 1] + t[..., 1, 0])
    c = 0.5 * (sxx + syy)
    r = np.hypot(0.5 * (sxx - syy), sxy)
    ang = np.degrees(0.5 * np.arctan2(2.0 * sxy, sxx - syy)) % 180.0
    return c + r, c - r, ang


def unbalanced_ratio(sim):
    """Mean |unbalanced force| over balls / mean |force| of the ball-ball contacts that carry one (last step).

    The unbalanced force of a ball is the sum of its contact forces (``balls.force``, walls
    included); 0 in static equilibrium. Genesis and the biaxial consolidation use it.
    """
    c = sim.contacts()
    fm = np.hypot(c["fx"], c["fy"])
    fm = fm[fm > 0]
    un = float(np.mean(np.hypot(sim.balls.force[:, 0], sim.balls.force[:, 1])))
    if fm.size == 0:
        return 0.0 if un == 0.0 else math.inf
    return un / float(np.mean(fm))
