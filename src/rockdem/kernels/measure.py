"""Serial jitted sums behind the measurements of rockdem.measure (fixed order: reproducible).

:func:`sample_slot_sums` runs two of them side by side, one a thread: each stays serial, so the values
do not change.

They read the engine's contact slots directly (``fj.out``, ``lin.out``, ``sj.out``,
``wc.out``: forces of the last step) instead of :meth:`System.contacts`, which
may rebuild the neighbour lists and would then see zero linear forces. Plain
arrays in, plain numbers or arrays out; every kernel has a NumPy twin in the
tests.
"""

import math

import numpy as np

from .jit import njit, pjit, prange
from .laws import fj_interface_stiffness, lever_arms, sj_stiffness, unit_normal


@njit(inline="always")
def _loaded_pair(pos, radius, a, b, out, c):
    """Slot ``c`` of a ball-pair family: (loaded, fx, fy, ia, ib, lx, ly, d, r_a, r_b).

    fx, fy: the force on b [N]; (lx, ly) = x_b - x_a and its length d [m]; r_a, r_b the
    centre-to-contact distances [m]. ``loaded`` is False for a slot without force (or d = 0).
    """
    fx = out[c, 0]
    fy = out[c, 1]
    ia = a[c]
    ib = b[c]
    lx = pos[ib, 0] - pos[ia, 0]
    ly = pos[ib, 1] - pos[ia, 1]
    if fx == 0.0 and fy == 0.0:
        return False, fx, fy, ia, ib, lx, ly, 0.0, 0.0, 0.0
    d = math.sqrt(lx * lx + ly * ly)
    if d <= 0.0:
        return False, fx, fy, ia, ib, lx, ly, d, 0.0, 0.0
    arm_a, arm_b = lever_arms(radius[ia], radius[ib], d - radius[ia] - radius[ib])
    return True, fx, fy, ia, ib, lx, ly, d, arm_a, arm_b


@njit(inline="always")
def _family(fam, fa, fb, fout, la, lb, lout, sa, sb, sout):
    """(a, b, out) of ball-pair family ``fam``: 0 flat joints, 1 linear, 2 smooth joints."""
    if fam == 0:
        return fa, fb, fout
    if fam == 1:
        return la, lb, lout
    return sa, sb, sout


@njit
def circle_force_branch_sum(pos, radius, fa, fb, fout, la, lb, lout, sa, sb, sout, cx, cy, r):
    """sum_c F_i L_j [N m] over ball-ball slots whose contact point lies in the circle.

    Families in order: flat joints, linear, smooth joints. F is the force on ball b (last
    step), L = x_b - x_a; slots without force add nothing. Returns a (2, 2) array; the
    circle stress is -sum / (pi r^2).
    """
    s = np.zeros((2, 2))
    r2 = r * r
    for fam in range(3):
        a, b, out = _family(fam, fa, fb, fout, la, lb, lout, sa, sb, sout)
        for c in range(a.shape[0]):
            loaded, fx, fy, ia, ib, lx, ly, d, arm_a, _ = _loaded_pair(pos, radius, a, b, out, c)
            if not loaded:
                continue
            f = arm_a / d
            px = pos[ia, 0] + f * lx - cx
            py = pos[ia, 1] + f * ly - cy
            if px * px + py * py > r2:
                continue
            s[0, 0] += fx * lx
            s[0, 1] += fx * ly
            s[1, 0] += fy * lx
            s[1, 1] += fy * ly
    return s


@njit
def best_fit_gradient(ref, cur, ids):
    """Least-squares gradient G with (cur - mean) ~ G (ref - mean) over balls ``ids``.

    ``ref`` (N, 2) reference coordinates, ``cur`` (N, 2) the field to fit (a
    displacement or a velocity); G = (sum dv dX^T)(sum dX dX^T)^-1. Returns (2, 2).
    """
    n = ids.shape[0]
    g = np.zeros((2, 2))
    if n < 3:
        return g * np.nan
    mx = 0.0
    my = 0.0
    ux = 0.0
    uy = 0.0
    for k in range(n):
        i = ids[k]
        mx += ref[i, 0]
        my += ref[i, 1]
        ux += cur[i, 0]
        uy += cur[i, 1]
    mx /= n
    my /= n
    ux /= n
    uy /= n
    axx = 0.0
    axy = 0.0
    ayy = 0.0
    bxx = 0.0
    bxy = 0.0
    byx = 0.0
    byy = 0.0
    for k in range(n):
        i = ids[k]
        dx = ref[i, 0] - mx
        dy = ref[i, 1] - my
        vx = cur[i, 0] - ux
        vy = cur[i, 1] - uy
        axx += dx * dx
        axy += dx * dy
        ayy += dy * dy
        bxx += vx * dx
        bxy += vx * dy
        byx += vy * dx
        byy += vy * dy
    det = axx * ayy - axy * axy
    if det <= 0.0:
        return g * np.nan
    ixx = ayy / det
    ixy = -axy / det
    iyy = axx / det
    g[0, 0] = bxx * ixx + bxy * ixy
    g[0, 1] = bxx * ixy + bxy * iyy
    g[1, 0] = byx * ixx + byy * ixy
    g[1, 1] = byx * ixy + byy * iyy
    return g


@njit
def mean_displacement(ref, cur, ids):
    """Mean of cur - ref over balls ``ids`` (2,) [m]."""
    out = np.zeros(2)
    n = ids.shape[0]
    for k in range(n):
        i = ids[k]
        out[0] += cur[i, 0] - ref[i, 0]
        out[1] += cur[i, 1] - ref[i, 1]
    if n > 0:
        out /= n
    return out


@njit
def sum_rows(arr, ids):
    """sum of arr[ids] over the first axis, (2,)."""
    out = np.zeros(2)
    for k in range(ids.shape[0]):
        out[0] += arr[ids[k], 0]
        out[1] += arr[ids[k], 1]
    return out


@njit
def contact_strain_energy(pos, radius, fa, fb, factive, fkn, fks, frbar, flkn, flks, fout, la, lb, lkn, lks, lout,
                          snormal, skn, sks, sarea, sout, wkn, wks, wout):  # fmt: skip
    """Elastic energy stored in the contact springs [J] (t = 1 m).

    Each contact: F_n^2 / (2 K_n) + F_s^2 / (2 K_s), K the contact's normal and
    shear stiffness [N/m]; a flat joint adds its bending part M_c^2 / (2 K_r),
    K_n, K_s, K_r from :func:`.laws.fj_interface_stiffness`, with M_c from the
    moments on a and b. Partially broken joints use the intact stiffnesses (an
    estimate: the ratio to the kinetic energy is a quasi-static check, not a
    balance). Linear contacts without shear stiffness store no shear energy. A
    smooth joint's force is split along its own normal n_j and tangent t_j, with
    K_n = k_n A, K_s = k_s A (:func:`.laws.sj_stiffness`; exact while it is elastic).
    """
    e = 0.0
    for c in range(fa.shape[0]):
        fx = fout[c, 0]
        fy = fout[c, 1]
        if fx == 0.0 and fy == 0.0 and fout[c, 2] == 0.0 and fout[c, 3] == 0.0:
            continue
        ia = fa[c]
        ib = fb[c]
        lx = pos[ib, 0] - pos[ia, 0]
        ly = pos[ib, 1] - pos[ia, 1]
        nx, ny, _, _ = unit_normal(lx, ly, math.sqrt(lx * lx + ly * ly))
        fn = fx * nx + fy * ny
        fs = -fx * ny + fy * nx
        if factive[c]:
            kn, ks, kr = fj_interface_stiffness(fkn[c], fks[c], frbar[c])
            mc = 0.5 * (fout[c, 3] - fout[c, 2] + (radius[ib] - radius[ia]) * fs)
            e += fn * fn / (2.0 * kn) + mc * mc / (2.0 * kr)
            if ks > 0.0:
                e += fs * fs / (2.0 * ks)
        else:
            e += fn * fn / (2.0 * flkn[c])
            if flks[c] > 0.0:
                e += fs * fs / (2.0 * flks[c])
    for c in range(la.shape[0]):
        fx = lout[c, 0]
        fy = lout[c, 1]
        if fx == 0.0 and fy == 0.0:
            continue
        ia = la[c]
        ib = lb[c]
        lx = pos[ib, 0] - pos[ia, 0]
        ly = pos[ib, 1] - pos[ia, 1]
        nx, ny, _, _ = unit_normal(lx, ly, math.sqrt(lx * lx + ly * ly))
        fn = fx * nx + fy * ny
        fs = -fx * ny + fy * nx
        e += fn * fn / (2.0 * lkn[c])
        if lks[c] > 0.0:
            e += fs * fs / (2.0 * lks[c])
    for c in range(skn.shape[0]):
        fx = sout[c, 0]
        fy = sout[c, 1]
        if fx == 0.0 and fy == 0.0:
            continue
        jx = snormal[c, 0]
        jy = snormal[c, 1]
        fn = fx * jx + fy * jy
        fs = -fx * jy + fy * jx
        k_n, k_s = sj_stiffness(skn[c], sks[c], sarea[c])
        e += fn * fn / (2.0 * k_n) + fs * fs / (2.0 * k_s)
    for k in range(wkn.shape[0]):
        f2 = wout[k, 0] * wout[k, 0] + wout[k, 1] * wout[k, 1]
        if f2 > 0.0:
            e += f2 / (2.0 * wkn[k])  # frictionless platens: the force is normal
    return e


@njit
def ball_stress_sums(n, pos, radius, fa, fb, fout, la, lb, lout, sa, sb, sout, wball, wout):
    """sum over each ball's contacts of (x_c - x_i) (x) F_i [N m], (n, 2, 2).

    F_i is the force on ball i, x_c the contact point (a smooth joint's too: its force acts
    there). Ball-wall contacts put the contact point at distance R against the force
    (frictionless walls). Families in order: flat joints, linear, smooth joints, walls.
    """
    s = np.zeros((n, 2, 2))
    for fam in range(3):
        a, b, out = _family(fam, fa, fb, fout, la, lb, lout, sa, sb, sout)
        for c in range(a.shape[0]):
            loaded, fx, fy, ia, ib, lx, ly, d, arm_a, arm_b = _loaded_pair(pos, radius, a, b, out, c)
            if not loaded:
                continue
            ra = arm_a / d
            rb = arm_b / d
            # offsets: a -> contact = +ra L, b -> contact = -rb L; force on b = +F, on a = -F
            oax = ra * lx
            oay = ra * ly
            obx = -rb * lx
            oby = -rb * ly
            s[ia, 0, 0] -= oax * fx
            s[ia, 0, 1] -= oax * fy
            s[ia, 1, 0] -= oay * fx
            s[ia, 1, 1] -= oay * fy
            s[ib, 0, 0] += obx * fx
            s[ib, 0, 1] += obx * fy
            s[ib, 1, 0] += oby * fx
            s[ib, 1, 1] += oby * fy
    for k in range(wball.shape[0]):
        fx = wout[k, 0]
        fy = wout[k, 1]
        f = math.sqrt(fx * fx + fy * fy)
        if f == 0.0:
            continue
        i = wball[k]
        ox = -radius[i] * fx / f
        oy = -radius[i] * fy / f
        s[i, 0, 0] += ox * fx
        s[i, 0, 1] += ox * fy
        s[i, 1, 0] += oy * fx
        s[i, 1, 1] += oy * fy
    return s


@njit
def sample_slot_sums(balls, fj, lin, sj, wc, cx, cy, r, energy, branch, bonded):
    """One lab-test sample's sums: :func:`contact_strain_energy` into ``energy[0]`` [J],
    :func:`circle_force_branch_sum` of the circle (cx, cy, r) [m] into ``branch`` (2, 2) [N m], and the
    bonded elements into ``bonded[0]``.

    Two tasks, one a thread: the energy, and the circle sum with the count. Each is the serial sum
    it is alone (the same values, bit for bit, on any thread count), and on 2 threads they take
    about the time of the longer.
    """
    _sample_slot_sums(balls.pos, balls.radius, fj.a, fj.b, fj.active, fj.kn, fj.ks, fj.rbar, fj.lkn, fj.lks,
                      fj.out, fj.bonded, lin.a, lin.b, lin.kn, lin.ks, lin.out, sj.a, sj.b, sj.normal, sj.kn, sj.ks,
                      sj.area, sj.out, wc.kn, wc.ks, wc.out, cx, cy, r, energy, branch, bonded)  # fmt: skip


@pjit
def _sample_slot_sums(pos, radius, fa, fb, factive, fkn, fks, frbar, flkn, flks, fout, fbonded, la, lb, lkn, lks,
                      lout, sa, sb, snormal, skn, sks, sarea, sout, wkn, wks, wout, cx, cy, r, energy, branch,
                      bonded):  # fmt: skip
    for task in prange(2):
        if task == 0:
            energy[0] = contact_strain_energy(pos, radius, fa, fb, factive, fkn, fks, frbar, flkn, flks, fout, la, lb,
                                              lkn, lks, lout, snormal, skn, sks, sarea, sout, wkn, wks,
                                              wout)  # fmt: skip
        else:
            branch[:, :] = circle_force_branch_sum(pos, radius, fa, fb, fout, la, lb, lout, sa, sb, sout, cx, cy, r)
            n = 0
            for c in range(fbonded.shape[0]):
                for e in range(fbonded.shape[1]):
                    n += fbonded[c, e]
            bonded[0] = n
