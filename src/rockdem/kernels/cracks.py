"""Crack records (docs/model.md section 5), gathered serially after the force loop.

The force loop only flags broken elements and smooth joints; this pass turns flags
into records in a fixed order (flat joint, then element; then smooth joint), so the
record list does not depend on the thread count. The buffers start small and double when full
(:func:`grow_crack_buffers`): no record is ever dropped, and a specimen pays
only for the cracks it has.
"""

import math

import numpy as np

from ..state import SJ_MODE_OFFSET
from .flags import byte_words
from .jit import njit
from .laws import lever_arms, unit_normal


@njit(inline="always")
def _direction_deg(tx, ty):
    """Angle of the direction (t_x, t_y) from the x axis in [0, 180) [deg]."""
    ang = math.degrees(math.atan2(ty, tx)) % 180.0
    if ang >= 180.0:
        ang = 0.0
    return ang


@njit
def collect_cracks(balls, fj, sj, step, time, stress, strain, ci, cf, n):
    """Append one record per flagged element, then per broken smooth joint, to (ci, cf) from row n;
    returns the new n.

    ci columns: step, mode (1 tension, 2 shear; smooth joints 3 tension, 4 shear), ball a,
    ball b, contact (flat-joint or smooth-joint index), element (0 for a smooth joint).
    cf columns: time [s], x, y (element centroid; a smooth joint's contact point) [m],
    orientation of the interface direction t (a smooth joint's plane t_j) in [0, 180) [deg],
    element length (a smooth joint's 2 Rbar = A / t) [m], axial stress [Pa] and strain [-]
    of the test at that step.
    """
    n = _collect_flat_joint_cracks(balls, fj, step, time, stress, strain, ci, cf, n)
    return _collect_smooth_joint_cracks(balls, sj, step, time, stress, strain, ci, cf, n)


@njit(inline="always")
def _contact_frame(pos, radius, ia, ib):
    """(x, y, n_x, n_y, t_x, t_y): the contact point of balls a and b (a's lever arm along the
    line of centres, docs/model.md 2.1) and the contact's normal and direction."""
    dx = pos[ib, 0] - pos[ia, 0]
    dy = pos[ib, 1] - pos[ia, 1]
    d = math.sqrt(dx * dx + dy * dy)
    nx, ny, tx, ty = unit_normal(dx, dy, d)
    ra, _ = lever_arms(radius[ia], radius[ib], d - radius[ia] - radius[ib])
    return pos[ia, 0] + ra * nx, pos[ia, 1] + ra * ny, nx, ny, tx, ty


@njit(inline="always")
def _record(ci, cf, n, step, mode, ia, ib, c, e, time, x, y, ang, length, stress, strain):
    """Write crack record n (the columns of :func:`collect_cracks`)."""
    ci[n, 0] = step
    ci[n, 1] = mode
    ci[n, 2] = ia
    ci[n, 3] = ib
    ci[n, 4] = c
    ci[n, 5] = e
    cf[n, 0] = time
    cf[n, 1] = x
    cf[n, 2] = y
    cf[n, 3] = ang
    cf[n, 4] = length
    cf[n, 5] = stress
    cf[n, 6] = strain


@njit
def _collect_flat_joint_cracks(balls, fj, step, time, stress, strain, ci, cf, n):
    nf = fj.a.shape[0]
    words = byte_words(fj.flag)
    for w in range(words.shape[0]):
        if words[w] != 0:
            for c in range(8 * w, 8 * w + 8):
                n = _flat_joint_records(balls, fj, c, step, time, stress, strain, ci, cf, n)
    for c in range(8 * words.shape[0], nf):  # the last nf % 8
        n = _flat_joint_records(balls, fj, c, step, time, stress, strain, ci, cf, n)
    return n


@njit(inline="always")
def _flat_joint_records(balls, fj, c, step, time, stress, strain, ci, cf, n):
    """The records of flat joint ``c``'s elements flagged this step (none if the joint is not flagged); the new n."""
    if fj.flag[c] != 0:
        fj.flag[c] = 0
        ia = fj.a[c]
        ib = fj.b[c]
        cx, cy, _, _, tx, ty = _contact_frame(balls.pos, balls.radius, ia, ib)
        ang = _direction_deg(tx, ty)
        nr = fj.nr[c]
        le = 2.0 * fj.rbar[c] / nr
        for e in range(nr):
            mode = fj.event[c, e]
            if mode == 0:
                continue
            fj.event[c, e] = 0
            xi = -fj.rbar[c] + (e + 0.5) * le  # the element's centroid along t
            _record(ci, cf, n, step, mode, ia, ib, c, e, time, cx + xi * tx, cy + xi * ty, ang, le, stress, strain)
            n += 1
    return n


@njit
def _collect_smooth_joint_cracks(balls, sj, step, time, stress, strain, ci, cf, n):
    for c in range(sj.a.shape[0]):
        mode = sj.event[c]
        if mode == 0:
            continue
        sj.event[c] = 0
        ia = sj.a[c]
        ib = sj.b[c]
        cx, cy, _, _, _, _ = _contact_frame(balls.pos, balls.radius, ia, ib)
        ang = _direction_deg(-sj.normal[c, 1], sj.normal[c, 0])  # the plane's t_j
        _record(ci, cf, n, step, mode + SJ_MODE_OFFSET, ia, ib, c, 0, time, cx, cy, ang, sj.area[c], stress, strain)
        n += 1
    return n


@njit
def grow_crack_buffers(ci, cf, need):
    """New (ci, cf) buffers holding the records of the old ones, with room for at least ``need`` rows."""
    cap = max(need, 2 * ci.shape[0], 256)
    ci2 = np.zeros((cap, ci.shape[1]), np.int64)
    cf2 = np.zeros((cap, cf.shape[1]))
    ci2[: ci.shape[0]] = ci
    cf2[: cf.shape[0]] = cf
    return ci2, cf2
