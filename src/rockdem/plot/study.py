"""Figures of a study, from plain rows and arrays (the study report hands them in), as PNGs.

- :func:`property_figure`: a macro property against a micro parameter, one line per value of
  another (mean over the remaining parameters, their range shaded, the packing scatter as
  error bars when there are several seeds); :func:`study_figures` writes the thesis's set;
- :func:`trend_figure`: properties against the study's variable (mixture fraction, rod angle),
  mean +- standard deviation over the seeds, every seed's value as a dot;
- :func:`curves_figure`: the stress-strain and crack-count curves of all members on one figure;
- :func:`specimens_figure`: small multiples of the specimens (by phase, or by fragment after failure);
- :func:`rosettes_figure`: crack-orientation rosettes side by side.

Figures are built without pyplot (:class:`matplotlib.figure.Figure`) and written
atomically. Axes and legends carry display units (MPa, GPa; :mod:`rockdem.plot.columns`).
Only valid values are drawn (a ``*_valid`` column that is False leaves the value out).
"""

import matplotlib
import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.figure import Figure

from . import columns as C
from .labtest import MODE_COLORS, crack_segments, fragment_colors, save_png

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


def valid(row, prop):
    """Whether ``row`` holds a finite, valid value of ``prop``."""
    v = row.get(prop)
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
    return ok and row.get(f"{prop}_valid", True) is not False


def caption(prop, xname, group, seeded=False):
    """The figure's caption in words."""
    text = C.words(prop)
    text = f"{text[0].upper()}{text[1:]} ({C.label(prop)}) against {C.words(xname)} ({C.label(xname)})"
    if group:
        text += f", one line per value of {C.words(group)} ({C.label(group)})"
    text += (". Each point is the mean over the materials that share these values (the other varied parameters "
             "differ); the shaded band spans their minimum to maximum.")  # fmt: skip
    if seeded:
        text += " Error bars: the packing scatter (pooled standard deviation over the seeds of each material)."
    return text


def property_figure(rows, prop, xname, group, path):
    """Write one PNG; returns the path, or None if the rows lack the columns (invalid values left out).

    Per x and line: the mean over the other parameters (and seeds), the range over the other
    parameters shaded; with several seeds the error bars are the pooled standard deviation over
    seeds (sqrt of the mean per-material variance): the packing scatter.
    """
    have = [r for r in rows if valid(r, prop) and xname in r]
    if not have:
        return None
    fig = Figure(figsize=(5.5, 4))
    ax = fig.subplots()
    groups = sorted({r.get(group) for r in have}, key=lambda v: (v is None, v))
    seeded = len({r.get("seed") for r in have}) > 1
    for g in groups:
        sub = [r for r in have if r.get(group) == g]
        xv = sorted({r[xname] for r in sub})
        ys_ = [[C.shown(prop, r[prop]) for r in sub if r[xname] == x] for x in xv]
        mean = np.array([np.mean(v) for v in ys_])
        lab = None
        if g is not None:
            u = C.unit(group)
            lab = f"{C.short(group)} = {C.shown(group, g):g}" + (f" {u}" if u and u != "-" else "")
        xs = np.array([C.shown(xname, x) for x in xv])
        (line,) = ax.plot(xs, mean, "o-", label=lab)
        ax.fill_between(xs, [min(v) for v in ys_], [max(v) for v in ys_], color=line.get_color(), alpha=0.15, lw=0)
        if seeded:
            err = []
            for x in xv:
                per = {}
                for r in sub:
                    if r[xname] == x:
                        per.setdefault(r["material"], []).append(C.shown(prop, r[prop]))
                var = [np.var(v, ddof=1) for v in per.values() if len(v) > 1]
                err.append(np.sqrt(np.mean(var)) if var else 0.0)
            ax.errorbar(xs, mean, yerr=err, fmt="none", ecolor=line.get_color(), capsize=3)
    ax.set_xlabel(C.label(xname))
    ax.set_ylabel(C.label(prop))
    ax.grid(alpha=0.3)
    if len(groups) > 1:
        ax.legend(fontsize=8, title=C.label(group), title_fontsize=8)
    note = "; bars: packing scatter" if seeded else ""
    ax.set_title(f"{C.short(prop)} against {C.short(xname)} (mean; band: range over the other parameters{note})",
                 fontsize=9)  # fmt: skip
    fig.tight_layout()
    return save_png(fig, path, 110)


def study_figures(rows, out_dir):
    """All standard parametric figures the rows allow; returns [(PNG path, caption)]."""
    out_dir.mkdir(parents=True, exist_ok=True)
    seeded = len({r.get("seed") for r in rows}) > 1
    out = []
    for prop, x, g in STANDARD_FIGURES:
        if not any(x in r for r in rows):
            continue
        gname = g if any(g in r for r in rows) else None
        p = property_figure(rows, prop, x, gname, out_dir / f"{prop}_vs_{x}.png")
        if p:
            out.append((p, caption(prop, x, gname, seeded)))
    return out


def trend_figure(points, props, x_label, path, title=""):
    """Properties against the study's variable: ``points`` [(x, {prop: [values over seeds]})] (SI).

    One panel per property: mean +- standard deviation (error bars, n - 1) and each seed as a dot.
    """
    props = [p for p in props if any(vals.get(p) for _, vals in points)]
    if not props:
        return None
    fig = Figure(figsize=(4.2 * len(props), 3.8))
    axes = fig.subplots(1, len(props), squeeze=False)
    for ax, prop in zip(axes[0], props):
        xs, mean, std = [], [], []
        for x, vals in points:
            v = np.asarray([C.shown(prop, u) for u in vals.get(prop) or []], float)
            if v.size:
                ax.plot(np.full(v.size, x), v, ".", color="0.55", ms=5, zorder=2)
                xs.append(x)
                mean.append(v.mean())
                std.append(v.std(ddof=1) if v.size > 1 else 0.0)
        ax.errorbar(xs, mean, yerr=std, fmt="o-", color="#1f77b4", capsize=3, zorder=3, label="mean +- std over seeds")
        ax.set_xlabel(x_label)
        ax.set_ylabel(C.label(prop))
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_png(fig, path, 110)


def curves_figure(curves, path, stress_label="axial stress [MPa]"):
    """Stress-strain (left) and cumulative crack count (right) of every member: [(label, strain, stress, cracks)]."""
    fig = Figure(figsize=(11, 4.2))
    a1, a2 = fig.subplots(1, 2)
    cmap = matplotlib.colormaps["viridis"].resampled(max(2, len(curves)))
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
    return save_png(fig, path, 110)


def _specimen_axes(ax, pos, r, colors):
    ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros(len(r)), units="xy", offsets=pos,
                                        offset_transform=ax.transData, facecolors=colors, edgecolors="none"))
    pad = r.max()
    ax.set_xlim(pos[:, 0].min() - pad, pos[:, 0].max() + pad)
    ax.set_ylim(pos[:, 1].min() - pad, pos[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


PHASE_COLORS = np.array([[0.8, 0.8, 0.8, 1.0], [0.84, 0.15, 0.16, 1.0], [0.12, 0.47, 0.71, 1.0]])


def specimens_figure(panels, path, kind="phase"):
    """Small multiples of specimens: [(label, positions, radius, values, cracks or None)].

    kind "phase": values are phase indices (grey the first phase, red the second, blue a
    third); "fragment": fragment ids (each its own colour, -1 never bonded) with the cracks in black.
    """
    n = len(panels)
    if not n:
        return None
    cols = min(n, 5)
    rows = int(np.ceil(n / cols))
    pos0, r0 = np.asarray(panels[0][1], float), np.asarray(panels[0][2], float)
    aspect = (np.ptp(pos0[:, 1]) + 2 * r0.max()) / (np.ptp(pos0[:, 0]) + 2 * r0.max())
    fig = Figure(figsize=(2.6 * cols, 2.6 * aspect * rows + 0.4))
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (lab, pos, r, vals, cracks) in zip(axes.ravel(), panels):
        ax.axis("on")
        v = np.asarray(vals, np.int64)
        colors = PHASE_COLORS[np.clip(v, 0, 2)] if kind == "phase" else fragment_colors(v)
        _specimen_axes(ax, np.asarray(pos, float), np.asarray(r, float), colors)
        if cracks is not None and len(cracks.get("x", [])):
            ax.add_collection(LineCollection(crack_segments(cracks), colors="k", linewidths=0.4, alpha=0.7))
        ax.set_title(lab, fontsize=8)
    fig.tight_layout()
    return save_png(fig, path, 100)


def rosettes_figure(panels, path, bins=18):
    """Crack-orientation rosettes side by side: [(label, angle_deg, mode)] (tension red, shear black)."""
    n = len(panels)
    if not n:
        return None
    cols = min(n, 5)
    rows = int(np.ceil(n / cols))
    fig = Figure(figsize=(2.6 * cols, 2.7 * rows))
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
    return save_png(fig, path, 100)
