"""Every contact law, once: the contact frame, relative motion, stiffnesses and forces.

docs/model.md section 2 states the laws; this module is their only implementation.
The loops (:mod:`.forces`), the time step (:mod:`.timestep`), the measurements
(:mod:`.measure`), genesis (:mod:`rockdem.genesis.fire`) and the engine's setup
(:mod:`rockdem.engine`) call these functions. A new contact model is a new law
function here plus its family in :mod:`.forces` (and its stiffness in the time step).

Conventions (docs/model.md 2): the normal n points from ball a to ball b, the tangent
t = (-n_y, n_x); the surface gap g_c = d - R_a - R_b (negative: overlap); r_a = R_a +
g_c/2 and r_b = R_b + g_c/2 are the centre-to-contact distances; shear forces are
scalars along t, the force on b; flat-joint normal forces are tension positive. A smooth
joint (docs/model.md 2.3) works in its own fixed frame n_j, t_j = (-n_jy, n_jx) instead,
its normal force tension positive, its shear force along t_j. SI units, unit thickness
t = 1 m (an area is a length).

The stiffness helpers are plain arithmetic, so they work on scalars inside kernels
and on NumPy arrays when the engine sets a system up (the same expression, the same
rounding).
"""

import numpy as np

from .jit import njit

# ----------------------------------------------------------------- frame and motion


@njit(inline="always")
def unit_normal(dx, dy, d):
    """(n_x, n_y, t_x, t_y) of the branch vector (dx, dy) of length d [m]."""
    nx = dx / d
    ny = dy / d
    return nx, ny, -ny, nx


@njit(inline="always")
def unit_normal_inv(dx, dy, inv):
    """:func:`unit_normal` from the reciprocal length 1/d [1/m] (one division serves later uses too).

    The two forms differ in the last bit; the flat-joint loop has always used this one.
    """
    nx = dx * inv
    ny = dy * inv
    return nx, ny, -ny, nx


@njit(inline="always")
def lever_arms(ra, rb, gc):
    """Centre-to-contact distances (r_a, r_b) = (R_a + g_c/2, R_b + g_c/2) [m]."""
    return ra + 0.5 * gc, rb + 0.5 * gc


@njit(inline="always")
def relative_shear(dvx, dvy, tx, ty, spin, dt):
    """Relative tangential displacement of b's contact point against a's over one step [m]:

        delta_s = [(v_b - v_a) . t - (omega_a r_a + omega_b r_b)] dt

    (dvx, dvy) = v_b - v_a [m/s]; ``spin`` = omega_a r_a + omega_b r_b [m/s] (a wall,
    which does not rotate, adds nothing). Two balls rolling on each other give zero.
    """
    return (dvx * tx + dvy * ty - spin) * dt


@njit(inline="always")
def relative_displacement(dvx, dvy, tx, ty, spin, dt):
    """Relative displacement of b's contact point against a's over one step, as a vector [m]:

        delta = [(v_b - v_a) - (omega_a r_a + omega_b r_b) t] dt

    (t the contact tangent, ``spin`` = omega_a r_a + omega_b r_b [m/s]); its component along t
    is :func:`relative_shear`. The smooth joint projects it onto its own frame (docs/model.md 2.3).
    """
    return (dvx - spin * tx) * dt, (dvy - spin * ty) * dt


@njit(inline="always")
def coulomb_cap(fs, cap):
    """Clamp shear force ``fs`` [N] to ``|fs| <= cap`` (cap >= 0) [N]."""
    if fs > cap:
        return cap
    if fs < -cap:
        return -cap
    return fs


# ----------------------------------------------------------------- linear model


@njit(inline="always")
def linear_normal_stiffness(emod, ra, rb):
    """Ball-ball linear k_n = E* A / L, A = 2 min(R_a, R_b) t, L = R_a + R_b [N/m] (docs/model.md 2.1).

    Scalars or arrays (``emod`` [Pa]: the pair's modulus; a pair of different balls uses
    the mean of their E*_lin, :func:`linear_pair_stiffness`).
    """
    return emod * 2.0 * np.minimum(ra, rb) / (ra + rb)


@njit(inline="always")
def wall_normal_stiffness(emod):
    """Ball-wall linear k_n = E*_wall 2R t / R = 2 E*_wall t [N/m], independent of the radius."""
    return 2.0 * emod


@njit
def linear_pair_stiffness(emod_a, emod_b, kratio_a, kratio_b, fric_a, fric_b, ra, rb):
    """(k_n [N/m], k_s [N/m], mu [-]) of linear contacts between balls a and b (arrays).

    *Decision* (docs/model.md 2.1): E* and kappa* are the means of the two balls'
    values, mu the smaller friction; k_s = k_n / kappa* and 0 when mu = 0 (it could
    never carry force, and the time step should not pay for it).
    """
    kn = linear_normal_stiffness(0.5 * (emod_a + emod_b), ra, rb)
    mu = np.minimum(fric_a, fric_b)
    ks = np.where(mu > 0, kn / (0.5 * (kratio_a + kratio_b)), 0.0)
    return kn, ks, mu


@njit(inline="always")
def linear_law(kn, ks, mu, gc, fs_old, ds):
    """Linear contact that touches (g_c < 0): (f_n [N], compression positive; F_s [N]).

    f_n = k_n (-g_c) pushes the bodies apart; F_s = cap(F_s,old - k_s delta_s, mu f_n)
    (Coulomb slip). The caller sets both to zero for an open contact.
    """
    fn = -kn * gc
    return fn, coulomb_cap(fs_old - ks * ds, mu * fn)


# ----------------------------------------------------------------- flat joints


@njit(inline="always")
def fj_stiffness(emod, kratio, ra, rb):
    """Flat-joint stresses per displacement (k_n = E* / (R_a + R_b), k_s = k_n / kappa*) [Pa/m]."""
    kn = emod / (ra + rb)
    return kn, kn / kratio


@njit(inline="always")
def fj_geometry(rmul, nr, ra, rb):
    """(Rbar = lambda min(R_a, R_b), element length l = 2 Rbar / N_r) [m]."""
    rbar = rmul * np.minimum(ra, rb)
    return rbar, 2.0 * rbar / nr


@njit(inline="always")
def fj_interface_stiffness(kn, ks, rbar):
    """Stiffnesses of a fully bonded interface of half-length Rbar (a parallel bond of width 2 Rbar):

    axial K_n = k_n 2Rbar t [N/m], shear K_s = k_s 2Rbar t [N/m], bending
    K_r = k_n t (2Rbar)^3 / 12 [N m/rad]. Used by the time step and the strain energy.
    """
    w = 2.0 * rbar
    return kn * w, ks * w, kn * w * w * w / 12.0


@njit(inline="always")
def bonded_breaks(sig, tau, ten, coh, tanfa):
    """Strength check of a bonded element (docs/model.md 2.2).

    sig = F_n,e / A_e (tension positive) [Pa], tau = |F_s,e| / A_e [Pa].
    Returns 1 for a tension break (sig > ten), 2 for a shear break
    (tau > coh - sig tan(phi_b), with the element's own sig), 0 if the element holds.
    """
    if sig > ten:
        return 1
    if tau > coh - sig * tanfa:
        return 2
    return 0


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


# Element counts whose repeated sum :func:`repeated_sum` writes without a loop (the SIMD pass of the
# flat-joint loop takes the intact joints with nr up to this; the law itself takes any nr).
SHORT_SUM = 8


@njit(inline="always")
def repeated_sum(f, n, short=False):
    """``f`` added ``n`` times to 0.0, in order [the unit of f]: the rounding of the element loop's sum.

    The first SHORT_SUM terms are a chain of selects; the rest, if any, a loop, which ``short`` = True
    (a constant: the caller knows n <= SHORT_SUM) leaves out, so that a loop calling this can vectorise.
    """
    s = 0.0 + f if 0 < n else 0.0
    for e in range(1, SHORT_SUM):
        t = s + f
        s = t if e < n else s
    if not short:
        for _ in range(SHORT_SUM, n):
            s += f
    return s


@njit(inline="always")
def fj_intact_law(un, th, ds, kn, ks, ten, coh, tanfa, rbar, le, nr, fs, short=False):
    """An intact flat joint (every element bonded, the element shears equal to ``fs`` [N]) over one step.

    The closed forms of :func:`flat_joint_law`'s fast path: F_s,e = fs - k_s A_e delta_s for
    every element, F_n = k_n 2Rbar t u_n, M_c = -k_n t theta (2Rbar)^3 / 12, F_s = sum_e F_s,e.
    Returns (holds, new element shear [N], F_n [N], F_s [N], M_c [N m]); ``holds`` is False
    when the outermost element would break (the caller then keeps ``fs`` and runs the element
    law), with the same check and the same arithmetic as the fast path. Branch-free where ``short``
    (:func:`repeated_sum`): the SIMD pass of the flat-joint loop (kernels.forces) calls it so, for nr <= SHORT_SUM.
    """
    dfs = -ks * le * ds
    f_e = fs + dfs
    sig_max = kn * (un + abs(th) * (rbar - 0.5 * le))
    holds = bonded_breaks(sig_max, max(0.0, abs(f_e)) * (1.0 / le), ten, coh, tanfa) == 0
    w = 2.0 * rbar
    return holds, f_e, kn * w * un, repeated_sum(f_e, nr, short), -kn * th * (w * w * w) * (1.0 / 12.0)


@njit(inline="always")
def _all_bonded(bonded, c, nr):
    for e in range(nr):
        if bonded[c, e] == 0:
            return False
    return True


@njit(inline="always")
def flat_joint_law(c, un, th, ds, kn, ks, ten, coh, tanfa, fric, rbar, le, nr, bonded, fse, event):
    """One flat joint over one step (docs/model.md 2.2): element forces, breakage, resultants.

    Kinematics: u_n = g_c - g_c0 [m], theta_rel [rad], delta_s [m] (:func:`relative_shear`).
    Per element e (centroid xi_e = -Rbar + (e + 1/2) l, A_e = l t): g_e = u_n - theta_rel xi_e;
    F_s,e += -k_s A_e delta_s; bonded: F_n,e = k_n A_e g_e, M_e = -k_n t theta_rel l^3 / 12,
    then the strength check with the element's own stresses (a broken element switches
    to the unbonded law at once); unbonded: the compression-only integral and the
    Coulomb cap |F_s,e| <= mu max(0, -F_n,e).

    ``bonded``, ``fse``, ``event`` are the joints' (F, R) arrays; row ``c`` is updated
    (a break sets ``event[c, e]`` to 1 tension or 2 shear). While every element is bonded the
    sums have closed forms (F_n = k_n 2Rbar t u_n, M_c = -k_n t theta (2Rbar)^3 / 12), and
    the element with the largest sigma (lowest tau_c) is the only one that can break
    first: that fast path is used unless it would break (docs/model.md 10).

    Returns (F_n tension positive [N], F_s on b [N], M_c on b about the contact point
    [N m], element breaks, elements still bonded).
    """
    dfs = -ks * le * ds
    inv_le = 1.0 / le
    fast = _all_bonded(bonded, c, nr)
    if fast:
        xo = rbar - 0.5 * le
        sig_max = kn * (un + abs(th) * xo)
        fs_max = 0.0
        for e in range(nr):
            fs_max = max(fs_max, abs(fse[c, e] + dfs))
        fast = bonded_breaks(sig_max, fs_max * inv_le, ten, coh, tanfa) == 0
    fn_sum = 0.0
    fs_sum = 0.0
    mc = 0.0
    nbreak = 0
    nbonded = 0
    if fast:
        for e in range(nr):
            f_e = fse[c, e] + dfs
            fse[c, e] = f_e
            fs_sum += f_e
        w = 2.0 * rbar
        fn_sum = kn * w * un
        mc = -kn * th * (w * w * w) * (1.0 / 12.0)
        nbonded = nr
    else:
        mbond = -kn * th * (le * le * le) * (1.0 / 12.0)
        for e in range(nr):
            xi = -rbar + (e + 0.5) * le
            ge = un - th * xi
            f_e = fse[c, e] + dfs
            is_bonded = bonded[c, e] != 0
            fne = 0.0
            me = 0.0
            if is_bonded:
                sig = kn * ge
                fne = sig * le
                me = mbond
                mode = bonded_breaks(sig, abs(f_e) * inv_le, ten, coh, tanfa)
                if mode != 0:
                    is_bonded = False
                    bonded[c, e] = 0
                    event[c, e] = mode
                    nbreak += 1
            if is_bonded:
                nbonded += 1
            else:
                fne, me = unbonded_element(kn, ge, th, le)
                f_e = coulomb_cap(f_e, fric * -fne)
            fse[c, e] = f_e
            fn_sum += fne
            fs_sum += f_e
            mc += fne * xi + me
    return fn_sum, fs_sum, mc, nbreak, nbonded


@njit(inline="always")
def fj_interface_open(un, th, rbar):
    """True when the whole interface is open: g(xi) > 0 at both ends xi = +-Rbar."""
    return un + th * rbar > 0.0 and un - th * rbar > 0.0


# ----------------------------------------------------------------- smooth joints


@njit(inline="always")
def sj_area(rmul, ra, rb):
    """Smooth-joint cross-section A = 2 Rbar t, Rbar = lambda min(R_a, R_b) [m^2] (t = 1 m; as a flat joint)."""
    return 2.0 * rmul * np.minimum(ra, rb)


@njit(inline="always")
def sj_in_range(dx, dy, jtx, jty, ra, rb):
    """True while the two balls' shadows on the joint plane overlap: |(x_b - x_a) . t_j| < R_a + R_b.

    An unbonded smooth joint acts only then (docs/model.md 2.3); (dx, dy) = x_b - x_a [m].
    """
    return abs(dx * jtx + dy * jty) < ra + rb


@njit(inline="always")
def sj_stiffness(kn, ks, area):
    """(K_n = k_n A, K_s = k_s A) [N/m] of a smooth joint (k_n, k_s [Pa/m], A [m^2])."""
    return kn * area, ks * area


@njit(inline="always")
def smooth_joint_law(bonded, dn, ds, un, ud, fs, kn, ks, area, ten, coh, tanfa, fric, tanda, in_range):
    """One smooth joint over one step, in the joint's frame (docs/model.md 2.3).

    ``dn``, ``ds``: the step's relative contact-point displacement of b against a along the joint
    normal n_j and tangent t_j [m] (:func:`relative_displacement` projected); ``un``: the normal
    opening so far [m]; ``ud``: the dilation (the opening at which an unbonded joint is
    stress-free) [m]; ``fs``: the shear force on b along t_j [N]. k_n, k_s [Pa/m], A [m^2].

    - shear trial F_s* = F_s - k_s A delta_s;
    - bonded: F_n = k_n A u_n (tension positive), F_s = F_s*; strength of
      :func:`bonded_breaks` with sigma = F_n / A, tau = |F_s*| / A (tension sigma > sj_ten, else
      shear tau > sj_coh - sigma tan(sj_fa)); a joint that breaks takes the unbonded law in the
      same step, without dilation in that step (the released shear is not slip yet);
    - unbonded: compression only, F_n = k_n A (u_n - u_d) while u_n < u_d and ``in_range``, else
      F_n = F_s = 0; Coulomb |F_s| <= mu (-F_n); a slip s = (|F_s*| - mu (-F_n)) / (k_s A) moves
      u_d by tan(sj_da) s and adds k_n A tan(sj_da) s to the compression.

    Returns (F_n tension positive [N], F_s [N], u_n [m], u_d [m], break: 0, 1 tension, 2 shear).
    """
    un = un + dn
    f_try = fs - ks * area * ds
    mode = 0
    fn = 0.0
    f_out = 0.0
    if bonded:
        fn = kn * area * un
        mode = bonded_breaks(fn / area, abs(f_try) / area, ten, coh, tanfa)
        f_out = f_try
    if mode != 0 or not bonded:
        fn = 0.0
        f_out = 0.0
        g = un - ud
        if g < 0.0 and in_range:
            fn = kn * area * g
            cap = -fric * fn
            if abs(f_try) > cap:
                if mode == 0:
                    slip = (abs(f_try) - cap) / (ks * area)
                    ud += tanda * slip
                    fn -= kn * area * tanda * slip
                f_try = coulomb_cap(f_try, cap)
            f_out = f_try
    return fn, f_out, un, ud, mode
