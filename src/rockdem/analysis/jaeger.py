"""Single plane of weakness (Jaeger 1960; Jaeger, Cook & Zimmerman, Fundamentals of Rock Mechanics, 4th ed., 9.2).

A rock with one joint of cohesion c_j and friction coefficient mu_j = tan(phi_j), loaded by
sigma_1 with sigma_3 = 0 (unconfined compression), slips on the joint when

    sigma_1 = 2 c_j / ((1 - mu_j cot b) sin 2b),

b the angle between the load and the joint's normal (for a joint at dip delta from the plane
normal to the load, b = delta). The joint can slip only for phi_j < b < 90 deg; the curve is
least at b = 45 deg + phi_j / 2, where sigma_1 = 2 c_j (sqrt(1 + mu_j^2) + mu_j). Elsewhere, and
wherever the curve lies above the intact strength, the rock fails through the intact material.
"""

import math

import numpy as np


def joint_slip_stress(b_deg, c_j, mu_j):
    """sigma_1 [Pa] at which the joint slips (np.inf where it cannot), b [deg] scalar or array."""
    b = np.radians(np.asarray(b_deg, float))
    with np.errstate(divide="ignore", invalid="ignore"):
        den = (1.0 - mu_j / np.tan(b)) * np.sin(2.0 * b)
        out = np.where((den > 0) & (b > 0) & (b < 0.5 * math.pi), 2.0 * c_j / den, np.inf)
    return out if out.ndim else float(out)


def weakest_angle(phi_j_deg):
    """b [deg] of the least slip stress: 45 + phi_j / 2."""
    return 45.0 + 0.5 * phi_j_deg


def jaeger_strength(b_deg, c_j, mu_j, intact):
    """The strength of the jointed rock: min(joint slip stress, intact strength) [Pa]."""
    return np.minimum(joint_slip_stress(b_deg, c_j, mu_j), intact)
