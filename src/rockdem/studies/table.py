"""The tables of a study (CSV, and Parquet when pandas is there), with units in every column name.

``results.csv``: one row per point (material and packing seed): the grid values, the
properties of each test (``ucs_pa``, ``young_pa``, ..., ``tensile_pa``), the validity of
the main ones (``*_valid``: the test reached the state that defines the number; if not,
``*_not_valid_because`` says why), each test's stop reason, status (``ucs_status``,
``tension_status``: ok, failed or missing; ``status``: all of them in one column, e.g.
"ucs:ok tension:failed"), run file and seconds. Properties a point's tests did not
produce are left empty. Brazilian and biaxial columns: ``brazilian_pa``, ``split_from_centre``;
``peak_deviatoric_pa``, ``sigma1_at_peak_pa``, ``sigma3_at_peak_pa`` (measured), ``biaxial_young_pa``,
``biaxial_poisson``, ``lateral_stress_error_pre_peak``, ... An envelope study adds each point's
fitted sigma_1 and residual (rockdem.studies.envelope.add_fit_columns).

``summary.csv``: one row per material: the grid values and, for each property, the mean,
the standard deviation (n - 1) and the count over the packing seeds whose value is valid
(``ucs_pa_mean``, ``ucs_pa_std``, ``ucs_pa_n``): the replicate spread that tells a trend
from packing scatter (docs/studies.md section 7).
"""

import csv
import io
import json
import math

import numpy as np

from ..genesis.config import ASSIGNMENT_KEYS, GENESIS_KEYS, PHASE_KEYS, SPECIMEN_KEYS, parse_gap
from ..genesis.fractures import FRACTURE_KEYS, SET_KEYS
from ..io.atomic import atomic_write_bytes, atomic_write_text
from ..labtests.params import TEST
from ..model.params import FLAT_JOINT, SMOOTH_JOINT
from .grid import kind_of

# summary key of each test -> table column
_UCS = {"ucs_pa": "ucs_pa", "young_pa": "young_pa", "young_secant_pa": "young_secant_pa", "poisson": "poisson",
        "young_circle_pa": "young_circle_pa", "poisson_circle": "poisson_circle",
        "young_elastic_pa": "young_elastic_pa", "poisson_elastic": "poisson_elastic",
        "strain_at_peak": "ucs_strain_at_peak", "sigma_ci_pa": "sigma_ci_pa", "sigma_cd_pa": "sigma_cd_pa",
        "cracks_tension": "ucs_cracks_tension", "cracks_shear": "ucs_cracks_shear", "fragments": "ucs_fragments"}
_TEN = {"tensile_pa": "tensile_pa", "tensile_grip_pa": "tensile_grip_pa", "strain_at_peak": "tension_strain_at_peak",
        "cracks_tension": "tension_cracks_tension", "cracks_shear": "tension_cracks_shear",
        "fragments": "tension_fragments"}  # fmt: skip
_BRA = {"brazilian_pa": "brazilian_pa", "force_peak_n": "brazilian_force_peak_n",
        "tensile_circle_pa": "brazilian_circle_pa", "split_from_centre": "split_from_centre",
        "strain_at_peak": "brazilian_strain_at_peak", "cracks_tension": "brazilian_cracks_tension",
        "cracks_shear": "brazilian_cracks_shear", "fragments": "brazilian_fragments"}  # fmt: skip
# biaxial: the confinement is the grid's (or fixed) ``confining_pa`` column; E and nu at confinement prefixed
_BIA = {"peak_deviatoric_pa": "peak_deviatoric_pa", "sigma1_at_peak_pa": "sigma1_at_peak_pa",
        "sigma3_at_peak_pa": "sigma3_at_peak_pa", "young_pa": "biaxial_young_pa", "poisson": "biaxial_poisson",
        "young_elastic_pa": "biaxial_young_elastic_pa", "poisson_elastic": "biaxial_poisson_elastic",
        "strain_at_peak": "biaxial_strain_at_peak", "volumetric_strain_at_peak": "volumetric_strain_at_peak",
        "dilatancy_onset_q_pa": "dilatancy_onset_q_pa", "lateral_stress_error_max": "lateral_stress_error_max",
        "lateral_stress_error_pre_peak": "lateral_stress_error_pre_peak",
        "lateral_stress_error_pre_peak_instant": "lateral_stress_error_pre_peak_instant",
        "consolidated": "consolidated",
        "cracks_tension": "biaxial_cracks_tension", "cracks_shear": "biaxial_cracks_shear",
        "fragments": "biaxial_fragments"}  # fmt: skip
MAPPINGS = {"ucs": _UCS, "tension": _TEN, "brazilian": _BRA, "biaxial": _BIA}
# properties whose validity gets a column (named after the property's column; the others share their test's
# stop reason)
VALIDITY = ("ucs_pa", "young_pa", "young_secant_pa", "poisson", "young_elastic_pa", "poisson_elastic", "sigma_cd_pa",
            "tensile_pa", "brazilian_pa", "peak_deviatoric_pa", "sigma1_at_peak_pa",
            "lateral_stress_error_pre_peak")  # fmt: skip
# properties the summary aggregates over seeds
AGGREGATED = ("ucs_pa", "tensile_pa", "ucs_over_tensile", "young_pa", "young_secant_pa", "poisson", "young_elastic_pa",
              "poisson_elastic", "young_circle_pa", "poisson_circle", "ucs_strain_at_peak", "tension_strain_at_peak",
              "sigma_ci_pa", "sigma_cd_pa", "brazilian_pa", "peak_deviatoric_pa", "sigma1_at_peak_pa",
              "biaxial_young_pa", "biaxial_poisson")  # fmt: skip
SUFFIX = {"pressure": "_pa", "speed": "_m_per_s", "angle": "_deg", "length": "_m", "density": "_kg_per_m3",
          "time": "_s", "stress_per_length": "_pa_per_m", "per_length": "_per_m"}  # fmt: skip


def _param(name):
    """The Param of a grid name (None for a genesis key without a unit, e.g. a phase name)."""
    kind = kind_of(name)
    if kind == "material":
        return FLAT_JOINT[name]
    if kind == "test":
        return TEST[name]
    last = name.split(".")[-1]
    head = name.split(".")[0]
    if head in ("fractures", "fracture_sets", "smooth_joint"):  # fractures.0.dip, fracture_sets.0.spacing, ...
        return {**SMOOTH_JOINT, **(FRACTURE_KEYS if head == "fractures" else SET_KEYS)}.get(last)
    table = ASSIGNMENT_KEYS if name.startswith("assignment.") else {**SPECIMEN_KEYS, **GENESIS_KEYS, **PHASE_KEYS}
    return table.get(last)


def gap_ratio_given(name, value):
    """Whether ``value`` of grid name ``name`` is an installation gap relative to the mean radius ("0.57R")."""
    return name == "gap" and isinstance(value, str) and value.strip().endswith("R")


def column(name, value=None):
    """The table column of a grid name, with its unit: fj_emod -> fj_emod_pa, assignment.angle -> assignment.angle_deg;
    ``gap`` -> gap_m, or gap_ratio when its values are ratios to R_mean (``value``: one of the grid's values)."""
    if gap_ratio_given(name, value):
        return "gap_ratio"
    p = _param(name)
    return name + SUFFIX.get(p.dimension if p is not None else None, "")


def grid_column(grid, name):
    """The table column of grid name ``name`` as ``grid`` gives it (gap_ratio when the grid's gaps are ratios)."""
    vals = grid.axes.get(name) or ([grid.fixed[name]] if name in grid.fixed else [None])
    return column(name, vals[0])


def si_value(name, value):
    """A grid value in SI (genesis values are kept as given in the grid: '0.2mm' -> 0.0002); lists as JSON text."""
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    if gap_ratio_given(name, value):
        return parse_gap(value)[1]
    p = _param(name)
    if kind_of(name) == "genesis" and p is not None and p.dimension is not None and not isinstance(value, bool):
        return p.parse(value)
    return value


def study_rows(study):
    """One row dict per point, in grid order (see the module docstring)."""
    results = study.results()
    rows = []
    for p in study.design.points():
        row = {"material": p.material, "seed": p.seed, **{column(k, v): si_value(k, v) for k, v in p.values.items()}}
        status = []
        for test in study.tests:
            r = results.get(f"{p.id}-{test}")
            if r is None:
                status.append(f"{test}:missing")
                row[f"{test}_status"] = "missing"
                continue
            row[f"{test}_status"] = r["status"]
            status.append(f"{test}:{r['status']}")
            if r["status"] == "ok":
                props = r["properties"]
                for src, dst in MAPPINGS[test].items():
                    row[dst] = props.get(src)
                row[f"{test}_stop_reason"] = props.get("stop_reason")
                for key in VALIDITY:
                    if key in props.get("valid", {}) and key in MAPPINGS[test]:
                        col = MAPPINGS[test][key]
                        row[f"{col}_valid"] = bool(props["valid"][key])
                        if not props["valid"][key]:
                            row[f"{col}_not_valid_because"] = (props.get("not_valid_because") or {}).get(key)
            else:
                row[f"{test}_error"] = r.get("error")
            row[f"{test}_seconds"] = r.get("seconds")
            row[f"{test}_run_file"] = r.get("run_file")
        u, t = row.get("ucs_pa"), row.get("tensile_pa")
        if u is not None and t:
            row["ucs_over_tensile"] = u / t
            row["ucs_over_tensile_valid"] = bool(row.get("ucs_pa_valid", True) and row.get("tensile_pa_valid", True))
        row["status"] = " ".join(status)
        rows.append(row)
    if study.design.kind == "envelope":
        from .envelope import add_fit_columns

        add_fit_columns(rows)
    return rows


def _valid(row, prop):
    v = row.get(prop)
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return None
    base = prop if f"{prop}_valid" in row else {"ucs_strain_at_peak": "ucs_pa", "tension_strain_at_peak":
                                                "tensile_pa"}.get(prop, prop)  # fmt: skip
    return None if row.get(f"{base}_valid") is False else float(v)


def summary_rows(rows, grid_columns):
    """One row per material: the grid values and mean / std / count of every aggregated property over its seeds."""
    by = {}
    for r in rows:
        by.setdefault(r["material"], []).append(r)
    out = []
    for mid, members in by.items():
        row = {"material": mid, **{c: members[0].get(c) for c in grid_columns}, "seeds": len(members)}
        for prop in AGGREGATED:
            vals = [v for v in (_valid(m, prop) for m in members) if v is not None]
            if not any(prop in m for m in members):
                continue
            row[f"{prop}_mean"] = float(np.mean(vals)) if vals else None
            row[f"{prop}_std"] = float(np.std(vals, ddof=1)) if len(vals) > 1 else None
            row[f"{prop}_n"] = len(vals)
        out.append(row)
    return out


def _columns(rows):
    cols = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def _csv(rows):
    cols = _columns(rows)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols)
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None or (isinstance(v, float) and math.isnan(v)) else v) for k, v in r.items()})
    return buf.getvalue(), cols


def write_table(study):
    """Write DIR/results.csv and DIR/summary.csv (and .parquet with pandas + pyarrow); returns the paths."""
    rows = study_rows(study)
    grid_cols = [grid_column(study.design.grid, k) for k in (*study.design.grid.axes, *study.design.grid.fixed)]
    summ = summary_rows(rows, grid_cols)
    paths = []
    for name, table in (("results", rows), ("summary", summ)):
        text, cols = _csv(table)
        paths.append(study.dir / f"{name}.csv")
        atomic_write_text(paths[-1], text)
        try:
            import pandas as pd

            out = io.BytesIO()
            pd.DataFrame(table, columns=cols).to_parquet(out, index=False)
            paths.append(study.dir / f"{name}.parquet")
            atomic_write_bytes(paths[-1], out.getvalue())
        except ImportError:
            pass
    return paths
