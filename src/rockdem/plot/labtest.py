"""Figures of one laboratory test (docs/report-and-vtk.md), from plain arrays.

- :func:`stress_strain_plot`: axial stress vs axial strain with the crack count on a
  second axis (by mode) and the crack-development stage bounds;
- :func:`specimen_plot`: balls coloured by a per-ball value (radius, phase,
  fragment, a principal stress) with cracks drawn as short segments;
- :func:`principal_stress_plot`: maps of the per-ball maximum and minimum principal
  stresses side by side (compression positive);
- :func:`crack_stress_plot`: axial stress against axial, lateral and volumetric strain with
  sigma_ci, sigma_cd and the UCS (compression);
- :func:`rosette_plot`: polar histogram of crack orientations;
- :func:`thumbnail_plot`: a small picture of the specimen and its cracks (no axes), for
  the study dashboard's table.

Each ``*_plot`` builds and returns a :class:`matplotlib.figure.Figure` (no pyplot, no
backend chosen: a notebook shows it inline, a script saves it); its ``*_figure`` twin
(``stress_strain_figure(path, ...)``, ..., ``specimen_thumbnail``) writes it as one PNG,
atomically, and returns the path. Nothing here reads files: the report
(:mod:`rockdem.plot.report`) and :mod:`rockdem.plot` hand the arrays in.
"""

import matplotlib
import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import Normalize, TwoSlopeNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import FuncFormatter

from ..io.atomic import atomic_path

STAGE_NAMES = ["undamaged", "micro-cracking (linear elastic)", "strain hardening", "fragmentation", "collapse"]
STAGE_COLORS = ["#e8e8e8", "#cfe3f7", "#fde5b8", "#f7c6c6", "#d9cdea"]
MODE_COLORS = {1: "#d62728", 2: "#111111"}  # tension red, shear black
MODE_NAMES = {1: "tension", 2: "shear"}


def _save(fig, path, dpi, tight=True):
    """Save ``fig`` to ``path`` atomically (a reader never sees half a PNG)."""
    with atomic_path(path) as tmp:
        if tight:
            fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight", pad_inches=0.08)
        else:
            fig.savefig(tmp, dpi=dpi, format="png")
    return path


def save_png(fig, path, dpi):
    """Write Figure ``fig`` as a PNG at ``path`` (atomically, tight bounding box); returns ``path``."""
    return _save(fig, path, dpi)


def _subplots(figsize, *grid, **kw):
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*grid, **kw)


def stress_strain_figure(path, *args, **kwargs):
    """Write :func:`stress_strain_plot` (same arguments after ``path``) as a PNG; returns ``path``."""
    return _save(stress_strain_plot(*args, **kwargs), path, 120)


def stress_strain_plot(strain, stress, cracks_tension=None, cracks_shear=None, stages=None, title="",
                       stress_label="axial stress [MPa]", peak=None, stage_names=None, strain_label="axial strain [%]",
                       extra=()):  # fmt: skip
    """Stress-strain curve with the crack counts on a second axis and the stage bounds (a Figure).

    strain [-], stress [Pa] (loading sense positive); cracks_*: cumulative counts per
    sample; stages: list of (start, end) strains, one per stage (None or end <= start:
    the stage is absent); peak: (strain, stress) to mark; extra: further curves on the
    stress axis, (strain, stress, label) tuples (thin grey).
    """
    e = np.asarray(strain, float) * 100
    s = np.asarray(stress, float) / 1e6
    fig, ax = _subplots((7.4, 5.6))
    stage_handles, crack_handles, handles = [], [], []
    if stages:
        names = list(stage_names or STAGE_NAMES)
        for i, (s0, s1) in enumerate(stages):
            if s0 is None or s1 is None or not np.isfinite(s0) or not np.isfinite(s1) or s1 <= s0:
                continue
            ax.axvspan(s0 * 100, s1 * 100, color=STAGE_COLORS[i % 5], alpha=0.8, lw=0, zorder=0)
            ax.axvline(s0 * 100, color="0.55", lw=0.6, ls="--", zorder=1)
            ax.text(0.5 * (s0 + s1) * 100, 0.985, str(i + 1), ha="center", va="top", fontsize=9,
                    transform=ax.get_xaxis_transform(), color="0.25", fontweight="bold")  # fmt: skip
            name = names[i] if i < len(names) else ""
            stage_handles.append(Patch(color=STAGE_COLORS[i % 5], label=f"stage {i + 1}: {name}"))
    (ls,) = ax.plot(e, s, "k-", lw=1.5, label="stress", zorder=3)
    handles.append(ls)
    for k, (xe, ys, lab) in enumerate(extra or ()):
        (lx,) = ax.plot(np.asarray(xe, float) * 100, np.asarray(ys, float) / 1e6, ("-", "--", "-.")[k % 3],
                        color="0.55", lw=0.9, label=lab, zorder=2)  # fmt: skip
        handles.append(lx)
    if peak is not None and np.isfinite(peak[0]) and np.isfinite(peak[1]):
        (lp,) = ax.plot([peak[0] * 100], [peak[1] / 1e6], "o", color="#d62728", ms=5, label="peak", zorder=4)
        handles.append(lp)
    ax.set_xlabel(strain_label)
    ax.set_ylabel(stress_label)
    ax.grid(alpha=0.3)
    ax.set_xlim(min(0.0, float(np.nanmin(e))) if e.size else 0, float(np.nanmax(e)) * 1.02 if e.size else 1)
    if s.size:
        ax.set_ylim(min(0.0, float(np.nanmin(s)) * 1.05), max(float(np.nanmax(s)) * 1.12, 1e-9))
    if cracks_tension is not None:
        ax2 = ax.twinx()
        ct = np.asarray(cracks_tension)
        cs = np.asarray(cracks_shear) if cracks_shear is not None else np.zeros_like(ct)
        (l1,) = ax2.plot(e, ct + cs, "-", color="#1f77b4", lw=1.1, label="cracks (all)")
        (l2,) = ax2.plot(e, ct, "--", color=MODE_COLORS[1], lw=0.9, label="tension cracks")
        (l3,) = ax2.plot(e, cs, ":", color="0.2", lw=1.1, label="shear cracks")
        ax2.set_ylabel("cumulative crack count", color="#1f77b4")
        ax2.tick_params(axis="y", colors="#1f77b4")
        ax2.set_ylim(0, max(1, int((ct + cs).max()) if ct.size else 1) * 1.12)
        crack_handles = [l1, l2, l3]
    ax.set_title(title, fontsize=10)
    leg = ax.legend(handles=handles + crack_handles + stage_handles, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                    ncol=3, fontsize=7.5, frameon=False, borderaxespad=0.0)  # fmt: skip
    leg.set_zorder(10)
    fig.tight_layout()
    return fig


def crack_stress_plot(strain_axial, strain_lateral, stress, sigma_ci=None, sigma_cd=None, ucs=None,
                      title="crack initiation and crack damage stresses"):  # fmt: skip
    """Axial stress against the axial, lateral and volumetric strains with sigma_ci, sigma_cd and the UCS (a Figure).

    Compression positive: strain_axial > 0 when shortening, strain_lateral < 0 when the
    specimen widens; 2D volumetric strain eps_v = eps_a + eps_l (area change per area). The
    volumetric curve's reversal (its largest value before the peak) is marked: where there is
    one it is sigma_cd (docs/labtests.md); sigma_ci is the stress at the first crack. The axes
    frame the curves up to the peak; the post-peak parts are drawn faint.
    """
    ea = np.asarray(strain_axial, float)
    el = np.asarray(strain_lateral, float)
    sg = np.asarray(stress, float) / 1e6
    ev = ea + el
    fig, ax = _subplots((7.4, 5.2))
    k = int(np.argmax(sg)) if sg.size else 0
    for x, style, color, lab in ((ea, "-", "k", "axial strain"), (el, "-", "#1f77b4", "lateral strain"),
                                 (ev, "-", "#2ca02c", "volumetric strain (2D: axial + lateral)")):  # fmt: skip
        ax.plot(x[: k + 1] * 100, sg[: k + 1], style, color=color, lw=1.4, label=lab)
        ax.plot(x[k:] * 100, sg[k:], style, color=color, lw=0.8, alpha=0.35)  # after the peak: faint
    if sg.size:
        j = int(np.argmax(ev[: k + 1]))
        if 0 < j < k:
            ax.plot([ev[j] * 100], [sg[j]], "o", color="#2ca02c", ms=5, label="volumetric reversal")
        lo = min(float(el[: k + 1].min()), float(ev[: k + 1].min()), 0.0)
        hi = max(float(ea[: k + 1].max()), 0.0)
        pad = 0.15 * (hi - lo) if hi > lo else 1e-4
        ax.set_xlim(100 * (lo - pad), 100 * (hi + pad))  # the part up to the peak (after it, the sides fly off)
    for value, name, color in ((sigma_ci, "sigma_ci", "#ff7f0e"), (sigma_cd, "sigma_cd", "#d62728"),
                               (ucs, "UCS", "0.35")):  # fmt: skip
        if value is not None and np.isfinite(value):
            ax.axhline(value / 1e6, color=color, ls="--", lw=0.9, label=f"{name} = {value / 1e6:.3g} MPa")
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("strain [%] (compression positive; lateral and volumetric < 0 when the specimen dilates)")
    ax.set_ylabel("axial stress [MPa]")
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="lower left", fontsize=7.5)
    fig.tight_layout()
    return fig


def crack_stress_figure(path, *args, **kwargs):
    """Write :func:`crack_stress_plot` (same arguments after ``path``) as a PNG; returns ``path``."""
    return _save(crack_stress_plot(*args, **kwargs), path, 120)


def _figure_for(pos, r, extra_width=1.6, height=6.5):
    w = pos[:, 0].max() - pos[:, 0].min() + 2 * r.max()
    h = pos[:, 1].max() - pos[:, 1].min() + 2 * r.max()
    return min(12.0, max(2.5, (height - 0.8) * w / h)) + extra_width, height


def _disks(ax, pos, r, **kw):
    coll = EllipseCollection(2 * r, 2 * r, np.zeros(len(r)), units="xy", offsets=pos, offset_transform=ax.transData,
                             **kw)  # fmt: skip
    ax.add_collection(coll)
    return coll


def crack_segments(cracks):
    """(K, 2, 2) end points of the crack records (element-long segments along the interface)."""
    ang = np.radians(np.asarray(cracks["angle_deg"], float))
    half = 0.5 * np.asarray(cracks["length"], float)
    c = np.column_stack([cracks["x"], cracks["y"]]).reshape(-1, 2)
    d = np.column_stack([np.cos(ang) * half, np.sin(ang) * half]).reshape(-1, 2)
    return np.stack([c - d, c + d], axis=1)


def _draw_cracks(ax, cracks, crack_color, lw=1.0):
    """Crack segments; returns legend handles."""
    if cracks is None or not len(cracks["x"]):
        return []
    segs = crack_segments(cracks)
    modes = np.asarray(cracks["mode"])
    if crack_color == "mode":
        handles = []
        for m in (1, 2):
            sel = modes == m
            if sel.any():
                ax.add_collection(LineCollection(segs[sel], colors=MODE_COLORS[m], linewidths=lw, zorder=3))
                handles.append(Line2D([], [], color=MODE_COLORS[m], lw=1.5,
                                      label=f"{MODE_NAMES[m]} cracks ({int(sel.sum())})"))  # fmt: skip
        return handles
    ax.add_collection(LineCollection(segs, colors=crack_color, linewidths=lw, zorder=3))
    return [Line2D([], [], color=crack_color, lw=1.5, label=f"cracks ({len(segs)})")]


def _draw_walls(ax, walls):
    if walls is None:
        return
    p0, p1 = (np.asarray(w, float).reshape(-1, 2) for w in walls)
    if len(p0):
        ax.add_collection(LineCollection(np.stack([p0, p1], axis=1), colors="#555555", linewidths=2.5, zorder=4))


def _frame(ax, pos, r, title, walls=None):
    pad = r.max()
    x0, x1 = pos[:, 0].min() - pad, pos[:, 0].max() + pad
    y0, y1 = pos[:, 1].min() - pad, pos[:, 1].max() + pad
    if walls is not None:
        wy = np.concatenate([np.asarray(walls[0]).reshape(-1, 2)[:, 1], np.asarray(walls[1]).reshape(-1, 2)[:, 1]])
        if wy.size:
            y0, y1 = min(y0, wy.min() - pad), max(y1, wy.max() + pad)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v * 1e3:g}"))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v * 1e3:g}"))
    ax.set_title(title, fontsize=10)


def fragment_colors(labels, seed=0):
    """RGBA per ball for fragment labels (0 the largest): distinct colours, -1 (never bonded) white-grey."""
    lab = np.asarray(labels, np.int64)
    cm = matplotlib.colormaps
    base = np.vstack([cm["tab20"](np.arange(20)), cm["tab20b"](np.arange(20))])
    rng = np.random.default_rng(seed)
    order = np.concatenate([[0, 2, 4, 6, 8], rng.permutation(np.arange(40)[5:])])  # the big ones well apart
    cols = base[order[np.maximum(lab, 0) % len(order)]]
    cols[lab < 0] = (0.93, 0.93, 0.93, 1.0)
    return cols


def specimen_figure(path, *args, **kwargs):
    """Write :func:`specimen_plot` (same arguments after ``path``) as a PNG; returns ``path``."""
    return _save(specimen_plot(*args, **kwargs), path, 130)


def specimen_plot(positions, radius, values=None, cracks=None, title="", cmap="viridis", label="", categorical=False,
                  crack_color="mode", walls=None, norm=None, ball_alpha=1.0, highlight=None, highlight_label="grips",
                  legend_name="fragment"):  # fmt: skip
    """Balls as disks coloured by ``values`` (N,), cracks (dict x, y, angle_deg, length, mode) as segments (a Figure).

    values None: plain light-grey balls (so that the cracks stand out); categorical:
    ``values`` are fragment labels (0 the largest, -1 never bonded), each fragment
    gets its own colour and the legend lists the largest. walls: (p0, p1) end points;
    highlight: indices of balls drawn darker (with values None), e.g. the tension grips.
    """
    pos = np.asarray(positions, float)
    r = np.asarray(radius, float)
    fig, ax = _subplots(_figure_for(pos, r, extra_width=2.4 if (categorical or cracks) else 1.6))
    handles = []
    if values is None:
        face = np.tile(np.array([0.85, 0.85, 0.85, ball_alpha]), (len(r), 1))
        if highlight is not None and len(highlight):
            face[np.asarray(highlight, np.int64)] = (0.6, 0.6, 0.6, ball_alpha)
            handles.append(Patch(color=(0.6, 0.6, 0.6), label=highlight_label))
        _disks(ax, pos, r, facecolors=face, edgecolors="#b0b0b0", linewidths=0.2)
    elif categorical:
        lab = np.asarray(values, np.int64)
        _disks(ax, pos, r, facecolors=fragment_colors(lab), edgecolors="none", linewidths=0)
        ids, sizes = np.unique(lab[lab >= 0], return_counts=True)
        order = np.argsort(-sizes, kind="stable")
        cols = fragment_colors(ids[order])
        for k, i in enumerate(order[:8]):
            handles.append(Patch(color=cols[k], label=f"{legend_name} {ids[i]}: {sizes[i]} balls"))
        if len(ids) > 8:
            handles.append(Patch(color="none", label=f"... {len(ids)} {legend_name}s in all"))
        if (lab < 0).any():
            handles.append(Patch(facecolor=fragment_colors([-1])[0], edgecolor="0.6", label="never bonded"))
    else:
        coll = _disks(ax, pos, r, cmap=cmap, norm=norm, linewidths=0)
        coll.set_array(np.asarray(values, float))
        fig.colorbar(coll, ax=ax, shrink=0.7, label=label)
    handles += _draw_cracks(ax, cracks, crack_color)
    _draw_walls(ax, walls)
    _frame(ax, pos, r, title, walls)
    if handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7.5, frameon=False,
                  borderaxespad=0.0)  # fmt: skip
    fig.tight_layout()
    return fig


def _stress_norm(v):
    """(norm, cmap, extend) for a stress map: colour limits over the 1st-99th percentiles (outliers at walls or
    grips do not wash the map out); centred on zero (blue tension, red compression) when both signs occur."""
    v = np.asarray(v, float)
    v = v[np.isfinite(v)]
    if not v.size:
        return Normalize(-1, 1), "RdBu_r", "neither"
    lo, hi = np.percentile(v, [1, 99])
    if hi <= lo:
        lo, hi = lo - 1e-9 - abs(lo) * 0.01, hi + 1e-9 + abs(hi) * 0.01
    if lo < 0 < hi:
        norm, cmap = TwoSlopeNorm(0.0, lo, hi), "RdBu_r"
    elif lo >= 0:
        norm, cmap = Normalize(0.0 if lo < 0.2 * hi else lo, hi), "Reds"
    else:
        norm, cmap = Normalize(lo, 0.0 if hi > 0.2 * lo else hi), "Blues_r"
    below, above = v.min() < norm.vmin, v.max() > norm.vmax
    return norm, cmap, "both" if below and above else "min" if below else "max" if above else "neither"


def principal_stress_figure(path, *args, **kwargs):
    """Write :func:`principal_stress_plot` (same arguments after ``path``) as a PNG; returns ``path``."""
    return _save(principal_stress_plot(*args, **kwargs), path, 120)


def principal_stress_plot(positions, radius, sigma_1, sigma_3, cracks=None, title="", walls=None, unit=1e6,
                          unit_label="MPa"):  # fmt: skip
    """Two maps side by side: the per-ball maximum (sigma_1) and minimum (sigma_3) principal stress (a Figure).

    sigma_1 >= sigma_3 in the **compression positive** convention (sigma_1 the most
    compressive), in Pa. Colour limits: 1st-99th percentile, zero-centred when both
    signs occur (red compression, blue tension). Cracks, when given, in thin black.
    """
    pos = np.asarray(positions, float)
    r = np.asarray(radius, float)
    wfig, hfig = _figure_for(pos, r, extra_width=1.4, height=6.0)
    fig, axes = _subplots((2 * wfig, hfig), 1, 2)
    for ax, vals, name in ((axes[0], sigma_1, "maximum principal stress $\\sigma_1$"),
                           (axes[1], sigma_3, "minimum principal stress $\\sigma_3$")):  # fmt: skip
        v = np.asarray(vals, float) / unit
        norm, cmap, extend = _stress_norm(v)
        coll = _disks(ax, pos, r, cmap=cmap, norm=norm, linewidths=0)
        coll.set_array(v)
        fig.colorbar(coll, ax=ax, shrink=0.75, extend=extend, label=f"{unit_label}, compression positive")
        if cracks is not None and len(cracks["x"]):
            ax.add_collection(LineCollection(crack_segments(cracks), colors="k", linewidths=0.6, alpha=0.6, zorder=3))
        _draw_walls(ax, walls)
        _frame(ax, pos, r, name, walls)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def rosette_figure(path, *args, **kwargs):
    """Write :func:`rosette_plot` (same arguments after ``path``) as a PNG; returns ``path``."""
    return _save(rosette_plot(*args, **kwargs), path, 120)


def rosette_plot(angle_deg, modes=None, bins=18, title="crack orientations"):
    """Polar histogram of crack orientations in [0, 180) degrees, mirrored to a full rose (a Figure).

    Angles are the interface (crack) directions from the x axis, counter-clockwise;
    with ``modes`` the bars are stacked by mode (tension red, shear black).
    """
    fig = Figure(figsize=(4.8, 4.6))
    ax = fig.add_subplot(projection="polar")
    a = np.asarray(angle_deg, float) % 180.0
    edges = np.linspace(0, 180, bins + 1)
    width = np.radians(180 / bins)
    if modes is None:
        groups = [(a, "all cracks", "0.45")]
    else:
        m = np.asarray(modes)
        groups = [(a[m == k], f"{MODE_NAMES[k]} ({int((m == k).sum())})", MODE_COLORS[k]) for k in (1, 2)]
    bottom = np.zeros(bins)
    for sub, lab, col in groups:
        hist = np.histogram(sub, edges)[0]
        if not hist.any():
            continue
        for off in (0.0, np.pi):
            ax.bar(np.radians(edges[:-1]) + off + width / 2, hist, width=width, bottom=bottom, color=col, alpha=0.75,
                   label=lab if off == 0 else None, edgecolor="white", lw=0.5)  # fmt: skip
        bottom = bottom + hist
    ax.set_title(title, fontsize=10)
    if len(a):
        ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.12, -0.12), frameon=False)
    else:
        ax.text(0.5, 0.5, "no cracks", transform=ax.transAxes, ha="center", va="center", color="0.4")
        ax.set_yticks([])
    fig.tight_layout()
    return fig



def specimen_thumbnail(path, *args, **kwargs):
    """Write :func:`thumbnail_plot` (same arguments after ``path``) as a PNG at 80 dpi; returns ``path``."""
    return _save(thumbnail_plot(*args, **kwargs), path, 80, tight=False)


def thumbnail_plot(positions, radius, cracks=None, walls=None, height_px=160):
    """A small Figure (``height_px`` pixels tall at 80 dpi, no axes): pale balls, cracks red (tension) and black."""
    pos = np.asarray(positions, float)
    r = np.asarray(radius, float)
    w = pos[:, 0].max() - pos[:, 0].min() + 2 * r.max()
    h = pos[:, 1].max() - pos[:, 1].min() + 2 * r.max()
    dpi = 80
    fig = Figure(figsize=(max(0.4, height_px / dpi * w / h), height_px / dpi))
    ax = fig.add_axes((0, 0, 1, 1))
    _disks(ax, pos, r, facecolors=(0.86, 0.86, 0.86, 1.0), edgecolors="none", linewidths=0)
    _draw_cracks(ax, cracks, "mode", lw=0.6)
    _draw_walls(ax, walls)
    ax.set_xlim(pos[:, 0].min() - r.max(), pos[:, 0].max() + r.max())
    ax.set_ylim(pos[:, 1].min() - r.max(), pos[:, 1].max() + r.max())
    ax.set_aspect("equal")
    ax.axis("off")
    return fig
