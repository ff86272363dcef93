"""Critical time step per ball (docs/model.md section 4).

dt_i = min(sqrt(m / K_t), sqrt(I / K_r)), dt = safety * min_i dt_i.

*Decision* (documented in docs/model.md): besides the normal
stiffnesses of the spec, K_t adds each contact's shear stiffness and K_r adds
k_s r^2 of each contact (shear acting at lever arm r), so that rotation driven
by shear stays stable for fj_kratio as low as 1. A flat joint contributes
K_n + K_s to K_t and K_r + K_s r^2 to K_r (:func:`.laws.fj_interface_stiffness`). A smooth
joint contributes K_n + K_s (k_n A, k_s A) to K_t and max(K_n, K_s) r^2 to K_r: its normal
and shear springs act along the joint's frame, which may make any angle with the line of
centres, so the lever arm of either may be the full r (docs/model.md 4).
Linear candidates count whether or not they touch at the moment (they may
touch before the next rebuild).
"""

import math

import numpy as np

from .flags import byte_words
from .jit import njit, pjit, prange
from .laws import fj_interface_stiffness, sj_stiffness


@njit
def ball_critical_steps(balls, fj, lin, sj, wc, out):
    """Write each ball's critical step [s] into ``out`` (inf for a free ball)."""
    _ball_critical_steps(balls.radius, balls.mass, balls.inertia, fj.active, fj.kn, fj.ks, fj.rbar, fj.lkn, fj.lks,
                         fj.row_start, fj.trans_start, fj.trans_idx, lin.kn, lin.ks, lin.row_start, lin.trans_start,
                         lin.trans_idx, sj.kn, sj.ks, sj.area, sj.row_start, sj.trans_start, sj.trans_idx, wc.kn,
                         wc.ks, wc.start, out)  # fmt: skip


@njit
def update_critical_steps(balls, fj, lin, sj, wc, out, seen):
    """Bring ``out`` (:func:`ball_critical_steps` of an earlier state) up to date after flat joints were deleted.

    ``seen``: the joints' ``active`` flags when ``out`` was last made or updated. A ball's critical step depends
    only on its contacts' stiffnesses and active flags, so only the two balls of a joint whose flag changed are
    recomputed (the same arithmetic: the same values as a full pass, bit for bit); ``seen`` is updated. Between
    neighbour rebuilds nothing else changes them (System drops the kept steps at each rebuild).
    """
    _update_critical_steps(balls.radius, balls.mass, balls.inertia, fj.active, fj.kn, fj.ks, fj.rbar, fj.lkn,
                           fj.lks, fj.row_start, fj.trans_start, fj.trans_idx, lin.kn, lin.ks, lin.row_start,
                           lin.trans_start, lin.trans_idx, sj.kn, sj.ks, sj.area, sj.row_start, sj.trans_start,
                           sj.trans_idx, wc.kn, wc.ks, wc.start, fj.a, fj.b, out, seen)  # fmt: skip


@njit(inline="always")
def _ball_step(i, radius, mass, inertia, factive, fkn, fks, frbar, flkn, flks, frow, ftstart, ftidx, lkn, lks, lrow,
               ltstart, ltidx, skn, sks, sarea, srow, ststart, stidx, wkn, wks, wstart):  # fmt: skip
    """Ball i's critical step [s] (module docstring; inf for a free ball)."""
    kt = 0.0
    kr = 0.0
    r2 = radius[i] * radius[i]
    nf = frow[i + 1] - frow[i]
    for k in range(nf + ftstart[i + 1] - ftstart[i]):
        # the joints where i is a, then those where i is b
        c = frow[i] + k if k < nf else ftidx[ftstart[i] + k - nf]
        if factive[c]:
            k_n, k_s, k_r = fj_interface_stiffness(fkn[c], fks[c], frbar[c])
            kt += k_n + k_s
            kr += k_r + k_s * r2
        else:
            kt += flkn[c] + flks[c]
            kr += flks[c] * r2
    nl = lrow[i + 1] - lrow[i]
    for k in range(nl + ltstart[i + 1] - ltstart[i]):
        c = lrow[i] + k if k < nl else ltidx[ltstart[i] + k - nl]
        kt += lkn[c] + lks[c]
        kr += lks[c] * r2
    if skn.shape[0] > 0:
        ns = srow[i + 1] - srow[i]
        for k in range(ns + ststart[i + 1] - ststart[i]):
            c = srow[i] + k if k < ns else stidx[ststart[i] + k - ns]
            k_n, k_s = sj_stiffness(skn[c], sks[c], sarea[c])
            kt += k_n + k_s
            kr += max(k_n, k_s) * r2
    for k in range(wstart[i], wstart[i + 1]):
        kt += wkn[k] + wks[k]
        kr += wks[k] * r2
    dt = np.inf
    if kt > 0.0:
        dt = math.sqrt(mass[i] / kt)
    if kr > 0.0:
        dt = min(dt, math.sqrt(inertia[i] / kr))
    return dt


@pjit
def _ball_critical_steps(radius, mass, inertia, factive, fkn, fks, frbar, flkn, flks, frow, ftstart, ftidx, lkn, lks,
                         lrow, ltstart, ltidx, skn, sks, sarea, srow, ststart, stidx, wkn, wks, wstart,
                         out):  # fmt: skip
    for i in prange(radius.shape[0]):
        out[i] = _ball_step(i, radius, mass, inertia, factive, fkn, fks, frbar, flkn, flks, frow, ftstart, ftidx, lkn,
                            lks, lrow, ltstart, ltidx, skn, sks, sarea, srow, ststart, stidx, wkn, wks,
                            wstart)  # fmt: skip


@njit
def _update_critical_steps(radius, mass, inertia, factive, fkn, fks, frbar, flkn, flks, frow, ftstart, ftidx, lkn,
                           lks, lrow, ltstart, ltidx, skn, sks, sarea, srow, ststart, stidx, wkn, wks, wstart, fa, fb,
                           out, seen):  # fmt: skip
    now = byte_words(factive)
    before = byte_words(seen)
    for w in range(now.shape[0]):  # 8 joints a word: most words are unchanged
        if now[w] != before[w]:
            for c in range(8 * w, 8 * w + 8):
                _update_joint_balls(c, radius, mass, inertia, factive, fkn, fks, frbar, flkn, flks, frow, ftstart,
                                    ftidx, lkn, lks, lrow, ltstart, ltidx, skn, sks, sarea, srow, ststart, stidx, wkn,
                                    wks, wstart, fa, fb, out, seen)  # fmt: skip
    for c in range(8 * now.shape[0], factive.shape[0]):  # the last F % 8
        _update_joint_balls(c, radius, mass, inertia, factive, fkn, fks, frbar, flkn, flks, frow, ftstart, ftidx, lkn,
                            lks, lrow, ltstart, ltidx, skn, sks, sarea, srow, ststart, stidx, wkn, wks, wstart, fa, fb,
                            out, seen)  # fmt: skip


@njit
def _update_joint_balls(c, radius, mass, inertia, factive, fkn, fks, frbar, flkn, flks, frow, ftstart, ftidx, lkn,
                        lks, lrow, ltstart, ltidx, skn, sks, sarea, srow, ststart, stidx, wkn, wks, wstart, fa, fb, out,
                        seen):  # fmt: skip
    """If joint c's active flag changed since ``seen``: record it and recompute the critical steps of its balls."""
    if factive[c] != seen[c]:
        seen[c] = factive[c]
        for i in (fa[c], fb[c]):
            out[i] = _ball_step(i, radius, mass, inertia, factive, fkn, fks, frbar, flkn, flks, frow, ftstart, ftidx,
                                lkn, lks, lrow, ltstart, ltidx, skn, sks, sarea, srow, ststart, stidx, wkn, wks,
                                wstart)  # fmt: skip


@njit
def smallest_step(out, safety):
    """safety * min over balls of ``out`` (:func:`ball_critical_steps`) [s]; inf if nothing touches."""
    dt = np.inf
    for i in range(out.shape[0]):
        dt = min(dt, out[i])
    return safety * dt


@njit
def critical_step(balls, fj, lin, sj, wc, safety):
    """safety * min over balls of the critical step [s]; inf if nothing touches."""
    out = np.empty(balls.pos.shape[0])
    ball_critical_steps(balls, fj, lin, sj, wc, out)
    return smallest_step(out, safety)
