"""Figures of one laboratory test (specimens-and-tests.md section 5), from plain arrays.

- :func:`stress_strain_figure`: axial stress vs axial strain with the crack count on a
  second axis (by mode) and the crack-development stage bounds;
- :func:`specimen_figure`: balls coloured by a per-ball value (radius, phase,
  fragment, a principal stress) with cracks drawn as short segments;
- :func:`rosette_figure`: polar histogram of crack orientations.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection, LineCollection  # noqa: E402

STAGE_NAMES = ["undamaged", "micro-cracks", "hardening", "fragmentation", "collapse"]


def stress_strain_figure(path, strain, stress, cracks_tension=None, cracks_shear=None, stages=None,
                         title="", stress_label="axial stress [MPa]", peak=None):  # fmt: skip
    """strain [-], stress [Pa]; cracks_*: cumulative counts per sample; stages: list of (start, end) strains."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(np.asarray(strain) * 100, np.asarray(stress) / 1e6, "k-", lw=1.4, label="stress")
    if peak is not None:
        ax.plot([peak[0] * 100], [peak[1] / 1e6], "ro", ms=5, label="peak")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel(stress_label)
    ax.grid(alpha=0.3)
    if cracks_tension is not None:
        ax2 = ax.twinx()
        ct = np.asarray(cracks_tension)
        cs = np.asarray(cracks_shear) if cracks_shear is not None else np.zeros_like(ct)
        ax2.plot(np.asarray(strain) * 100, ct + cs, "b-", lw=1, label="cracks (all)")
        ax2.plot(np.asarray(strain) * 100, ct, "c--", lw=0.8, label="tension")
        ax2.plot(np.asarray(strain) * 100, cs, "m:", lw=0.8, label="shear")
        ax2.set_ylabel("crack count", color="b")
        ax2.legend(loc="center right", fontsize=7)
    if stages:
        colors = plt.cm.Pastel1(np.arange(len(stages)))
        for i, (s0, s1) in enumerate(stages):
            if s0 is None or s1 is None or s1 <= s0:
                continue
            ax.axvspan(s0 * 100, s1 * 100, color=colors[i], alpha=0.35, lw=0)
            ax.text(0.5 * (s0 + s1) * 100, ax.get_ylim()[1] * 0.97, str(i + 1), ha="center", va="top", fontsize=8)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def specimen_figure(path, positions, radius, values=None, cracks=None, title="", cmap="viridis", label="",
                    categorical=False, crack_color="mode"):  # fmt: skip
    """Balls as disks coloured by ``values`` (N,), cracks (dict x, y, angle_deg, length, mode) as segments."""
    pos = np.asarray(positions)
    r = np.asarray(radius)
    w = pos[:, 0].max() - pos[:, 0].min() + 2 * r.max()
    h = pos[:, 1].max() - pos[:, 1].min() + 2 * r.max()
    fig, ax = plt.subplots(figsize=(min(12.0, max(2.5, 6.0 * w / h)) + 1.6, 6.5))
    vals = np.zeros(len(r)) if values is None else np.asarray(values, float)
    if categorical:
        rng = np.random.default_rng(0)
        ids = np.unique(vals.astype(np.int64), return_inverse=True)[1]
        palette = rng.permutation(max(ids.max() + 1, 1)) % 20
        vals = palette[ids]
        cmap = "tab20"
    coll = EllipseCollection(2 * r, 2 * r, np.zeros(len(r)), units="xy", offsets=pos, offset_transform=ax.transData,
                             cmap=cmap, linewidths=0)  # fmt: skip
    coll.set_array(vals)
    ax.add_collection(coll)
    if not categorical and values is not None:
        fig.colorbar(coll, ax=ax, shrink=0.7, label=label)
    if cracks is not None and len(cracks["x"]):
        ang = np.radians(np.asarray(cracks["angle_deg"]))
        half = 0.5 * np.asarray(cracks["length"])
        c = np.column_stack([cracks["x"], cracks["y"]])
        d = np.column_stack([np.cos(ang) * half, np.sin(ang) * half])
        segs = np.stack([c - d, c + d], axis=1)
        if crack_color == "mode":
            col = np.where(np.asarray(cracks["mode"]) == 1, "red", "black")
        else:
            col = "black"
        ax.add_collection(LineCollection(segs, colors=col, linewidths=0.8))
    ax.set_xlim(pos[:, 0].min() - r.max(), pos[:, 0].max() + r.max())
    ax.set_ylim(pos[:, 1].min() - r.max(), pos[:, 1].max() + r.max())
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def rosette_figure(path, angle_deg, modes=None, bins=18, title="crack orientations"):
    """Polar histogram of crack orientations in [0, 180) degrees, mirrored to a full rose."""
    fig = plt.figure(figsize=(4.2, 4.2))
    ax = fig.add_subplot(projection="polar")
    a = np.asarray(angle_deg, float) % 180.0
    edges = np.linspace(0, 180, bins + 1)
    width = np.radians(180 / bins)
    groups = [(a, "all", "gray")] if modes is None else [
        (a[np.asarray(modes) == 1], "tension", "red"), (a[np.asarray(modes) == 2], "shear", "black")]  # fmt: skip
    bottom = np.zeros(bins)
    for sub, lab, col in groups:
        hist = np.histogram(sub, edges)[0]
        for off in (0.0, np.pi):
            ax.bar(np.radians(edges[:-1]) + off + width / 2, hist, width=width, bottom=bottom, color=col, alpha=0.7,
                   label=lab if off == 0 else None, edgecolor="white", lw=0.5)  # fmt: skip
        bottom = bottom + hist
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
