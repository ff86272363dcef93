"""The study dashboard (report.html): units in the headers, status per test, run pages, replicate spread.

The page is checked as HTML here; tests/test_browser.py loads it in Chromium (sorting, links).
"""

import math
import re
from html.parser import HTMLParser
from types import SimpleNamespace

import pytest

from rockdem.studies import columns as C
from rockdem.studies.dashboard import dashboard_html
from rockdem.studies.replicates import mean_std, replicate_spread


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


def _study(tests=("ucs", "tension"), axes=("fj_ten", "fj_coh"), fixed=None):
    grid = SimpleNamespace(axes={a: [] for a in axes}, fixed=fixed or {"speed": 0.05})
    return SimpleNamespace(grid=grid, tests=tests, specimen_hash="abcdef0123456789")


ROWS = [
    {"material": "m000", "fj_ten": 2e6, "fj_coh": 1e7, "ucs_pa": 22.5e6, "tensile_pa": 1.3e6, "young_pa": 18.8e9,
     "poisson": 0.21, "sigma_ci_pa": 4.5e6, "sigma_cd_pa": None, "ucs_status": "ok", "tension_status": "ok"},
    {"material": "m001", "fj_ten": 4e6, "fj_coh": 1e7, "ucs_pa": 30.1e6, "young_pa": 20.1e9, "sigma_ci_pa": 9.1e6,
     "sigma_cd_pa": 17.9e6, "ucs_status": "ok", "tension_status": "failed", "tension_error": "blew up"},
]  # fmt: skip


def test_headers_carry_units_and_cells_show_mpa_gpa_with_si_sort_keys():
    page = dashboard_html(_study(), ROWS, [], {})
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
    page = dashboard_html(_study(), ROWS, [], pages)
    for target in pages["m000-ucs"].values():
        assert f'href="{target}"' in page or f'src="{target}"' in page
    assert "1 run pages" in page
    page = dashboard_html(_study(), ROWS, [], {})
    assert "rockdem report DIR" in page and "index.html" not in page


def test_mean_std_is_the_sample_spread():
    m, s, n = mean_std([1.0, 2.0, 3.0, None, math.nan])
    assert (m, n) == (2.0, 3) and s == pytest.approx(1.0)
    assert mean_std([5.0]) == (5.0, None, 1) and mean_std([]) == (None, None, 0)


def test_replicates_group_rows_that_differ_only_by_seed():
    rows = [{"material": f"m{i}", "fj_ten": t, "seed": seed, "ucs_pa": u}
            for i, (t, seed, u) in enumerate([(2e6, 1, 20e6), (2e6, 2, 22e6), (2e6, 3, 24e6), (4e6, 1, 30e6)])]
    groups = replicate_spread(rows, ["fj_ten", "seed"], ["ucs_pa"])
    assert len(groups) == 1  # fj_ten = 4 MPa ran on one seed only
    g = groups[0]
    assert g["key"] == {"fj_ten": 2e6} and g["seeds"] == [1, 2, 3] and g["materials"] == ["m0", "m1", "m2"]
    mean, std, n = g["stats"]["ucs_pa"]
    assert (mean, n) == (22e6, 3) and std == pytest.approx(2e6)
    assert replicate_spread([{k: v for k, v in r.items() if k != "seed"} for r in rows], ["fj_ten"], ["ucs_pa"]) == []
    page = dashboard_html(_study(axes=("fj_ten", "seed")), rows, [], {})
    assert "Replicate spread" in page and "22 &plusmn; 2" in page


def test_no_replicate_table_without_seeds():
    assert "Replicate spread" not in dashboard_html(_study(), ROWS, [], {})


def test_columns_give_units_and_display_values():
    assert C.label("fj_emod") == "fj_emod [GPa]" and C.shown("fj_emod", 20e9) == pytest.approx(20.0)
    assert C.label("speed") == "speed [mm/s]" and C.shown("speed", 0.005) == pytest.approx(5.0)
    assert C.label("unknown_column") == "unknown_column" and C.shown("x", "text") == "text"
