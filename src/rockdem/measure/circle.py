"""Measurement circles (docs/model.md 7.4): average stress in a circle.

sigma_ij = -(1/V) sum_c F_i^(c) L_j^(c), V = pi r^2 t (t = 1 m), over the
contacts whose contact point lies inside the circle; F^(c) is the force on
ball b, L^(c) the branch vector from a to b. The result is in the mechanics
convention, **tension positive** (a compressed specimen has negative
diagonal entries); lab-test outputs flip the sign to report compression
positive. The tensor is symmetrised (contact moments make it slightly
asymmetric).
"""

import numpy as np


def contact_points(sim, contacts=None):
    """(K, 2) contact points x_a + (R_a + g_c/2) n of ``sim.contacts()`` [m]."""
    c = sim.contacts() if contacts is None else contacts
    pos, r = sim.balls.pos, sim.balls.radius
    br = c["branch"]
    d = np.linalg.norm(br, axis=1)
    d = np.where(d > 0, d, 1.0)
    gap = d - r[c["a"]] - r[c["b"]]
    return pos[c["a"]] + (r[c["a"]] + 0.5 * gap)[:, None] * br / d[:, None]


def circle_stress(sim, center, radius, contacts=None):
    """2x2 average stress [Pa] in the circle (center [m], radius [m]); tension positive."""
    c = sim.contacts() if contacts is None else contacts
    x = contact_points(sim, c)
    inside = np.sum((x - np.asarray(center, float)) ** 2, axis=1) <= radius * radius
    f = np.column_stack([c["fx"][inside], c["fy"][inside]])
    s = -(f.T @ c["branch"][inside]) / (np.pi * radius * radius)
    return 0.5 * (s + s.T)


def mean_stress(tensor):
    """Isotropic (mean normal) stress (s_xx + s_yy) / 2 of a 2x2 tensor [Pa]."""
    return 0.5 * (tensor[0, 0] + tensor[1, 1])
