"""Force loops: every contact family applying its law from :mod:`.laws`, in one parallel region.

Each contact writes its own output slot (no races; the balls gather later), so the
results do not depend on the thread count. Families (docs/model.md 2):

- flat joints (``FlatJoints``): an intact joint (every element bonded, equal element
  shears) uses :func:`.laws.fj_intact_law` on its one shear value ``fs1``; any other
  (or one whose outer element breaks) :func:`.laws.flat_joint_law` on its per-element
  shears ``fse``; a deleted joint's slot holds the pair's linear contact (:func:`.laws.linear_law`).
  The intact joints that hold are done first, in SIMD lanes (:func:`_fj_intact_pass`); the
  slot (:func:`_fj_slot`) redoes the joints that pass flags;
- linear ball-ball candidates (``Linear``): :func:`.laws.linear_law`;
- smooth joints (``SmoothJoints``): :func:`.laws.smooth_joint_law` in the joint's frame;
- ball-wall candidates (``WallContacts``): :func:`.laws.linear_law`, the wall as body b.

:func:`contact_forces` runs all four in one parallel region per step, thread t of T taking
the t-th of T equal, contiguous shares of every family (so a family of costlier slots, such as
the smooth joints, is spread over all threads), each with subnormal numbers flushed to zero
(:mod:`.fpmode`); :func:`flat_joint_forces`, :func:`linear_forces`,
:func:`smooth_joint_forces` and :func:`wall_forces` run one family (the tests use them).
Each slot function is the one home of its family's loop body.

Ball and contact indices are read as unsigned (they are never negative): Numba then
skips the negative-index wrap-around on every array access of the hot loops.

Each public kernel takes the state tuples and calls a parallel kernel on plain arrays:
a Numba parfor can silently lose writes made through tuple members.
"""

import math

import numpy as np

from .fpmode import flush_subnormals, restore_mode
from .geometry import segment_offset
from .jit import njit, pjit, prange, vjit
from .laws import (
    SHORT_SUM,
    fj_interface_open,
    fj_intact_law,
    flat_joint_law,
    lever_arms,
    linear_law,
    relative_displacement,
    relative_shear,
    sj_in_range,
    smooth_joint_law,
    unit_normal,
    unit_normal_inv,
)


@njit(inline="always")
def _joint_kinematics(c, pos, vel, radius, theta, omega, fa, fb, dt):
    """(n_x, n_y, t_x, t_y, g_c, r_a, r_b, delta_s, theta_b - theta_a) of flat-joint slot ``c``."""
    ia = np.uint64(fa[c])
    ib = np.uint64(fb[c])
    dx = pos[ib, 0] - pos[ia, 0]
    dy = pos[ib, 1] - pos[ia, 1]
    d = math.sqrt(dx * dx + dy * dy)
    nx, ny, tx, ty = unit_normal_inv(dx, dy, 1.0 / d)
    gc = d - radius[ia] - radius[ib]
    ra, rb = lever_arms(radius[ia], radius[ib], gc)
    ds = relative_shear(vel[ib, 0] - vel[ia, 0], vel[ib, 1] - vel[ia, 1], tx, ty, omega[ia] * ra + omega[ib] * rb,
                        dt)  # fmt: skip
    return nx, ny, tx, ty, gc, ra, rb, ds, theta[ib] - theta[ia]


@njit(inline="always")
def _fj_resultants(nx, ny, tx, ty, ra, rb, fn, fs, mc):
    """A flat joint's slot from its resultants (F_n tension positive [N], F_s [N], M_c [N m]): (force on b, x and
    y [N]; M_a, M_b [N m]) = (-F_n n + F_s t; -M_c - r_a F_s, M_c - r_b F_s)."""
    return -fn * nx + fs * tx, -fn * ny + fs * ty, -mc - ra * fs, mc - rb * fs


@njit(inline="always")
def _fj_slot(c, kin, active, intact, gc0, dth0, fkn, fks, ften, fcoh, ftanfa, ffric, frbar, fle, fnr, lkn, lks, lmu,
             fbonded, ffse, fs1, fevent, fflag, fout):  # fmt: skip
    """Flat-joint slot ``c`` over one step (``kin`` from :func:`_joint_kinematics`); returns
    (element breaks, 1 if the joint was deleted else 0).

    Resultants: :func:`_fj_resultants`.
    A joint whose elements are all broken and whose interface is open at both ends is
    deleted (active = 0); its slot then holds the linear contact of the same pair.
    """
    nx, ny, tx, ty, gc, ra, rb, ds, dth = kin
    nb = 0
    deleted = 0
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
    else:
        un = gc - gc0[c]
        th = dth - dth0[c]
        nr = fnr[c]
        holds = False
        fn_sum = 0.0
        fs_sum = 0.0
        mc = 0.0
        if intact[c] != 0:
            holds, f_e, fn_sum, fs_sum, mc = fj_intact_law(un, th, ds, fkn[c], fks[c], ften[c], fcoh[c], ftanfa[c],
                                                           frbar[c], fle[c], nr, fs1[c])  # fmt: skip
            if holds:
                fs1[c] = f_e
            else:  # the outer element is about to break: per-element shears from here on
                intact[c] = 0
                for e in range(nr):
                    ffse[c, e] = fs1[c]
        if not holds:
            fn_sum, fs_sum, mc, nb, nbonded = flat_joint_law(c, un, th, ds, fkn[c], fks[c], ften[c], fcoh[c],
                                                             ftanfa[c], ffric[c], frbar[c], fle[c], nr, fbonded, ffse,
                                                             fevent)  # fmt: skip
            if nb > 0:
                fflag[c] = 1
            if nbonded == 0 and fj_interface_open(un, th, frbar[c]):
                active[c] = 0
                deleted = 1
                for e in range(nr):
                    ffse[c, e] = 0.0
                fn_sum = 0.0
                fs_sum = 0.0
                mc = 0.0
        fout[c, 0], fout[c, 1], fout[c, 2], fout[c, 3] = _fj_resultants(nx, ny, tx, ty, ra, rb, fn_sum, fs_sum, mc)
    return nb, deleted


@vjit
def _fj_intact_pass(lo, hi, pos, vel, radius, theta, omega, fa, fb, active, intact, gc0, dth0, fkn, fks, ften, fcoh,
                    ftanfa, frbar, fle, fnr, fs1, fout_flat, slow, dt):  # fmt: skip
    """Flat-joint slots lo ... hi - 1 that are intact and hold, as :func:`_fj_slot` would do them, in SIMD lanes.

    For every slot it computes the kinematics and :func:`.laws.fj_intact_law`, writes the resultants
    (``fout_flat``: ``fout`` as one row of 4 per slot) and, where the joint is active, intact, holds and has
    nr <= SHORT_SUM elements, the new shear ``fs1``; ``slow[c]`` = 1 marks the others, whose
    ``fout`` row is junk until :func:`_fj_slot` redoes them (deleted, broken or breaking joints, long
    interfaces). Branch-free and without inner loops, so the compiler runs it 8 slots at a time where the
    machine has the lanes (AVX-512): same operations, same order, same bits as the slot. Returns the number
    of flagged slots.
    """
    nslow = 0
    for c in range(lo, hi):
        nx, ny, tx, ty, gc, ra, rb, ds, dth = _joint_kinematics(c, pos, vel, radius, theta, omega, fa, fb, dt)
        nr = fnr[c]
        holds, f_e, fn_sum, fs_sum, mc = fj_intact_law(gc - gc0[c], dth - dth0[c], ds, fkn[c], fks[c], ften[c],
                                                       fcoh[c], ftanfa[c], frbar[c], fle[c], nr, fs1[c],
                                                       True)  # fmt: skip
        ok = holds & (active[c] != 0) & (intact[c] != 0) & (nr <= SHORT_SUM)
        fs1[c] = f_e if ok else fs1[c]
        slow[c] = 0 if ok else 1
        nslow += 0 if ok else 1
        r = np.uint64(4) * np.uint64(c)
        fx, fy, m_a, m_b = _fj_resultants(nx, ny, tx, ty, ra, rb, fn_sum, fs_sum, mc)
        fout_flat[r] = fx
        fout_flat[r + np.uint64(1)] = fy
        fout_flat[r + np.uint64(2)] = m_a
        fout_flat[r + np.uint64(3)] = m_b
    return nslow


@njit(inline="always")
def _linear_slot(c, pos, vel, radius, omega, la, lb, lkn, lks, lmu, lfs, lout, dt):
    """Linear ball-ball slot ``c``: f_n = k_n max(0, -g_c) pushing apart; Coulomb shear.

    Force on b = f_n n + F_s t, M_b = -r_b F_s, M_a = -r_a F_s.
    """
    ia = np.uint64(la[c])
    ib = np.uint64(lb[c])
    dx = pos[ib, 0] - pos[ia, 0]
    dy = pos[ib, 1] - pos[ia, 1]
    d2 = dx * dx + dy * dy
    rsum = radius[ia] + radius[ib]
    if d2 >= rsum * rsum:  # open
        lfs[c] = 0.0
        lout[c, 0] = 0.0
        lout[c, 1] = 0.0
        lout[c, 2] = 0.0
        lout[c, 3] = 0.0
    else:
        d = math.sqrt(d2)
        nx, ny, tx, ty = unit_normal(dx, dy, d)
        gc = d - rsum
        ra, rb = lever_arms(radius[ia], radius[ib], gc)
        ds = relative_shear(vel[ib, 0] - vel[ia, 0], vel[ib, 1] - vel[ia, 1], tx, ty, omega[ia] * ra + omega[ib] * rb,
                            dt)  # fmt: skip
        fn, fs = linear_law(lkn[c], lks[c], lmu[c], gc, lfs[c], ds)
        lfs[c] = fs
        lout[c, 0] = fn * nx + fs * tx
        lout[c, 1] = fn * ny + fs * ty
        lout[c, 2] = -ra * fs
        lout[c, 3] = -rb * fs


@njit(inline="always")
def _sj_slot(c, pos, vel, radius, omega, sa, sb, snormal, skn, sks, sarea, sten, scoh, stanfa, sfric, standa, sun,
             sud, sfs, sbonded, sevent, sout, dt):  # fmt: skip
    """Smooth-joint slot ``c`` over one step (docs/model.md 2.3); returns 1 if it broke, else 0.

    The step's relative contact-point displacement (:func:`.laws.relative_displacement`, contact
    frame n, t of the line of centres) is projected on the joint frame n_j, t_j = (-n_jy, n_jx).
    Force on b: F = -F_n n_j + F_s t_j (F_n tension positive), applied at the contact point:
    M_a = -r_a (F . t), M_b = -r_b (F . t).
    """
    ia = np.uint64(sa[c])
    ib = np.uint64(sb[c])
    dx = pos[ib, 0] - pos[ia, 0]
    dy = pos[ib, 1] - pos[ia, 1]
    d = math.sqrt(dx * dx + dy * dy)
    nx, ny, tx, ty = unit_normal(dx, dy, d)
    rad_a = radius[ia]
    rad_b = radius[ib]
    ra, rb = lever_arms(rad_a, rad_b, d - rad_a - rad_b)
    ux, uy = relative_displacement(vel[ib, 0] - vel[ia, 0], vel[ib, 1] - vel[ia, 1], tx, ty,
                                   omega[ia] * ra + omega[ib] * rb, dt)  # fmt: skip
    jx = snormal[c, 0]
    jy = snormal[c, 1]
    fn, fs, un, ud, mode = smooth_joint_law(sbonded[c] != 0, ux * jx + uy * jy, ux * -jy + uy * jx, sun[c], sud[c],
                                            sfs[c], skn[c], sks[c], sarea[c], sten[c], scoh[c], stanfa[c], sfric[c],
                                            standa[c], sj_in_range(dx, dy, -jy, jx, rad_a, rad_b))  # fmt: skip
    sun[c] = un
    sud[c] = ud
    sfs[c] = fs
    nb = 0
    if mode != 0:
        sbonded[c] = 0
        sevent[c] = mode
        nb = 1
    fx = -fn * jx - fs * jy
    fy = -fn * jy + fs * jx
    ft = fx * tx + fy * ty
    sout[c, 0] = fx
    sout[c, 1] = fy
    sout[c, 2] = -ra * ft
    sout[c, 3] = -rb * ft
    return nb


@njit(inline="always")
def _wall_slot(k, pos, vel, radius, omega, p0, p1, wvel, cball, cwall, ckn, cks, cmu, cfs, cout, dt):
    """Ball-wall slot ``k`` (the wall plays b, the ball a): the force and moment on the ball.

    n points from the ball centre to the nearest point of the segment; the gap is g_c = d - R.
    """
    i = np.uint64(cball[k])
    w = np.uint64(cwall[k])
    dx, dy = segment_offset(p0, p1, w, pos[i, 0], pos[i, 1])
    d2 = dx * dx + dy * dy
    r = radius[i]
    if d2 >= r * r or d2 == 0.0:  # open
        cfs[k] = 0.0
        cout[k, 0] = 0.0
        cout[k, 1] = 0.0
        cout[k, 2] = 0.0
    else:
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


# ----------------------------------------------------------------- all families, one region
@njit
def contact_forces(balls, walls, fj, lin, sj, wc, dt, nthreads, slow, mark=False, spread=False):
    """Every contact slot over one step (flat joints, linear pairs, smooth joints, ball-wall).

    ``nthreads``: the Numba threads in use (kernels.jit.get_threads), one share of each family each; ``slow``:
    scratch, one uint32 per flat joint: the flags of :func:`_fj_intact_pass`, then the flagged joints' indices.
    ``mark``: each flat joint is first marked as :func:`mark_intact` would (the first step of a run; in the
    step's flushed mode, where a subnormal shear compares equal to 0, which the loop's own steps never
    leave in ``fse``); ``spread``: each intact joint's shear is then written into its elements as
    :func:`spread_intact` would (the last step of a run). Returns (breaks: flat-joint elements plus smooth joints, flat
    joints deleted).
    """
    return _contact_forces(
        balls.pos, balls.vel, balls.radius, balls.theta, balls.omega,
        fj.a, fj.b, fj.active, fj.intact, fj.gc0, fj.dth0, fj.kn, fj.ks, fj.ten, fj.coh, fj.tanfa, fj.fric,
        fj.rbar, fj.le, fj.nr, fj.lkn, fj.lks, fj.lmu, fj.bonded, fj.fse, fj.fs1, fj.event, fj.flag, fj.out,
        lin.a, lin.b, lin.kn, lin.ks, lin.mu, lin.fs, lin.out,
        sj.a, sj.b, sj.normal, sj.kn, sj.ks, sj.area, sj.ten, sj.coh, sj.tanfa, sj.fric, sj.tanda, sj.un, sj.ud,
        sj.fs, sj.bonded, sj.event, sj.out,
        walls.p0, walls.p1, walls.vel, wc.ball, wc.wall, wc.kn, wc.ks, wc.mu, wc.fs, wc.out, dt, max(nthreads, 1),
        slow, mark, spread,
    )  # fmt: skip


@pjit
def _contact_forces(pos, vel, radius, theta, omega, fa, fb, active, intact, gc0, dth0, fkn, fks, ften, fcoh, ftanfa,
                    ffric, frbar, fle, fnr, lkn, lks, lmu, fbonded, ffse, fs1, fevent, fflag, fout,
                    la, lb, llkn, llks, llmu, lfs, lout,
                    sa, sb, snormal, skn, sks, sarea, sten, scoh, stanfa, sfric, standa, sun, sud, sfs, sbonded, sevent,
                    sout,
                    p0, p1, wvel, cball, cwall, ckn, cks, cmu, cfs, cout, dt, nt, slow, mark, spread):  # fmt: skip
    nf = fa.shape[0]
    nl = la.shape[0]
    ns = sa.shape[0]
    nw = cball.shape[0]
    nbreak = 0
    ndel = 0
    for t in prange(nt):  # thread t takes the t-th share of every family: balanced whatever the mix
        mode = flush_subnormals()  # the step loop's arithmetic on every thread (.fpmode)
        nb_t = 0
        nd_t = 0
        lo = np.uint64(nf * t // nt)
        hi = np.uint64(nf * (t + 1) // nt)
        if mark:  # the run's first step: which joints are intact, before any of them steps
            for k in range(lo, hi):
                _mark_joint(k, active, fnr, fbonded, ffse, intact, fs1)
        # the intact joints that hold, in SIMD lanes; the others flagged, then their indices in order from slow[lo] on
        # (the compaction never writes ahead of the flag it reads) for the slot
        nslow = _fj_intact_pass(lo, hi, pos, vel, radius, theta, omega, fa, fb, active, intact, gc0, dth0, fkn, fks,
                                ften, fcoh, ftanfa, frbar, fle, fnr, fs1, fout.reshape(-1), slow, dt)  # fmt: skip
        if nslow > 0:
            n = lo
            for k in range(lo, hi):
                f = slow[k]
                slow[n] = k
                n += f
        for j in range(lo, lo + np.uint64(nslow)):
            k = np.uint64(slow[j])
            kin = _joint_kinematics(k, pos, vel, radius, theta, omega, fa, fb, dt)
            nb, nd = _fj_slot(k, kin, active, intact, gc0, dth0, fkn, fks, ften, fcoh, ftanfa, ffric, frbar, fle, fnr,
                              lkn, lks, lmu, fbonded, ffse, fs1, fevent, fflag, fout)  # fmt: skip
            nb_t += nb
            nd_t += nd
        if spread:  # the run's last step: the intact joints' shear into their elements
            for k in range(lo, hi):
                _spread_joint(k, intact, fnr, fs1, ffse)
        for k in range(np.uint64(nl * t // nt), np.uint64(nl * (t + 1) // nt)):
            _linear_slot(k, pos, vel, radius, omega, la, lb, llkn, llks, llmu, lfs, lout, dt)
        for k in range(np.uint64(ns * t // nt), np.uint64(ns * (t + 1) // nt)):
            nb_t += _sj_slot(k, pos, vel, radius, omega, sa, sb, snormal, skn, sks, sarea, sten, scoh, stanfa, sfric,
                             standa, sun, sud, sfs, sbonded, sevent, sout, dt)  # fmt: skip
        for k in range(np.uint64(nw * t // nt), np.uint64(nw * (t + 1) // nt)):
            _wall_slot(k, pos, vel, radius, omega, p0, p1, wvel, cball, cwall, ckn, cks, cmu, cfs, cout, dt)
        restore_mode(mode)
        nbreak += nb_t
        ndel += nd_t
    return nbreak, ndel


# ----------------------------------------------------------------- one family
@njit
def flat_joint_forces(balls, fj, dt):
    """Update every flat-joint slot; returns (element breaks, joints deleted) this step."""
    return _flat_joint_forces(
        balls.pos, balls.vel, balls.radius, balls.theta, balls.omega,
        fj.a, fj.b, fj.active, fj.intact, fj.gc0, fj.dth0, fj.kn, fj.ks, fj.ten, fj.coh, fj.tanfa, fj.fric,
        fj.rbar, fj.le, fj.nr, fj.lkn, fj.lks, fj.lmu, fj.bonded, fj.fse, fj.fs1, fj.event, fj.flag, fj.out, dt,
    )  # fmt: skip


@pjit
def _flat_joint_forces(pos, vel, radius, theta, omega, fa, fb, active, intact, gc0, dth0, fkn, fks, ften, fcoh,
                       ftanfa, ffric, frbar, fle, fnr, lkn, lks, lmu, fbonded, ffse, fs1, fevent, fflag, fout,
                       dt):  # fmt: skip
    nbreak = 0
    ndel = 0
    for c in prange(fa.shape[0]):
        kin = _joint_kinematics(c, pos, vel, radius, theta, omega, fa, fb, dt)
        nb, nd = _fj_slot(c, kin, active, intact, gc0, dth0, fkn, fks, ften, fcoh, ftanfa, ffric, frbar, fle, fnr, lkn,
                          lks, lmu, fbonded, ffse, fs1, fevent, fflag, fout)  # fmt: skip
        nbreak += nb
        ndel += nd
    return nbreak, ndel


@njit
def linear_forces(balls, lin, dt):
    """Every linear ball-ball slot (:func:`_linear_slot`)."""
    _linear_forces(balls.pos, balls.vel, balls.radius, balls.omega, lin.a, lin.b, lin.kn, lin.ks, lin.mu, lin.fs,
                   lin.out, dt)  # fmt: skip


@pjit
def _linear_forces(pos, vel, radius, omega, la, lb, lkn, lks, lmu, lfs, lout, dt):
    for c in prange(la.shape[0]):
        _linear_slot(c, pos, vel, radius, omega, la, lb, lkn, lks, lmu, lfs, lout, dt)


@njit
def smooth_joint_forces(balls, sj, dt):
    """Every smooth-joint slot (:func:`_sj_slot`); returns the number of smooth joints that broke."""
    return _smooth_joint_forces(balls.pos, balls.vel, balls.radius, balls.omega, sj.a, sj.b, sj.normal, sj.kn, sj.ks,
                                sj.area, sj.ten, sj.coh, sj.tanfa, sj.fric, sj.tanda, sj.un, sj.ud, sj.fs, sj.bonded,
                                sj.event, sj.out, dt)  # fmt: skip


@pjit
def _smooth_joint_forces(pos, vel, radius, omega, sa, sb, snormal, skn, sks, sarea, sten, scoh, stanfa, sfric, standa,
                         sun, sud, sfs, sbonded, sevent, sout, dt):  # fmt: skip
    nbreak = 0
    for c in prange(sa.shape[0]):
        nbreak += _sj_slot(c, pos, vel, radius, omega, sa, sb, snormal, skn, sks, sarea, sten, scoh, stanfa, sfric,
                           standa, sun, sud, sfs, sbonded, sevent, sout, dt)  # fmt: skip
    return nbreak


@njit
def wall_forces(balls, walls, wc, dt):
    """Every ball-wall slot (:func:`_wall_slot`)."""
    _wall_forces(balls.pos, balls.vel, balls.radius, balls.omega, walls.p0, walls.p1, walls.vel, wc.ball, wc.wall,
                 wc.kn, wc.ks, wc.mu, wc.fs, wc.out, dt)  # fmt: skip


@pjit
def _wall_forces(pos, vel, radius, omega, p0, p1, wvel, cball, cwall, ckn, cks, cmu, cfs, cout, dt):
    for k in prange(cball.shape[0]):
        _wall_slot(k, pos, vel, radius, omega, p0, p1, wvel, cball, cwall, ckn, cks, cmu, cfs, cout, dt)


# ----------------------------------------------------------------- intact joints
# A run marks every joint in its first step (the element arrays may have been changed from Python) and spreads
# the intact joints' shear into their elements in its last, so that ``fse`` is whole between runs: the step loop
# does both inside those steps' force region (:func:`contact_forces`), and System.run calls :func:`spread_intact`
# when a run stops early. :func:`mark_intact` is the separate pass the tests compare the loop's marking with.
@njit(inline="always")
def _mark_joint(c, active, nr, bonded, fse, intact, fs1):
    """Joint c uses the intact law if it is active, every element bonded, its element shears equal; ``fs1`` takes
    its first element's shear force [N]."""
    f = fse[c, 0]
    ok = active[c] != 0
    for e in range(nr[c]):
        if bonded[c, e] == 0 or fse[c, e] != f:
            ok = False
    intact[c] = 1 if ok else 0
    fs1[c] = f


@njit(inline="always")
def _spread_joint(c, intact, nr, fs1, fse):
    """If joint c is intact, write its shear force ``fs1`` into its elements."""
    if intact[c] != 0:
        for e in range(nr[c]):
            fse[c, e] = fs1[c]


@njit
def mark_intact(fj):
    """Mark the joints that use the intact law (:func:`_mark_joint`). Each joint is its own (parallel; no sums)."""
    _mark_intact(fj.active, fj.nr, fj.bonded, fj.fse, fj.intact, fj.fs1)


@pjit
def _mark_intact(active, nr, bonded, fse, intact, fs1):
    for c in prange(active.shape[0]):
        _mark_joint(c, active, nr, bonded, fse, intact, fs1)


@njit
def spread_intact(fj):
    """Write each intact joint's shear force ``fs1`` into its elements (``fse`` is whole between runs)."""
    _spread_intact(fj.intact, fj.nr, fj.fs1, fj.fse)


@pjit
def _spread_intact(intact, nr, fs1, fse):
    for c in prange(intact.shape[0]):
        _spread_joint(c, intact, nr, fs1, fse)
