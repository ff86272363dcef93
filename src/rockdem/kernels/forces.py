"""Force loops: one ``prange`` loop per contact family, each contact writing its
own output slot (no races; the balls gather later). physics.md section 2.

Relative shear motion over one step (all families):
    delta_s = [(v_b - v_a) . t - (omega_a r_a + omega_b r_b)] dt,
r_a = R_a + g_c/2, r_b = R_b + g_c/2 the centre-to-contact distances.

Each public kernel takes the state tuples and calls a parallel kernel on plain
arrays: a Numba parfor can silently lose writes made through tuple members.
"""

import math

from .jit import njit, pjit, prange
from .geometry import segment_offset
from .laws import bonded_breaks, coulomb_cap, unbonded_element


@njit
def flat_joint_forces(balls, fj, dt):
    """Update every flat-joint slot; returns (element breaks, joints deleted) this step.

    Per element e (centroid xi_e = -Rbar + (e + 1/2) l, l = 2 Rbar / N_r, A_e = l t):
    g_e = u_n - theta_rel xi_e; bonded: F_n,e = kn A_e g_e, M_e = -kn t theta_rel l^3/12,
    then the strength check (a broken element switches to the unbonded law at once);
    unbonded: compression-only integral and Coulomb cap on F_s,e.
    Resultants: force on b = -F_n n + F_s t, M_b = M_c - r_b F_s, M_a = -M_c - r_a F_s.

    A joint whose elements are all broken and whose interface is open at both
    ends is deleted (active = 0). Its slot then holds the linear contact of the
    same pair (physics.md 2.1, with fresh shear force), so a pair that touches
    again is not missed and the linear candidate list never needs the pair.
    """
    return _flat_joint_forces(
        balls.pos, balls.vel, balls.radius, balls.theta, balls.omega,
        fj.a, fj.b, fj.active, fj.gc0, fj.dth0, fj.kn, fj.ks, fj.ten, fj.coh, fj.tanfa, fj.fric,
        fj.rbar, fj.le, fj.nr, fj.lkn, fj.lks, fj.lmu, fj.bonded, fj.fse, fj.event, fj.flag, fj.out, dt,
    )  # fmt: skip


@pjit
def _flat_joint_forces(pos, vel, radius, theta, omega, fa, fb, active, gc0, dth0, fkn, fks, ften, fcoh, ftanfa,
                       ffric, frbar, fle, fnr, lkn, lks, lmu, fbonded, ffse, fevent, fflag, fout, dt):  # fmt: skip
    nbreak = 0
    ndel = 0
    for c in prange(fa.shape[0]):
        ia = fa[c]
        ib = fb[c]
        dx = pos[ib, 0] - pos[ia, 0]
        dy = pos[ib, 1] - pos[ia, 1]
        d = math.sqrt(dx * dx + dy * dy)
        inv = 1.0 / d
        nx = dx * inv
        ny = dy * inv
        tx = -ny
        ty = nx
        gc = d - radius[ia] - radius[ib]
        ra = radius[ia] + 0.5 * gc
        rb = radius[ib] + 0.5 * gc
        ds = ((vel[ib, 0] - vel[ia, 0]) * tx + (vel[ib, 1] - vel[ia, 1]) * ty - (omega[ia] * ra + omega[ib] * rb)) * dt
        if active[c] == 0:
            # deleted joint: linear contact of the pair
            if gc >= 0.0:
                fn_lin = 0.0
                fs = 0.0
            else:
                fn_lin = -lkn[c] * gc
                fs = coulomb_cap(ffse[c, 0] - lks[c] * ds, lmu[c] * fn_lin)
            ffse[c, 0] = fs
            fout[c, 0] = fn_lin * nx + fs * tx
            fout[c, 1] = fn_lin * ny + fs * ty
            fout[c, 2] = -ra * fs
            fout[c, 3] = -rb * fs
            continue
        un = gc - gc0[c]
        th = (theta[ib] - theta[ia]) - dth0[c]
        kn = fkn[c]
        nr = fnr[c]
        rbar = frbar[c]
        le = fle[c]
        dfs = -fks[c] * le * ds
        mbond = -kn * th * (le * le * le) * (1.0 / 12.0)
        inv_le = 1.0 / le
        if _all_bonded(fbonded, c, nr):
            # Fast path, identical to the element sums while every element is bonded:
            # F_n = kn 2Rbar t u_n, M_c = -kn t theta (2Rbar)^3 / 12 (sum xi_e = 0), and
            # the element with the largest sigma (lowest tau_c) is the only one that can
            # break first; if it does, fall through to the element loop.
            xo = rbar - 0.5 * le
            sig_max = kn * (un + abs(th) * xo)
            fs_max = 0.0
            for e in range(nr):
                fs_max = max(fs_max, abs(ffse[c, e] + dfs))
            if bonded_breaks(sig_max, fs_max * inv_le, ften[c], fcoh[c], ftanfa[c]) == 0:
                fs_sum = 0.0
                for e in range(nr):
                    f_e = ffse[c, e] + dfs
                    ffse[c, e] = f_e
                    fs_sum += f_e
                w = 2.0 * rbar
                fn_sum = kn * w * un
                mc = -kn * th * (w * w * w) * (1.0 / 12.0)
                fout[c, 0] = -fn_sum * nx + fs_sum * tx
                fout[c, 1] = -fn_sum * ny + fs_sum * ty
                fout[c, 2] = -mc - ra * fs_sum
                fout[c, 3] = mc - rb * fs_sum
                continue
        fn_sum = 0.0
        fs_sum = 0.0
        mc = 0.0
        any_bonded = False
        for e in range(nr):
            xi = -rbar + (e + 0.5) * le
            ge = un - th * xi
            fse = ffse[c, e] + dfs
            bonded = fbonded[c, e] != 0
            if bonded:
                sig = kn * ge
                fne = sig * le
                me = mbond
                mode = bonded_breaks(sig, abs(fse) * inv_le, ften[c], fcoh[c], ftanfa[c])
                if mode != 0:
                    bonded = False
                    fbonded[c, e] = 0
                    fevent[c, e] = mode
                    fflag[c] = 1
                    nbreak += 1
            if not bonded:
                fne, me = unbonded_element(kn, ge, th, le)
                fse = coulomb_cap(fse, ffric[c] * -fne)
            else:
                any_bonded = True
            ffse[c, e] = fse
            fn_sum += fne
            fs_sum += fse
            mc += fne * xi + me
        if not any_bonded and un + th * rbar > 0.0 and un - th * rbar > 0.0:
            active[c] = 0
            ndel += 1
            for e in range(nr):
                ffse[c, e] = 0.0
            fn_sum = 0.0
            fs_sum = 0.0
            mc = 0.0
        fout[c, 0] = -fn_sum * nx + fs_sum * tx
        fout[c, 1] = -fn_sum * ny + fs_sum * ty
        fout[c, 2] = -mc - ra * fs_sum
        fout[c, 3] = mc - rb * fs_sum
    return nbreak, ndel


@njit(inline="always")
def _all_bonded(bonded, c, nr):
    for e in range(nr):
        if bonded[c, e] == 0:
            return False
    return True


@njit
def linear_forces(balls, lin, dt):
    """Linear ball-ball contacts: f_n = k_n max(0, -g_c) pushing apart; Coulomb shear.

    Force on b = f_n n + F_s t, M_b = -r_b F_s, M_a = -r_a F_s.
    """
    _linear_forces(balls.pos, balls.vel, balls.radius, balls.omega, lin.a, lin.b, lin.kn, lin.ks, lin.mu, lin.fs,
                   lin.out, dt)  # fmt: skip


@pjit
def _linear_forces(pos, vel, radius, omega, la, lb, lkn, lks, lmu, lfs, lout, dt):
    for c in prange(la.shape[0]):
        ia = la[c]
        ib = lb[c]
        dx = pos[ib, 0] - pos[ia, 0]
        dy = pos[ib, 1] - pos[ia, 1]
        d2 = dx * dx + dy * dy
        rsum = radius[ia] + radius[ib]
        if d2 >= rsum * rsum:
            lfs[c] = 0.0
            lout[c, 0] = 0.0
            lout[c, 1] = 0.0
            lout[c, 2] = 0.0
            lout[c, 3] = 0.0
            continue
        d = math.sqrt(d2)
        nx = dx / d
        ny = dy / d
        tx = -ny
        ty = nx
        gc = d - rsum
        ra = radius[ia] + 0.5 * gc
        rb = radius[ib] + 0.5 * gc
        fn = -lkn[c] * gc
        ds = ((vel[ib, 0] - vel[ia, 0]) * tx + (vel[ib, 1] - vel[ia, 1]) * ty - (omega[ia] * ra + omega[ib] * rb)) * dt
        fs = coulomb_cap(lfs[c] - lks[c] * ds, lmu[c] * fn)
        lfs[c] = fs
        lout[c, 0] = fn * nx + fs * tx
        lout[c, 1] = fn * ny + fs * ty
        lout[c, 2] = -ra * fs
        lout[c, 3] = -rb * fs


@njit
def wall_forces(balls, walls, wc, dt):
    """Ball-wall linear contacts (the wall plays b, the ball a).

    n points from the ball centre to the nearest point of the segment; the gap is
    g_c = d - R. Stores the force and moment on the ball.
    """
    _wall_forces(balls.pos, balls.vel, balls.radius, balls.omega, walls.p0, walls.p1, walls.vel, wc.ball, wc.wall,
                 wc.kn, wc.ks, wc.mu, wc.fs, wc.out, dt)  # fmt: skip


@pjit
def _wall_forces(pos, vel, radius, omega, p0, p1, wvel, cball, cwall, ckn, cks, cmu, cfs, cout, dt):
    for k in prange(cball.shape[0]):
        i = cball[k]
        w = cwall[k]
        dx, dy = segment_offset(p0, p1, w, pos[i, 0], pos[i, 1])
        d2 = dx * dx + dy * dy
        r = radius[i]
        if d2 >= r * r or d2 == 0.0:
            cfs[k] = 0.0
            cout[k, 0] = 0.0
            cout[k, 1] = 0.0
            cout[k, 2] = 0.0
            continue
        d = math.sqrt(d2)
        nx = dx / d
        ny = dy / d
        tx = -ny
        ty = nx
        gc = d - r
        ra = r + 0.5 * gc
        fn = -ckn[k] * gc
        ds = ((wvel[w, 0] - vel[i, 0]) * tx + (wvel[w, 1] - vel[i, 1]) * ty - omega[i] * ra) * dt
        fs = coulomb_cap(cfs[k] - cks[k] * ds, cmu[k] * fn)
        cfs[k] = fs
        cout[k, 0] = -(fn * nx + fs * tx)
        cout[k, 1] = -(fn * ny + fs * ty)
        cout[k, 2] = -ra * fs
