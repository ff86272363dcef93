"""A jointed specimen's run in the outputs: the run file keeps the fracture traces, VTK writes them and
marks the smooth-joint contacts (broken ones by their crack records), the report and the viewer draw
them (docs/report-and-vtk.md, docs/run-file.md)."""

import numpy as np
import pytest
from labtest_specimens import flat_specimen

from rockdem.genesis.fractures import explicit_network, with_fractures
from rockdem.io.runfile import read_run
from rockdem.io.vtk import export_run, read_polydata
from rockdem.labtests import run_labtest
from rockdem.plot.report import read_report_data, write_report
from rockdem.plot.viewer import viewer_data

# a weak bonded joint (it breaks during the test: crack records of modes 3 and 4)
JOINT = dict(sj_kn=1e11, sj_ks=5e10, sj_bonded=1, sj_ten=0.5e6, sj_coh=0.5e6, sj_fa=20.0, sj_fric=0.36, sj_da=0.0)


@pytest.fixture(scope="module")
def jointed_run(tmp_path_factory):
    base = flat_specimen(0.006, 0.012)  # ~160 balls
    w, h = base.width, base.height
    traces = [dict(x=w / 2, y=h / 2, dip=60.0, length=1.0, **JOINT), dict(x=w / 2, y=0.8 * h, dip=10.0,
                                                                           length=0.4 * w, **JOINT)]  # fmt: skip
    net = explicit_network(traces, "rectangle", w, h)
    spec = with_fractures(base, net)
    path = tmp_path_factory.mktemp("joints") / "j.h5"
    run_labtest("ucs", spec, {"speed": "50mm/s", "sample_every": 100, "snapshot_every": 1000}, out=path)
    return spec, path


def test_run_file_keeps_the_fracture_traces(jointed_run):
    spec, path = jointed_run
    sp = read_run(path).specimen
    np.testing.assert_array_equal(sp["fracture_segments"], spec.fractures["segments"])
    np.testing.assert_array_equal(sp["fracture_set"], spec.fractures["set"])
    # each trace is clipped to the specimen
    seg = sp["fracture_segments"]
    assert np.all(seg[:, [0, 2]] >= -1e-12) and np.all(seg[:, [0, 2]] <= spec.width + 1e-12)


def test_vtk_writes_the_fractures_and_marks_smooth_joints(jointed_run, tmp_path):
    spec, path = jointed_run
    rec = read_run(path)
    out = export_run(path, tmp_path)
    _, frac = read_polydata(tmp_path / "j_fractures.vtp")
    seg, pts = spec.fractures["segments"], frac["Points"]["Points"]
    np.testing.assert_allclose(pts[0::2, :2], seg[:, :2])
    np.testing.assert_allclose(pts[1::2, :2], seg[:, 2:])
    assert list(frac["CellData"]["set"]) == [-1, -1]
    assert "j_fractures.vtp" in out["pvd"].read_text()
    cr = rec.main.cracks
    sj_cr = np.isin(cr["mode"], (3, 4))
    assert sj_cr.any(), "the weak joint should break in this test"
    for k, row in enumerate(out["snapshots"]):
        _, bonds = read_polydata(tmp_path / f"j_bonds_{k:04d}.vtp")
        cd = bonds["CellData"]
        smooth = cd["smooth"] >= 0
        assert smooth.sum() == spec.n_smooth  # every smooth joint drawn once, with its own index
        assert sorted(cd["smooth"][smooth]) == list(range(spec.n_smooth))
        assert set(cd["state"][smooth]) <= {4, 5} and not set(cd["state"][~smooth]) & {4, 5}
        lines = bonds["Lines"]["connectivity"].reshape(-1, 2)[smooth]
        order = cd["smooth"][smooth]
        np.testing.assert_array_equal(lines[np.argsort(order)], spec.smooth_joints["pairs"])
        broken = set(cr["contact"][sj_cr & (cr["step"] < row["step"])].tolist())
        assert set(cd["smooth"][smooth & (cd["state"] == 5)].tolist()) == broken


def test_report_and_viewer_draw_the_joints(jointed_run, tmp_path):
    spec, path = jointed_run
    d = read_report_data(path)
    got = write_report(d, tmp_path)
    assert "specimen_joints" in got["figures"] and got["figures"]["specimen_joints"].stat().st_size > 0
    page = got["html"].read_text()
    assert "specimen_joints.png" in page and "smooth joints" in page
    v = viewer_data(d)
    assert len(v["fractures"]) == 2
    np.testing.assert_allclose(np.array(v["fractures"]), spec.fractures["segments"] * 1e3, rtol=1e-6)
    a = np.frombuffer(__import__("base64").b64decode(v["smooth_a"]["b64"]), "<i4")
    np.testing.assert_array_equal(a, spec.smooth_joints["pairs"][:, 0])
    assert v["mode_names"]["3"] == "smooth-joint tension"


def test_an_unjointed_run_has_no_joint_outputs(tmp_path):
    path = tmp_path / "plain.h5"
    run_labtest("ucs", flat_specimen(0.004, 0.008), {"speed": "50mm/s", "max_steps": 400, "snapshot_every": 200},
                out=path)  # fmt: skip
    assert "fracture_segments" not in read_run(path).specimen
    export_run(path, tmp_path / "vtk")
    assert not (tmp_path / "vtk" / "plain_fractures.vtp").exists()
    d = read_report_data(path)
    assert "fractures" not in viewer_data(d) and "smooth_a" not in viewer_data(d)
