"""Damage: crack counts over a test, the five crack-development stages, rosettes
(docs/model.md section 9). Plain arrays in, plain arrays/dicts out.

Crack-development stages of the crack-count curve (as in the thesis's
homogeneous study), bounded by strains read from the stress-strain curve:

1. undamaged: from the start to the first crack;
2. micro-cracks within the linear elastic part: to the crack damage stress sigma_cd
   (``MacroProperties.strain_cd``: the volumetric-strain reversal where there is one,
   else where the curve leaves the linear fit; the peak if neither) — one definition
   for both the stage boundary and the reported sigma_cd;
3. strain hardening (non-linear pre-peak): to the peak;
4. fragmentation: from the peak through the stress drop;
5. collapse: the stress roughly constant while damage goes on: from the first
   post-peak sample after which the stress stays within ``collapse_tolerance``
   x peak of its value there until the end, over at least ``collapse_span``
   x strain_at_peak of further strain, with cracks still forming; absent when
   the run stopped before that (stage 4 then runs to the end).

Bounds are clamped to be non-decreasing: a stage whose two bounds coincide is
reported with ``present`` False (e.g. stage 2 when the first crack comes after
the departure from the line).
"""

import numpy as np

from .macro import value_at

STAGE_NAMES = ("undamaged", "micro-cracking (linear elastic)", "strain hardening", "fragmentation", "collapse")
# the same five bounds read on a direct-tension curve (no hardening or collapse in tension)
TENSION_STAGE_NAMES = ("undamaged", "micro-cracking (linear elastic)", "pre-peak crack growth", "post-peak softening",
                       "residual (separated)")  # fmt: skip


def crack_counts(crack_step, crack_mode, sample_step, modes=(1, 2)):
    """Cumulative crack counts at each sample, per mode.

    crack_step: (K,) step of each crack record (a crack at step s happened in the
    (s+1)-th step); crack_mode: (K,) 1 tension, 2 shear; sample_step: (n,) steps
    done at each sample. Returns {mode: (n,) int64}.
    """
    cs = np.asarray(crack_step, np.int64)
    cm = np.asarray(crack_mode, np.int64)
    st = np.asarray(sample_step, np.int64)
    out = {}
    for m in modes:
        s = np.sort(cs[cm == m])
        out[m] = np.searchsorted(s, st, side="left").astype(np.int64)
    return out


def crack_stages(strain, stress, crack_count, props, collapse_tolerance=0.05, collapse_span=0.1, names=STAGE_NAMES):
    """The five stages as a list of dicts (see the module docstring).

    strain, stress: (n,) the curve (loading direction positive); crack_count: (n,)
    cumulative cracks; props: the curve's :class:`~rockdem.analysis.macro.MacroProperties`;
    names: the stage names (:data:`STAGE_NAMES`, or :data:`TENSION_STAGE_NAMES`).
    Each dict: stage, name, present, strain_start, strain_end, stress_start,
    stress_end, cracks_start, cracks_end.
    """
    e = np.asarray(strain, float)
    s = np.asarray(stress, float)
    cc = np.asarray(crack_count, float)
    ip = int(props.peak_index)
    end = float(e[-1])
    b0 = float(e[0])
    eci = props.strain_ci if np.isfinite(props.strain_ci) else end
    b1 = min(max(eci, b0), end)
    ecd = props.strain_cd if np.isfinite(props.strain_cd) else props.strain_at_peak
    b2 = min(max(ecd, b1), end)
    b3 = min(max(props.strain_at_peak, b2), end)
    if not np.isfinite(props.strain_ci):  # no cracks: everything is stage 1
        b1 = b2 = b3 = end
    b4 = end
    tol = collapse_tolerance * props.peak
    for j in range(ip + 1, s.size - 1):
        rest = s[j:]
        if np.all(np.abs(rest - s[j]) <= tol) and e[-1] - e[j] >= collapse_span * props.strain_at_peak \
                and cc[-1] > cc[j]:  # fmt: skip
            b4 = max(float(e[j]), b3)
            break
    bounds = [b0, b1, b2, b3, b4, end]
    stages = []
    for k in range(5):
        lo, hi = bounds[k], bounds[k + 1]
        stages.append({
            "stage": k + 1,
            "name": names[k],
            "present": bool(hi > lo),
            "strain_start": lo,
            "strain_end": hi,
            "stress_start": value_at(e, s, lo) + 0.0,  # + 0.0: no "-0" stress in tables
            "stress_end": value_at(e, s, hi) + 0.0,
            "cracks_start": round(value_at(e, cc, lo)) if lo > b0 else int(cc[0]),
            "cracks_end": int(cc[np.flatnonzero(e <= hi)[-1]]) if np.any(e <= hi) else int(cc[0]),
        })  # fmt: skip
    return stages


def rosette(angle_deg, bins=18, weights=None):
    """Histogram of crack orientations over [0, 180) deg.

    Returns (edges_deg (bins+1,), counts (bins,)); for a polar plot draw each
    bin at theta and theta + 180 (an orientation has no sense).
    """
    ang = np.mod(np.asarray(angle_deg, float), 180.0)
    edges = np.linspace(0.0, 180.0, int(bins) + 1)
    counts, _ = np.histogram(ang, bins=edges, weights=weights)
    return edges, counts
