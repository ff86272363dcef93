"""Figures of a parametric study: a macro property against a micro parameter,
one line per value of another parameter (mean over the remaining parameters,
with their min-max range shaded), as PNGs.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

LABELS = {
    "fj_emod": ("fj_emod [GPa]", 1e-9), "fj_kratio": ("fj_kratio [-]", 1.0), "fj_coh": ("fj_coh [MPa]", 1e-6),
    "fj_ten": ("fj_ten [MPa]", 1e-6), "fj_fa": ("fj_fa [deg]", 1.0), "fj_fric": ("fj_fric [-]", 1.0),
    "ucs_pa": ("UCS [MPa]", 1e-6), "tensile_pa": ("sigma_t [MPa]", 1e-6), "young_pa": ("E [GPa]", 1e-9),
    "poisson": ("Poisson's ratio [-]", 1.0), "ucs_over_tensile": ("UCS / sigma_t [-]", 1.0),
}  # fmt: skip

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


def _label(name):
    return LABELS.get(name, (name, 1.0))


def property_figure(rows, prop, xname, group, path):
    """Write one PNG; returns the path, or None if the rows lack the columns."""
    have = [r for r in rows if r.get(prop) is not None and xname in r]
    if not have:
        return None
    xl, xs = _label(xname)
    yl, ys = _label(prop)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    groups = sorted({r.get(group) for r in have}, key=lambda v: (v is None, v))
    for g in groups:
        sub = [r for r in have if r.get(group) == g]
        xv = sorted({r[xname] for r in sub})
        ys_ = [[r[prop] * ys for r in sub if r[xname] == x] for x in xv]
        mean = [np.mean(v) for v in ys_]
        gl, gs = _label(group)
        label = f"{group} = {g * gs:g}" if g is not None else None
        (line,) = ax.plot(np.array(xv) * xs, mean, "o-", label=label)
        ax.fill_between(np.array(xv) * xs, [min(v) for v in ys_], [max(v) for v in ys_], color=line.get_color(),
                        alpha=0.15, lw=0)  # fmt: skip
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    ax.grid(alpha=0.3)
    if len(groups) > 1:
        ax.legend(fontsize=8)
    ax.set_title(f"{yl.split(' [')[0]} vs {xname} (mean, range over other parameters)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def study_figures(rows, out_dir):
    """All standard figures the rows allow; returns the list of PNG paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for prop, x, g in STANDARD_FIGURES:
        if not any(x in r for r in rows):
            continue
        gname = g if any(g in r for r in rows) else None
        p = property_figure(rows, prop, x, gname, out_dir / f"{prop}_vs_{x}.png")
        if p:
            paths.append(p)
    return paths
