"""Study outputs: the results table, the figures and an HTML page."""

import html

from ..io.atomic import atomic_write_text
from ..plot.study import study_figures
from .table import study_rows, write_table


def write_study_outputs(study):
    """Write results.csv/.parquet, figures/*.png and report.html; returns their paths."""
    paths = write_table(study)
    rows = study_rows(study)
    figs = study_figures(rows, study.dir / "figures")
    page = study.dir / "report.html"
    atomic_write_text(page, study_html(study, rows, figs))
    out = {"csv": paths[0], "html": page}
    if len(paths) > 1:
        out["parquet"] = paths[1]
    return out


def study_html(study, rows, figs):
    cols = [c for c in ("material", *study.grid.axes, "ucs_pa", "tensile_pa", "ucs_over_tensile", "young_pa",
                        "poisson", "status") if any(c in r for r in rows)]  # fmt: skip

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return html.escape("" if v is None else str(v))

    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "\n".join("<tr>" + "".join(f"<td>{fmt(r.get(c))}</td>" for c in cols) + "</tr>" for r in rows)
    imgs = "\n".join(f'<figure><img src="figures/{p.name}" width="480"><figcaption>{html.escape(p.stem)}'
                     "</figcaption></figure>" for p in figs)  # fmt: skip
    fixed = ", ".join(f"{k} = {v:g}" for k, v in study.grid.fixed.items()) or "none"
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>rockdem parametric study</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse;font-size:12px}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}}figure{{display:inline-block;margin:6px}}</style>
</head><body><h1>Parametric study</h1>
<p>{len(rows)} materials, tests: {", ".join(study.tests)}; fixed parameters: {html.escape(fixed)};
specimen hash {study.specimen_hash[:12]}. Units: SI (Pa). Table: <a href="results.csv">results.csv</a>.</p>
<h2>Which parameter moves which property</h2>{imgs}
<h2>Results</h2><table><tr>{head}</tr>
{body}</table></body></html>
"""
