"""``rockdem report``: the HTML page and figures of a run file, a study's report, bad input."""

import json
import re
from html.parser import HTMLParser

import h5py
import numpy as np
import pytest
from labtest_specimens import flat_specimen

from rockdem.labtests import run_labtest
from rockdem.plot import report as R
from helpers import invoke

PNG = b"\x89PNG\r\n\x1a\n"
# fast (not quasi-static) loading: these tests are about files, not mechanics
PARAMS = dict(speed="50mm/s", sample_every=50, snapshot_every=400)




pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture(scope="module")
def runs(small_runs):
    return small_runs


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.tables, self.text = [], 0, []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.imgs.append(dict(attrs)["src"])
        if tag == "table":
            self.tables += 1

    def handle_data(self, data):
        self.text.append(data)


def _page(path):
    p = _Page()
    p.feed(path.read_text())
    return p


@pytest.mark.parametrize("test", ["ucs", "tension"])
def test_report_default_folder_page_and_figures(runs, test):
    run = runs[test]
    r = invoke("report", run)
    assert r.exit_code == 0, r.output
    d = run.with_name(f"{test}_report")
    page = _page(d / "index.html")
    assert set(page.imgs) == {f"{k}.png" for k in R.FIGURES + R.TEST_FIGURES.get(test, ())}
    for src in page.imgs:
        data = (d / src).read_bytes()
        assert data[:8] == PNG and len(data) > 5000
    assert page.tables >= 4  # macro properties, stages, parameters, flat joints, specimen
    text = " ".join(page.text)
    with h5py.File(run) as f:
        summary = json.loads(f.attrs["summary"])
    key = "ucs_pa" if test == "ucs" else "tensile_pa"
    assert f"{summary[key] * 1e-6:.4g}" in text  # the peak in MPa
    assert "compression positive" in text
    assert "fj_ten" in text and "3" in text
    assert not list(d.glob(".*.tmp"))  # atomic writes left nothing behind


def test_report_out_option_and_json(runs, tmp_path):
    out = tmp_path / "rep"
    r = invoke("report", runs["ucs"], "-o", out, "--json")
    assert r.exit_code == 0, r.output
    res = json.loads(r.stdout)
    assert res["kind"] == "run" and res["html"] == str(out / "index.html")
    assert set(res["figures"]) == set(R.FIGURES + R.TEST_FIGURES["ucs"])
    assert all((out / f"{k}.png").exists() for k in res["figures"])


def test_bad_input_exit_2_nothing_written(tmp_path):
    out = tmp_path / "rep"
    r = invoke("report", tmp_path / "missing.h5", "-o", out)
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and "does not exist" in r.stderr
    text = tmp_path / "notes.h5"
    text.write_text("not a run file")
    r = invoke("report", text, "-o", out)
    assert r.exit_code == 2 and r.stderr.startswith("error: ")
    foreign = tmp_path / "other.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.arange(3)
    r = invoke("report", foreign)
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and "not a rockdem run file" in r.stderr
    r = invoke("report", tmp_path)  # a folder that is not a study
    assert r.exit_code == 2 and "study" in r.stderr
    assert not out.exists() and not (tmp_path / "other_report").exists() and not (tmp_path / "notes_report").exists()


def test_output_path_is_a_file(runs, tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    r = invoke("report", runs["ucs"], "-o", f)
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and f.read_text() == "x"


def test_study_directory_goes_to_the_study_report(tmp_path, monkeypatch):
    import rockdem.studies.study as P
    import rockdem.studies.report as SR

    (tmp_path / "study.json").write_text("{}")
    calls = []
    monkeypatch.setattr(P, "load_study", lambda d: calls.append(("load", d)) or "STUDY")
    monkeypatch.setattr(SR, "write_study_outputs",
                        lambda s, **kw: calls.append(("write", s)) or {"csv": tmp_path / "results.csv",
                                                                 "html": tmp_path / "report.html"})  # fmt: skip
    r = invoke("report", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    assert calls == [("load", tmp_path), ("write", "STUDY")]
    assert json.loads(r.stdout)["html"] == str(tmp_path / "report.html")
    r = invoke("report", tmp_path, "-o", tmp_path / "x")
    assert r.exit_code == 2 and r.stderr.startswith("error: ")


def test_ball_stress_from_forces_matches_the_run_file(runs):
    """The fallback (snapshot forces) equals the engine's ball_stress wherever no wall touches the ball."""
    with h5py.File(runs["ucs"]) as f:
        sp, s = f["specimen"], f["snapshots/peak"]
        pos = s["positions"][()]
        bs = R.ball_stress_from_forces(pos, sp["radius"][()], sp["bond_a"][()], sp["bond_b"][()], s["bond_force"][()],
                                       s["contact_a"][()], s["contact_b"][()], s["contact_force"][()])  # fmt: skip
        ref = s["ball_stress"][()]
        r = sp["radius"][()]
        y0 = s["walls_p0"][()][:, 1]
    near_wall = (pos[:, 1] - r < y0.min() + 2 * r.max()) | (pos[:, 1] + r > y0.max() - 2 * r.max())
    scale = np.abs(ref).max()
    assert scale > 1e5
    np.testing.assert_allclose(bs[~near_wall], ref[~near_wall], rtol=0, atol=1e-9 * scale)
    # compression positive in the maps: sigma_1 >= sigma_3, and the compressed specimen is mostly positive
    s1, s3, source = R.compression_positive_principals({"ball_stress": ref}, r, [], [])
    assert np.all(s1 >= s3 - 1e-6) and np.median(s1) > 0 and "run file" in source
    s1b, s3b, source = R.compression_positive_principals({"positions": pos, "bond_force": np.zeros((0, 2))}, r, [], [])
    assert "computed" in source and np.all(s1b == 0)


def test_principal_values():
    smax, smin = R.principal(np.array([[-3.0, -1.0, 0.0], [1.0, 1.0, 2.0]]))
    np.testing.assert_allclose(smax, [-1.0, 3.0])
    np.testing.assert_allclose(smin, [-3.0, -1.0])


def test_report_of_a_checkpoint_file(tmp_path):
    """A run file left by a killed run (status running) still gets a page, without macro properties."""

    class Stop(Exception):
        pass

    def stop(job):
        raise Stop

    path = tmp_path / "killed.h5"
    with pytest.raises(Stop):
        run_labtest("ucs", flat_specimen(0.006, 0.012), dict(PARAMS, checkpoint_every=300), out=path,
                    on_checkpoint=stop)  # fmt: skip
    r = invoke("report", path)
    assert r.exit_code == 0, r.output
    html = (tmp_path / "killed_report" / "index.html").read_text()
    assert "not complete" in html and "rockdem resume" in html
    assert re.search(r"stress_strain\.png", html) and (tmp_path / "killed_report" / "specimen_cracks.png").exists()


def test_viewer_page_is_self_contained_and_carries_the_run_data(runs):
    """viewer.html: no external script or style, uPlot inlined, and the embedded arrays are the run file's."""
    import base64

    res = R.write_run_report(runs["ucs"])
    page = res["viewer"].read_text()
    assert res["viewer"].name == "viewer.html" and "viewer.html" in res["html"].read_text()
    assert not re.search(r"<script[^>]*\bsrc=|<link[^>]*stylesheet|https?://(?!github\.com/leeoniya)", page)
    assert "uPlot (v1.6.32)" in page
    data = json.loads(re.search(r'<script type="application/json" id="rockdem-data">(.*?)</script>', page,
                                re.S).group(1).replace("<\\/", "</"))  # fmt: skip

    def arr(enc):
        return np.frombuffer(base64.b64decode(enc["b64"]), dtype=np.dtype(enc["dtype"]).newbyteorder("<"))

    with h5py.File(runs["ucs"]) as f:
        labels = json.loads(f["snapshots"].attrs["order"])
        snaps = sorted(((int(f["snapshots"][k].attrs["step"]), k) for k in labels))
        pos = np.stack([f["snapshots"][k]["positions"][()] for _, k in snaps]) * 1e3
        frag = np.stack([f["snapshots"][k]["fragment_id"][()] for _, k in snaps])
        sig1 = np.stack([-f["snapshots"][k]["principal_min"][()] for _, k in snaps]) * 1e-6
        radius = f["specimen/radius"][()] * 1e3
        crack_steps = np.sort(f["cracks/step"][()])
    assert data["n_snapshots"] == len(labels) > 3 and [s["step"] for s in data["snapshots"]] == [s for s, _ in snaps]
    np.testing.assert_allclose(arr(data["radius"]), radius, rtol=1e-6)
    np.testing.assert_allclose(arr(data["positions"]).reshape(pos.shape), pos, rtol=1e-6)
    np.testing.assert_array_equal(arr(data["fragment"]).reshape(frag.shape), frag)
    np.testing.assert_allclose(arr(data["sigma_1"]).reshape(sig1.shape), sig1, rtol=1e-5, atol=1e-6)
    assert data["cracks"]["count"] == len(crack_steps)
    np.testing.assert_array_equal(arr(data["cracks"]["step"]), crack_steps)  # in step order


def test_viewer_stress_scale_is_centred_only_when_both_signs_matter():
    from rockdem.plot.viewer import stress_scale

    both = stress_scale(np.linspace(-4.0, 3.0, 1001))
    assert both["center"] == 0.0 and both["lo"] < 0 < both["hi"]
    sliver = stress_scale(np.r_[np.linspace(-4.0, 0.0, 1001), np.full(20, 0.01)])  # 0.01 against -4: one-sided
    assert sliver["center"] is None and sliver["hi"] == 0.0 and sliver["lo"] < -3.9
    positive = stress_scale(np.linspace(1.0, 30.0, 1001))
    assert positive["center"] is None and positive["lo"] == 0.0 and positive["hi"] == pytest.approx(29.71)
    assert len(both["colors"]) == 64 and all(re.fullmatch(r"#[0-9a-f]{6}", c) for c in both["colors"])


def test_crack_stress_figure_draws_the_strains_and_stresses_that_define_sigma_ci_and_sigma_cd(runs):
    """The volumetric curve is axial + lateral strain (2D), and the dashed lines sit at the summary's
    sigma_ci, sigma_cd and UCS; tension has no such figure."""
    import numpy as np

    d = R.read_report_data(runs["ucs"])
    fig, caption = R.report_figure(d, "crack_stresses")
    s, summ = d["series"], d["summary"]
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    vol = lines["volumetric strain (2D: axial + lateral)"]  # up to the peak (the rest is drawn faint)
    k = int(np.argmax(s["stress_axial"])) + 1
    assert np.allclose(vol.get_xdata(), 100 * (s["strain_axial"] + s["strain_lateral"])[:k])
    assert np.allclose(vol.get_ydata(), s["stress_axial"][:k] / 1e6)
    for key, name in (("sigma_ci_pa", "sigma_ci"), ("sigma_cd_pa", "sigma_cd"), ("ucs_pa", "UCS")):
        line = next(ln for lab, ln in lines.items() if lab.startswith(name + " ="))
        assert np.allclose(line.get_ydata(), summ[key] / 1e6)
    assert "sigma_cd" in caption
    assert R.report_figure(R.read_report_data(runs["tension"]), "crack_stresses") is None
