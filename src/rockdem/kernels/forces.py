"""Force loops: one ``prange`` loop per contact family applying its law from :mod:`.laws`.

Each contact writes its own output slot (no races; the balls gather later), so the
results do not depend on the thread count. Families (docs/model.md 2):

- flat joints (``FlatJoints``): :func:`.laws.flat_joint_law`; a deleted joint's slot
  holds the pair's linear contact (:func:`.laws.linear_law`);
- linear ball-ball candidates (``Linear``): :func:`.laws.linear_law`;
- ball-wall candidates (``WallContacts``): :func:`.laws.linear_law`, the wall as body b.

Each public kernel takes the state tuples and calls a parallel kernel on plain
arrays: a Numba parfor can silently lose writes made through tuple members.
"""

import math

from .geometry import segment_offset
from .jit import njit, pjit, prange
from .laws import (
    fj_interface_open,
    flat_joint_law,
    lever_arms,
    linear_law,
    relative_shear,
    unit_normal,
    unit_normal_inv,
)


@njit
def flat_joint_forces(balls, fj, dt):
    """Update every flat-joint slot; returns (element breaks, joints deleted) this step.

    Resultants: force on b = -F_n n + F_s t, M_b = M_c - r_b F_s, M_a = -M_c - r_a F_s.
    A joint whose elements are all broken and whose interface is open at both ends is
    deleted (active = 0). Its slot then holds the linear contact of the same pair (with
    fresh shear force), so a pair that touches again is not missed and the linear
    candidate list never needs the pair.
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
        nx, ny, tx, ty = unit_normal_inv(dx, dy, 1.0 / d)
        gc = d - radius[ia] - radius[ib]
        ra, rb = lever_arms(radius[ia], radius[ib], gc)
        ds = relative_shear(vel[ib, 0] - vel[ia, 0], vel[ib, 1] - vel[ia, 1], tx, ty,
                            omega[ia] * ra + omega[ib] * rb, dt)  # fmt: skip
        if active[c] == 0:  # deleted joint: the pair's linear contact
            fs = 0.0
            fn_lin = 0.0
            if gc < 0.0:
                fn_lin, fs = linear_law(lkn[c], lks[c], lmu[c], gc, ffse[c, 0], ds)
            ffse[c, 0] = fs
            fout[c, 0] = fn_lin * nx + fs * tx
            fout[c, 1] = fn_lin * ny + fs * ty
            fout[c, 2] = -ra * fs
            fout[c, 3] = -rb * fs
            continue
        un = gc - gc0[c]
        th = (theta[ib] - theta[ia]) - dth0[c]
        fn_sum, fs_sum, mc, nb, nbonded = flat_joint_law(c, un, th, ds, fkn[c], fks[c], ften[c], fcoh[c],
                                                            ftanfa[c], ffric[c], frbar[c], fle[c], fnr[c],
                                                            fbonded, ffse, fevent)  # fmt: skip
        if nb > 0:
            fflag[c] = 1
            nbreak += nb
        if nbonded == 0 and fj_interface_open(un, th, frbar[c]):
            active[c] = 0
            ndel += 1
            for e in range(fnr[c]):
                ffse[c, e] = 0.0
            fn_sum = 0.0
            fs_sum = 0.0
            mc = 0.0
        fout[c, 0] = -fn_sum * nx + fs_sum * tx
        fout[c, 1] = -fn_sum * ny + fs_sum * ty
        fout[c, 2] = -mc - ra * fs_sum
        fout[c, 3] = mc - rb * fs_sum
    return nbreak, ndel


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
        nx, ny, tx, ty = unit_normal(dx, dy, d)
        gc = d - rsum
        ra, rb = lever_arms(radius[ia], radius[ib], gc)
        ds = relative_shear(vel[ib, 0] - vel[ia, 0], vel[ib, 1] - vel[ia, 1], tx, ty,
                            omega[ia] * ra + omega[ib] * rb, dt)  # fmt: skip
        fn, fs = linear_law(lkn[c], lks[c], lmu[c], gc, lfs[c], ds)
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
        nx, ny, tx, ty = unit_normal(dx, dy, d)
        gc = d - r
        ra = r + 0.5 * gc
        ds = relative_shear(wvel[w, 0] - vel[i, 0], wvel[w, 1] - vel[i, 1], tx, ty, omega[i] * ra, dt)
        fn, fs = linear_law(ckn[k], cks[k], cmu[k], gc, cfs[k], ds)
        cfs[k] = fs
        cout[k, 0] = -(fn * nx + fs * tx)
        cout[k, 1] = -(fn * ny + fs * ty)
        cout[k, 2] = -ra * fs
