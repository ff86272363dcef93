"""The report of one lab-test run file: an HTML page with the figures of
docs/report-and-vtk.md and tables of the results and parameters.

    from rockdem.plot.report import write_run_report
    out = write_run_report("ucs.h5")            # -> ucs_report/index.html + PNGs + viewer.html
    out["html"], out["figures"], out["viewer"]  # paths

Figures (PNG, in the report folder):

- ``stress_strain.png``: the test's stress-strain curve (loading sense positive),
  the cumulative crack count by mode on a second axis, the five crack-development
  stages shaded and numbered, the peak marked;
- ``crack_stresses.png`` (compression): axial stress against the axial, lateral and
  volumetric strains with sigma_ci, sigma_cd and the UCS drawn (their definitions);
- ``specimen_cracks.png``: the specimen at the end of the test with every crack as
  an element-long segment along its interface (red tension, black shear);
- ``fragments.png``: the end state, each fragment its own colour (legend: sizes);
- ``principal_stress.png``: per-ball maximum and minimum principal stress at the
  peak, **compression positive** (sigma_1 >= sigma_3, sigma_1 the most compressive);
- ``rosette.png``: polar histogram of crack orientations by mode;
- ``specimen_radius.png``: the packing at the start coloured by radius;
- ``specimen_phase.png``: coloured by phase (only for specimens with more than one phase;
  the phases come from /specimen/phase, or from the specimen file the run names).

Beside them, ``thumbnail.png`` (the end state, small: the study dashboard's) and ``viewer.html``:
the interactive run viewer (:mod:`rockdem.plot.viewer`), linked
from the page.

Everything is read from the run file (docs/run-file.md) by rockdem.io.runfile.read_run. Per-ball stresses
come from the snapshot's ``ball_stress``; a run file without it gets them from the
snapshot's joint and contact forces (:func:`ball_stress_from_forces`).
"""

import html
import math
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_text
from ..io.runfile import read_run
from ..io.vtk import specimen_phase
from . import labtest as F
from .viewer import write_viewer

FIGURES = ("stress_strain", "specimen_cracks", "fragments", "principal_stress", "rosette", "specimen_radius")
TEST_FIGURES = {"ucs": ("crack_stresses",)}  # a test's own figures, besides FIGURES


# ------------------------------------------------------------------ reading
def _stages(analysis):
    """The stages as {field: array} (stage, present, strain_start, ...), and their names."""
    stages = (analysis or {}).get("stages") or []
    if not stages:
        return {}, None
    keys = [k for k in stages[0] if k != "name"]
    return {k: np.asarray([st[k] for st in stages]) for k in keys}, [st.get("name", "") for st in stages]


def read_report_data(path):
    """Everything the report draws, from a run file (raises RunFileError for a missing/foreign file)."""
    return report_data(read_run(path), path)


def report_data(rec, path=None):
    """Everything the report draws, from a :class:`~rockdem.io.records.RunRecord` (a run file's, or a job's
    ``record()`` in memory); ``path`` names it on the pages."""
    path = path if path is not None else f"{rec.test}-run (in memory)"
    main = rec.main
    stages, names = _stages(main.analysis)
    sp = rec.specimen
    d = {
        "path": Path(path),
        "status": rec.status,
        "attrs": {"test": rec.test, **{k: rec.info.get(k) for k in ("seed", "specimen_path", "specimen_hash",
                                                                      "code_version", "created_utc")
                                         if rec.info.get(k) is not None}},
        "summary": rec.summary,
        "warnings": rec.warnings,
        "info": rec.info,
        "series": main.series,
        "cracks": main.cracks,
        "specimen": {k: v for k, v in sp.items() if isinstance(v, np.ndarray)},
        "specimen_attrs": {k: v for k, v in sp.items() if not isinstance(v, np.ndarray)},
        "parameters": main.parameters,
        "material": main.material,
        "flat_joint": rec.flat_joint,
        "geometry": {k: v for k, v in main.geometry.items() if isinstance(v, np.ndarray)},
        "stages": stages,
        "stage_names": names,
        "fragments": (main.analysis or {}).get("fragments", {}),
        "checks": (main.analysis or {}).get("checks", {}),
        "labels": main.labels,
        "phase": specimen_phase(rec),
    }
    d["snapshot_list"] = list(main.snapshots)  # all of them, in the order taken (the viewer's)
    by_label = {s["attrs"]["label"]: s for s in main.snapshots}
    d["snapshots"] = {lab: by_label[lab] for lab in ("start", "peak", "end") if lab in by_label}
    if main.snapshots and "end" not in d["snapshots"]:  # a checkpoint file: the latest snapshot stands for "end"
        d["snapshots"]["end"] = main.snapshots[-1]
    return d


# ------------------------------------------------------------------ per-ball stress
def ball_stress_from_forces(positions, radius, bond_a, bond_b, bond_force, contact_a=None, contact_b=None,
                            contact_force=None):  # fmt: skip
    """Per-ball stress (N, 3) = xx, yy, xy [Pa], **tension positive**, from a snapshot's forces.

    sigma_i = sym( sum over the ball's contacts of (x_c - x_i) (x) F_i ) / (pi R_i^2 t), t = 1 m;
    F on ball b of each joint/contact is given (on a it is -F); the contact point x_c lies
    on the centre line at R_a + g/2 from a (g the gap). Wall contacts are not in the run
    file's snapshots, so balls touching a platen miss that term here (the engine's own
    ``ball_stress`` includes it).
    """
    pos = np.asarray(positions, float)
    r = np.asarray(radius, float)
    n = len(r)
    s = np.zeros((n, 2, 2))
    fams = [(bond_a, bond_b, bond_force)]
    if contact_a is not None and len(contact_a):
        fams.append((contact_a, contact_b, contact_force))
    for a, b, fb in fams:
        a = np.asarray(a, np.int64)
        b = np.asarray(b, np.int64)
        fb = np.asarray(fb, float).reshape(-1, 2)[:, :2]
        if not len(a):
            continue
        L = pos[b] - pos[a]
        d = np.hypot(L[:, 0], L[:, 1])
        d = np.where(d > 0, d, 1.0)
        gc = d - r[a] - r[b]
        oa = ((r[a] + 0.5 * gc) / d)[:, None] * L  # a -> contact point
        ob = -((r[b] + 0.5 * gc) / d)[:, None] * L  # b -> contact point
        np.add.at(s, a, -oa[:, :, None] * fb[:, None, :])
        np.add.at(s, b, ob[:, :, None] * fb[:, None, :])
    s /= (np.pi * r**2)[:, None, None]
    s = 0.5 * (s + np.swapaxes(s, 1, 2))
    return np.column_stack([s[:, 0, 0], s[:, 1, 1], s[:, 0, 1]])


def principal(ball_stress):
    """(s_max, s_min) of (N, 3) xx, yy, xy stresses, in the convention of the input."""
    bs = np.asarray(ball_stress, float)
    c = 0.5 * (bs[:, 0] + bs[:, 1])
    rr = np.hypot(0.5 * (bs[:, 0] - bs[:, 1]), bs[:, 2])
    return c + rr, c - rr


def compression_positive_principals(snap, radius, bond_a, bond_b):
    """(sigma_1, sigma_3) per ball, compression positive (sigma_1 >= sigma_3), and where they came from."""
    if "principal_max" in snap and "principal_min" in snap:
        return -np.asarray(snap["principal_min"]), -np.asarray(snap["principal_max"]), "run file (ball_stress)"
    if "ball_stress" in snap:
        smax, smin = principal(snap["ball_stress"])
        return -smin, -smax, "run file (ball_stress)"
    bs = ball_stress_from_forces(snap["positions"], radius, bond_a, bond_b, snap["bond_force"],
                                 snap.get("contact_a"), snap.get("contact_b"), snap.get("contact_force"))  # fmt: skip
    smax, smin = principal(bs)
    return -smin, -smax, "computed from the snapshot's joint and contact forces (wall contacts not included)"


# ------------------------------------------------------------------ figures
def _cracks_until(cracks, step=None):
    if not cracks or "x" not in cracks:
        return None
    if step is None or "step" not in cracks:
        return cracks
    keep = np.asarray(cracks["step"]) < step  # a crack at step s happened in step s + 1
    return {k: np.asarray(v)[keep] for k, v in cracks.items() if np.ndim(v) == 1 and len(v) == len(keep)}


def _walls(snap):
    if "walls_p0" in snap and len(snap["walls_p0"]):
        return snap["walls_p0"], snap["walls_p1"]
    return None


def _test_name(d):
    return {"ucs": "unconfined compression", "tension": "direct tension", "brazilian": "Brazilian (splitting)",
            "biaxial": "biaxial (confined) compression"}.get(d["attrs"].get("test"), "lab test")


def _stress_strain(d):
    test = d["attrs"].get("test", "")
    s, summ = d["series"], d["summary"] or {}
    if "strain_axial" not in s or "stress_axial" not in s:
        return None
    st = d["stages"]
    stages = None
    if st and "strain_start" in st:
        present = st.get("present", np.ones(len(st["strain_start"]), bool))
        stages = [(float(a), float(b)) if p else (None, None)
                  for a, b, p in zip(st["strain_start"], st["strain_end"], present)]  # fmt: skip
    peak_key = {"ucs": "ucs_pa", "brazilian": "brazilian_pa",
                "biaxial": "peak_deviatoric_pa"}.get(test, "tensile_pa")  # fmt: skip
    peak = None
    if summ.get(peak_key) is not None and summ.get("strain_at_peak") is not None:
        peak = (summ["strain_at_peak"], summ[peak_key])
    label = {"ucs": "axial stress [MPa] (compression positive)",
             "tension": "tensile stress [MPa] (circle $\\sigma_{yy}$, tension positive)",
             "brazilian": "splitting tensile stress $2F/(\\pi D t)$ [MPa]",
             "biaxial": "deviatoric stress $q = \\sigma_1 - \\sigma_3$ [MPa]"}.get(test, "stress [MPa]")
    extra = []
    if test == "tension" and "stress_grip" in s:
        extra.append((s["strain_axial"], s["stress_grip"], "grip force / W"))
    elif test == "ucs" and "stress_circle_axial" in s:
        extra.append((s["strain_axial"], s["stress_circle_axial"], "measurement circle"))
    elif test == "brazilian" and "stress_circle_xx" in s:
        extra.append((s["strain_axial"], s["stress_circle_xx"], "centre circle $\\sigma_{xx}$"))
    elif test == "biaxial" and "stress_lateral" in s:
        extra.append((s["strain_axial"], s["stress_lateral"], "lateral wall stress $\\sigma_3$"))
    fig = F.stress_strain_plot(s["strain_axial"], s["stress_axial"], s.get("cracks_tension"), s.get("cracks_shear"),
                               stages, title=f"{_test_name(d)}: stress, cracks and crack-development stages",
                               stress_label=label, peak=peak, stage_names=d["stage_names"], extra=extra,
                               strain_label={"brazilian": "platen approach / D [%]"}.get(test, "axial strain [%]"))  # fmt: skip
    return fig, ("Stress against axial strain (black, left axis; loading sense positive; grey: "
                 "the cross-check: the measurement circle's axial stress for ucs, the grip "
                 "force over W for tension, the centre circle's sigma_xx for brazilian (against the "
                 "platen approach / D), the measured lateral stress sigma_3 for biaxial (the black "
                 "curve being q = sigma_1 - sigma_3)) with the cumulative crack count on the right axis "
                 "(all, tension, shear). Shaded bands: the crack-development stages ("
                 + ", ".join(f"{i + 1} {n}" for i, n in enumerate(d["stage_names"] or F.STAGE_NAMES))
                 + "); an absent stage has no band. Red dot: the peak.")  # fmt: skip


def _crack_stresses(d):
    """Compression only: the strains that define sigma_ci and sigma_cd."""
    s, summ = d["series"], d["summary"] or {}
    if d["attrs"].get("test") != "ucs" or not {"strain_axial", "strain_lateral", "stress_axial"} <= set(s):
        return None
    fig = F.crack_stress_plot(s["strain_axial"], s["strain_lateral"], s["stress_axial"], summ.get("sigma_ci_pa"),
                              summ.get("sigma_cd_pa"), summ.get("ucs_pa"))  # fmt: skip
    return fig, ("Axial stress against the axial (black), lateral (blue) and volumetric (green) strain, compression "
                 "positive. sigma_ci: the stress at the first crack. sigma_cd: the crack damage stress, where the "
                 "volumetric strain reverses (the green dot, the specimen starts to dilate) or, without a reversal "
                 "before the peak, where the curve leaves its linear fit; it is also the bound between stages 2 "
                 "and 3 of the stress-strain figure.")  # fmt: skip


def _end(d):
    """(end snapshot, its label, the cracks up to it) or None."""
    end = d["snapshots"].get("end")
    if end is None or d["specimen"].get("radius") is None:
        return None
    cracks = d["cracks"] if d["cracks"] else None
    lab = end["attrs"].get("label", "end")
    return end, lab, cracks if lab == "end" else _cracks_until(cracks, end["attrs"].get("step"))


def _joint_lines(d, positions):
    """(fracture traces (M, 4) or None, smooth-joint contacts centre to centre (S, 2, 2) or None) of a run."""
    sp = d["specimen"]
    frac = sp.get("fracture_segments")
    frac = np.asarray(frac, float).reshape(-1, 4) if frac is not None and len(frac) else None
    sa, sb = sp.get("smooth_a"), sp.get("smooth_b")
    if sa is None or not len(sa):
        return frac, None
    pos = np.asarray(positions, float)
    return frac, np.stack([pos[np.asarray(sa, np.int64)], pos[np.asarray(sb, np.int64)]], axis=1)


def _specimen_joints(d):
    start, radius = d["snapshots"].get("start"), d["specimen"].get("radius")
    if start is None or radius is None:
        return None
    frac, smooth = _joint_lines(d, start["positions"])
    if frac is None and smooth is None:
        return None
    nf, ns = 0 if frac is None else len(frac), 0 if smooth is None else len(smooth)
    fig = F.specimen_plot(start["positions"], np.asarray(radius), None, walls=_walls(start), fractures=frac,
                          smooth_lines=smooth, title=f"joints: {nf} fractures, {ns} smooth-joint contacts")  # fmt: skip
    return fig, ("The jointed specimen at the start of the test: dashed blue lines, the fracture traces "
                 "(clipped to the specimen); green, the contacts they cross, which are smooth joints (their "
                 "forces act in the joint's frame, docs/model.md 2.3), drawn from centre to centre.")  # fmt: skip


def _specimen_cracks(d):
    got = _end(d)
    if got is None:
        return None
    end, lab, cr_end = got
    frac, _ = _joint_lines(d, end["positions"])
    when = "end of the test" if lab == "end" else f"latest snapshot ({lab})"
    ncr = 0 if cr_end is None else len(cr_end["x"])
    g = d["geometry"]
    grips = np.concatenate([g["grip_top"], g["grip_bottom"]]) if "grip_top" in g and "grip_bottom" in g else None
    fig = F.specimen_plot(end["positions"], d["specimen"]["radius"], None, cracks=cr_end, walls=_walls(end),
                          title=f"{when} (step {end['attrs'].get('step', '?')}): {ncr} cracks",
                          highlight=grips, fractures=frac)  # fmt: skip
    return fig, ("The specimen at the end of the test; each crack (a broken flat-joint "
                 "element) is drawn as an element-long segment along its interface, at the "
                 "position where it broke: red tension, black shear. Dark grey bars: platens "
                 "(ucs); darker balls: the grips (tension)."
                 + (" Dashed blue: the fracture traces (as placed); orange and blue segments: broken smooth "
                    "joints (tension, shear)." if frac is not None else ""))  # fmt: skip


def _fragments(d):
    got = _end(d)
    if got is None or "fragment_id" not in got[0]:
        return None
    end, lab, _ = got
    nfrag = int(np.unique(end["fragment_id"][end["fragment_id"] >= 0]).size)
    fig = F.specimen_plot(end["positions"], d["specimen"]["radius"], end["fragment_id"], categorical=True,
                          walls=_walls(end), title=f"fragments at the {lab}: {nfrag}")  # fmt: skip
    return fig, ("Fragments at the end of the test: connected groups of balls joined by joints "
                 "with at least one bonded element, each in its own colour (colours repeat "
                 "after 40 fragments); the legend gives the largest by size.")  # fmt: skip


def _principal_stress(d):
    radius = d["specimen"].get("radius")
    snap = d["snapshots"].get("peak") or d["snapshots"].get("end")
    if snap is None or radius is None:
        return None
    cracks = d["cracks"] if d["cracks"] else None
    s1, s3, source = compression_positive_principals(snap, radius, d["specimen"].get("bond_a", []),
                                                     d["specimen"].get("bond_b", []))  # fmt: skip
    lab = snap["attrs"].get("label", "")
    fig = F.principal_stress_plot(snap["positions"], radius, s1, s3,
                                  cracks=_cracks_until(cracks, snap["attrs"].get("step")), walls=_walls(snap),
                                  title=f"per-ball principal stresses at the {lab} (step "
                                        f"{snap['attrs'].get('step', '?')}), compression positive")  # fmt: skip
    return fig, (f"Per-ball principal stresses at the {lab}, compression positive: left the "
                 "maximum sigma_1 (the most compressive), right the minimum sigma_3. Ball "
                 "stress = sum over the ball's contacts of (contact point - centre) (x) force "
                 f"/ ball area (source: {source}). Colour limits: 1st-99th percentile; "
                 "zero-centred red (compression) / blue (tension) when both signs occur. "
                 "Black: the cracks up to that moment.")  # fmt: skip


def _rosette(d):
    cracks = d["cracks"] if d["cracks"] else None
    if cracks is None or "angle_deg" not in cracks:
        return None
    fig = F.rosette_plot(cracks["angle_deg"], cracks.get("mode"), title="crack orientations (interface direction)")
    return fig, ("Polar histogram of crack orientations (the broken interface's direction from the x "
                 "axis, counter-clockwise, 10-degree bins, mirrored), stacked by mode. Loading is "
                 "along y: axial splitting cracks in compression are near 90 degrees, tension "
                 "cracks in direct tension near 0.")  # fmt: skip


def _specimen_radius(d):
    start, radius = d["snapshots"].get("start"), d["specimen"].get("radius")
    if start is None or radius is None:
        return None
    fig = F.specimen_plot(start["positions"], np.asarray(radius), np.asarray(radius) * 1e3, label="radius [mm]",
                          walls=_walls(start), title=f"the specimen: {len(radius)} balls, "
                                                     f"{len(d['specimen'].get('bond_a', []))} flat joints")  # fmt: skip
    return fig, "The specimen at the start of the test, balls coloured by radius."


def _specimen_phase(d):
    start, radius, phase = d["snapshots"].get("start"), d["specimen"].get("radius"), d.get("phase")
    if start is None or radius is None or phase is None or len(np.unique(phase)) < 2:
        return None
    fig = F.specimen_plot(start["positions"], np.asarray(radius), phase, categorical=True, walls=_walls(start),
                          title="phases", legend_name="phase")  # fmt: skip
    return fig, "The specimen at the start of the test, balls coloured by phase."


# name: (builder of (Figure, caption) or None, PNG dpi)
BUILDERS = {"stress_strain": (_stress_strain, 120), "crack_stresses": (_crack_stresses, 120),
            "specimen_cracks": (_specimen_cracks, 130),
            "fragments": (_fragments, 130), "principal_stress": (_principal_stress, 120), "rosette": (_rosette, 120),
            "specimen_radius": (_specimen_radius, 130), "specimen_phase": (_specimen_phase, 130),
            "specimen_joints": (_specimen_joints, 130)}  # fmt: skip


def report_figure(d, name):
    """(matplotlib Figure, caption) of the report's figure ``name`` (one of BUILDERS) for run data ``d``;
    None where the run lacks what it shows (e.g. no snapshots)."""
    if name not in BUILDERS:
        raise ValueError(f"unknown figure {name!r}; known: {', '.join(BUILDERS)}")
    return BUILDERS[name][0](d)


def make_figures(d, out_dir):
    """Write the report's PNGs into ``out_dir``; returns {name: (path, caption)}."""
    figs = {}
    for name, (build, dpi) in BUILDERS.items():
        got = build(d)
        if got is not None:
            figs[name] = (F.save_png(got[0], Path(out_dir) / f"{name}.png", dpi), got[1])
    return figs


# ------------------------------------------------------------------ tables
SUMMARY_LABELS = {
    "ucs_pa": ("UCS (peak axial stress)", "MPa", 1e-6),
    "tensile_pa": ("tensile strength sigma_t (circle)", "MPa", 1e-6),
    "tensile_grip_pa": ("tensile strength from the grip force", "MPa", 1e-6),
    "young_pa": ("Young's modulus E (tangent at 50%, platens)", "GPa", 1e-9),
    "young_secant_pa": ("E secant at 50%", "GPa", 1e-9),
    "young_circle_pa": ("E from the measurement circle", "GPa", 1e-9),
    "poisson": ("Poisson's ratio nu (side balls)", "-", 1.0),
    "poisson_circle": ("nu from the measurement circle", "-", 1.0),
    "strain_at_peak": ("axial strain at the peak", "%", 100.0),
    "sigma_ci_pa": ("crack initiation stress sigma_ci", "MPa", 1e-6),
    "sigma_cd_pa": ("crack damage stress sigma_cd", "MPa", 1e-6),
    "cracks_tension": ("tension cracks", "", 1),
    "cracks_shear": ("shear cracks", "", 1),
    "fragments": ("fragments at the end", "", 1),
    "steps": ("time steps", "", 1),
    "seconds": ("wall-clock time", "s", 1.0),
    "max_step_strain_rate": ("max step strain rate 2 v dt / H0", "-", 1.0),
    "ucs_half_speed_pa": ("UCS at half speed", "MPa", 1e-6),
    "tensile_half_speed_pa": ("sigma_t at half speed", "MPa", 1e-6),
    "rate_change": ("rate check: change of the peak at half speed", "%", 100.0),
    "brazilian_pa": ("Brazilian tensile strength 2F/(pi D t)", "MPa", 1e-6),
    "force_peak_n": ("peak platen force (per m thickness)", "kN", 1e-3),
    "tensile_circle_pa": ("peak sigma_xx of the centre circle", "MPa", 1e-6),
    "confining_pa": ("confining stress sigma_3", "MPa", 1e-6),
    "peak_deviatoric_pa": ("peak deviatoric stress q = sigma_1 - sigma_3", "MPa", 1e-6),
    "sigma1_at_peak_pa": ("sigma_1 at the peak of q", "MPa", 1e-6),
    "sigma3_at_peak_pa": ("measured sigma_3 at the peak of q", "MPa", 1e-6),
    "lateral_stress_error_max": ("max |sigma_lateral / sigma_3 - 1|", "%", 100.0),
    "lateral_stress_error_pre_peak": ("the same up to the peak", "%", 100.0),
    "brazilian_half_speed_pa": ("Brazilian strength at half speed", "MPa", 1e-6),
    "peak_deviatoric_half_speed_pa": ("peak q at half speed", "MPa", 1e-6),
}

FJ_LABELS = {
    "fj_emod": ("effective modulus E*", "GPa", 1e-9), "fj_kratio": ("stiffness ratio kn/ks", "-", 1.0),
    "fj_ten": ("tensile strength", "MPa", 1e-6), "fj_coh": ("cohesion", "MPa", 1e-6),
    "fj_fa": ("friction angle", "deg", 1.0), "fj_fric": ("friction coefficient", "-", 1.0),
    "fj_nr": ("elements per joint", "", 1), "fj_rmul": ("radius multiplier", "-", 1.0),
}  # fmt: skip


def _num(v, scale=1.0, digits=4):
    if v is None:
        return "n/a"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)) and scale == 1:
        return f"{int(v):,d}"
    try:
        x = float(v) * scale
    except (TypeError, ValueError):
        return html.escape(str(v))
    if not math.isfinite(x):
        return "n/a"
    return f"{x:.{digits}g}"


def _table(rows, head=None, cls=""):
    out = [f'<table class="{cls}">']
    if head:
        out.append("<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>")
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def summary_rows(summary):
    rows = []
    for k, v in summary.items():
        lab, unit, scale = SUMMARY_LABELS.get(k, (k, "", 1.0))
        rows.append([html.escape(lab), _num(v, scale), html.escape(unit), f"<code>{html.escape(k)}</code>"])
    return rows


def _param_value(k, v):
    if k == "speed":
        return f"{float(v) * 1e3:.4g} mm/s"
    return _num(v)


def flat_joint_rows(fj):
    rows = []
    for k in sorted(fj, key=lambda k: list(FJ_LABELS).index(k) if k in FJ_LABELS else 99):
        v = np.asarray(fj[k])
        lab, unit, scale = FJ_LABELS.get(k, (k, "", 1.0))
        if not v.size:
            txt = "(no joints)"
        elif np.all(v == v.flat[0]):
            txt = _num(v.flat[0].item(), scale)
        else:
            txt = f"{_num(v.min().item(), scale)} - {_num(v.max().item(), scale)} (mean {_num(v.mean(), scale)})"
        rows.append([f"<code>{k}</code>", html.escape(lab), txt, html.escape(unit)])
    return rows


def stage_rows(st, names):
    rows = []
    if not st or "stage" not in st:
        return rows
    names = names or F.STAGE_NAMES
    for i in range(len(st["stage"])):
        present = bool(st["present"][i]) if "present" in st else True
        name = names[i] if i < len(names) else str(st["stage"][i])
        cells = [str(int(st["stage"][i])), html.escape(name), "yes" if present else "no"]
        for key, scale in (("strain_start", 100), ("strain_end", 100), ("stress_start", 1e-6),
                           ("stress_end", 1e-6), ("cracks_start", 1), ("cracks_end", 1)):  # fmt: skip
            cells.append(_num(st[key][i].item(), scale) if key in st and present else "")
        rows.append(cells)
    return rows


CSS = """p.viewer{background:#eef5fc;border:1px solid #c6dcf2;padding:0.5em 0.8em;font-size:14px}
body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1250px;color:#222;padding:0 1em}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:13px;margin:0.4em 0}td,th{border:1px solid #ccc;padding:3px 8px}
th{background:#f3f3f3}td:nth-child(2){text-align:right}table.left td{text-align:left}
figure{margin:0.8em 0}figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:13px;color:#444;max-width:900px}.warn{color:#a40}.grid{display:flex;flex-wrap:wrap;gap:2em}
code{font-size:12px}"""


def run_html(d, figs, out_dir):
    a = d["attrs"]
    summ = d["summary"] or {}
    title = f"rockdem {html.escape(str(a.get('test', '')))} run: {html.escape(d['path'].name)}"
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{title}</title><style>{CSS}</style>"
             f"</head><body><h1>{title}</h1>"]  # fmt: skip
    status = d["status"]
    parts.append(f"<p>{_test_name(d).capitalize()} test, run file <code>{html.escape(str(d['path']))}</code>, "
                 f"status <b>{html.escape(status)}</b>"
                 + (f", stopped by <b>{html.escape(str(d['checks'].get('stop_reason')))}</b>"
                    if d["checks"].get("stop_reason") else "")
                 + ". SI units in the file; the tables show MPa, GPa, mm/s and % where marked.</p>")  # fmt: skip
    if d.get("viewer"):
        n = len(d.get("snapshot_list") or ())
        parts.append(f"<p class='viewer'><a href='{html.escape(d['viewer'])}'><b>Open the interactive viewer</b></a>: "
                     f"scrub or play through the {n} snapshots (specimen, cracks by mode, fragments, stresses) "
                     "with a cursor on the stress-strain and crack-count curves; hover a ball or a crack for its "
                     "data. One self-contained page, no network needed.</p>")  # fmt: skip
    if status != "complete":
        parts.append("<p class='warn'>The run is not complete (a checkpoint): macro properties and stages are not "
                     "available yet; the figures show the state at the last checkpoint. "
                     f"<code>rockdem resume {html.escape(str(d['path']))}</code> finishes it.</p>")  # fmt: skip
    warnings = list(dict.fromkeys(str(w) for w in d["warnings"] or []))
    for w in warnings[:3]:
        parts.append(f"<p class='warn'>warning: {html.escape(w)}</p>")
    if len(warnings) > 3:
        parts.append(f"<p class='warn'>... and {len(warnings) - 3} more warnings (run file attribute "
                     "<code>warnings</code>)</p>")  # fmt: skip
    if summ:
        parts.append("<h2>Macro properties</h2>")
        parts.append(_table(summary_rows(summ), ["property", "value", "unit", "key"]))
    if d["stages"]:
        parts.append("<h2>Crack-development stages</h2>")
        parts.append(_table(stage_rows(d["stages"], d["stage_names"]),
                            ["stage", "name", "present", "strain from [%]", "to [%]", "stress from [MPa]",
                             "to [MPa]", "cracks from", "to"]))  # fmt: skip

    def fig(name):
        if name not in figs:
            return ""
        p, cap = figs[name]
        rel = Path(p).relative_to(out_dir).as_posix()
        return (f"<figure><img src='{html.escape(rel)}' alt='{name}'><figcaption>{html.escape(cap)}</figcaption>"
                "</figure>")

    parts.append("<h2>Stress, strain and cracks</h2>" + fig("stress_strain") + fig("crack_stresses"))
    parts.append("<h2>Cracks and fragments</h2><div class='grid'>" + fig("specimen_cracks") + fig("fragments")
                 + "</div>")  # fmt: skip
    parts.append("<h2>Principal stresses</h2>" + fig("principal_stress"))
    parts.append("<h2>Crack orientations and the packing</h2><div class='grid'>" + fig("rosette")
                 + fig("specimen_radius") + fig("specimen_phase") + fig("specimen_joints") + "</div>")  # fmt: skip
    fr = d["fragments"]
    if fr and "sizes" in fr:
        sizes = np.asarray(fr["sizes"])
        parts.append(f"<p>Fragments at the end: {len(sizes)}; sizes (balls, largest first): "
                     f"{html.escape(', '.join(str(int(x)) for x in sizes[:20]))}"
                     f"{' ...' if len(sizes) > 20 else ''}.</p>")  # fmt: skip
    parts.append("<h2>Parameters</h2><div class='grid'><div><h3>Test</h3>")
    parts.append(_table([[f"<code>{html.escape(k)}</code>", _param_value(k, v)]
                         for k, v in sorted(d["parameters"].items())], ["parameter", "value"]))  # fmt: skip
    parts.append("</div><div><h3>Flat joints (as used)</h3>")
    parts.append(_table(flat_joint_rows(d["flat_joint"]), ["name", "meaning", "value", "unit"]))
    if d["material"]:
        parts.append("<p>Overrides given for this run: "
                     + html.escape(", ".join(f"{k} = {v}" for k, v in d["material"].items())) + "</p>")  # fmt: skip
    parts.append("</div><div><h3>Specimen and provenance</h3>")
    sp, spa = d["specimen"], d["specimen_attrs"]
    rows = [["balls", _num(spa.get("n_balls"))], ["flat joints", _num(spa.get("n_bonds"))],
            ["width W [mm]", _num(spa.get("width"), 1e3)], ["height [mm]", _num(spa.get("height"), 1e3)],
            ["H0 [mm]", _num(spa.get("h0"), 1e3)]]  # fmt: skip
    if spa.get("n_smooth"):
        rows.append(["smooth joints", _num(spa.get("n_smooth"))])
    if "fracture_segments" in sp and len(sp["fracture_segments"]):
        rows.append(["fractures", _num(len(sp["fracture_segments"]))])
    if "radius" in sp and len(sp["radius"]):
        rows.append(["radius [mm]", f"{_num(sp['radius'].min(), 1e3)} - {_num(sp['radius'].max(), 1e3)}"])
    for k in ("seed", "specimen_path", "specimen_hash", "code_version", "created_utc"):
        if k in a:
            v = a[k]
            rows.append([k, html.escape(str(v))[:80] if k != "seed" else _num(v)])
    parts.append(_table(rows, ["", "value"], cls="left"))
    if d["checks"]:
        parts.append("<h3>Quasi-static checks</h3>")
        parts.append(_table([[f"<code>{html.escape(k)}</code>", _num(v) if not isinstance(v, str) else html.escape(v)]
                             for k, v in sorted(d["checks"].items())], ["check", "value"]))  # fmt: skip
    parts.append("</div></div>")
    parts.append("<p style='font-size:12px;color:#666'>Sign conventions: the stress-strain curve and the macro "
                 "properties are in the loading sense of the test (compression positive for ucs, tension positive "
                 "for tension); the principal-stress maps are compression positive; the run file's tensors "
                 "(ball_stress, circle_stress) are tension positive. See docs/report-and-vtk.md.</p>")  # fmt: skip
    parts.append("</body></html>\n")
    return "\n".join(parts)


def default_report_dir(run_path):
    """RUN_report next to RUN.h5."""
    p = Path(run_path)
    return p.with_name(p.stem + "_report")


def write_run_report(run_path, out_dir=None):
    """Write the report of one run file; returns {"html": path, "dir": path, "figures": {name: path}, ...}.

    Raises RunFileError (nothing written) if the file is missing or not a run file.
    """
    d = read_report_data(run_path)
    return write_report(d, Path(out_dir) if out_dir is not None else default_report_dir(run_path))


def write_thumbnail(d, out_dir):
    """``thumbnail.png``: the last snapshot with its cracks, small (the study dashboard's); None without one."""
    end = d["snapshots"].get("end")
    radius = d["specimen"].get("radius")
    if end is None or radius is None:
        return None
    cracks = d["cracks"] if d["cracks"] else None
    cr = cracks if end["attrs"].get("label") == "end" else _cracks_until(cracks, end["attrs"].get("step"))
    return F.specimen_thumbnail(Path(out_dir) / "thumbnail.png", end["positions"], radius, cr, _walls(end))


def write_report(d, out_dir):
    """Write the report of the run data ``d`` (:func:`read_report_data`) into ``out_dir``: index.html, the
    PNG figures and viewer.html (when the run has snapshots); returns the paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figs = make_figures(d, out_dir)
    thumb = write_thumbnail(d, out_dir)
    viewer = write_viewer(d, out_dir) if d.get("snapshot_list") else None
    page = out_dir / "index.html"
    atomic_write_text(page, run_html({**d, "viewer": viewer.name if viewer else None}, figs, out_dir))
    return {"html": page, "dir": out_dir, "figures": {k: v[0] for k, v in figs.items()}, "summary": d["summary"],
            "test": d["attrs"].get("test"), "viewer": viewer, "thumbnail": thumb}  # fmt: skip
