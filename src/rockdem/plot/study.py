"""Figures of a study, from plain rows and arrays (the study report hands them in), as PNGs.

- :func:`property_figure`: a macro property against a micro parameter, one line per value of
  another (mean over the remaining parameters, their range shaded, the packing scatter as
  error bars when there are several seeds);
- :func:`trend_figure`: properties against the study's variable (mixture fraction, rod angle),
  mean +- standard deviation over the seeds, every seed's value as a dot;
- :func:`curves_figure`: the stress-strain and crack-count curves of all members on one figure;
- :func:`specimens_figure`: small multiples of the specimens (by phase, or by fragment after failure);
- :func:`rosettes_figure`: crack-orientation rosettes side by side.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection, LineCollection  # noqa: E402

from ..io.atomic import atomic_path  # noqa: E402
from .labtest import MODE_COLORS, crack_segments, fragment_colors  # noqa: E402

LABELS = {
    "fj_emod_pa": ("fj_emod [GPa]", 1e-9), "fj_kratio": ("fj_kratio [-]", 1.0), "fj_coh_pa": ("fj_coh [MPa]", 1e-6),
    "fj_ten_pa": ("fj_ten [MPa]", 1e-6), "fj_fa_deg": ("fj_fa [deg]", 1.0), "fj_fric": ("fj_fric [-]", 1.0),
    "ucs_pa": ("UCS [MPa]", 1e-6), "tensile_pa": ("sigma_t [MPa]", 1e-6), "young_pa": ("E [GPa]", 1e-9),
    "young_elastic_pa": ("E before cracking [GPa]", 1e-9), "poisson": ("Poisson's ratio [-]", 1.0),
    "poisson_elastic": ("nu before cracking [-]", 1.0), "ucs_over_tensile": ("UCS / sigma_t [-]", 1.0),
    "ucs_strain_at_peak": ("axial strain at the peak [%]", 100.0), "sigma_cd_pa": ("sigma_cd [MPa]", 1e-6),
    "sigma_ci_pa": ("sigma_ci [MPa]", 1e-6), "assignment.angle_deg": ("rod angle to the loading axis [deg]", 1.0),
}  # fmt: skip

# (property, x parameter, line parameter): the figures of docs/studies.md section 1.
STANDARD_FIGURES = [
    ("young_pa", "fj_emod_pa", "fj_kratio"),
    ("poisson", "fj_kratio", "fj_emod_pa"),
    ("ucs_pa", "fj_kratio", "fj_emod_pa"),
    ("tensile_pa", "fj_kratio", "fj_emod_pa"),
    ("ucs_pa", "fj_coh_pa", "fj_ten_pa"),
    ("tensile_pa", "fj_coh_pa", "fj_ten_pa"),
    ("ucs_pa", "fj_ten_pa", "fj_coh_pa"),
    ("tensile_pa", "fj_ten_pa", "fj_coh_pa"),
]


def label(name):
    """(axis label with unit, scale from SI) of a table column."""
    return LABELS.get(name, (name, 1.0))


def _save(fig, path, dpi=110):
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight")
    plt.close(fig)
    return path


def _valid(r, prop):
    v = r.get(prop)
    return v is not None and r.get(f"{prop}_valid", True) is not False and np.isfinite(v)


def property_figure(rows, prop, xname, group, path):
    """Write one PNG; returns the path, or None if the rows lack the columns (invalid values left out).

    Per x and line: the mean over the other parameters (and seeds), the range over the other
    parameters shaded; with several seeds the error bars are the pooled standard deviation over
    seeds (sqrt of the mean per-material variance): the packing scatter.
    """
    have = [r for r in rows if _valid(r, prop) and xname in r]
    if not have:
        return None
    xl, xs = label(xname)
    yl, ys = label(prop)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    groups = sorted({r.get(group) for r in have}, key=lambda v: (v is None, v))
    seeded = len({r.get("seed") for r in have}) > 1
    for g in groups:
        sub = [r for r in have if r.get(group) == g]
        xv = sorted({r[xname] for r in sub})
        ys_ = [[r[prop] * ys for r in sub if r[xname] == x] for x in xv]
        mean = np.array([np.mean(v) for v in ys_])
        gl, gs = label(group) if group else ("", 1.0)
        lab = f"{gl.split(' [')[0]} = {g * gs:g}" if g is not None else None
        (line,) = ax.plot(np.array(xv) * xs, mean, "o-", label=lab)
        ax.fill_between(np.array(xv) * xs, [min(v) for v in ys_], [max(v) for v in ys_], color=line.get_color(),
                        alpha=0.15, lw=0)  # fmt: skip
        if seeded:
            err = []
            for x in xv:
                per = {}
                for r in sub:
                    if r[xname] == x:
                        per.setdefault(r["material"], []).append(r[prop] * ys)
                var = [np.var(v, ddof=1) for v in per.values() if len(v) > 1]
                err.append(np.sqrt(np.mean(var)) if var else 0.0)
            ax.errorbar(np.array(xv) * xs, mean, yerr=err, fmt="none", ecolor=line.get_color(), capsize=3)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    ax.grid(alpha=0.3)
    if len(groups) > 1:
        ax.legend(fontsize=8)
    note = "; bars: packing scatter" if seeded else ""
    ax.set_title(f"{yl.split(' [')[0]} vs {xl.split(' [')[0]} (mean, range over other parameters{note})", fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def study_figures(rows, out_dir):
    """All standard parametric figures the rows allow; returns the list of PNG paths."""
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


def trend_figure(points, props, x_label, path, title=""):
    """Properties against the study's variable: ``points`` [(x, {prop: [values over seeds]})] (SI).

    One panel per property: mean +- standard deviation (error bars, n - 1) and each seed as a dot.
    """
    props = [p for p in props if any(vals.get(p) for _, vals in points)]
    if not props:
        return None
    fig, axes = plt.subplots(1, len(props), figsize=(4.2 * len(props), 3.8), squeeze=False)
    for ax, prop in zip(axes[0], props):
        yl, ys = label(prop)
        xs, mean, std = [], [], []
        for x, vals in points:
            v = np.asarray(vals.get(prop) or [], float) * ys
            if v.size:
                ax.plot(np.full(v.size, x), v, ".", color="0.55", ms=5, zorder=2)
                xs.append(x)
                mean.append(v.mean())
                std.append(v.std(ddof=1) if v.size > 1 else 0.0)
        ax.errorbar(xs, mean, yerr=std, fmt="o-", color="#1f77b4", capsize=3, zorder=3, label="mean +- std over seeds")
        ax.set_xlabel(x_label)
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def curves_figure(curves, path, stress_label="axial stress [MPa]"):
    """Stress-strain (left) and cumulative crack count (right) of every member: [(label, strain, stress, cracks)]."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    cmap = plt.get_cmap("viridis", max(2, len(curves)))
    for i, (lab, e, s, c) in enumerate(curves):
        col = cmap(i)
        a1.plot(np.asarray(e) * 100, np.asarray(s) / 1e6, color=col, lw=1.2, label=lab)
        a2.plot(np.asarray(e) * 100, c, color=col, lw=1.2, label=lab)
    for ax, yl in ((a1, stress_label), (a2, "cumulative crack count")):
        ax.set_xlabel("axial strain [%]")
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
    a1.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return _save(fig, path)


def _disks(ax, pos, r, colors):
    ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros(len(r)), units="xy", offsets=pos,
                                        offset_transform=ax.transData, facecolors=colors, edgecolors="none"))
    pad = r.max()
    ax.set_xlim(pos[:, 0].min() - pad, pos[:, 0].max() + pad)
    ax.set_ylim(pos[:, 1].min() - pad, pos[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def specimens_figure(panels, path, kind="phase"):
    """Small multiples of specimens: [(label, positions, radius, values, cracks or None)].

    kind "phase": values are phase indices (grey matrix, red second phase); "fragment": fragment
    ids (each its own colour, -1 never bonded) with the cracks in black.
    """
    n = len(panels)
    if not n:
        return None
    cols = min(n, 5)
    rows = int(np.ceil(n / cols))
    pos0, r0 = panels[0][1], panels[0][2]
    aspect = (np.ptp(pos0[:, 1]) + 2 * r0.max()) / (np.ptp(pos0[:, 0]) + 2 * r0.max())
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.6 * aspect * rows + 0.4), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    phase_colors = np.array([[0.8, 0.8, 0.8, 1.0], [0.84, 0.15, 0.16, 1.0], [0.12, 0.47, 0.71, 1.0]])
    for ax, (lab, pos, r, vals, cracks) in zip(axes.ravel(), panels):
        ax.axis("on")
        v = np.asarray(vals, np.int64)
        colors = phase_colors[np.clip(v, 0, 2)] if kind == "phase" else fragment_colors(v)
        _disks(ax, np.asarray(pos, float), np.asarray(r, float), colors)
        if cracks is not None and len(cracks.get("x", [])):
            ax.add_collection(LineCollection(crack_segments(cracks), colors="k", linewidths=0.4, alpha=0.7))
        ax.set_title(lab, fontsize=8)
    fig.tight_layout()
    return _save(fig, path, dpi=100)


def rosettes_figure(panels, path, bins=18):
    """Crack-orientation rosettes side by side: [(label, angle_deg, mode)] (tension red, shear black)."""
    n = len(panels)
    if not n:
        return None
    cols = min(n, 5)
    rows = int(np.ceil(n / cols))
    fig = plt.figure(figsize=(2.6 * cols, 2.7 * rows))
    edges = np.linspace(0, 180, bins + 1)
    width = np.radians(180 / bins)
    for k, (lab, ang, mode) in enumerate(panels):
        ax = fig.add_subplot(rows, cols, k + 1, projection="polar")
        a = np.mod(np.asarray(ang, float), 180.0)
        m = np.asarray(mode)
        bottom = np.zeros(bins)
        for md in (1, 2):
            h = np.histogram(a[m == md], edges)[0]
            for off in (0.0, np.pi):
                ax.bar(np.radians(edges[:-1]) + off + width / 2, h, width=width, bottom=bottom, color=MODE_COLORS[md],
                       alpha=0.75, edgecolor="white", lw=0.3)  # fmt: skip
            bottom = bottom + h
        ax.set_yticks([])
        ax.set_xticks(np.radians([0, 90, 180, 270]))
        ax.set_title(f"{lab} ({a.size})", fontsize=8)
    fig.tight_layout()
    return _save(fig, path, dpi=100)
