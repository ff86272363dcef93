"""The analysis of a lab test: a function of its record (docs/labtests.md, "Macro properties", "Damage").

:func:`analyze` reads a :class:`~rockdem.io.records.TestRecord` (series, crack records,
geometry, the end snapshot) and returns the macro properties of the test curve and of
the measurement circle, the crack-development stages, the fragments at the end, the
crack-orientation rosettes, the quasi-static checks and the test's summary.
"""

import math

import numpy as np

from ..analysis.damage import STAGE_NAMES, TENSION_STAGE_NAMES, crack_counts, crack_stages, rosette
from ..analysis.fragments import fragments
from ..analysis.macro import macro_properties
from ..state import MODE_SHEAR, MODE_SJ_SHEAR, MODE_SJ_TENSION, MODE_TENSION


def crack_strain(series, times, column="strain_axial"):
    """The series ``column`` interpolated at each crack record's time (the strain of the test at the crack)."""
    return np.interp(np.asarray(times, float), np.asarray(series["time"], float), np.asarray(series[column], float))


def _nanmax(x):
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(x.max()) if x.size else math.nan


def analyze(rec, bond_a, bond_b, summary):
    """The analysis of ``rec`` (a finished or stopped test); ``bond_a``, ``bond_b``: the joint pairs.

    ``summary(analysis, rec) -> dict`` is the test's own result dict (its ``--json``).
    Returns {"macro", "macro_circle" (MacroProperties), "stages" (list of dicts),
    "fragments" (Fragments), "rosette" ({"all", "tension", "shear", "edges_deg"}),
    "checks" (dict), "crack_counts_check" (bool), "summary" (dict)}.
    """
    s, cracks, g = rec.series, rec.cracks, rec.geometry
    first_t = cracks["time"][:1]
    props = macro_properties(s["strain_axial"], s["stress_axial"], s.get("strain_lateral"),
                             crack_strain=crack_strain(s, first_t))  # fmt: skip
    circle = macro_properties(s["strain_circle_axial"], s["stress_circle_axial"], s["strain_circle_lateral"],
                              crack_strain=crack_strain(s, first_t, "strain_circle_axial"),
                              window_index=props.window_indices)  # fmt: skip
    names = TENSION_STAGE_NAMES if rec.test == "tension" else STAGE_NAMES
    stages = crack_stages(s["strain_axial"], s["stress_axial"], s["cracks_total"], props, names=names)
    end = rec.snapshot("end")
    frag = fragments(len(g["pos0"]), bond_a, bond_b, end["bonded_elements"], g["eligible"])
    ros = {}
    for name, sel in (("all", slice(None)), ("tension", cracks["mode"] == MODE_TENSION),
                      ("shear", cracks["mode"] == MODE_SHEAR)):  # fmt: skip
        edges, counts = rosette(cracks["angle_deg"][sel])
        ros[name] = counts
    ros["edges_deg"] = edges
    ip = props.peak_index
    pre = np.arange(ip + 1)
    loaded = pre[s["stress_axial"][pre] >= 0.1 * props.peak] if props.peak > 0 else pre
    checks = {
        "max_step_strain_rate": float(np.max(s["step_strain_rate"])),
        "quasi_static_limit": rec.geometry["quasi_static_limit"],
        "max_energy_ratio_pre_peak": _nanmax(s["energy_ratio"][loaded]),
        "max_force_mismatch_pre_peak": _nanmax(s["force_mismatch"][loaded]),
        "stop_reason": rec.state["stop_reason"],
    }
    modes = (MODE_TENSION, MODE_SHEAR, MODE_SJ_TENSION, MODE_SJ_SHEAR)  # every kind counts in cracks_total
    counts = crack_counts(cracks["step"], cracks["mode"], s["step"], modes=modes)
    out = {
        "macro": props,
        "macro_circle": circle,
        "stages": stages,
        "fragments": frag,
        "rosette": ros,
        "checks": checks,
        "crack_counts_check": bool(np.array_equal(sum(counts[m] for m in modes), s["cracks_total"])),
    }
    out["summary"] = summary(out, rec)
    return out
