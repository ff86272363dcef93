"""Figures of one laboratory test (docs/report-and-vtk.md), from plain arrays.

- :func:`stress_strain_figure`: axial stress vs axial strain with the crack count on a
  second axis (by mode) and the crack-development stage bounds;
- :func:`specimen_figure`: balls coloured by a per-ball value (radius, phase,
  fragment, a principal stress) with cracks drawn as short segments;
- :func:`principal_stress_figure`: maps of the per-ball maximum and minimum principal
  stresses side by side (compression positive);
- :func:`rosette_figure`: polar histogram of crack orientations.

Every function writes one PNG (atomically) and returns its path. Nothing here reads
files: the report (:mod:`rockdem.plot.report`) hands the arrays in.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection, LineCollection  # noqa: E402
from matplotlib.colors import Normalize, TwoSlopeNorm  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from ..io.atomic import atomic_path  # noqa: E402

STAGE_NAMES = ["undamaged", "micro-cracking (linear elastic)", "strain hardening", "fragmentation", "collapse"]
STAGE_COLORS = ["#e8e8e8", "#cfe3f7", "#fde5b8", "#f7c6c6", "#d9cdea"]
MODE_COLORS = {1: "#d62728", 2: "#111111"}  # tension red, shear black
MODE_NAMES = {1: "tension", 2: "shear"}


def save_figure(fig, path, dpi):
    """Save ``fig`` to ``path`` atomically (a reader never sees half a PNG) and close it."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight", pad_inches=0.08)
    plt.close(fig)
    return path


def stress_strain_figure(path, strain, stress, cracks_tension=None, cracks_shear=None, stages=None,
                         title="", stress_label="axial stress [MPa]", peak=None, stage_names=None,
                         strain_label="axial strain [%]", extra=()):  # fmt: skip
    """Stress-strain curve with the crack counts on a second axis and the stage bounds.

    strain [-], stress [Pa] (loading sense positive); cracks_*: cumulative counts per
    sample; stages: list of (start, end) strains, one per stage (None or end <= start:
    the stage is absent); peak: (strain, stress) to mark; extra: further curves on the
    stress axis, (strain, stress, label) tuples (thin grey).
    """
    e = np.asarray(strain, float) * 100
    s = np.asarray(stress, float) / 1e6
    fig, ax = plt.subplots(figsize=(7.4, 5.6))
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
    return save_figure(fig, path, 120)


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
    ax.xaxis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v * 1e3:g}"))
    ax.yaxis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v * 1e3:g}"))
    ax.set_title(title, fontsize=10)


def fragment_colors(labels, seed=0):
    """RGBA per ball for fragment labels (0 the largest): distinct colours, -1 (never bonded) white-grey."""
    lab = np.asarray(labels, np.int64)
    base = np.vstack([plt.cm.tab20(np.arange(20)), plt.cm.tab20b(np.arange(20))])
    rng = np.random.default_rng(seed)
    order = np.concatenate([[0, 2, 4, 6, 8], rng.permutation(np.arange(40)[5:])])  # the big ones well apart
    cols = base[order[np.maximum(lab, 0) % len(order)]]
    cols[lab < 0] = (0.93, 0.93, 0.93, 1.0)
    return cols


def specimen_figure(path, positions, radius, values=None, cracks=None, title="", cmap="viridis", label="",
                    categorical=False, crack_color="mode", walls=None, norm=None, ball_alpha=1.0, highlight=None,
                    highlight_label="grips", legend_name="fragment"):  # fmt: skip
    """Balls as disks coloured by ``values`` (N,), cracks (dict x, y, angle_deg, length, mode) as segments.

    values None: plain light-grey balls (so that the cracks stand out); categorical:
    ``values`` are fragment labels (0 the largest, -1 never bonded), each fragment
    gets its own colour and the legend lists the largest. walls: (p0, p1) end points;
    highlight: indices of balls drawn darker (with values None), e.g. the tension grips.
    """
    pos = np.asarray(positions, float)
    r = np.asarray(radius, float)
    fig, ax = plt.subplots(figsize=_figure_for(pos, r, extra_width=2.4 if (categorical or cracks) else 1.6))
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
    return save_figure(fig, path, 130)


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


def principal_stress_figure(path, positions, radius, sigma_1, sigma_3, cracks=None, title="", walls=None,
                            unit=1e6, unit_label="MPa"):  # fmt: skip
    """Two maps side by side: the per-ball maximum (sigma_1) and minimum (sigma_3) principal stress.

    sigma_1 >= sigma_3 in the **compression positive** convention (sigma_1 the most
    compressive), in Pa. Colour limits: 1st-99th percentile, zero-centred when both
    signs occur (red compression, blue tension). Cracks, when given, in thin black.
    """
    pos = np.asarray(positions, float)
    r = np.asarray(radius, float)
    wfig, hfig = _figure_for(pos, r, extra_width=1.4, height=6.0)
    fig, axes = plt.subplots(1, 2, figsize=(2 * wfig, hfig))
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
    return save_figure(fig, path, 120)


def rosette_figure(path, angle_deg, modes=None, bins=18, title="crack orientations"):
    """Polar histogram of crack orientations in [0, 180) degrees, mirrored to a full rose.

    Angles are the interface (crack) directions from the x axis, counter-clockwise;
    with ``modes`` the bars are stacked by mode (tension red, shear black).
    """
    fig = plt.figure(figsize=(4.8, 4.6))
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
    return save_figure(fig, path, 120)

