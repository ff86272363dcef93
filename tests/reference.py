"""Plain NumPy twins of every jitted kernel in rockdem.kernels (the "naive" versions).

Each function here is written from docs/model.md (and the kernels' documented
decisions), not copied from the kernel: where a closed form could be written
another way it is (e.g. the compression-only element integral uses the exact
trapezoid/Simpson forms of a linear stress; the fully bonded interface is
always summed element by element; per-ball sums use ``np.add.at`` over the
contact lists instead of the CSR gather). tests/test_kernels_reference.py
checks that the kernels agree with these to round-off.

Functions that update state work like the kernels: they modify the arrays of
the named tuples they are given (pass a :func:`copy_state` copy).
"""

import math

import numpy as np

TENSION, SHEAR = 1, 2


def copy_state(tup):
    """Deep copy of a state named tuple (same type, same dtypes, C order)."""
    return type(tup)(*(np.array(a, copy=True) for a in tup))


# --------------------------------------------------------------------- laws
def coulomb_cap(fs, cap):
    """|fs| <= cap, sign kept (cap >= 0)."""
    return float(np.clip(fs, -cap, cap))


def unbonded_element(kn, ge, th, le):
    """Compression-only element: (F_n,e, M_e) of sigma = kn * min(g, 0), g(eta) = ge - th eta.

    The closed part [a, b] of [-le/2, le/2] is where g < 0; on it g is linear, so
    the trapezoid rule is exact for the force and the two-point rule
    int g eta = (b - a)/6 [g(a)(2a + b) + g(b)(a + 2b)] is exact for the moment.
    """
    h = 0.5 * le
    g_lo, g_hi = ge + th * h, ge - th * h  # g at eta = -h and eta = +h
    if g_lo >= 0.0 and g_hi >= 0.0:
        return 0.0, 0.0
    if g_lo < 0.0 and g_hi < 0.0:
        a, b = -h, h
    else:
        z = ge / th  # the zero crossing lies inside the element
        a, b = (z, h) if g_hi < 0.0 else (-h, z)
    if not b > a:
        return 0.0, 0.0
    ga, gb = ge - th * a, ge - th * b
    fn = kn * (b - a) * 0.5 * (ga + gb)
    me = kn * (b - a) / 6.0 * (ga * (2.0 * a + b) + gb * (a + 2.0 * b))
    return min(fn, 0.0), me


def bonded_breaks(sig, tau, ten, coh, tanfa):
    """0 holds, 1 tension (sig > ten), 2 shear (tau > coh - sig tan(phi_b))."""
    if sig > ten:
        return TENSION
    if tau > coh - sig * tanfa:
        return SHEAR
    return 0


# ------------------------------------------------------------ contact frame
def _frame(pos, radius, ia, ib):
    br = pos[ib] - pos[ia]
    d = math.hypot(br[0], br[1])
    n = br / d
    t = np.array([-n[1], n[0]])
    gc = d - radius[ia] - radius[ib]
    return d, n, t, gc, radius[ia] + 0.5 * gc, radius[ib] + 0.5 * gc


def _shear_motion(balls, ia, ib, t, ra, rb, dt):
    """delta_s = [(v_b - v_a) . t - (omega_a r_a + omega_b r_b)] dt."""
    dv = balls.vel[ib] - balls.vel[ia]
    return (dv[0] * t[0] + dv[1] * t[1] - (balls.omega[ia] * ra + balls.omega[ib] * rb)) * dt


def _resultants(fn, fs, mc, n, t, ra, rb):
    """out row: force on b = -F_n n + F_s t, M_a = -M_c - r_a F_s, M_b = M_c - r_b F_s."""
    fb = -fn * n + fs * t
    return np.array([fb[0], fb[1], -mc - ra * fs, mc - rb * fs])


# ------------------------------------------------------------------ forces
def flat_joint_forces(balls, fj, dt):
    """Reference of kernels.forces.flat_joint_forces: always the element sums of docs/model.md 2.2."""
    nbreak = 0
    ndel = 0
    for c in range(fj.a.size):
        ia, ib = int(fj.a[c]), int(fj.b[c])
        _, n, t, gc, ra, rb = _frame(balls.pos, balls.radius, ia, ib)
        ds = _shear_motion(balls, ia, ib, t, ra, rb, dt)
        if not fj.active[c]:
            # deleted joint: the pair's linear contact (docs/model.md 2.1)
            fn_lin = max(0.0, -fj.lkn[c] * gc) if gc < 0.0 else 0.0
            fs = coulomb_cap(fj.fse[c, 0] - fj.lks[c] * ds, fj.lmu[c] * fn_lin) if gc < 0.0 else 0.0
            fj.fse[c, 0] = fs
            fb = fn_lin * n + fs * t
            fj.out[c] = [fb[0], fb[1], -ra * fs, -rb * fs]
            continue
        nr = int(fj.nr[c])
        rbar = fj.rbar[c]
        kn = fj.kn[c]
        le = 2.0 * rbar / nr
        un = gc - fj.gc0[c]
        th = (balls.theta[ib] - balls.theta[ia]) - fj.dth0[c]
        xi = -rbar + (np.arange(nr) + 0.5) * le
        fse = fj.fse[c, :nr] - fj.ks[c] * le * ds
        fne = np.zeros(nr)
        me = np.zeros(nr)
        for e in range(nr):
            ge = un - th * xi[e]
            bonded = fj.bonded[c, e] != 0
            if bonded:
                mode = bonded_breaks(kn * ge, abs(fse[e]) / le, fj.ten[c], fj.coh[c], fj.tanfa[c])
                if mode:
                    bonded = False
                    fj.bonded[c, e] = 0
                    fj.event[c, e] = mode
                    fj.flag[c] = 1
                    nbreak += 1
            if bonded:
                fne[e] = kn * le * ge
                me[e] = -kn * th * le**3 / 12.0
            else:
                fne[e], me[e] = unbonded_element(kn, ge, th, le)
                fse[e] = coulomb_cap(fse[e], fj.fric[c] * max(0.0, -fne[e]))
        fj.fse[c, :nr] = fse
        fn, fs, mc = fne.sum(), fse.sum(), np.sum(fne * xi + me)
        open_both_ends = un - th * rbar > 0.0 and un + th * rbar > 0.0
        if not fj.bonded[c, :nr].any() and open_both_ends:
            fj.active[c] = 0
            ndel += 1
            fj.fse[c, :nr] = 0.0
            fn = fs = mc = 0.0
        fj.out[c] = _resultants(fn, fs, mc, n, t, ra, rb)
    return nbreak, ndel


def smooth_joint_forces(balls, sj, dt):
    """Reference of kernels.forces.smooth_joint_forces (docs/model.md 2.3), in vector form per joint.

    The relative contact-point displacement delta = [(v_b - v_a) - (omega_a r_a + omega_b r_b) t] dt
    is split on the joint's normal n_j and tangent t_j; forces F = -F_n n_j + F_s t_j act at
    the contact point. Returns the number of joints that broke.
    """
    nbreak = 0
    for c in range(sj.a.size):
        ia, ib = int(sj.a[c]), int(sj.b[c])
        _, n, t, _, ra, rb = _frame(balls.pos, balls.radius, ia, ib)
        spin = balls.omega[ia] * ra + balls.omega[ib] * rb
        delta = ((balls.vel[ib] - balls.vel[ia]) - spin * t) * dt
        nj = sj.normal[c]
        tj = np.array([-nj[1], nj[0]])
        kn_a, ks_a = sj.kn[c] * sj.area[c], sj.ks[c] * sj.area[c]  # K_n, K_s [N/m]
        un = sj.un[c] + delta @ nj
        fs_try = sj.fs[c] - ks_a * (delta @ tj)
        broke = 0
        fn = fs = 0.0
        if sj.bonded[c]:
            fn = kn_a * un
            broke = bonded_breaks(fn / sj.area[c], abs(fs_try) / sj.area[c], sj.ten[c], sj.coh[c], sj.tanfa[c])
            fs = fs_try
        if broke or not sj.bonded[c]:
            fn = fs = 0.0
            closure = sj.ud[c] - un  # > 0: the joint is pressed together
            branch = balls.pos[ib] - balls.pos[ia]
            shadows_overlap = abs(branch @ tj) < balls.radius[ia] + balls.radius[ib]
            if closure > 0.0 and shadows_overlap:
                fn = -kn_a * closure
                cap = sj.fric[c] * kn_a * closure
                fs = fs_try
                if abs(fs_try) > cap:
                    fs = math.copysign(cap, fs_try)
                    if not broke:  # slip dilates the joint (not in the step it breaks)
                        slip = (abs(fs_try) - cap) / ks_a
                        sj.ud[c] += sj.tanda[c] * slip
                        fn -= kn_a * sj.tanda[c] * slip
        if broke:
            sj.bonded[c] = 0
            sj.event[c] = broke
            nbreak += 1
        sj.un[c] = un
        sj.fs[c] = fs
        f = -fn * nj + fs * tj
        ft = f @ t
        sj.out[c] = [f[0], f[1], -ra * ft, -rb * ft]
    return nbreak


def linear_forces(balls, lin, dt):
    """Reference of kernels.forces.linear_forces (vectorised over contacts)."""
    a, b = lin.a, lin.b
    br = balls.pos[b] - balls.pos[a]
    d = np.hypot(br[:, 0], br[:, 1])
    touch = d < balls.radius[a] + balls.radius[b]
    dd = np.where(touch, d, 1.0)
    n = br / dd[:, None]
    t = np.column_stack([-n[:, 1], n[:, 0]])
    gc = d - balls.radius[a] - balls.radius[b]
    ra = balls.radius[a] + 0.5 * gc
    rb = balls.radius[b] + 0.5 * gc
    dv = balls.vel[b] - balls.vel[a]
    ds = (np.sum(dv * t, axis=1) - (balls.omega[a] * ra + balls.omega[b] * rb)) * dt
    fn = -lin.kn * gc
    fs = np.clip(lin.fs - lin.ks * ds, -lin.mu * fn, lin.mu * fn)
    fn = np.where(touch, fn, 0.0)
    fs = np.where(touch, fs, 0.0)
    lin.fs[:] = fs
    fb = fn[:, None] * n + fs[:, None] * t
    lin.out[:, 0:2] = np.where(touch[:, None], fb, 0.0)
    lin.out[:, 2] = np.where(touch, -ra * fs, 0.0)
    lin.out[:, 3] = np.where(touch, -rb * fs, 0.0)


def closest_on_segment(p, p0, p1):
    """Nearest points of segments p0-p1 to points p (row-wise)."""
    e = p1 - p0
    ee = np.sum(e * e, axis=1)
    s = np.where(ee > 0, np.sum((p - p0) * e, axis=1) / np.where(ee > 0, ee, 1.0), 0.0)
    s = np.clip(s, 0.0, 1.0)
    return p0 + s[:, None] * e


def wall_forces(balls, walls, wc, dt):
    """Reference of kernels.forces.wall_forces: the wall plays b, the ball a; out holds the force on the ball."""
    i, w = wc.ball, wc.wall
    q = closest_on_segment(balls.pos[i], walls.p0[w], walls.p1[w])
    br = q - balls.pos[i]
    d = np.hypot(br[:, 0], br[:, 1])
    r = balls.radius[i]
    touch = (d < r) & (d > 0)
    n = br / np.where(touch, d, 1.0)[:, None]
    t = np.column_stack([-n[:, 1], n[:, 0]])
    gc = d - r
    ra = r + 0.5 * gc
    ds = (np.sum((walls.vel[w] - balls.vel[i]) * t, axis=1) - balls.omega[i] * ra) * dt
    fn = -wc.kn * gc
    fs = np.where(touch, np.clip(wc.fs - wc.ks * ds, -wc.mu * fn, wc.mu * fn), 0.0)
    wc.fs[:] = fs
    f_wall = fn[:, None] * n + fs[:, None] * t  # force on the wall (b)
    wc.out[:, 0:2] = np.where(touch[:, None], -f_wall, 0.0)
    wc.out[:, 2] = np.where(touch, -ra * fs, 0.0)


def wall_reactions(walls, wc):
    """Force the balls exert on each wall."""
    walls.force[:] = 0.0
    np.add.at(walls.force, wc.wall, -wc.out[:, 0:2])


def move_walls(walls, dt):
    walls.p0[:] += walls.vel * dt
    walls.p1[:] += walls.vel * dt
    return float(np.max(np.hypot(walls.vel[:, 0], walls.vel[:, 1]) * dt, initial=0.0))


# -------------------------------------------------------------- integration
def servo_walls(walls, wc, sv, dt):
    """Servo walls (docs/model.md 7.3): sigma = -sign F_w[axis] / L; K = sum of k_n of the wall's loaded
    contacts; v = alpha L (sigma - target) / (K dt) + u outward, |v| <= vmax (vmax toward the target if K = 0);
    the integral term u += alpha L (sigma - target) / (K dt T_i) when T_i > 0, |u| <= vmax; the interval sums
    stress_sum += sigma, stress_steps += 1."""
    for s in np.flatnonzero(sv.active):
        w, ax, sign = int(sv.wall[s]), int(sv.axis[s]), float(sv.sign[s])
        if sv.len_a[s] >= 0:
            length = abs(walls.p0[sv.len_b[s], 1 - ax] - walls.p0[sv.len_a[s], 1 - ax])
        else:
            length = sv.length[s]
        sigma = -sign * walls.force[w, ax] / length
        loaded = (wc.wall == w) & np.any(wc.out[:, :2] != 0, axis=1)
        k = float(wc.kn[loaded].sum())
        err = sigma - sv.target[s]
        if k > 0:
            gain = sv.alpha[s] * length / (k * dt)
            v = gain * err
            if sv.isteps[s] > 0:
                sv.integ[s] = float(np.clip(sv.integ[s] + v / sv.isteps[s], -sv.vmax[s], sv.vmax[s]))
                v += sv.integ[s]
        else:
            gain = math.inf
            v = math.copysign(sv.vmax[s], err) if err != 0 else 0.0
        walls.vel[w, ax] = -sign * float(np.clip(v, -sv.vmax[s], sv.vmax[s]))
        sv.stress[s] = sigma
        sv.gain[s] = gain
        sv.stress_sum[s] += sigma
        sv.stress_steps[s] += 1.0


def ball_sums(n, fj, lin, sj, wc):
    """(force (n, 2), moment (n,)) on every ball from all contact slots."""
    force = np.zeros((n, 2))
    moment = np.zeros(n)
    for slots in (fj, lin, sj):
        np.add.at(force, slots.b, slots.out[:, 0:2])
        np.add.at(force, slots.a, -slots.out[:, 0:2])
        np.add.at(moment, slots.a, slots.out[:, 2])
        np.add.at(moment, slots.b, slots.out[:, 3])
    np.add.at(force, wc.ball, wc.out[:, 0:2])
    np.add.at(moment, wc.ball, wc.out[:, 2])
    return force, moment


def bad_balls(balls, dt, blow_frac):
    """Free balls whose velocity moves them more than blow_frac R per step, or with a non-finite state."""
    step = np.hypot(balls.vel[:, 0], balls.vel[:, 1]) * dt
    bad = ~(step <= blow_frac * balls.radius) | ~np.isfinite(balls.omega)
    return np.flatnonzero(bad & ((balls.fix & 1) == 0))


def find_bad_ball(balls, dt, blow_frac):
    bad = bad_balls(balls, dt, blow_frac)
    return int(bad[0]) if bad.size else -1


def gather_and_integrate(balls, fj, lin, sj, wc, dt, alpha, gx, gy, half_skin, blow_frac):
    """Reference of kernels.integrate.gather_and_integrate: returns (moved balls, bad ball or -1)."""
    n = balls.pos.shape[0]
    force, moment = ball_sums(n, fj, lin, sj, wc)
    balls.force[:] = force
    balls.moment[:] = moment
    f = force + balls.ext_force + balls.mass[:, None] * np.array([gx, gy])
    m = moment + balls.ext_moment
    free_v = (balls.fix & 1) == 0
    free_w = (balls.fix & 2) == 0
    # local damping F - alpha |F| sign(v), with v = v(t - dt/2)
    fd = f - alpha * np.abs(f) * np.sign(balls.vel)
    md = m - alpha * np.abs(m) * np.sign(balls.omega)
    balls.vel[free_v] += fd[free_v] / balls.mass[free_v, None] * dt
    balls.omega[free_w] += md[free_w] / balls.inertia[free_w] * dt
    balls.pos[:] += balls.vel * dt
    balls.theta[:] += balls.omega * dt
    moved = np.sum((balls.pos - balls.pos_build) ** 2, axis=1) > half_skin**2
    return int(moved.sum()), find_bad_ball(balls, dt, blow_frac)


# ---------------------------------------------------------------- time step
def ball_critical_steps(balls, fj, lin, sj, wc):
    """Per-ball critical step with the kernel's documented stiffness sums (timestep.py docstring)."""
    n = balls.pos.shape[0]
    r2 = balls.radius**2
    kt = np.zeros(n)
    kr = np.zeros(n)
    act = fj.active != 0
    w = 2.0 * fj.rbar
    kt_fj = np.where(act, fj.kn * w + fj.ks * w, fj.lkn + fj.lks)
    ks_fj = np.where(act, fj.ks * w, fj.lks)
    kb_fj = np.where(act, fj.kn * w**3 / 12.0, 0.0)
    for side in (fj.a, fj.b):
        np.add.at(kt, side, kt_fj)
        np.add.at(kr, side, kb_fj + ks_fj * r2[side])
    for side in (lin.a, lin.b):
        np.add.at(kt, side, lin.kn + lin.ks)
        np.add.at(kr, side, lin.ks * r2[side])
    kn_sj, ks_sj = sj.kn * sj.area, sj.ks * sj.area  # the joint frame's springs may act at the full lever arm
    for side in (sj.a, sj.b):
        np.add.at(kt, side, kn_sj + ks_sj)
        np.add.at(kr, side, np.maximum(kn_sj, ks_sj) * r2[side])
    np.add.at(kt, wc.ball, wc.kn + wc.ks)
    np.add.at(kr, wc.ball, wc.ks * r2[wc.ball])
    with np.errstate(divide="ignore"):
        dt_t = np.where(kt > 0, np.sqrt(balls.mass / np.where(kt > 0, kt, 1.0)), np.inf)
        dt_r = np.where(kr > 0, np.sqrt(balls.inertia / np.where(kr > 0, kr, 1.0)), np.inf)
    return np.minimum(dt_t, dt_r)


def critical_step(balls, fj, lin, sj, wc, safety):
    return safety * float(np.min(ball_critical_steps(balls, fj, lin, sj, wc)))


# --------------------------------------------------------------- neighbours
def candidate_pairs(pos, radius, skin):
    """Brute force: all (a < b) with d < R_a + R_b + skin, sorted by (a, b); with CSR row starts."""
    n = pos.shape[0]
    a, b = np.triu_indices(n, k=1)
    d = pos[b] - pos[a]
    cut = radius[a] + radius[b] + skin
    keep = d[:, 0] ** 2 + d[:, 1] ** 2 < cut**2
    a, b = a[keep].astype(np.int64), b[keep].astype(np.int64)
    return a, b, _row_starts(a, n)


def _row_starts(a, n):
    row = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(a, minlength=n), out=row[1:])
    return row


def unjointed_pairs(pos, radius, skin, joint_pairs):
    """Brute force: the candidate pairs not in ``joint_pairs`` (a set of (a, b)), with CSR row starts."""
    a, b, _ = candidate_pairs(pos, radius, skin)
    keep = np.array([(int(x), int(y)) not in joint_pairs for x, y in zip(a, b, strict=True)], bool)
    return a[keep], b[keep], _row_starts(a[keep], pos.shape[0])


def find_in_rows(row_start, b_sorted, qa, qb):
    n = row_start.size - 1
    index = {}
    for i in range(n):
        for c in range(row_start[i], row_start[i + 1]):
            index.setdefault((i, int(b_sorted[c])), c)
    return np.array([index.get((int(x), int(y)), -1) for x, y in zip(qa, qb, strict=True)], np.int64)


def wall_candidates(pos, radius, p0, p1, skin):
    """Brute force: ball-wall pairs with gap < skin, sorted by (ball, wall)."""
    n, nw = pos.shape[0], p0.shape[0]
    ball, wall = np.meshgrid(np.arange(n), np.arange(nw), indexing="ij")
    ball, wall = ball.ravel(), wall.ravel()
    q = closest_on_segment(pos[ball], p0[wall], p1[wall])
    gap = np.hypot(*(q - pos[ball]).T) - radius[ball]
    keep = gap < skin
    ball, wall = ball[keep].astype(np.int64), wall[keep].astype(np.int64)
    start = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(ball, minlength=n), out=start[1:])
    return ball, wall, start


# ------------------------------------------------------------------- cracks
def collect_cracks(balls, fj, sj, step, time, stress, strain, ci, cf, n):
    """One record per flagged element (joint order, then element), then per broken smooth joint
    (mode 2 + break kind, at the contact point, along the joint plane, length A / t), docs/model.md 5;
    clears the flags."""
    for c in np.flatnonzero(fj.flag):
        fj.flag[c] = 0
        ia, ib = int(fj.a[c]), int(fj.b[c])
        _, nvec, t, _, ra, _ = _frame(balls.pos, balls.radius, ia, ib)
        xc = balls.pos[ia] + ra * nvec
        ang = math.degrees(math.atan2(t[1], t[0]))
        ang = ang + 180.0 if ang < 0 else ang
        ang = 0.0 if ang >= 180.0 else ang
        nr = int(fj.nr[c])
        le = 2.0 * fj.rbar[c] / nr
        for e in range(nr):
            mode = int(fj.event[c, e])
            if mode == 0:
                continue
            fj.event[c, e] = 0
            x = xc + (-fj.rbar[c] + (e + 0.5) * le) * t
            ci[n] = [step, mode, ia, ib, c, e]
            cf[n] = [time, x[0], x[1], ang, le, stress, strain]
            n += 1
    for c in np.flatnonzero(sj.event):
        ia, ib = int(sj.a[c]), int(sj.b[c])
        _, nvec, _, _, ra, _ = _frame(balls.pos, balls.radius, ia, ib)
        xc = balls.pos[ia] + ra * nvec
        ang = math.degrees(math.atan2(sj.normal[c, 0], -sj.normal[c, 1]))  # t_j = (-n_y, n_x)
        ang = ang + 180.0 if ang < 0 else ang
        ang = 0.0 if ang >= 180.0 else ang
        ci[n] = [step, 2 + int(sj.event[c]), ia, ib, c, 0]
        cf[n] = [time, xc[0], xc[1], ang, sj.area[c], stress, strain]
        sj.event[c] = 0
        n += 1
    return n


# ---------------------------------------------------------------- the loop
def run_steps(nsteps, balls, walls, fj, lin, sj, wc, sv, sim, istate, ci, cf, auto_dt, blow_frac):
    """Reference of kernels.loop.run_steps, composed of the functions above (same order of operations)."""
    from rockdem import state as S
    from rockdem.kernels.loop import BLOWUP, DONE, REBUILD

    dt = sim[S.SIM_DT]
    half_skin = 0.5 * sim[S.SIM_SKIN]
    for s in range(nsteps):
        nbreak, ndel = flat_joint_forces(balls, fj, dt)
        linear_forces(balls, lin, dt)
        nbreak += smooth_joint_forces(balls, sj, dt)
        wall_forces(balls, walls, wc, dt)
        wall_reactions(walls, wc)
        servo_walls(walls, wc, sv, dt)
        if nbreak:
            istate[1] = collect_cracks(
                balls, fj, sj, istate[0], sim[S.SIM_TIME], sim[S.SIM_STRESS], sim[S.SIM_STRAIN], ci, cf, istate[1]
            )
        nmoved, bad = gather_and_integrate(
            balls, fj, lin, sj, wc, dt, sim[S.SIM_ALPHA], sim[S.SIM_GX], sim[S.SIM_GY], half_skin, blow_frac
        )
        sim[S.SIM_WALLDISP] += move_walls(walls, dt)
        sim[S.SIM_TIME] += dt
        istate[0] += 1
        if bad >= 0:
            return s + 1, BLOWUP, bad
        if ndel and auto_dt:
            new_dt = critical_step(balls, fj, lin, sj, wc, sim[S.SIM_SAFETY])
            if np.isfinite(new_dt):
                dt = new_dt
                sim[S.SIM_DT] = dt
        if nmoved or sim[S.SIM_WALLDISP] > half_skin:
            return s + 1, REBUILD, -1
    return nsteps, DONE, -1


# ------------------------------------------------------ energy (test helper)
def flat_joint_energy(balls, fj):
    """Strain energy [J] stored in the bonded flat joints (all elements bonded).

    Normal: k_n 2Rbar t u_n^2 / 2; bending: k_n t (2Rbar)^3 / 12 theta^2 / 2;
    shear: sum_e F_s,e^2 / (2 k_s A_e).
    """
    a, b = fj.a, fj.b
    br = balls.pos[b] - balls.pos[a]
    un = np.hypot(br[:, 0], br[:, 1]) - balls.radius[a] - balls.radius[b] - fj.gc0
    th = balls.theta[b] - balls.theta[a] - fj.dth0
    w = 2.0 * fj.rbar
    e_n = 0.5 * fj.kn * w * un**2
    e_b = 0.5 * fj.kn * w**3 / 12.0 * th**2
    le = (2.0 * fj.rbar / fj.nr)[:, None]
    used = np.arange(fj.fse.shape[1])[None, :] < fj.nr[:, None]
    e_s = np.where(used, fj.fse**2 / (2.0 * fj.ks[:, None] * le), 0.0).sum(axis=1)
    return float(np.sum(e_n + e_b + e_s))
