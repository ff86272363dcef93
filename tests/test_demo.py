"""``rockdem demo``: the reduced (--quick) demo writes every file it promises and prints the properties.

The full demo (``make demo``) is timed by hand: docs/report-and-vtk.md.
"""

import json

import h5py
import pytest

from helpers import invoke




def test_quick_demo_writes_everything_and_prints_properties(tmp_path, restore_threads):
    out = tmp_path / "demo"
    r = invoke("demo", "--quick", "-o", out, "--threads", 1)
    assert r.exit_code == 0, r.output
    for name in ("material.toml", "specimen.h5", "ucs.h5", "tension.h5", "index.html", "ucs_report/index.html",
                 "tension_report/index.html", "ucs_report/viewer.html", "tension_report/viewer.html",
                 "ucs_vtk/ucs.pvd", "tension_vtk/tension.pvd"):  # fmt: skip
        assert (out / name).exists(), name
    for word in ("UCS", "E (tangent", "nu", "sigma_t", "MPa", "GPa", str(out / "ucs_report" / "index.html"),
                 str(out / "tension_report" / "index.html")):  # fmt: skip
        assert word in r.stdout, word
    for test in ("ucs", "tension"):
        with h5py.File(out / f"{test}.h5") as f:
            assert f.attrs["status"] == "complete" and f.attrs["test"] == test
            assert json.loads(f.attrs["summary"])["ucs_pa" if test == "ucs" else "tensile_pa"] > 0
            fj = f["parameters/flat_joint"]
            assert fj["fj_emod"][0] == 20e9 and fj["fj_kratio"][0] == 2.0
            assert fj["fj_ten"][0] == 4e6 and fj["fj_coh"][0] == 10e6
            assert len(json.loads(f["snapshots"].attrs["order"])) > 3  # snapshot_every: more than start/peak/end
    index = (out / "index.html").read_text()
    assert "ucs_report/index.html" in index and "UCS" in index
    for link in ("ucs_report/viewer.html", "tension_report/viewer.html", "ucs_report/specimen_cracks.png"):
        assert link in index and (out / link).exists()


def test_demo_output_must_be_a_folder(tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    r = invoke("demo", "-o", f)
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and f.read_text() == "x"
    r = invoke("demo", "-o", tmp_path / "d", "--threads", 0)
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and not (tmp_path / "d").exists()
