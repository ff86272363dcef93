"""``rockdem vtk``: .vtp snapshots and .pvd indexes that parse, with the right counts.

The files are binary by default (appended raw data, zlib blocks): they are decoded here with
rockdem.io.vtk.read_polydata, whose block decoding is itself checked against zlib below.
"""

import json
import xml.etree.ElementTree as ET
import zlib

import h5py
import numpy as np
import pytest
from labtest_specimens import flat_specimen

from rockdem.io import vtk as V
from rockdem.labtests import run_labtest
from helpers import invoke

PARAMS = dict(speed="50mm/s", sample_every=50, snapshot_every=400)




pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture(scope="module")
def runs(small_runs):
    return small_runs


def parse_vtp(path, binary=True):
    """Decode a .vtp and check its internal consistency; returns (piece attrs, {section: {name: array}})."""
    data = path.read_bytes()
    root = ET.fromstring(data[:data.find(b"<AppendedData")] + b"</VTKFile>" if binary else data)
    assert root.tag == "VTKFile" and root.attrib["type"] == "PolyData"
    formats = {da.attrib["format"] for da in root.iter("DataArray")}
    if binary:  # the default: every array in the compressed appended block
        assert root.attrib["compressor"] == "vtkZLibDataCompressor" and root.attrib["header_type"] == "UInt64"
        assert formats == {"appended"} and b'<AppendedData encoding="raw">' in data
    else:
        assert "compressor" not in root.attrib and formats == {"ascii"}
    attrs, out = V.read_polydata(path)
    npts, nverts, nlines = (int(attrs[k]) for k in ("NumberOfPoints", "NumberOfVerts", "NumberOfLines"))
    assert out["Points"]["Points"].shape == (npts, 3)
    for name, v in out["PointData"].items():
        assert len(v) == npts, name
    for name, v in out["CellData"].items():
        assert len(v) == nverts + nlines, name
    for sec, n, per in (("Verts", nverts, 1), ("Lines", nlines, 2)):
        if n:
            conn, offs = out[sec]["connectivity"], out[sec]["offsets"]
            assert len(offs) == n and offs[-1] == len(conn) == per * n
            assert conn.min() >= 0 and conn.max() < npts
    return attrs, out


@pytest.mark.parametrize("test", ["ucs", "tension"])
def test_vtk_export_parses_with_the_right_counts(runs, test, tmp_path):
    run = runs[test]
    out = tmp_path / "vtk"
    r = invoke("vtk", run, "-o", out, "--json")
    assert r.exit_code == 0, r.output
    res = json.loads(r.stdout)
    with h5py.File(run) as f:
        labels = json.loads(f["snapshots"].attrs["order"])
        n = int(f["specimen"].attrs["n_balls"])
        crack_steps = f["cracks/step"][()]
        radius = f["specimen/radius"][()]
        snaps = {lab: {k: f["snapshots"][lab][k][()] for k in ("positions", "velocity", "fragment_id", "active",
                                                                 "contact_a", "principal_min")}
                 | {"step": int(f["snapshots"][lab].attrs["step"])} for lab in labels}  # fmt: skip
    assert len(labels) >= 3 and len(res["snapshots"]) == len(labels)
    kinds = ["balls", "bonds", "cracks"] + (["walls"] if test == "ucs" else [])
    assert res["files"] == len(kinds) * len(labels)
    for k, lab in enumerate(labels):
        s = snaps[lab]
        _, balls = parse_vtp(out / f"{test}_balls_{k:04d}.vtp")
        np.testing.assert_allclose(balls["Points"]["Points"][:, :2], s["positions"], rtol=1e-8)
        assert len(balls["Verts"]["connectivity"]) == n
        pd = balls["PointData"]
        assert set(pd) >= {"radius", "phase", "fragment", "velocity", "sigma_1", "sigma_3"}
        np.testing.assert_allclose(pd["radius"], radius, rtol=1e-8)
        np.testing.assert_array_equal(pd["fragment"], s["fragment_id"])
        np.testing.assert_allclose(pd["velocity"][:, :2], s["velocity"], rtol=1e-8, atol=1e-300)
        np.testing.assert_allclose(pd["sigma_1"], -s["principal_min"], rtol=1e-8)
        attrs, bonds = parse_vtp(out / f"{test}_bonds_{k:04d}.vtp")
        assert int(attrs["NumberOfPoints"]) == n
        assert int(attrs["NumberOfLines"]) == int(s["active"].sum()) + len(s["contact_a"])
        if int(attrs["NumberOfLines"]):
            assert set(bonds["CellData"]) >= {"state", "bonded", "force", "normal_force"}
            assert set(np.unique(bonds["CellData"]["state"])) <= {0, 1, 2, 3}
        attrs, cr = parse_vtp(out / f"{test}_cracks_{k:04d}.vtp")
        assert int(attrs["NumberOfLines"]) == int((crack_steps < s["step"]).sum())
    # the last snapshot shows every crack
    assert int(parse_vtp(out / f"{test}_cracks_{len(labels) - 1:04d}.vtp")[0]["NumberOfLines"]) == len(crack_steps)
    # the .pvd indexes
    for pvd in [out / f"{test}.pvd", *(out / f"{test}_{kind}.pvd" for kind in kinds)]:
        root = ET.parse(pvd).getroot()
        assert root.attrib["type"] == "Collection"
        ds = root.findall("Collection/DataSet")
        times = [float(d.attrib["timestep"]) for d in ds]
        assert times == sorted(times) and ds
        for d in ds:
            assert (out / d.attrib["file"]).exists()
    whole = ET.parse(out / f"{test}.pvd").getroot().findall("Collection/DataSet")
    assert {int(d.attrib["part"]) for d in whole} == set(range(len(kinds)))
    assert not list(out.glob(".*.tmp"))


def test_vtk_default_folder(runs):
    r = invoke("vtk", runs["tension"])
    assert r.exit_code == 0, r.output
    d = runs["tension"].with_name("tension_vtk")
    for name in ("tension.pvd", "tension_balls.pvd", "tension_snapshots.csv"):
        assert (d / name).exists()


def test_vtk_files_read_with_vtk_if_installed(runs, tmp_path):
    vtk = pytest.importorskip("vtk")
    res = V.export_run(runs["ucs"], tmp_path)
    for path in res["files"]:
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(path))
        reader.Update()
        assert reader.GetErrorCode() == 0
        assert reader.GetOutput().GetNumberOfPoints() > 0 or "_cracks_" in path.name


def test_bad_input_exit_2_nothing_written(tmp_path):
    out = tmp_path / "vtk"
    r = invoke("vtk", tmp_path / "missing.h5", "-o", out)
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and "does not exist" in r.stderr
    text = tmp_path / "notes.h5"
    text.write_text("not a run file")
    r = invoke("vtk", text, "-o", out)
    assert r.exit_code == 2 and r.stderr.startswith("error: ")
    foreign = tmp_path / "other.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.arange(3)
    r = invoke("vtk", foreign)
    assert r.exit_code == 2 and r.stderr.startswith("error: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.h5", "other.h5"]


def test_polydata_checks_lengths_and_writes_vertices():
    text = V.polydata(np.zeros((3, 2)), {"radius": np.ones(3), "v": np.ones((3, 2))}, verts=True, ascii=True)
    root = ET.fromstring(text)
    piece = root.find("PolyData/Piece")
    assert piece.attrib["NumberOfVerts"] == "3"
    assert piece.find("PointData/DataArray[@Name='v']").attrib["NumberOfComponents"] == "3"
    with pytest.raises(ValueError, match="point data"):
        V.polydata(np.zeros((3, 2)), {"radius": np.ones(2)})
    with pytest.raises(ValueError, match="cell data"):
        V.polydata(np.zeros((3, 2)), lines=[[0, 1]], cell_data={"state": [1, 2]})
    empty = V.read_polydata(V.segments_polydata(np.zeros((0, 2)), np.zeros((0, 2)), {"mode": np.zeros(0, int)}))
    assert empty[0]["NumberOfLines"] == "0" and empty[1]["CellData"]["mode"].size == 0


@pytest.mark.parametrize("n", [0, 1, 4096, 10_000])  # no block, one partial, one full (32 KiB), three blocks
def test_binary_arrays_round_trip_through_the_zlib_blocks(n):
    rng = np.random.default_rng(n)
    pos = rng.normal(size=(n, 2))
    pd = {"radius": rng.uniform(1e-4, 2e-4, n), "fragment": rng.integers(-1, 5, n), "v": rng.normal(size=(n, 2))}
    data = V.polydata(pos, pd, verts=True)
    assert isinstance(data, bytes)
    attrs, out = V.read_polydata(data)
    assert int(attrs["NumberOfPoints"]) == n
    np.testing.assert_array_equal(out["Points"]["Points"][:, :2], pos)
    np.testing.assert_array_equal(out["PointData"]["radius"], pd["radius"])
    np.testing.assert_array_equal(out["PointData"]["fragment"], pd["fragment"])
    np.testing.assert_array_equal(out["PointData"]["v"][:, :2], pd["v"])
    np.testing.assert_array_equal(out["Verts"].get("offsets", np.zeros(0)), np.arange(1, n + 1))
    raw = pd["radius"].astype("<f8").tobytes()
    block = V.zlib_blocks(raw)
    nblocks, size, last = np.frombuffer(block, "<u8", 3)
    assert nblocks == -(-len(raw) // V.BLOCK) and size == V.BLOCK
    assert last == (0 if len(raw) % V.BLOCK == 0 else len(raw) % V.BLOCK)
    assert V.unzlib_blocks(block) == raw
    if n:
        with pytest.raises(zlib.error):
            V.unzlib_blocks(block[:-3])  # a truncated block does not decode


def test_ascii_on_request_holds_the_same_arrays_and_is_larger(runs, tmp_path):
    r = invoke("vtk", runs["ucs"], "-o", tmp_path / "a", "--ascii")
    assert r.exit_code == 0, r.output
    assert "ASCII" in r.stdout
    V.export_run(runs["ucs"], tmp_path / "b")
    files = sorted(p.name for p in (tmp_path / "a").glob("*.vtp"))
    assert files == sorted(p.name for p in (tmp_path / "b").glob("*.vtp")) and files
    for name in files:
        (pa, a), (pb, b) = parse_vtp(tmp_path / "a" / name, binary=False), parse_vtp(tmp_path / "b" / name)
        assert pa == pb and {k: set(v) for k, v in a.items()} == {k: set(v) for k, v in b.items()}
        for sec in a:
            for key in a[sec]:
                np.testing.assert_allclose(a[sec][key], b[sec][key], rtol=1e-8, atol=1e-300)
    size = {d: sum(p.stat().st_size for p in (tmp_path / d).glob("*_balls_*.vtp")) for d in "ab"}
    assert size["b"] < 0.8 * size["a"]


def test_phase_is_kept_in_the_run_file_and_else_comes_from_the_specimen_file_it_names(tmp_path):
    sf = pytest.importorskip("rockdem.io.specimen_file")
    from rockdem.io.runfile import read_run

    spec = flat_specimen(0.006, 0.012)
    spec.phase = (spec.positions[:, 0] > spec.positions[:, 0].mean()).astype(np.int64)
    spec_path = tmp_path / "spec.h5"
    sf.save_specimen(spec, spec_path)
    run = tmp_path / "run.h5"
    run_labtest("ucs", spec, dict(PARAMS, max_steps=200), out=run, specimen_info={"specimen_path": str(spec_path)})
    res = V.export_run(run, tmp_path / "vtk")
    _, balls = parse_vtp(res["files"][0])
    np.testing.assert_array_equal(balls["PointData"]["phase"], spec.phase)
    from rockdem.plot.report import write_run_report

    assert "specimen_phase" in write_run_report(run)["figures"]
    rec = read_run(run)
    del rec.specimen["phase"]  # a run file written before /specimen/phase: the named specimen file answers
    np.testing.assert_array_equal(V.specimen_phase(rec), spec.phase)
    spec_path.unlink()  # the specimen file gone: the run file still carries the phases
    res = V.export_run(run, tmp_path / "vtk2")
    np.testing.assert_array_equal(parse_vtp(res["files"][0])[1]["PointData"]["phase"], spec.phase)
    assert V.specimen_phase(rec) is None  # neither source: no phases (the export draws phase 0)
