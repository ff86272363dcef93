"""The run viewer: one self-contained HTML page (``RUN_report/viewer.html``) to scrub or play
through a lab test's snapshots (docs/report-and-vtk.md, "The run viewer").

    from rockdem.plot.report import read_report_data
    from rockdem.plot.viewer import write_viewer
    write_viewer(read_report_data("ucs.h5"), "ucs_report")     # -> ucs_report/viewer.html

The page draws the specimen (balls as disks, plain or coloured by fragment or principal
stress) with the cracks formed up to the snapshot (red tension, black shear), and two
curves (stress-strain, crack counts) with a cursor at the snapshot. Hovering a ball or a
crack shows its data. Everything is inside the page: the data as base64 typed arrays
(float32 positions in mm and stresses in MPa, int16/int32 fragment ids), the viewer's
script and the charting library uPlot (MIT licence, vendored in ``plot/assets``; see
``assets/uPlot.LICENSE``). No server, no network.
"""

import base64
import html
import json
from importlib import resources
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_text
from .labtest import MODE_COLORS, fragment_colors

ASSETS = resources.files(__package__) / "assets"
UPLOT_VERSION = "1.6.32"
STRESS_COLORS = 64  # entries of the stress colour tables


def _b64(arr, dtype):
    """{"dtype": name, "b64": base64 of the little-endian bytes} (the page decodes it into a typed array)."""
    a = np.ascontiguousarray(np.asarray(arr), dtype=np.dtype(dtype).newbyteorder("<"))
    return {"dtype": np.dtype(dtype).name, "b64": base64.b64encode(a.tobytes()).decode("ascii")}


def _hex(rgba):
    r, g, b = (int(round(255 * float(c))) for c in rgba[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


def _cmap(name, n=STRESS_COLORS):
    import matplotlib

    cm = matplotlib.colormaps[name]
    return [_hex(cm(i / (n - 1))) for i in range(n)]


def stress_scale(values):
    """Colour scale of a stress map [MPa] over all snapshots: {"lo", "hi", "center", "colors"}.

    Limits at the 1st and 99th percentiles; centred on zero with blue (tension) to red
    (compression) when both signs occur (``center`` 0), else a one-sided ramp (``center`` None);
    a sign within 2% of the other's range counts as absent (clamped to zero).
    """
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if not v.size:
        return {"lo": -1.0, "hi": 1.0, "center": 0.0, "colors": _cmap("RdBu_r")}
    lo, hi = (float(x) for x in np.percentile(v, [1, 99]))
    if lo < 0 < hi and min(-lo, hi) < 0.02 * max(-lo, hi):  # a sliver of the other sign: one-sided
        lo, hi = (lo, 0.0) if -lo > hi else (0.0, hi)
    if hi <= lo:
        lo, hi = lo - 1e-9 - abs(lo) * 0.01, hi + 1e-9 + abs(hi) * 0.01
    if lo < 0 < hi:
        return {"lo": lo, "hi": hi, "center": 0.0, "colors": _cmap("RdBu_r")}
    if lo >= 0:
        return {"lo": 0.0 if lo < 0.2 * hi else lo, "hi": hi, "center": None, "colors": _cmap("Reds")}
    return {"lo": lo, "hi": 0.0 if hi > 0.2 * lo else hi, "center": None, "colors": _cmap("Blues_r")}


def _principals(snap):
    """(sigma_1, sigma_3) [Pa] compression positive, or None (as the report's principal-stress map)."""
    if "principal_min" in snap and "principal_max" in snap:
        return -np.asarray(snap["principal_min"], float), -np.asarray(snap["principal_max"], float)
    if "ball_stress" in snap:
        bs = np.asarray(snap["ball_stress"], float)
        c = 0.5 * (bs[:, 0] + bs[:, 1])
        r = np.hypot(0.5 * (bs[:, 0] - bs[:, 1]), bs[:, 2])
        return -(c - r), -(c + r)
    return None


def _ordered_snapshots(snaps):
    """The snapshots in step order (a stable sort: two at one step keep the order they were taken in)."""
    return sorted(snaps, key=lambda s: int(s["attrs"].get("step", 0)))


STRESS_LABELS = {"ucs": "axial stress [MPa] (compression positive)",
                 "tension": "tensile stress [MPa] (circle, tension positive)"}  # fmt: skip


def viewer_data(d):
    """The page's data (a JSON-ready dict) from the run data of :func:`rockdem.plot.report.read_report_data`.

    Arrays are base64 typed arrays (see :func:`_b64`): ``radius`` [mm] (N,), ``positions``
    [mm] (S, N, 2), ``fragment`` (S, N) (-1 never bonded), ``sigma_1`` / ``sigma_3`` [MPa]
    (S, N) compression positive where the run file has ball stresses; cracks in step order
    (x, y [mm], angle [deg], length [mm], mode 1 tension / 2 shear, step); the series
    (strain [%], stress [MPa], crack counts), one row per sample.
    """
    snaps = _ordered_snapshots(d.get("snapshot_list") or list(d["snapshots"].values()))
    if not snaps:
        raise ValueError("the run file has no snapshots to view")
    radius = np.asarray(d["specimen"]["radius"], float)
    n = len(radius)
    s = d["series"]
    test = d["attrs"].get("test", "")
    nsamp = len(s.get("step", []))

    def at(name, k):
        return float(s[name][k]) if name in s and 0 <= k < nsamp else None

    meta, walls = [], []
    for snap in snaps:
        a = snap["attrs"]
        k = int(a.get("sample", -1))
        strain, stress = at("strain_axial", k), at("stress_axial", k)
        meta.append({"label": str(a.get("label", "")), "step": int(a.get("step", 0)), "time": float(a.get("time", 0)),
                     "sample": k, "strain_pct": None if strain is None else strain * 100,
                     "stress_mpa": None if stress is None else stress * 1e-6})  # fmt: skip
        w = []
        if "walls_p0" in snap and len(snap["walls_p0"]):
            p0 = np.asarray(snap["walls_p0"], float).reshape(-1, 2) * 1e3
            p1 = np.asarray(snap["walls_p1"], float).reshape(-1, 2) * 1e3
            w = np.column_stack([p0, p1]).round(6).tolist()
        walls.append(w)
    pos = np.stack([np.asarray(sn["positions"], float).reshape(n, 2) for sn in snaps]) * 1e3
    frag = np.stack([np.asarray(sn.get("fragment_id", np.zeros(n)), np.int64) for sn in snaps])
    out = {
        "test": test, "title": f"rockdem {test} run: {d['path'].name}", "n_balls": n, "n_snapshots": len(snaps),
        "snapshots": meta, "walls": walls, "radius": _b64(radius * 1e3, "f4"), "positions": _b64(pos, "f4"),
        "fragment": _b64(frag, "i2" if frag.size == 0 or (frag.min() >= -1 and frag.max() < 32767) else "i4"),
        "fragment_colors": [_hex(c) for c in fragment_colors(np.arange(40))], "fragment_never": "#ededed",
        "mode_colors": {str(k): v for k, v in MODE_COLORS.items()},
        "stress_label": STRESS_LABELS.get(test, "stress [MPa]"),
    }  # fmt: skip
    sig = [_principals(sn) for sn in snaps]
    if all(x is not None for x in sig):
        for j, name in ((0, "sigma_1"), (1, "sigma_3")):
            arr = np.stack([x[j] for x in sig]) * 1e-6
            out[name] = _b64(arr, "f4")
            out[name + "_scale"] = stress_scale(arr)
    g = d.get("geometry", {})
    if "grip_top" in g and "grip_bottom" in g:
        grip = np.zeros(n, np.uint8)
        grip[np.concatenate([g["grip_top"], g["grip_bottom"]]).astype(np.int64)] = 1
        out["grip"] = _b64(grip, "u1")
    cr = d.get("cracks") or {}
    if cr and "x" in cr and len(cr["x"]):
        order = np.argsort(np.asarray(cr.get("step", np.zeros(len(cr["x"]))), np.int64), kind="stable")
        out["cracks"] = {"count": int(len(order)),
                         "x": _b64(np.asarray(cr["x"], float)[order] * 1e3, "f4"),
                         "y": _b64(np.asarray(cr["y"], float)[order] * 1e3, "f4"),
                         "angle": _b64(np.asarray(cr["angle_deg"], float)[order], "f4"),
                         "length": _b64(np.asarray(cr["length"], float)[order] * 1e3, "f4"),
                         "mode": _b64(np.asarray(cr["mode"])[order], "u1"),
                         "step": _b64(np.asarray(cr["step"])[order], "i4")}  # fmt: skip
    else:
        out["cracks"] = {"count": 0}
    ser = {}
    if "strain_axial" in s and "stress_axial" in s:
        ser["strain_pct"] = _b64(np.asarray(s["strain_axial"], float) * 100, "f4")
        ser["stress_mpa"] = _b64(np.asarray(s["stress_axial"], float) * 1e-6, "f4")
        for k in ("cracks_total", "cracks_tension", "cracks_shear"):
            if k in s:
                ser[k] = _b64(s[k], "i4")
    out["series"] = ser
    return out


def _asset(name):
    return (ASSETS / name).read_text(encoding="utf-8")


def _script_json(obj):
    """JSON safe inside a <script> element."""
    return json.dumps(obj, separators=(",", ":")).replace("</", "<\\/")


def viewer_html(data, report_link="index.html"):
    """The page's text for the data of :func:`viewer_data`."""
    title = html.escape(data["title"])
    link = f'<a href="{html.escape(report_link)}">report</a> · ' if report_link else ""
    return f"""<!doctype html><html lang="en"><head><meta charset="utf-8"><title>{title} (viewer)</title>
<meta name="viewport" content="width=device-width, initial-scale=1"><link rel="icon" href="data:,">
<style>{_asset("uPlot.min.css")}</style><style>{_asset("viewer.css")}</style></head><body>
<header><h1>{title}</h1><span class="nav">{link}snapshots drawn from the run file; hover a ball or a crack;
wheel to zoom, drag to pan, double-click to reset</span></header>
<div id="controls"><button id="play" type="button" title="play / pause (space)">&#9654; play</button>
<input id="scrub" type="range" min="0" max="0" value="0" step="1" aria-label="snapshot">
<span id="snap-label" data-step="">loading ...</span></div>
<div id="options"><label>colour <select id="colour"><option value="plain">plain (cracks stand out)</option>
<option value="fragment">fragment id</option></select></label>
<label><input id="show-cracks" type="checkbox" checked> cracks</label>
<label>speed <select id="fps"><option value="2">2 /s</option><option value="5" selected>5 /s</option>
<option value="10">10 /s</option><option value="25">25 /s</option></select></label>
<span id="legend"></span></div>
<main><section id="view"><canvas id="specimen" data-index="" data-step=""></canvas><div id="tip" hidden></div>
</section><section id="charts"><div id="chart-stress"></div><div id="chart-cracks"></div>
<p class="note">Click a curve to jump to the nearest snapshot. Cursor: the shown snapshot.</p></section></main>
<script>{_asset("uPlot.iife.min.js")}</script>
<script type="application/json" id="rockdem-data">{_script_json(data)}</script>
<script>{_asset("viewer.js")}</script>
</body></html>
"""


def write_viewer(d, out_dir, name="viewer.html"):
    """Write the viewer of the run data ``d`` (:func:`rockdem.plot.report.read_report_data`) into ``out_dir``;
    returns its path."""
    path = Path(out_dir) / name
    atomic_write_text(path, viewer_html(viewer_data(d)))
    return path
