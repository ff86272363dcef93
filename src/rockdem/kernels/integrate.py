"""Gather contact forces per ball and integrate (docs/model.md section 3)."""

import math

import numpy as np

from .fpmode import flush_subnormals, restore_mode
from .jit import njit, pjit, prange, vjit


@njit(inline="always")
def _damp(f, v, alpha):
    """Local non-viscous damping: F - alpha |F| sign(v) (F itself for v = 0).

    Written as two selects rather than branches: the sign of v is a coin toss from ball to ball,
    and a mispredicted branch per component cost a quarter of the gather (docs/performance.md).
    The values are those of the branches, bit for bit (a NaN v, which the old branches passed as F
    and this passes as F + alpha |F|, makes the new velocity NaN either way).
    """
    d = alpha * abs(f)
    g = f - d if v > 0.0 else f + d
    return g if v != 0.0 else f


@njit(inline="always")
def _gather_pairs(fx, fy, m, i, out, row, tstart, tidx):
    """Add ball i's share of a pair family's slots to (fx, fy, m): as a (-F, M_a), then as b (+F, M_b)."""
    for c in range(np.uint64(row[i]), np.uint64(row[i + 1])):
        fx -= out[c, 0]
        fy -= out[c, 1]
        m += out[c, 2]
    for k in range(np.uint64(tstart[i]), np.uint64(tstart[i + 1])):
        c = np.uint64(tidx[k])
        fx += out[c, 0]
        fy += out[c, 1]
        m += out[c, 3]
    return fx, fy, m


@njit
def gather_and_integrate(balls, fj, lin, sj, wc, dt, alpha, gx, gy, has_ext, half_skin, blow_frac, nthreads=1):
    """Sum the contact slots of every ball, then one centred-difference step.

    v(t + dt/2) = v(t - dt/2) + F_damped / m dt, x(t + dt) = x(t) + v(t + dt/2) dt
    (same for theta with I and the moment). Balls with prescribed velocity
    (fix bit 0) or rotation (bit 1) keep it. External forces and gravity are added only when
    ``has_ext`` says there are any (the caller checks once per run). The gather order per ball is fixed
    (flat joints as a, as b; linear as a, as b, and smooth joints as a, as b, when there are any;
    walls), so results do not depend on the thread count.

    ``nthreads``: the balls are split in that many contiguous shares, one per thread, each computed with
    subnormal numbers flushed to zero (:mod:`.fpmode`). Returns (balls moved more than half the skin since
    the last build, index of a bad ball or -1). A ball is bad when its state is not finite or
    it moves more than ``blow_frac`` of its radius in one step (a blow-up).
    """
    nmoved, nbad = _gather_and_integrate(
        balls.pos,
        balls.vel,
        balls.theta,
        balls.omega,
        balls.radius,
        balls.mass,
        balls.inertia,
        balls.fix,
        balls.ext_force,
        balls.ext_moment,
        balls.force,
        balls.moment,
        balls.pos_build,
        fj.out,
        fj.row_start,
        fj.trans_start,
        fj.trans_idx,
        lin.out,
        lin.row_start,
        lin.trans_start,
        lin.trans_idx,
        sj.out,
        sj.end_start,
        sj.end_slot,
        wc.out,
        wc.start,
        dt,
        alpha,
        gx,
        gy,
        has_ext,
        half_skin,
        blow_frac,
        max(nthreads, 1),
    )
    return nmoved, (find_bad_ball(balls, dt, blow_frac) if nbad > 0 else -1)


@pjit
def _gather_and_integrate(
    pos,
    vel,
    theta,
    omega,
    radius,
    bmass,
    binertia,
    bfix,
    ext_force,
    ext_moment,
    bforce,
    bmoment,
    pos_build,
    fout,
    frow,
    ftstart,
    ftidx,
    lout,
    lrow,
    ltstart,
    ltidx,
    sout,
    sstart,
    sslot,
    wout,
    wstart,
    dt,
    alpha,
    gx,
    gy,
    has_ext,
    half_skin,
    blow_frac,
    nt,
):
    # Arrays, not tuples: a Numba parfor can lose writes made through tuple members.
    n = pos.shape[0]
    has_lin = lout.shape[0] > 0  # without linear contacts (a specimen before it breaks) or smooth joints
    has_sj = sout.shape[0] > 0  # their (empty) rows are not even read
    nmoved = 0
    nbad = 0
    for t in prange(nt):  # thread t takes the t-th of nt contiguous shares, in the step loop's mode (.fpmode)
        mode = flush_subnormals()
        nm_t, nb_t = _gather_share(pos, vel, theta, omega, radius, bmass, binertia, bfix, ext_force, ext_moment,
                                   bforce, bmoment, pos_build, fout, frow, ftstart, ftidx, lout, lrow, ltstart, ltidx,
                                   sout, sstart, sslot, wout, wstart, dt, alpha, gx, gy, has_ext, half_skin, blow_frac,
                                   has_lin, has_sj, np.uint64(n * t // nt), np.uint64(n * (t + 1) // nt))  # fmt: skip
        restore_mode(mode)
        nmoved += nm_t
        nbad += nb_t
    return nmoved, nbad


@njit
def _gather_share(pos, vel, theta, omega, radius, bmass, binertia, bfix, ext_force, ext_moment, bforce, bmoment,
                  pos_build, fout, frow, ftstart, ftidx, lout, lrow, ltstart, ltidx, sout, sstart, sslot, wout, wstart,
                  dt, alpha, gx, gy, has_ext, half_skin, blow_frac, has_lin, has_sj, lo, hi):  # fmt: skip
    """Balls lo ... hi - 1 of :func:`_gather_and_integrate`: each ball's slots summed in order (scalar: a variable
    number of slots per ball), then :func:`_integrate_share`; returns (moved, bad) counts."""
    for i in range(lo, hi):
        fx, fy, m = _gather_pairs(0.0, 0.0, 0.0, i, fout, frow, ftstart, ftidx)
        if has_lin:
            fx, fy, m = _gather_pairs(fx, fy, m, i, lout, lrow, ltstart, ltidx)
        if has_sj:  # one loop over the ends: as a (-F, M_a), then as b (+F, M_b); (-1) x is exact
            for k in range(np.uint64(sstart[i]), np.uint64(sstart[i + 1])):
                e = np.uint64(sslot[k])
                c = e >> np.uint64(1)
                r = e & np.uint64(1)
                sign = 2.0 * np.float64(r) - 1.0
                fx += sign * sout[c, 0]
                fy += sign * sout[c, 1]
                m += sout[c, np.uint64(2) + r]
        for k in range(np.uint64(wstart[i]), np.uint64(wstart[i + 1])):
            fx += wout[k, 0]
            fy += wout[k, 1]
            m += wout[k, 2]
        bforce[i, 0] = fx
        bforce[i, 1] = fy
        bmoment[i] = m
    return _integrate_share(lo, hi, pos.reshape(-1), vel.reshape(-1), theta, omega, radius, bmass, binertia, bfix,
                            ext_force.reshape(-1), ext_moment, bforce.reshape(-1), bmoment, pos_build.reshape(-1), dt,
                            alpha, gx, gy, has_ext, half_skin, blow_frac)  # fmt: skip


@vjit
def _integrate_share(lo, hi, pos, vel, theta, omega, radius, bmass, binertia, bfix, ext_force, ext_moment, bforce,
                     bmoment, pos_build, dt, alpha, gx, gy, has_ext, half_skin, blow_frac):  # fmt: skip
    """The centred-difference step of balls lo ... hi - 1 from their gathered forces, in SIMD lanes (kernels.jit.vjit);
    returns (moved, bad) counts. The (N, 2) arrays come as flat views (x, y of ball i at 2i, 2i + 1); a fixed
    component is computed and left as it was (a select, not a branch)."""
    nmoved = 0
    nbad = 0
    for i in range(lo, hi):
        ix = np.uint64(2) * np.uint64(i)
        iy = ix + np.uint64(1)
        fx = bforce[ix]
        fy = bforce[iy]
        m = bmoment[i]
        mass = bmass[i]
        if has_ext:
            fx += ext_force[ix] + mass * gx
            fy += ext_force[iy] + mass * gy
            m += ext_moment[i]
        fix = bfix[i]
        free = fix & 1 == 0
        vx = vel[ix]
        vy = vel[iy]
        w = omega[i]
        vx = vx + _damp(fx, vx, alpha) / mass * dt if free else vx
        vy = vy + _damp(fy, vy, alpha) / mass * dt if free else vy
        vel[ix] = vx
        vel[iy] = vy
        w = w + _damp(m, w, alpha) / binertia[i] * dt if fix & 2 == 0 else w
        omega[i] = w
        x = pos[ix] + vx * dt
        y = pos[iy] + vy * dt
        pos[ix] = x
        pos[iy] = y
        theta[i] += w * dt
        ddx = x - pos_build[ix]
        ddy = y - pos_build[iy]
        nmoved += 1 if ddx * ddx + ddy * ddy > half_skin * half_skin else 0
        step = math.sqrt(vx * vx + vy * vy) * dt
        bad = (not (step <= blow_frac * radius[i])) | (not math.isfinite(w))
        nbad += 1 if bad & free else 0
    return nmoved, nbad


@njit
def find_bad_ball(balls, dt, blow_frac):
    """Index of the first ball that is not finite or moves too far in one step."""
    for i in range(balls.pos.shape[0]):
        if balls.fix[i] & 1:
            continue
        vx = balls.vel[i, 0]
        vy = balls.vel[i, 1]
        step = math.sqrt(vx * vx + vy * vy) * dt
        if not (step <= blow_frac * balls.radius[i]) or not math.isfinite(balls.omega[i]):
            return i
    return -1


@njit
def wall_reactions(walls, wc):
    """Force the balls exert on each wall [N] (serial: a fixed summation order)."""
    walls.force[:, :] = 0.0
    for k in range(wc.ball.shape[0]):
        w = wc.wall[k]
        walls.force[w, 0] -= wc.out[k, 0]
        walls.force[w, 1] -= wc.out[k, 1]


@njit
def move_walls(walls, dt):
    """Translate every wall by its prescribed velocity; returns the largest move [m]."""
    dmax = 0.0
    for w in range(walls.p0.shape[0]):
        vx = walls.vel[w, 0]
        vy = walls.vel[w, 1]
        walls.p0[w, 0] += vx * dt
        walls.p0[w, 1] += vy * dt
        walls.p1[w, 0] += vx * dt
        walls.p1[w, 1] += vy * dt
        dmax = max(dmax, math.sqrt(vx * vx + vy * vy) * dt)
    return dmax
