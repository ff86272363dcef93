"""Force loops: one ``prange`` loop per contact family, each contact writing its
own output slot (no races; the balls gather later). physics.md section 2.

Relative shear motion over one step (all families):
    delta_s = [(v_b - v_a) . t - (omega_a r_a + omega_b r_b)] dt,
r_a = R_a + g_c/2, r_b = R_b + g_c/2 the centre-to-contact distances.
"""

import math

from .jit import njit, pjit, prange
from .laws import bonded_breaks, coulomb_cap, unbonded_element


@njit
def flat_joint_forces(balls, fj, dt):
    """Update every active flat joint; returns (number of element breaks, deletions).

    Per element e (centroid xi_e = -Rbar + (e + 1/2) l, l = 2 Rbar / N_r, A_e = l t):
    g_e = u_n - theta_rel xi_e; bonded: F_n,e = kn A_e g_e, M_e = -kn t theta_rel l^3/12,
    then the strength check (a broken element switches to the unbonded law at once);
    unbonded: compression-only integral and Coulomb cap on F_s,e.
    Resultants: force on b = -F_n n + F_s t, M_b = M_c - r_b F_s, M_a = -M_c - r_a F_s.
    """
    return _flat_joint_forces(
        balls.pos,
        balls.vel,
        balls.radius,
        balls.theta,
        balls.omega,
        fj.a,
        fj.b,
        fj.active,
        fj.gc0,
        fj.dth0,
        fj.kn,
        fj.ks,
        fj.ten,
        fj.coh,
        fj.tanfa,
        fj.fric,
        fj.rbar,
        fj.nr,
        fj.bonded,
        fj.fse,
        fj.event,
        fj.flag,
        fj.out,
        fj.fn,
        fj.fs,
        fj.mc,
        dt,
    )


@pjit
def _flat_joint_forces(
    pos,
    vel,
    radius,
    theta,
    omega,
    fa,
    fb,
    active,
    gc0,
    dth0,
    fkn,
    fks,
    ften,
    fcoh,
    ftanfa,
    ffric,
    frbar,
    fnr,
    fbonded,
    ffse,
    fevent,
    fflag,
    fout,
    ffn,
    ffs,
    fmc,
    dt,
):
    # Arrays, not tuples: a Numba parfor can lose writes made through tuple members.
    nfj = fa.shape[0]
    nbreak = 0
    ndel = 0
    for c in prange(nfj):
        if active[c] == 0:
            continue
        ia = fa[c]
        ib = fb[c]
        dx = pos[ib, 0] - pos[ia, 0]
        dy = pos[ib, 1] - pos[ia, 1]
        d = math.sqrt(dx * dx + dy * dy)
        nx = dx / d
        ny = dy / d
        tx = -ny
        ty = nx
        ra_ = radius[ia]
        rb_ = radius[ib]
        gc = d - ra_ - rb_
        ra = ra_ + 0.5 * gc
        rb = rb_ + 0.5 * gc
        un = gc - gc0[c]
        th = (theta[ib] - theta[ia]) - dth0[c]
        ds = ((vel[ib, 0] - vel[ia, 0]) * tx + (vel[ib, 1] - vel[ia, 1]) * ty - (omega[ia] * ra + omega[ib] * rb)) * dt
        kn = fkn[c]
        nr = fnr[c]
        rbar = frbar[c]
        le = 2.0 * rbar / nr
        dfs = -fks[c] * le * ds
        mbond = -kn * th * le * le * le / 12.0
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
                fne = kn * le * ge
                me = mbond
                mode = bonded_breaks(fne, fse, le, ften[c], fcoh[c], ftanfa[c])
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
        ffn[c] = fn_sum
        ffs[c] = fs_sum
        fmc[c] = mc
        fout[c, 0] = -fn_sum * nx + fs_sum * tx
        fout[c, 1] = -fn_sum * ny + fs_sum * ty
        fout[c, 2] = -mc - ra * fs_sum
        fout[c, 3] = mc - rb * fs_sum
    return nbreak, ndel


@njit
def linear_forces(balls, lin, fj_active, dt):
    """Linear ball-ball contacts: f_n = k_n max(0, -g_c) pushing apart; Coulomb shear.

    Pairs covered by an active flat joint are skipped (their slot stays zero).
    Force on b = f_n n + F_s t, M_b = -r_b F_s, M_a = -r_a F_s.
    """
    return _linear_forces(
        balls.pos,
        balls.vel,
        balls.radius,
        balls.omega,
        lin.a,
        lin.b,
        lin.kn,
        lin.ks,
        lin.mu,
        lin.fs,
        lin.fj,
        lin.out,
        lin.fn,
        fj_active,
        dt,
    )


@pjit
def _linear_forces(pos, vel, radius, omega, la, lb, lkn, lks, lmu, lfs, lfj, lout, lfn, fj_active, dt):
    # Arrays, not tuples: a Numba parfor can lose writes made through tuple members.
    for c in prange(la.shape[0]):
        j = lfj[c]
        if j >= 0 and fj_active[j] != 0:
            continue
        ia = la[c]
        ib = lb[c]
        dx = pos[ib, 0] - pos[ia, 0]
        dy = pos[ib, 1] - pos[ia, 1]
        d2 = dx * dx + dy * dy
        rsum = radius[ia] + radius[ib]
        if d2 >= rsum * rsum:
            lfs[c] = 0.0
            lfn[c] = 0.0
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
        lfn[c] = fn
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
    return _wall_forces(
        balls.pos,
        balls.vel,
        balls.radius,
        balls.omega,
        walls.p0,
        walls.p1,
        walls.vel,
        wc.ball,
        wc.wall,
        wc.kn,
        wc.ks,
        wc.mu,
        wc.fs,
        wc.out,
        dt,
    )


@pjit
def _wall_forces(pos, vel, radius, omega, p0, p1, wvel, cball, cwall, ckn, cks, cmu, cfs, cout, dt):
    # Arrays, not tuples: a Numba parfor can lose writes made through tuple members.
    for k in prange(cball.shape[0]):
        i = cball[k]
        w = cwall[k]
        ex = p1[w, 0] - p0[w, 0]
        ey = p1[w, 1] - p0[w, 1]
        px = pos[i, 0] - p0[w, 0]
        py = pos[i, 1] - p0[w, 1]
        ee = ex * ex + ey * ey
        s = (px * ex + py * ey) / ee if ee > 0.0 else 0.0
        s = min(1.0, max(0.0, s))
        dx = p0[w, 0] + s * ex - pos[i, 0]
        dy = p0[w, 1] + s * ey - pos[i, 1]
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
