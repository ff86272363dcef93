"""The results table of a study: one row per material (CSV, and Parquet when pandas is there).

Columns: material id, the varied and fixed micro parameters (SI, fj_fa in degrees),
ucs_pa, tensile_pa, ucs_over_tensile, young_pa, poisson, young_circle_pa,
poisson_circle, sigma_ci_pa, sigma_cd_pa, crack counts of each test, run seconds, run
files, the status of each test (ucs_status, tension_status: ok, failed or missing) and
all of them in one column (status, e.g. "ucs:ok tension:failed").
Properties a material's tests did not produce are left empty.
"""

import csv
import io
import math

from ..io.atomic import atomic_write_bytes, atomic_write_text

_UCS = {"ucs_pa": "ucs_pa", "young_pa": "young_pa", "young_secant_pa": "young_secant_pa", "poisson": "poisson",
        "young_circle_pa": "young_circle_pa", "poisson_circle": "poisson_circle", "strain_at_peak": "ucs_strain_at_peak",
        "cracks_tension": "ucs_cracks_tension", "cracks_shear": "ucs_cracks_shear", "fragments": "ucs_fragments",
        "sigma_ci_pa": "sigma_ci_pa", "sigma_cd_pa": "sigma_cd_pa"}
_TEN = {"tensile_pa": "tensile_pa", "tensile_grip_pa": "tensile_grip_pa", "strain_at_peak": "tension_strain_at_peak",
        "cracks_tension": "tension_cracks_tension", "cracks_shear": "tension_cracks_shear"}  # fmt: skip


def study_rows(study):
    """List of row dicts, one per material, in grid order."""
    results = study.results()
    rows = []
    for mid, mat in study.materials():
        row = {"material": mid, **mat}
        status = []
        for test, mapping in (("ucs", _UCS), ("tension", _TEN)):
            if test not in study.tests:
                continue
            r = results.get(f"{mid}-{test}")
            if r is None:
                status.append(f"{test}:missing")
                row[f"{test}_status"] = "missing"
                continue
            status.append(f"{test}:{r['status']}")
            row[f"{test}_status"] = r["status"]
            if r["status"] == "ok":
                for src, dst in mapping.items():
                    row[dst] = r["properties"].get(src)
            row[f"{test}_seconds"] = r.get("seconds")
            row[f"{test}_run_file"] = r.get("run_file")
            if r["status"] == "failed":
                row[f"{test}_error"] = r.get("error")
        u, t = row.get("ucs_pa"), row.get("tensile_pa")
        if u is not None and t:
            row["ucs_over_tensile"] = u / t
        row["status"] = " ".join(status)
        rows.append(row)
    return rows


def _columns(rows):
    cols = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def write_table(study):
    """Write DIR/results.csv (and DIR/results.parquet if pandas+pyarrow); returns the paths."""
    rows = study_rows(study)
    cols = _columns(rows)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols)
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None or (isinstance(v, float) and math.isnan(v)) else v) for k, v in r.items()})
    paths = [study.dir / "results.csv"]
    atomic_write_text(paths[0], buf.getvalue())
    try:
        import pandas as pd

        out = io.BytesIO()
        pd.DataFrame(rows, columns=cols).to_parquet(out, index=False)
        paths.append(study.dir / "results.parquet")
        atomic_write_bytes(paths[1], out.getvalue())
    except ImportError:
        pass
    return paths
