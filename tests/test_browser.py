"""The run viewer, the run report and the study dashboard in a real browser: headless Chromium
(Debian's package, /usr/bin/chromium) driven by Playwright for Python.

Checked: the pages load with no console error; the viewer's scrubber, keys and play button
change the drawn snapshot (its label and the canvas pixels), hovering shows a ball's and a
crack's data, the colour choice redraws; the dashboard's links and images resolve to files
and a click on a header sorts the rows. Screenshots go to the test's tmp dir, and one of each
page to docs/images/ (they illustrate docs/report-and-vtk.md).

`make test` installs Chromium where it can (root with apt-get); elsewhere these tests skip,
saying so.
"""

import json
import re
import shutil
from pathlib import Path
from urllib.parse import unquote, urlparse

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
IMAGES = ROOT / "docs" / "images"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]  # fmt: skip

pytestmark = pytest.mark.usefixtures("one_thread")


def _chromium():
    for cand in (shutil.which("chromium"), "/usr/bin/chromium", shutil.which("chromium-browser")):
        if cand and Path(cand).exists():
            return cand
    return None


@pytest.fixture(scope="module")
def browser():
    exe = _chromium()
    if exe is None:
        pytest.skip("no Chromium found: `make test` installs Debian's chromium when run as root with apt-get; "
                    "elsewhere install it (apt-get install chromium) to run the browser tests")  # fmt: skip
    sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright for Python is not installed "
                                   "(it is in the dev extra: pip install -e .[dev])")  # fmt: skip
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=CHROMIUM_FLAGS)
        yield b
        b.close()


class Page:
    """A page with its console errors collected."""

    def __init__(self, browser, path, width=1300, height=850):
        self.errors = []
        self.page = browser.new_page(viewport={"width": width, "height": height})
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.goto(Path(path).resolve().as_uri())

    def close(self):
        self.page.close()


@pytest.fixture
def open_page(browser):
    pages = []

    def _open(path, **kw):
        pages.append(Page(browser, path, **kw))
        return pages[-1]

    yield _open
    for p in pages:
        p.close()


@pytest.fixture(scope="module")
def reports(small_runs, tmp_path_factory):
    """Run reports of the session's runs: ucs with snapshot_every (18 snapshots), tension ending before its
    first periodic snapshot (the default three: start, peak, end)."""
    from rockdem.plot.report import write_run_report

    d = tmp_path_factory.mktemp("browser")
    return {name: (run, write_run_report(run, d / f"{name}_report")) for name, run in small_runs.items()}


def _snapshot_steps(run):
    with h5py.File(run) as f:
        labels = json.loads(f["snapshots"].attrs["order"])
        steps = sorted(int(f["snapshots"][lab].attrs["step"]) for lab in labels)
        return steps, f["cracks/step"][()], f["cracks/mode"][()]


def _canvas(page):
    return page.evaluate("document.getElementById('specimen').toDataURL()")


def _state(page):
    c = page.query_selector("#specimen")
    return int(c.get_attribute("data-index")), int(c.get_attribute("data-step")), int(c.get_attribute("data-cracks"))


@pytest.mark.parametrize("name", ["ucs", "tension"])
def test_viewer_scrubs_plays_and_hovers(reports, open_page, name, tmp_path):
    run, rep = reports[name]
    steps, crack_steps, crack_modes = _snapshot_steps(run)
    assert rep["viewer"].exists() and (len(steps) > 10 if name == "ucs" else len(steps) >= 3)
    v = open_page(rep["viewer"])
    pg = v.page
    pg.wait_for_selector("body[data-ready='1']", timeout=15000)
    assert _state(pg) == (0, steps[0], 0)
    assert f"snapshot 1 / {len(steps)}" in pg.inner_text("#snap-label")
    first = _canvas(pg)
    # the scrubber: to the last snapshot
    pg.fill("#scrub", str(len(steps) - 1))
    k, step, ncr = _state(pg)
    assert (k, step) == (len(steps) - 1, steps[-1])
    assert ncr == int((crack_steps < steps[-1]).sum()) > 0  # the cracks formed before that step
    label = pg.inner_text("#snap-label")
    assert f"step {steps[-1]}" in label and f"{ncr} cracks" in label
    last = _canvas(pg)
    assert last != first
    # keys step back and forth
    pg.keyboard.press("ArrowLeft")
    assert _state(pg)[:2] == (len(steps) - 2, steps[-2])
    pg.keyboard.press("ArrowRight")
    assert _canvas(pg) == last  # the same snapshot draws the same picture
    # hover a crack of the last snapshot: its data
    j = int(np.flatnonzero(crack_steps < steps[-1])[-1])
    box = pg.query_selector("#specimen").bounding_box()
    x, y = pg.evaluate(f"rockdemViewer.crackScreen({j})")
    pg.mouse.move(box["x"] + x, box["y"] + y)
    tip = pg.inner_text("#tip")
    assert "crack" in tip and ("tension" if crack_modes[j] == 1 else "shear") in tip
    assert f"formed in step {crack_steps[j] + 1}" in tip
    # the colour choice redraws
    pg.select_option("#colour", "fragment")
    assert _canvas(pg) != last and "fragment" in pg.inner_text("#legend")
    # back to the start (no cracks drawn there) and hover a ball
    pg.fill("#scrub", "0")
    x, y = pg.evaluate("rockdemViewer.ballScreen(7)")
    pg.mouse.move(box["x"] + x, box["y"] + y)
    tip = pg.inner_text("#tip")
    assert "ball 7" in tip and "radius" in tip and "fragment" in tip and "MPa" in tip
    # play runs through to the end
    pg.select_option("#fps", "25")
    pg.click("#play")
    pg.wait_for_function(f"document.getElementById('specimen').dataset.index === '{len(steps) - 1}'", timeout=10000)
    assert "play" in pg.inner_text("#play")  # stopped at the end
    pg.select_option("#colour", "plain")
    pg.fill("#scrub", str(len(steps) - 2))
    pg.mouse.move(1, 1)
    shot = tmp_path / f"viewer_{name}.png"
    pg.screenshot(path=str(shot))
    assert shot.read_bytes()[:4] == b"\x89PNG"
    if name == "ucs":
        IMAGES.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(shot, IMAGES / "viewer.png")
    assert v.errors == []


def _local_targets(page):
    """Every href and src of the page that is a local file (no fragments, no data: URLs), as paths."""
    urls = page.evaluate("""Array.from(document.querySelectorAll('a[href], img[src]'))
        .map(e => e.href || e.src)""")
    out = []
    for u in urls:
        p = urlparse(u)
        assert p.scheme in ("file", "data"), f"a link leaves the machine: {u}"
        if p.scheme == "file":
            out.append(Path(unquote(p.path)))
    return out


def test_run_report_links_its_viewer_and_figures(reports, open_page):
    _, rep = reports["ucs"]
    r = open_page(rep["html"])
    targets = _local_targets(r.page)
    assert rep["viewer"].resolve() in [t.resolve() for t in targets]
    assert all(t.exists() for t in targets), [t for t in targets if not t.exists()]
    assert r.errors == []


@pytest.fixture(scope="module")
def study_dir(small_runs, tmp_path_factory):
    """A study directory laid out as `rockdem study parametric` leaves one (docs/studies.md): three materials
    (fj_ten 2, 3, 4 MPa), ucs and tension each, with made-up results: the dashboard, not the mechanics, is
    under test. m000's run files are copies of the session's small runs (so it gets run pages; the others' run
    files are gone); m002's tension failed."""
    d = tmp_path_factory.mktemp("study") / "study"
    (d / "runs").mkdir(parents=True)
    (d / "results").mkdir()
    (d / "study.json").write_text(json.dumps({
        "kind": "parametric", "grid": {"axes": {"fj_ten": [2e6, 3e6, 4e6]}, "fixed": {"speed": 0.05}},
        "tests": ["ucs", "tension"], "specimen": "specimen.h5", "specimen_hash": "0" * 64}))  # fmt: skip
    ucs = {"m000": 30e6, "m001": 20e6, "m002": 25e6}
    for mid, u in ucs.items():
        for test in ("ucs", "tension"):
            tid = f"{mid}-{test}"
            if tid == "m002-tension":
                res = {"status": "failed", "error": "SimulationBlowup: the measured stress is not finite"}
            else:
                if mid == "m000":
                    shutil.copyfile(small_runs[test], d / "runs" / f"{tid}.h5")
                props = {"ucs_pa": u, "young_pa": 20e9, "poisson": 0.2, "sigma_ci_pa": 0.3 * u, "sigma_cd_pa": 0.8 * u}
                res = {"status": "ok", "run_file": f"runs/{tid}.h5", "seconds": 1.0,
                       "properties": props if test == "ucs" else {"tensile_pa": u / 10}}  # fmt: skip
            (d / "results" / f"{tid}.json").write_text(json.dumps({"id": tid, "test": test, **res}))
    return d, ucs


def test_dashboard_links_resolve_and_sorting_reorders_rows(study_dir, open_page, tmp_path):
    from helpers import invoke

    d, ucs = study_dir
    r = invoke("report", d, "--json")
    assert r.exit_code == 0, r.output
    res = json.loads(r.stdout)
    assert res["run_pages"] == 2  # every run file got its report and viewer
    s = open_page(d / "report.html", width=1400, height=900)
    pg = s.page
    targets = _local_targets(pg)
    assert sum(t.name == "viewer.html" for t in targets) == 2 and sum(t.suffix == ".h5" for t in targets) == 2
    assert all(t.exists() for t in targets), [t for t in targets if not t.exists()]
    heads = [h.strip() for h in pg.eval_on_selector_all("#results thead th", "hs => hs.map(h => h.innerText)")]
    assert "UCS [MPa]" in heads and "tension status" in heads and "sigma_ci [MPa]" in heads
    col = heads.index("UCS [MPa]") + 1

    def column(name):
        i = heads.index(name) + 1
        return pg.eval_on_selector_all(f"#results tbody td:nth-child({i})", "cs => cs.map(c => c.innerText)")

    assert column("material") == ["m000", "m001", "m002"]
    assert column("tension status") == ["ok", "ok", "failed"]
    pg.click(f"#results thead th:nth-child({col})")
    assert column("material") == sorted(ucs, key=ucs.get)
    assert column("UCS [MPa]") == ["20", "25", "30"]
    pg.click(f"#results thead th:nth-child({col})")
    assert column("material") == sorted(ucs, key=ucs.get, reverse=True)
    pg.click(f"#results thead th:nth-child({heads.index('sigma_t [MPa]') + 1})")
    assert column("sigma_t [MPa]") == ["2", "3", ""]  # the failed run's empty cell last
    shot = tmp_path / "dashboard.png"
    pg.screenshot(path=str(shot), full_page=True)
    IMAGES.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(shot, IMAGES / "dashboard.png")
    # a run page the dashboard links opens without errors
    viewer = next(t for t in targets if t.name == "viewer.html")
    v = open_page(viewer)
    v.page.wait_for_selector("body[data-ready='1']", timeout=15000)
    assert s.errors == [] and v.errors == []
    assert re.search(r"\d+ / \d+", v.page.inner_text("#snap-label"))
