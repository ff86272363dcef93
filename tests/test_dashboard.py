"""The study dashboard (report.html): units in the headers, status per test, run pages, replicate spread.

The page is checked as HTML here; tests/test_browser.py loads it in Chromium (sorting, links).
"""

import re
from html.parser import HTMLParser
from types import SimpleNamespace

import pytest

from rockdem.plot import columns as C
from rockdem.studies.dashboard import dashboard_html
from rockdem.studies.table import summary_rows


class _Table(HTMLParser):
    """Header texts and the cells (text, data-v) of the first table with id="results"."""

    def __init__(self):
        super().__init__()
        self.heads, self.rows, self._in, self._cell, self._on = [], [], None, None, False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._on = a.get("id") == "results"
        if not self._on:
            return
        if tag == "tr":
            self._row = []
        if tag in ("th", "td"):
            self._cell = {"text": "", "v": a.get("data-v"), "tag": tag, "class": a.get("class", "")}

    def handle_endtag(self, tag):
        if not self._on:
            return
        if tag in ("th", "td") and self._cell is not None:
            (self.heads.append(self._cell["text"].strip()) if tag == "th" else self._row.append(self._cell))
            self._cell = None
        if tag == "tr" and self._row:
            self.rows.append(self._row)
        if tag == "table":
            self._on = False

    def handle_data(self, data):
        if self._cell is not None:
            self._cell["text"] += data


def _study(tests=("ucs", "tension"), axes=("fj_ten", "fj_coh"), fixed=None, seeds=(1,)):
    grid = SimpleNamespace(axes={a: [] for a in axes}, fixed=fixed or {"speed": 0.05})
    design = SimpleNamespace(kind="parametric", grid=grid, tests=tests, seeds=list(seeds))
    return SimpleNamespace(design=design, specimen_hash="abcdef0123456789")


def _page(study, rows, figs=(), pages=None):
    return dashboard_html(study, rows, summary_rows(rows, ["fj_ten_pa", "fj_coh_pa"]), list(figs), pages or {})


ROWS = [
    {"material": "m000", "seed": 1, "fj_ten_pa": 2e6, "fj_coh_pa": 1e7, "ucs_pa": 22.5e6, "tensile_pa": 1.3e6, "young_pa": 18.8e9,
     "poisson": 0.21, "sigma_ci_pa": 4.5e6, "sigma_cd_pa": None, "ucs_status": "ok", "tension_status": "ok",
     "ucs_run_file": "runs/m000-ucs.h5", "tension_run_file": "runs/m000-tension.h5"},
    {"material": "m001", "seed": 1, "fj_ten_pa": 4e6, "fj_coh_pa": 1e7, "ucs_pa": 30.1e6, "young_pa": 20.1e9, "sigma_ci_pa": 9.1e6,
     "sigma_cd_pa": 17.9e6, "ucs_status": "ok", "tension_status": "failed", "tension_error": "blew up"},
]  # fmt: skip


def test_headers_carry_units_and_cells_show_mpa_gpa_with_si_sort_keys():
    page = _page(_study(), ROWS)
    t = _Table()
    t.feed(page)
    for h in ("fj_ten [MPa]", "fj_coh [MPa]", "UCS [MPa]", "sigma_t [MPa]", "E [GPa]", "Poisson's ratio [-]",
              "sigma_ci [MPa]", "sigma_cd [MPa]", "ucs status", "tension status", "ucs run",
              "tension run"):  # fmt: skip
        assert h in t.heads, h
    assert len(t.rows) == 2
    col = {h: i for i, h in enumerate(t.heads)}
    r0, r1 = t.rows
    assert r0[col["UCS [MPa]"]]["text"] == "22.5" and float(r0[col["UCS [MPa]"]]["v"]) == 22.5e6
    assert r1[col["E [GPa]"]]["text"] == "20.1" and r1[col["sigma_cd [MPa]"]]["text"] == "17.9"
    assert r0[col["sigma_cd [MPa]"]]["text"] == "" and r0[col["sigma_cd [MPa]"]]["v"] == ""  # no value: empty
    assert r1[col["sigma_t [MPa]"]]["text"] == ""  # the failed tension produced none
    assert r1[col["tension status"]]["text"] == "failed" and "failed" in r1[col["tension status"]]["class"]
    assert 'title="blew up"' in page
    assert "speed = 50 mm/s" in page  # fixed parameters in display units
    assert "<script>" in page and "http" not in re.sub(r'href="[^"]*"', "", page)  # no network


def test_run_pages_are_linked_and_missing_ones_explained():
    pages = {"m000-ucs": {"run": "runs/m000-ucs.h5", "report": "runs/m000-ucs_report/index.html",
                          "viewer": "runs/m000-ucs_report/viewer.html", "thumb": "runs/m000-ucs_report/thumbnail.png"}}
    page = _page(_study(), ROWS, pages=pages)
    for target in pages["m000-ucs"].values():
        assert f'href="{target}"' in page or f'src="{target}"' in page
    assert "1 run pages" in page
    page = _page(_study(), ROWS)
    assert "rockdem report DIR" in page and "index.html" not in page


def test_replicate_table_shows_mean_spread_and_count_per_material():
    rows = [{"material": "m000" if t == 2e6 else "m001", "fj_ten_pa": t, "seed": seed, "ucs_pa": u}
            for t, seed, u in [(2e6, 1, 20e6), (2e6, 2, 22e6), (2e6, 3, 24e6), (4e6, 1, 30e6), (4e6, 2, None),
                               (4e6, 3, 31e6)]]  # fmt: skip
    rows[4]["ucs_pa"], rows[4]["ucs_pa_valid"] = 99e6, False  # an invalid value: struck out, left out of the mean
    page = dashboard_html(_study(axes=("fj_ten",), seeds=(1, 2, 3)), rows, summary_rows(rows, ["fj_ten_pa"]), [], {})
    assert "Replicate spread" in page and "22 &plusmn; 2 (3)" in page and "30.5 &plusmn; 0.71 (2)" in page
    assert 'class="n invalid"' in page and "not valid" in page


def test_no_replicate_table_with_one_seed():
    assert "Replicate spread" not in _page(_study(), ROWS)


def test_columns_give_units_and_display_values():
    assert C.label("fj_emod_pa") == "fj_emod [GPa]" and C.shown("fj_emod_pa", 20e9) == pytest.approx(20.0)
    assert C.label("speed_m_per_s") == "speed [mm/s]" and C.shown("speed_m_per_s", 0.005) == pytest.approx(5.0)
    # a column not in the table is shown by its unit suffix
    assert C.label("assignment.length_m") == "assignment.length [mm]" and C.shown("gap_m", 2e-4) == pytest.approx(0.2)
    assert C.label("unknown_column") == "unknown_column" and C.shown("x", "text") == "text"
