"""Static equilibrium of a frictionless packing by FIRE energy minimisation.

The packing steps of genesis (rearrangement and grain scaling) need the balls in
static equilibrium under *frictionless linear* contacts inside fixed walls. Such
a system has a potential energy

    U = sum_ball-ball 1/2 k_n overlap^2 + sum_ball-wall 1/2 k_w overlap^2,

k_n and k_w the engine's linear stiffnesses (:func:`rockdem.kernels.laws.linear_normal_stiffness`,
:func:`~rockdem.kernels.laws.wall_normal_stiffness`; docs/model.md 2.1), and its equilibria are exactly the states where every ball's
contact forces balance. Instead of cycling the engine with local damping, the
minimum is found with FIRE (Bitzek et al. 2006, PRL 97 170201; FIRE 2.0:
Guenole et al. 2020, Comput. Mater. Sci. 175 109584), which is much faster near
the jamming point where damped cycling crawls. All balls get unit mass (density
scaling: masses change the path, never the equilibrium); rotations play no part
(no friction, no moments).

The kernel is serial, so its results never depend on the thread count. The
state handed back is checked with the engine (rockdem.genesis.pack).
"""

import math

import numpy as np

from ..kernels.jit import njit
from ..kernels.laws import linear_normal_stiffness, wall_normal_stiffness
from ..kernels.geometry import segment_offset
from ..kernels.neighbors import candidate_pairs, wall_candidates

# FIRE 2.0 constants (Guenole 2020, table 1)
N_DELAY = 20
F_INC = 1.1
F_DEC = 0.5
ALPHA0 = 0.25
F_ALPHA = 0.99

CONVERGED, REBUILD, MAXED = 1, 2, 0


@njit
def packing_forces(pos, radius, pa, pb, wb, ww, p0, p1, emod, ewall, force):
    """Frictionless linear contact forces on every ball into ``force`` (N, 2) [N].

    Candidate pairs (pa, pb) and ball-wall candidates (wb, ww) come from a cell
    list with a skin. Returns (sum |f| over touching ball pairs [N], their count,
    potential energy [J]).
    """
    n = pos.shape[0]
    for i in range(n):
        force[i, 0] = 0.0
        force[i, 1] = 0.0
    fsum = 0.0
    nf = 0
    energy = 0.0
    for c in range(pa.shape[0]):
        i = pa[c]
        j = pb[c]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        rsum = radius[i] + radius[j]
        d2 = dx * dx + dy * dy
        if d2 >= rsum * rsum:
            continue
        d = math.sqrt(d2)
        ov = rsum - d
        f = linear_normal_stiffness(emod, radius[i], radius[j]) * ov
        fx = f * dx / d
        fy = f * dy / d
        force[j, 0] += fx
        force[j, 1] += fy
        force[i, 0] -= fx
        force[i, 1] -= fy
        fsum += f
        nf += 1
        energy += 0.5 * f * ov
    kw = wall_normal_stiffness(ewall)
    for c in range(wb.shape[0]):
        i = wb[c]
        w = ww[c]
        dx, dy = segment_offset(p0, p1, w, pos[i, 0], pos[i, 1])
        d2 = dx * dx + dy * dy
        r = radius[i]
        if d2 >= r * r or d2 == 0.0:
            continue
        d = math.sqrt(d2)
        ov = r - d
        f = kw * ov
        force[i, 0] -= f * dx / d
        force[i, 1] -= f * dy / d
        energy += 0.5 * f * ov
    return fsum, nf, energy


@njit
def _ratio(force, fsum, nf):
    """(mean |unbalanced force| over balls [N], that / mean contact force over touching pairs)."""
    n = force.shape[0]
    un = 0.0
    for i in range(n):
        un += math.sqrt(force[i, 0] * force[i, 0] + force[i, 1] * force[i, 1])
    un /= n
    if nf == 0:
        return un, (0.0 if un == 0.0 else np.inf)
    return un, un / (fsum / nf)


@njit
def fire_relax(pos, vel, radius, st, pa, pb, wb, ww, p0, p1, emod, ewall, dtmax, dtmin, pos_build, half_skin,
               nmax, tol, fabs, force):  # fmt: skip
    """Up to ``nmax`` FIRE steps (semi-implicit Euler, unit masses) on ``pos`` and ``vel``.

    ``st`` = [dt, alpha, n_positive, steps done] is the FIRE state (updated).
    Stops when the unbalanced-force ratio is <= ``tol`` or the mean unbalanced force
    is <= ``fabs`` [N] (a packing too loose to carry load; returns CONVERGED),
    when a ball has moved more than ``half_skin`` since ``pos_build`` (REBUILD:
    the caller rebuilds the candidate lists), or after ``nmax`` steps (MAXED).
    Returns (status, ratio).
    """
    n = pos.shape[0]
    dt = st[0]
    alpha = st[1]
    npos = int(st[2])
    fsum, nf, _ = packing_forces(pos, radius, pa, pb, wb, ww, p0, p1, emod, ewall, force)
    hs2 = half_skin * half_skin
    for _ in range(nmax):
        un, ratio = _ratio(force, fsum, nf)
        if ratio <= tol or un <= fabs:
            st[0] = dt
            st[1] = alpha
            st[2] = npos
            return CONVERGED, ratio
        power = 0.0
        for i in range(n):
            power += force[i, 0] * vel[i, 0] + force[i, 1] * vel[i, 1]
        if power > 0.0:
            npos += 1
            if npos > N_DELAY:
                dt = min(dt * F_INC, dtmax)
                alpha *= F_ALPHA
        else:
            npos = 0
            dt = max(dt * F_DEC, dtmin)
            alpha = ALPHA0
            for i in range(n):
                pos[i, 0] -= 0.5 * dt * vel[i, 0]
                pos[i, 1] -= 0.5 * dt * vel[i, 1]
                vel[i, 0] = 0.0
                vel[i, 1] = 0.0
        vnorm = 0.0
        fnorm = 0.0
        for i in range(n):
            vel[i, 0] += dt * force[i, 0]
            vel[i, 1] += dt * force[i, 1]
            vnorm += vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1]
            fnorm += force[i, 0] * force[i, 0] + force[i, 1] * force[i, 1]
        mix = alpha * math.sqrt(vnorm) / math.sqrt(fnorm) if fnorm > 0.0 else 0.0
        moved = False
        for i in range(n):
            vel[i, 0] = (1.0 - alpha) * vel[i, 0] + mix * force[i, 0]
            vel[i, 1] = (1.0 - alpha) * vel[i, 1] + mix * force[i, 1]
            pos[i, 0] += dt * vel[i, 0]
            pos[i, 1] += dt * vel[i, 1]
            ddx = pos[i, 0] - pos_build[i, 0]
            ddy = pos[i, 1] - pos_build[i, 1]
            if ddx * ddx + ddy * ddy > hs2:
                moved = True
        st[3] += 1.0
        fsum, nf, _ = packing_forces(pos, radius, pa, pb, wb, ww, p0, p1, emod, ewall, force)
        if moved:
            st[0] = dt
            st[1] = alpha
            st[2] = npos
            return REBUILD, _ratio(force, fsum, nf)[1]
    st[0] = dt
    st[1] = alpha
    st[2] = npos
    return MAXED, _ratio(force, fsum, nf)[1]


def relax_packing(pos, radius, p0, p1, emod, tol, max_steps, dtmax=0.5, skin=None, fabs=0.0):
    """Move ``pos`` (N, 2) [m] in place to static equilibrium (ratio <= ``tol``) of frictionless contacts.

    ``fabs`` [N]: also stop when the mean unbalanced force is below it (a loose
    packing whose last overlaps are vanishing has no meaningful ratio).

    radius (N,) [m]; walls p0, p1 (K, 2) [m]; emod: E* of the ball-ball and
    ball-wall contacts [Pa]. ``dtmax``: FIRE's largest step in units of
    sqrt(m/k) with k = E* (unit masses); 0.5 is stable and near the fastest.
    Returns (steps, ratio, converged).
    """
    pos_c = np.ascontiguousarray(pos)
    radius = np.ascontiguousarray(radius, dtype=np.float64)
    base = 0.3 * float(radius.min()) if skin is None else float(skin)
    skin = base
    tscale = math.sqrt(1.0 / emod)  # sqrt(m / k) with m = 1
    st = np.array([0.1 * tscale, ALPHA0, 0.0, 0.0])
    vel = np.zeros_like(pos_c)
    force = np.zeros_like(pos_c)
    status, ratio = MAXED, np.inf
    while st[3] < max_steps:
        pa, pb, _ = candidate_pairs(pos_c, radius, skin, True)
        wb, ww, _ = wall_candidates(pos_c, radius, p0, p1, skin)
        before = st[3]
        status, ratio = fire_relax(pos_c, vel, radius, st, pa, pb, wb, ww, p0, p1, float(emod), float(emod),
                                   dtmax * tscale, 0.002 * tscale, pos_c.copy(), 0.5 * skin,
                                   int(max_steps - st[3]), float(tol), float(fabs), force)  # fmt: skip
        if status == CONVERGED:
            break
        # adaptive skin: rebuilds every few steps (the cloud's first moves) widen it, long
        # quiet stretches narrow it back (fewer candidates); deterministic in the step counts
        lasted = st[3] - before
        if lasted < 20:
            skin = min(4.0 * base, 2.0 * skin)
        elif lasted > 200:
            skin = max(base, 0.5 * skin)
    if pos_c is not pos:
        pos[:] = pos_c
    return int(st[3]), float(ratio), status == CONVERGED
