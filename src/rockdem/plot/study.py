"""Figures of a parametric study: a macro property against a micro parameter,
one line per value of another parameter (mean over the remaining parameters,
with their min-max range shaded), as PNGs, each with a caption in words.

Axes and legends carry display units (MPa, GPa; :mod:`rockdem.studies.columns`).
"""

import numpy as np
from matplotlib.figure import Figure

from ..io.atomic import atomic_path
from ..studies import columns as C

# (property, x parameter, line parameter): the figures of docs/studies.md section 1.
STANDARD_FIGURES = [
    ("young_pa", "fj_emod", "fj_kratio"),
    ("poisson", "fj_kratio", "fj_emod"),
    ("ucs_pa", "fj_kratio", "fj_emod"),
    ("tensile_pa", "fj_kratio", "fj_emod"),
    ("ucs_pa", "fj_coh", "fj_ten"),
    ("tensile_pa", "fj_coh", "fj_ten"),
    ("ucs_pa", "fj_ten", "fj_coh"),
    ("tensile_pa", "fj_ten", "fj_coh"),
]


def caption(prop, xname, group):
    """The figure's caption in words."""
    text = C.words(prop)
    text = f"{text[0].upper()}{text[1:]} ({C.label(prop)}) against {C.words(xname)} ({C.label(xname)})"
    if group:
        text += f", one line per value of {C.words(group)} ({C.label(group)})"
    return (text + ". Each point is the mean over the materials that share these values (the other varied "
            "parameters differ); the shaded band spans their minimum to maximum.")


def property_figure(rows, prop, xname, group, path):
    """Write one PNG (atomically); returns the path, or None if the rows lack the columns."""
    have = [r for r in rows if r.get(prop) is not None and xname in r]
    if not have:
        return None
    fig = Figure(figsize=(5.5, 4))
    ax = fig.subplots()
    groups = sorted({r.get(group) for r in have}, key=lambda v: (v is None, v))
    for g in groups:
        sub = [r for r in have if r.get(group) == g]
        xv = sorted({r[xname] for r in sub})
        ys_ = [[C.shown(prop, r[prop]) for r in sub if r[xname] == x] for x in xv]
        mean = [np.mean(v) for v in ys_]
        label = None
        if g is not None:
            u = C.unit(group)
            label = f"{C.COLUMNS.get(group, (group,))[0]} = {C.shown(group, g):g}" + (f" {u}" if u and u != "-" else "")
        xs = np.array([C.shown(xname, x) for x in xv])
        (line,) = ax.plot(xs, mean, "o-", label=label)
        ax.fill_between(xs, [min(v) for v in ys_], [max(v) for v in ys_], color=line.get_color(), alpha=0.15, lw=0)
    ax.set_xlabel(C.label(xname))
    ax.set_ylabel(C.label(prop))
    ax.grid(alpha=0.3)
    if len(groups) > 1:
        ax.legend(fontsize=8, title=C.label(group), title_fontsize=8)
    ax.set_title(f"{C.COLUMNS.get(prop, (prop,))[0]} against {xname} (mean; band: range over the other parameters)",
                 fontsize=9)  # fmt: skip
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    return path


def study_figures(rows, out_dir):
    """All standard figures the rows allow; returns [(PNG path, caption)]."""
    out_dir.mkdir(parents=True, exist_ok=True)
    out = []
    for prop, x, g in STANDARD_FIGURES:
        if not any(x in r for r in rows):
            continue
        gname = g if any(g in r for r in rows) else None
        p = property_figure(rows, prop, x, gname, out_dir / f"{prop}_vs_{x}.png")
        if p:
            out.append((p, caption(prop, x, gname)))
    return out
