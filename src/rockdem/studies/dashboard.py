"""The study dashboard: ``DIR/report.html``, the page a researcher reads (docs/studies.md).

- a summary (materials, tests, runs done and failed, the specimen, the fixed parameters
  with units);
- the results table, sortable by any column (a click on the header; small inline script,
  no network): the varied parameters and the properties in MPa / GPa with the unit in
  every header, the status of each test in its own column, and each run's page (a
  thumbnail of the cracked specimen linking to the run's report, and its viewer);
- the replicate spread (mean +- std over the seeds of each material: summary.csv,
  :func:`rockdem.studies.table.summary_rows`) when the study has several seeds;
- the figures as thumbnails with captions in words, each linking to the full PNG.

Cells hold the display value; ``data-v`` holds the SI value the sort uses.
"""

import html
import math

from pathlib import Path

from ..plot import columns as C
from .table import column, grid_column, si_value

PROPERTIES = ("ucs_pa", "tensile_pa", "ucs_over_tensile", "young_pa", "poisson", "sigma_ci_pa", "sigma_cd_pa",
              "brazilian_pa", "peak_deviatoric_pa", "sigma1_at_peak_pa", "sigma3_at_peak_pa", "biaxial_young_pa",
              "biaxial_poisson", "lateral_stress_error_pre_peak", "sigma1_mohr_coulomb_pa", "residual_mohr_coulomb_pa",
              "sigma1_hoek_brown_pa", "residual_hoek_brown_pa")  # fmt: skip
# the test whose stop reason explains a property that is not valid (by the column's start; default ucs)
_TEST_OF = (("tensile", "tension"), ("brazilian", "brazilian"), ("peak_deviatoric", "biaxial"),
            ("sigma1_at", "biaxial"), ("sigma3_at", "biaxial"), ("biaxial", "biaxial"), ("lateral", "biaxial"))

CSS = """body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1400px;color:#222;padding:0 1em}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:13px;margin:0.4em 0}td,th{border:1px solid #ccc;padding:3px 7px}
th{background:#f3f3f3;vertical-align:bottom}td.n{text-align:right;font-variant-numeric:tabular-nums}
table.sortable th{cursor:pointer;user-select:none}table.sortable th:hover{background:#e6eef7}
th[aria-sort=ascending]::after{content:" \\25B2";font-size:10px}
th[aria-sort=descending]::after{content:" \\25BC";font-size:10px}
td.invalid{color:#999;text-decoration:line-through}td.ok{color:#17692b}td.failed{color:#b00020;font-weight:600}td.missing{color:#888}
td.run{white-space:nowrap;font-size:12px}td.run img{height:64px;vertical-align:middle;border:1px solid #eee}
.figs{display:flex;flex-wrap:wrap;gap:1.2em}.figs figure{margin:0;width:380px}
.figs img{width:100%;border:1px solid #eee}
figcaption{font-size:12.5px;color:#444}.note{font-size:12.5px;color:#555}code{font-size:12px}"""

SORT_JS = """(function () {
  function key(cell) {
    var v = cell.getAttribute("data-v");
    if (v === null || v === "") return null;
    var x = Number(v);
    return isNaN(x) ? v.toLowerCase() : x;
  }
  document.querySelectorAll("table.sortable").forEach(function (table) {
    var heads = table.tHead.rows[0].cells;
    Array.prototype.forEach.call(heads, function (th, col) {
      th.title = "sort by this column";
      th.addEventListener("click", function () {
        var asc = th.getAttribute("aria-sort") !== "ascending";
        Array.prototype.forEach.call(heads, function (h) { h.removeAttribute("aria-sort"); });
        th.setAttribute("aria-sort", asc ? "ascending" : "descending");
        var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
        rows.sort(function (a, b) {
          var x = key(a.cells[col]), y = key(b.cells[col]);
          if (x === null || y === null) return x === null ? (y === null ? 0 : 1) : -1;  // empty cells last
          return (x < y ? -1 : x > y ? 1 : 0) * (asc ? 1 : -1);
        });
        rows.forEach(function (r) { body.appendChild(r); });
      });
    });
  });
})();"""


NO_FIGURES = "<p>No figures: the grid varies none of the standard parameters.</p>"


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _fmt(name, v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if _finite(v):
        x = C.shown(name, v)
        return f"{x:.{digits}g}"
    return html.escape(str(v))


def _cell(name, v, cls="n"):
    sort = "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else html.escape(str(v), quote=True)
    return f'<td class="{cls}" data-v="{sort}">{_fmt(name, v)}</td>'


def _property_cell(row, name):
    """A property's cell; one whose test did not reach the state that defines it is marked not valid."""
    if row.get(f"{name}_valid") is not False:
        return _cell(name, row.get(name))
    test = next((t for start, t in _TEST_OF if name.startswith(start)), "ucs")
    why = row.get(f"{name}_not_valid_because") or f"the test stopped by {row.get(f'{test}_stop_reason') or '?'}"
    why = f"not valid: {why}"
    cell = _cell(name, row.get(name), cls="n invalid")
    return cell.replace(">", f' title="{html.escape(why, quote=True)}">', 1)


def _status_cell(row, test):
    st = row.get(f"{test}_status", "")
    err = row.get(f"{test}_error")
    title = f' title="{html.escape(str(err), quote=True)}"' if err else ""
    return f'<td class="{html.escape(st)}" data-v="{html.escape(st)}"{title}>{html.escape(st)}</td>'


def _run_cell(row, test, pages):
    rf = row.get(f"{test}_run_file")
    p = pages.get(Path(rf).stem) if rf else None
    if not p:
        return '<td class="run" data-v="">-</td>'
    bits = []
    tid = Path(rf).stem
    if p.get("report"):
        img = (f'<img src="{html.escape(p["thumb"])}" alt="{test} run {tid}" loading="lazy">'
               if p.get("thumb") else "report")  # fmt: skip
        bits.append(f'<a href="{html.escape(p["report"])}" title="the run\'s report">{img}</a>')
        if p.get("viewer"):
            bits.append(f'<a href="{html.escape(p["viewer"])}">viewer</a>')
    if p.get("run"):
        bits.append(f'<a href="{html.escape(p["run"])}">run file</a>')
    return f'<td class="run" data-v="{html.escape(tid)}">{" ".join(bits)}</td>'


def _pm(name, row):
    """'mean +- std (n)' of property ``name`` in a summary row."""
    m, s, n = row.get(f"{name}_mean"), row.get(f"{name}_std"), row.get(f"{name}_n")
    if m is None:
        return f'<td class="n" data-v="">{f"({n})" if n is not None else ""}</td>'
    text = _fmt(name, m) + (f" &plusmn; {_fmt(name, s, 2)}" if s is not None else "") + f" ({n})"
    return f'<td class="n" data-v="{m!r}">{text}</td>'


def replicate_table(summary, axes, props):
    """The replicate spread (summary rows: mean, std, n per material) as an HTML table ("" with one seed)."""
    if not summary or max(r.get("seeds", 1) for r in summary) < 2:
        return ""
    props = [p for p in props if any(f"{p}_mean" in r for r in summary)]
    head = ["material"] + [C.label(a) for a in axes] + ["seeds"] + [f"{C.label(p)} mean &plusmn; std (n)"
                                                                     for p in props]  # fmt: skip
    body = []
    for r in summary:
        cells = [f'<td data-v="{html.escape(str(r["material"]))}">{html.escape(str(r["material"]))}</td>']
        cells += [_cell(a, r.get(a)) for a in axes]
        cells.append(f'<td class="n" data-v="{r.get("seeds")}">{r.get("seeds")}</td>')
        cells += [_pm(p, r) for p in props]
        body.append("<tr>" + "".join(cells) + "</tr>")
    return ("<h2>Replicate spread</h2><p class='note'>Every material on several packings (seeds): the mean and the "
            "sample standard deviation (n - 1) over the seeds whose value is valid, and their count (n). A "
            "difference between two materials is a trend only when it is larger than their spreads. The file: "
            "<a href='summary.csv'>summary.csv</a>.</p>"
            "<table class='sortable' id='replicates'><thead><tr>" + "".join(f"<th>{h}</th>" for h in head)
            + "</tr></thead><tbody>" + "\n".join(body) + "</tbody></table>")  # fmt: skip


def dashboard_html(study, rows, summary, figs, pages, specimen=None):
    """The page's text.

    rows: :func:`rockdem.studies.table.study_rows`; summary:
    :func:`rockdem.studies.table.summary_rows`; figs: [(PNG path, caption)]; pages: {task id:
    {"report", "viewer", "thumb", "run": paths relative to the study directory}}; specimen:
    {"n_specimens", "n_balls", "width", "height"} or None.
    """
    d = study.design
    axes = [c for c in (grid_column(d.grid, a) for a in d.grid.axes) if any(c in r for r in rows)]
    seeded = len(d.seeds) > 1
    if seeded:
        axes.append("seed")
    props = [p for p in PROPERTIES if any(p in r for r in rows)]
    tests = list(d.tests)
    head = ["material"] + [C.label(a) for a in axes] + [C.label(p) for p in props]
    head += [f"{t} status" for t in tests] + [f"{t} run" for t in tests]
    body = []
    for r in rows:
        cells = [f'<td data-v="{html.escape(str(r["material"]))}">{html.escape(str(r["material"]))}</td>']
        cells += [_cell(a, r.get(a)) for a in axes]
        cells += [_property_cell(r, p) for p in props]
        cells += [_status_cell(r, t) for t in tests]
        cells += [_run_cell(r, t, pages) for t in tests]
        body.append("<tr>" + "".join(cells) + "</tr>")
    counts = {}
    for r in rows:
        for t in tests:
            st = r.get(f"{t}_status", "missing")
            counts[st] = counts.get(st, 0) + 1

    def _fixed(k, v):
        col = column(k, v)
        u = C.unit(col)
        return f"{C.short(col)} = {_fmt(col, si_value(k, v))}{(' ' + u) if u not in ('', '-') else ''}"

    fixed = ", ".join(_fixed(k, v) for k, v in d.grid.fixed.items()) or "none"
    spec = "not made yet"
    if specimen:
        spec = (f"{specimen['n_balls']:,d} balls, {specimen['width'] * 1e3:.3g} mm x {specimen['height'] * 1e3:.3g} mm"
                + (f" ({specimen['n_specimens']} specimens: one per genesis point and seed)"
                   if specimen["n_specimens"] > 1 else ""))  # fmt: skip
    if study.specimen_hash:
        spec += f", hash <code>{html.escape(study.specimen_hash[:12])}</code>"
    figures = "\n".join(
        f'<figure><a href="figures/{html.escape(p.name)}"><img src="figures/{html.escape(p.name)}" '
        f'alt="{html.escape(p.stem)}" loading="lazy"></a><figcaption>{html.escape(cap)}</figcaption></figure>'
        for p, cap in figs)  # fmt: skip
    n_pages = sum(1 for p in pages.values() if p.get("report"))
    pages_note = (f"{n_pages} run pages: a thumbnail (the specimen and its cracks at the end of the run) opens the "
                  "run's report, <i>viewer</i> its interactive viewer."
                  if n_pages else "No run pages yet: <code>rockdem report DIR</code> writes them (the report and "
                                  "viewer of every run).")  # fmt: skip
    n_mat = len(summary) if summary else len({r["material"] for r in rows})
    seeds = ", ".join(str(s) for s in d.seeds if s is not None)
    status = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
    return f"""<!doctype html><html lang="en"><head><meta charset="utf-8"><title>rockdem {html.escape(d.kind)} study</title>
<link rel="icon" href="data:,"><style>{CSS}</style></head><body>
<h1>{html.escape(d.kind.capitalize())} study: {n_mat} materials{f" x {len(d.seeds)} seeds ({seeds})" if seeded else ""}</h1>
<p>Tests: {html.escape(", ".join(tests))} ({html.escape(status)} runs). Specimen: {spec}.
Fixed parameters: {html.escape(fixed)}.
Varied: {html.escape(", ".join(C.label(a) for a in axes)) or "none"}.</p>
<p class="note">The table shows MPa, GPa and mm/s (the unit is in each header); the files are in SI:
<a href="results.csv">results.csv</a> (one row per material and seed, every column; Pa, m/s, strains as
fractions), <a href="summary.csv">summary.csv</a> (per material: mean, standard deviation and count over the
seeds) and their .parquet twins where pandas is installed.</p>
<h2>Results</h2><p class="note">Click a header to sort (again to reverse; empty cells last). {pages_note}
A failed run's error shows when the pointer rests on its status; a struck-out value is not valid (its test did
not reach the state that defines it: the pointer on it says why) and is left out of the means.</p>
<table class="sortable" id="results"><thead><tr>{"".join(f"<th>{html.escape(h)}</th>" for h in head)}</tr></thead>
<tbody>
{chr(10).join(body)}
</tbody></table>
{replicate_table(summary, [a for a in axes if a != "seed"], props)}
<h2>Figures</h2><div class="figs">{figures or NO_FIGURES}</div>
<script>{SORT_JS}</script></body></html>
"""
