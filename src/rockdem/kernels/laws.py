"""Contact laws as small scalar functions (physics.md section 2).

Each law takes the contact kinematics of one contact and returns forces; the
loops in :mod:`rockdem.kernels.forces` apply them. Units: SI, unit thickness
t = 1 m, so an area is a length.

Conventions (physics.md 2): normal n from a to b, tangent t = (-n_y, n_x);
gap g_c = d - R_a - R_b (negative: overlap); shear forces are scalars along t,
the force on b; flat-joint normal forces are tension positive.
"""

from .jit import njit


@njit(inline="always")
def coulomb_cap(fs, cap):
    """Clamp shear force ``fs`` [N] to ``|fs| <= cap`` (cap >= 0) [N]."""
    if fs > cap:
        return cap
    if fs < -cap:
        return -cap
    return fs


@njit(inline="always")
def unbonded_element(kn, ge, th, le):
    """Compression-only normal force and moment of an unbonded flat-joint element.

    The opening along the element is g(eta) = ge - th * eta for eta in
    [-le/2, le/2] measured from the element centroid along t. The stress
    sigma = kn * g [Pa] is integrated where g < 0 (contact):

        F_n,e = kn [ge (b - a) - th (b^2 - a^2) / 2]
        M_e   = kn [ge (b^2 - a^2) / 2 - th (b^3 - a^3) / 3]

    with [a, b] the closed part. kn [Pa/m], ge [m], th [rad], le [m].
    Returns (F_n,e [N], tension positive so <= 0; M_e [N m]).
    """
    h = 0.5 * le
    a = -h
    b = h
    if th > 0.0:
        # g decreases with eta: closed for eta > ge/th
        z = ge / th
        if z > a:
            a = z
    elif th < 0.0:
        z = ge / th
        if z < b:
            b = z
    elif ge >= 0.0:
        return 0.0, 0.0
    if a >= b:
        return 0.0, 0.0
    a2 = a * a
    b2 = b * b
    fn = kn * (ge * (b - a) - th * 0.5 * (b2 - a2))
    me = kn * (ge * 0.5 * (b2 - a2) - th * (b2 * b - a2 * a) / 3.0)
    if fn > 0.0:  # round-off guard: an unbonded element never pulls
        fn = 0.0
    return fn, me


@njit(inline="always")
def bonded_breaks(sig, tau, ten, coh, tanfa):
    """Strength check of a bonded element (physics.md 2.2).

    sig = F_n,e / A_e (tension positive) [Pa], tau = |F_s,e| / A_e [Pa].
    Returns 1 for a tension break (sig > ten), 2 for a shear break
    (tau > coh - sig tan(phi_b)), 0 if the element holds.
    """
    if sig > ten:
        return 1
    if tau > coh - sig * tanfa:
        return 2
    return 0
