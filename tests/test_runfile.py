"""Run files (docs/run-file.md): plain-h5py layout, atomic writes, resume bit-identical."""

import json

import h5py
import numpy as np
import pytest
from labtest_specimens import flat_specimen

from rockdem.io.runfile import RunFileError, read_run, read_summary
from rockdem.labtests.job import FinishedJob, load_job
from rockdem.labtests import resume, run_labtest


pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture(scope="module")
def specimen():
    return flat_specimen(0.006, 0.012)  # ~160 balls


# fast (not quasi-static) loading: these tests are about files, not mechanics
PARAMS = {"speed": "50mm/s", "checkpoint_every": 800, "sample_every": 100, "snapshot_every": 1000}


@pytest.fixture(scope="module")
def complete(specimen, tmp_path_factory):
    path = tmp_path_factory.mktemp("run") / "ucs.h5"
    job = run_labtest("ucs", specimen, PARAMS, {"fj_ten": "3MPa"}, out=path)
    return path, job


class Interrupt(Exception):
    pass


def test_layout_plain_h5py(complete):
    path, job = complete
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "rockdem-run" and f.attrs["status"] == "complete"
        assert f.attrs["test"] == "ucs" and "code_version" in f.attrs
        assert set(f) >= {"parameters", "specimen", "series", "cracks", "snapshots", "macro", "analysis", "geometry"}
        assert "checkpoint" not in f
        n = f["series/step"].shape[0]
        assert f["series/circle_stress"].shape == (n, 2, 2)
        assert f["series/stress_axial"].attrs["unit"] == "Pa"
        assert f["cracks/step"].shape[0] == f["series/cracks_total"][-1] == f["cracks"].attrs["count"]
        labels = json.loads(f["snapshots"].attrs["order"])
        assert labels[0] == "start" and "peak" in labels and labels[-1] == "end"
        assert any(k.startswith("step_") for k in labels)  # snapshot_every
        nb = f["specimen"].attrs["n_balls"]
        for lab in labels:
            g = f["snapshots"][lab]
            assert g["positions"].shape == (nb, 2) and g["fragment_id"].shape == (nb,)
            assert g["bonded"].shape[0] == f["specimen/bond_a"].shape[0]
            assert g["ball_stress"].shape == (nb, 3)
        summary = json.loads(f.attrs["summary"])
        assert summary == json.loads(f["macro"].attrs["summary"])
        assert f["macro"].attrs["ucs_pa"] == summary["ucs_pa"]
        assert f["macro/platen"].attrs["young"] == summary["young_pa"]
        assert f["parameters"].attrs["speed"] == pytest.approx(0.05)
        assert f["parameters/material"].attrs["fj_ten"] == 3e6
        assert np.all(f["parameters/flat_joint/fj_ten"][()] == 3e6)
        assert f["analysis/stages/stage"][()].tolist() == [1, 2, 3, 4, 5]
        assert f["analysis/fragments"].attrs["count"] == summary["fragments"]
        assert f["analysis/rosette/all"][()].sum() == f["cracks"].attrs["count"]
    assert not [p for p in path.parent.iterdir() if p.name != path.name]  # no temporary files left
    st, summary = read_summary(path)
    assert st == "complete" and summary["steps"] == job.main.sim.step


def test_resume_from_a_checkpoint_is_bit_identical(specimen, complete, tmp_path):
    path_a, job_a = complete
    path_b = tmp_path / "ucs.h5"
    seen = []

    def kill(job):  # a kill right after the second checkpoint
        seen.append(job.main.sim.step)
        if len(seen) == 2:
            raise Interrupt

    with pytest.raises(Interrupt):
        run_labtest("ucs", specimen, PARAMS, {"fj_ten": "3MPa"}, out=path_b, on_checkpoint=kill)
    assert seen == [800, 1600]
    st, summary = read_summary(path_b)
    assert st == "running" and summary is None
    with h5py.File(path_b, "r") as f:
        assert "checkpoint" in f and f["series/step"][-1] == 1600
    job_b = resume(path_b)
    ra, rb = read_run(path_a), read_run(path_b)
    a, b = ra.main, rb.main
    assert a.series.keys() == b.series.keys() and a.cracks.keys() == b.cracks.keys()
    for k in a.series:
        assert np.array_equal(a.series[k], b.series[k], equal_nan=True), k
    for k in a.cracks:
        assert np.array_equal(a.cracks[k], b.cracks[k]), k
    sa, sb = dict(ra.summary), dict(rb.summary)
    sa.pop("seconds"), sb.pop("seconds")
    assert sa == sb
    assert job_b.main.sim.step == job_a.main.sim.step
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        assert list(fa["snapshots"]) == list(fb["snapshots"])
        for lab in fa["snapshots"]:
            for k in fa["snapshots"][lab]:
                assert np.array_equal(fa["snapshots"][lab][k][()], fb["snapshots"][lab][k][()]), (lab, k)
        assert "checkpoint" not in fb


def test_resume_with_rate_check_phase(specimen, tmp_path):
    p = {"speed": "20mm/s", "checkpoint_every": 200, "max_steps": 5000}
    full = run_labtest("tension", specimen, p, out=tmp_path / "a.h5", check_rate=True).summary()
    seen = []

    def kill(job):
        seen.append((job.phase, job.tests[job.phase].sim.step))
        if job.phase == 1:
            raise Interrupt

    with pytest.raises(Interrupt):
        run_labtest("tension", specimen, p, out=tmp_path / "b.h5", check_rate=True, on_checkpoint=kill)
    assert seen[0][0] == 0 and seen[-1] == (1, 200)
    out = resume(tmp_path / "b.h5").summary()
    full.pop("seconds"), out.pop("seconds")
    assert out == full and "rate_change" in out
    a, b = read_run(tmp_path / "a.h5").rate_check, read_run(tmp_path / "b.h5").rate_check
    for k in a.series:
        assert np.array_equal(a.series[k], b.series[k], equal_nan=True), k


def test_checkpoints_do_not_change_the_run(specimen, complete):
    path, _ = complete
    mem = run_labtest("ucs", specimen, {**PARAMS, "checkpoint_every": 0}, {"fj_ten": "3MPa"})  # no file at all
    a, b = read_run(path).main.series, mem.main.series_arrays()
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True), k
    assert a["dt"][0] > 0 and a["step_strain_rate"][0] > 0  # the first row already knows the time step


def test_resume_of_a_complete_file_and_bad_files(complete, tmp_path):
    path, job = complete
    done = load_job(path)
    assert isinstance(done, FinishedJob) and done.summary()["ucs_pa"] == job.summary()["ucs_pa"]
    bad = tmp_path / "x.h5"
    bad.write_text("not hdf5")
    with pytest.raises(RunFileError, match="not an HDF5 file"):
        load_job(bad)
    with h5py.File(tmp_path / "y.h5", "w") as f:
        f.attrs["something"] = 1
    with pytest.raises(RunFileError, match="not a rockdem run file"):
        load_job(tmp_path / "y.h5")
    with pytest.raises(RunFileError, match="does not exist"):
        load_job(tmp_path / "missing.h5")


def test_no_checkpoint_means_no_resume(specimen, tmp_path):
    path = tmp_path / "r.h5"

    def kill(job):
        raise Interrupt

    # a job without checkpoints writes only the final file: nothing on disk if killed
    with pytest.raises(Interrupt):
        run_labtest("ucs", specimen, {"speed": "50mm/s", "max_steps": 300}, out=path,
                    progress=lambda info: kill(None))  # fmt: skip
    assert not path.exists()


def test_jointed_specimen_run_file_and_bit_identical_resume(specimen, tmp_path):
    """A specimen cut by a bonded smooth joint (docs/model.md 2.3): its snapshots carry the smooth-joint
    forces, its crack records kinds 3 and 4, and a killed run resumes bit-identically."""
    from rockdem.genesis.fractures import explicit_network, with_fractures

    w, h = specimen.bounds()[2], specimen.bounds()[3]
    frac = dict(x=w / 2, y=h / 2, dip=55.0, length=1.0, sj_kn=1e11, sj_ks=5e10, sj_bonded=1, sj_ten=2e6, sj_coh=2e6,
                sj_fa=20.0, sj_fric=0.36, sj_da=3.0)  # fmt: skip
    jointed = with_fractures(specimen, explicit_network([frac], "rectangle", w, h))
    params = {**PARAMS, "checkpoint_every": 2000}
    a = run_labtest("ucs", jointed, params, out=tmp_path / "a.h5")
    ra = read_run(tmp_path / "a.h5")
    assert np.any(ra.main.cracks["mode"] >= 3)
    with h5py.File(tmp_path / "a.h5", "r") as f:
        g = f["snapshots/end"]
        assert g["smooth_joint_force"].shape == (jointed.n_smooth, 2)
        np.testing.assert_array_equal(f["specimen/smooth_a"][()], jointed.smooth_joints["pairs"][:, 0])
        assert f["specimen"].attrs["n_smooth"] == jointed.n_smooth
    seen = []

    def kill(job):
        seen.append(job.main.sim.step)
        if len(seen) == 2:
            raise Interrupt

    with pytest.raises(Interrupt):
        run_labtest("ucs", jointed, params, out=tmp_path / "b.h5", on_checkpoint=kill)
    resume(tmp_path / "b.h5")
    rb = read_run(tmp_path / "b.h5")
    for k in ra.main.series:
        assert np.array_equal(ra.main.series[k], rb.main.series[k], equal_nan=True), k
    for k in ra.main.cracks:
        assert np.array_equal(ra.main.cracks[k], rb.main.cracks[k]), k
    assert a.summary()["valid"]["ucs_pa"]
    # the resumed file keeps the fracture traces (checkpointed with the test's geometry)
    np.testing.assert_array_equal(rb.specimen["fracture_segments"], jointed.fractures["segments"])


def test_resume_takes_the_lock_and_cleans_what_a_killed_write_left(specimen, tmp_path):
    """A run file being written (its lock held) cannot be resumed by a second process; the temporary a kill
    during a write left behind is removed by the next writer, and the resumed run completes."""
    from rockdem.io.locks import LockedError, lock_path, output_lock

    path = tmp_path / "r.h5"

    def kill(job):
        raise Interrupt

    with pytest.raises(Interrupt):
        run_labtest("ucs", specimen, PARAMS, {"fj_ten": "3MPa"}, out=path, on_checkpoint=kill)
    stale = tmp_path / ".r.h5.k1ll3d.tmp"  # what a kill inside the atomic write leaves (rockdem.io.atomic)
    with output_lock(path):  # flock locks belong to the open file: this holds it against resume's open
        stale.write_bytes(b"half an HDF5 file")  # (written under the lock: taking it cleans temporaries)
        with pytest.raises(LockedError, match="being written by another process"):
            resume(path)
    assert stale.exists() and read_summary(path)[0] == "running"  # the refused resume touched nothing
    resume(path)
    assert read_summary(path)[0] == "complete"
    assert not stale.exists() and not lock_path(path).exists()
    assert not list(tmp_path.glob(".*.tmp"))


def test_every_series_column_of_every_test_has_a_unit():
    """The run file's series carry a unit attribute for each column (labtests.driver.UNITS, docs/run-file.md)."""
    from rockdem.labtests.driver import UNITS
    from rockdem.labtests.job import TESTS

    missing = {name: [c for c in cls.columns if c not in UNITS] for name, cls in TESTS.items()}
    assert not any(missing.values()), missing
