"""Bad input on every command: one ``error:`` line on stderr, exit code 2, nothing on stdout,
nothing left behind (docs/labtests.md, "Bad input"). Checked before any work starts.

Each case is (command line, a word the message must contain); paths in the command line are
placeholders filled from the fixtures below (a specimen, a complete run file, a damaged one...).
"""

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from helpers import invoke


@pytest.fixture(scope="module")
def files(tmp_path_factory, small_runs):
    """Input files the cases refer to, in a folder of their own (outputs go to another)."""
    from labtest_specimens import flat_specimen

    from rockdem.io.specimen_file import save_specimen

    d = tmp_path_factory.mktemp("inputs")
    save_specimen(flat_specimen(0.006, 0.012), d / "spec.h5")
    from rockdem.genesis import make_preset_specimen

    save_specimen(make_preset_specimen("hex-lattice", overrides={"diameter": "5mm"}), d / "disk.h5")
    (d / "notes.txt").write_text("not hdf5\n")
    with h5py.File(d / "foreign.h5", "w") as f:
        f.attrs["something"] = 1
    with h5py.File(d / "empty_run.h5", "w") as f:  # claims to be a run file, holds nothing
        f.attrs["format"] = "rockdem-run"
    (d / "bad.toml").write_text("width = [\n")
    (d / "unknown.toml").write_text('fj_strength = "3MPa"\n')
    (d / "grid_unknown.toml").write_text('[grid]\nfj_tenn = ["2MPa"]\n')
    big = ", ".join(f'"{v}GPa"' for v in range(1, 101))
    (d / "grid_huge.toml").write_text("[grid]\n" + "\n".join(f"{k} = [{big}]" for k in
                                                               ("fj_emod", "fj_ten", "fj_coh", "fj_kratio")))
    (d / "grid_fractions.toml").write_text('[grid]\n"assignment.fractions" = [[0.5, 0.6]]\n')
    (d / "grid_long_rods.toml").write_text('[grid]\n"assignment.angle" = [30]\n[fixed]\n"assignment.length" = "1m"\n')
    (d / "grid_unknown_key.toml").write_text('[study]\npreset = "small"\n[grid]\nspacing = [1, 2]\n')
    (d / "grid_no_base.toml").write_text('[grid]\ngap = ["0.1mm"]\n')
    (d / "gap_both.toml").write_text('preset = "small"\n[genesis]\ngap = "0.2mm"\ngap_ratio = 0.5\n')
    (d / "grid_gap_ratio.toml").write_text('[study]\npreset = "small"\n[grid]\ngap = ["0.5R", "-0.2R"]\n')
    (d / "lab.csv").write_text("strain,stress [MPa]\n0,0\n0.001,x\n")
    (d / "lab_ok.csv").write_text("strain,stress [MPa]\n" + "\n".join(f"{e:.5f},{s:.4f}" for e, s in zip(
        np.linspace(0, 0.004, 41), np.concatenate([np.linspace(0, 30, 31), np.linspace(29, 20, 10)]))) + "\n")
    shutil.copy(small_runs["ucs"], d / "run.h5")
    shutil.copy(small_runs["ucs"], d / "nosummary.h5")
    with h5py.File(d / "nosummary.h5", "a") as f:
        del f.attrs["summary"]
    (d / "afile").write_text("x")
    (d / "study_like").mkdir()
    sj = '[smooth_joint]\nsj_kn = "20GPa/mm"\nsj_ks = "10GPa/mm"\n'
    frac = '[[fractures]]\nx = "{x}"\ny = "1cm"\ndip = 30\nlength = "{length}"\n'
    fset = '[[fracture_sets]]\ndip = 30\nkappa = {kappa}\nlength = "2mm"\np21 = "{p21}"\n'
    for name, text in (("frac_outside", sj + frac.format(x="3cm", length="1cm")),
                       ("frac_zero", sj + frac.format(x="5mm", length="0mm")),
                       ("frac_nosj", frac.format(x="5mm", length="1cm")),
                       ("frac_kappa", sj + fset.format(kappa=0, p21="10/m")),
                       ("frac_p21", sj + fset.format(kappa=5, p21="-5/m"))):  # fmt: skip
        (d / f"{name}.toml").write_text('preset = "small"\n' + text)
    return d


def _cut_run(files, tmp):
    """A run file killed at its first checkpoint, and the same with one bit of a checkpoint array flipped."""
    from labtest_specimens import flat_specimen

    from rockdem.labtests import run_labtest

    class Stop(Exception):
        pass

    def kill(job):
        raise Stop

    spec = flat_specimen(0.006, 0.012)
    with pytest.raises(Stop):
        run_labtest("ucs", spec, {"speed": "50mm/s", "checkpoint_every": 300}, out=tmp / "cut.h5", on_checkpoint=kill)
    shutil.copy(tmp / "cut.h5", tmp / "flipped.h5")
    with h5py.File(tmp / "flipped.h5", "a") as f:
        ds = f["checkpoint/main/sim/balls/pos"]
        a = ds[()]
        a.view(np.uint64)[3, 0] ^= np.uint64(1 << 40)
        ds[...] = a
    return tmp / "cut.h5", tmp / "flipped.h5"


@pytest.fixture(scope="module")
def cut_runs(files, tmp_path_factory):
    return _cut_run(files, tmp_path_factory.mktemp("cut"))


S = "{spec}"
OUT = "{out}"
CASES = [
    # specimen
    (["specimen", "granite", "-o", OUT + "/s.h5"], "unknown preset"),
    (["specimen", "small", "--set", "fj_bogus=1", "-o", OUT + "/s.h5"], "unknown parameter"),
    (["specimen", "small", "--set", "noequals", "-o", OUT + "/s.h5"], "name=value"),
    (["specimen", "small", "--set", "width=2mm", "-o", OUT + "/s.h5"], "width"),
    (["specimen", "small", "--set", "gap=3MPa", "-o", OUT + "/s.h5"], "gap"),
    (["specimen", "small", "--seed", "-2", "-o", OUT + "/s.h5"], "seed"),
    (["specimen", "small", "--seed", "99999999999999999999999", "-o", OUT + "/s.h5"], "seed"),
    (["specimen", "{inputs}/missing.toml", "-o", OUT + "/s.h5"], "does not exist"),
    (["specimen", "{inputs}/bad.toml", "-o", OUT + "/s.h5"], "TOML"),
    (["specimen", "small", "-o", OUT], "directory"),
    (["specimen", "small", "-o", OUT + "/no/dir/s.h5"], "does not exist"),
    (["specimen", "small", "-o", "/proc/x.h5"], "cannot write"),
    (["specimen", "small", "-o", "{inputs}/afile/s.h5"], "not a folder"),
    (["specimen", "small", "--set", "width=1m", "--set", "height=2m", "-o", OUT + "/s.h5"], "balls"),
    (["specimen", "small", "--set", "rmin=1um", "--set", "rmax=1.1um", "-o", OUT + "/s.h5"], "balls"),
    (["specimen", "small", "--set", "porosity=1.5", "-o", OUT + "/s.h5"], "porosity"),
    (["specimen", "small", "--set", "fj_emod=1e30", "-o", OUT + "/s.h5"], "fj_emod"),
    (["specimen", "small", "--set", "rmin=0.5mm", "-o", OUT + "/s.h5"], "rmin"),
    (["specimen", "small", "--set", "assignment.kind=bogus", "-o", OUT + "/s.h5"], "kind"),
    (["specimen", "small", "--set", "fj_nr=0", "-o", OUT + "/s.h5"], "fj_nr"),
    (["specimen", "small", "--set", "fj_fa=95deg", "-o", OUT + "/s.h5"], "fj_fa"),
    (["specimen", "small", "--set", "gap=-1mm", "-o", OUT + "/s.h5"], "gap"),
    (["specimen", "small", "--set", "gap=-0.5R", "-o", OUT + "/s.h5"], "negative"),
    (["specimen", "small", "--set", "gap=xR", "-o", OUT + "/s.h5"], "'xR' needs a number"),
    (["specimen", "small", "--set", "gap=0.5mmR", "-o", OUT + "/s.h5"], "'xR' needs a number"),
    (["specimen", "small", "--set", "gap=infR", "-o", OUT + "/s.h5"], "'xR' needs a number"),
    (["specimen", "small", "--set", "gap=R", "-o", OUT + "/s.h5"], "'xR' needs a number"),
    (["specimen", "small", "--set", "gap_ratio=0.5", "-o", OUT + "/s.h5"], "give the installation gap once"),
    (["specimen", "{inputs}/gap_both.toml", "-o", OUT + "/s.h5"], "give the installation gap once"),
    (["specimen", "{inputs}/frac_outside.toml", "-o", OUT + "/s.h5"], "outside the specimen"),
    (["specimen", "{inputs}/frac_zero.toml", "-o", OUT + "/s.h5"], "length"),
    (["specimen", "{inputs}/frac_nosj.toml", "-o", OUT + "/s.h5"], "sj_kn"),
    (["specimen", "{inputs}/frac_kappa.toml", "-o", OUT + "/s.h5"], "kappa"),
    (["specimen", "{inputs}/frac_p21.toml", "-o", OUT + "/s.h5"], "p21"),
    (["specimen", "{inputs}/frac_p21.toml", "--set", "fracture_sets.0.p21=5/m", "--set", "smooth_joint.sj_ks=-1",
      "-o", OUT + "/s.h5"], "sj_ks"),
    # lab tests (ucs and tension share their options)
    *[c for test in ("ucs", "tension") for c in [
        ([test, "{inputs}/missing.h5", "-o", OUT + "/r.h5"], "does not exist"),
        ([test, "{inputs}/notes.txt", "-o", OUT + "/r.h5"], "HDF5"),
        ([test, "{inputs}/foreign.h5", "-o", OUT + "/r.h5"], "not a rockdem specimen"),
        ([test, S, "--set", "fj_bogus=1", "-o", OUT + "/r.h5"], "unknown parameter"),
        ([test, S, "--stop-fraction", "1.5", "-o", OUT + "/r.h5"], "stop_fraction"),
        ([test, S, "--speed", "0", "-o", OUT + "/r.h5"], "speed"),
        ([test, S, "--speed", "5MPa", "-o", OUT + "/r.h5"], "speed"),
        ([test, S, "--speed", "1e6", "-o", OUT + "/r.h5"], "quasi-static"),
        ([test, S, "--speed", "1e-12", "-o", OUT + "/r.h5"], "steps"),
        ([test, S, "--set", "sample_every=1e9", "-o", OUT + "/r.h5"], "sample_every"),
        ([test, S, "--set", "max_steps=1e30", "-o", OUT + "/r.h5"], "max_steps"),
        ([test, S, "--set", "fj_emod=1e30", "-o", OUT + "/r.h5"], "fj_emod"),
        ([test, S, "--set", "fj_ten=-1MPa", "-o", OUT + "/r.h5"], "fj_ten"),
        ([test, S, "--material", "{inputs}/missing.toml", "-o", OUT + "/r.h5"], "does not exist"),
        ([test, S, "--material", "{inputs}/bad.toml", "-o", OUT + "/r.h5"], "TOML"),
        ([test, S, "--material", "{inputs}/unknown.toml", "-o", OUT + "/r.h5"], "fj_strength"),
        ([test, S, "-o", "/proc/r.h5"], "cannot write"),
        ([test, S, "-o", "{inputs}/afile/r.h5"], "not a folder"),
        ([test, S, "-o", OUT], "directory"),
        ([test, S, "-o", S], "overwrite"),
        ([test, S, "--threads", "0", "-o", OUT + "/r.h5"], "threads"),
        ([test, S, "--circle-size", "2", "-o", OUT + "/r.h5"], "circle_fraction"),
        ([test, S, "--set", "stop_rule=bogus", "-o", OUT + "/r.h5"], "stop_rule"),
        ([test, S, "--set", "quasi_static_limit=-1", "-o", OUT + "/r.h5"], "quasi_static_limit"),
    ]],
    (["tension", S, "--grip-thickness", "5MPa", "-o", OUT + "/r.h5"], "--grip-fraction"),
    # Brazilian and biaxial (the shared options as above)
    (["brazilian", S, "-o", OUT + "/r.h5"], "disk"),
    (["brazilian", "{inputs}/disk.h5", "--confining", "1MPa", "-o", OUT + "/r.h5"], "biaxial"),
    (["brazilian", "{inputs}/disk.h5", "--set", "stop_rule=split", "-o", OUT + "/r.h5"], "split"),
    (["brazilian", "{inputs}/disk.h5", "--speed", "0", "-o", OUT + "/r.h5"], "speed"),
    (["biaxial", S, "-o", OUT + "/r.h5"], "confining"),
    (["biaxial", S, "--confining", "-1MPa", "-o", OUT + "/r.h5"], "confining"),
    (["biaxial", S, "--confining", "2GPa", "-o", OUT + "/r.h5"], "confining"),
    (["biaxial", S, "--confining", "3mm", "-o", OUT + "/r.h5"], "confining"),
    (["biaxial", "{inputs}/disk.h5", "--confining", "1MPa", "-o", OUT + "/r.h5"], "rectangular"),
    (["biaxial", S, "--confining", "1MPa", "--set", "servo_alpha=0", "-o", OUT + "/r.h5"], "servo_alpha"),
    (["biaxial", S, "--confining", "1MPa", "--set", "consolidation_tolerance=0.7", "-o", OUT + "/r.h5"],
     "consolidation_tolerance"),
    (["biaxial", S, "--confining", "1MPa", "--set", "servo_max_speed=-1", "-o", OUT + "/r.h5"], "servo_max_speed"),
    (["ucs", S, "--confining", "1MPa", "-o", OUT + "/r.h5"], "biaxial"),
    (["ucs", S, "--grip-fraction", "0.1", "-o", OUT + "/r.h5"], "only the tension test has grips"),
    (["ucs", S, "--set", "fj_emod=20", "-o", OUT + "/r.h5"], "has no unit"),
    (["study", "envelope", "--specimen", S, "--confining", "0,2MPa,5", "-o", OUT + "/st"], "'5' has no unit"),
    (["calibrate", "--ucs", "29.24", "--preset", "small", "-o", OUT + "/cal"], "'29.24' has no unit"),
    (["ucs", S, "--set", "confining=1MPa", "-o", OUT + "/r.h5"], "confining"),
    (["ucs", S, "--set", "stop_rule=split", "-o", OUT + "/r.h5"], "split"),
    # resume
    (["resume", "{inputs}/missing.h5"], "does not exist"),
    (["resume", "{inputs}"], "directory"),
    (["resume", "{inputs}/notes.txt"], "HDF5"),
    (["resume", "{inputs}/foreign.h5"], "not a rockdem run file"),
    (["resume", "{inputs}/nosummary.h5"], "no summary"),
    (["resume", "{flipped}"], "damaged"),
    (["resume", "{cut}", "--threads", "0"], "threads"),
    # report
    (["report", "{inputs}/missing.h5"], "does not exist"),
    (["report", "{inputs}/foreign.h5"], "not a rockdem run file"),
    (["report", "{inputs}/empty_run.h5"], "damaged"),
    (["report", "{inputs}/study_like"], "not a study"),
    (["report", "{inputs}/run.h5", "-o", "{inputs}/afile"], "not a directory"),
    # vtk
    (["vtk", "{inputs}/missing.h5"], "does not exist"),
    (["vtk", "{inputs}"], "directory"),
    (["vtk", "{inputs}/notes.txt"], "HDF5"),
    (["vtk", "{inputs}/run.h5", "-o", "{inputs}/afile"], "not a directory"),
    # study envelope
    (["study", "envelope", "--specimen", S, "--confining", "0,5MPa", "-o", OUT + "/st"], "at least 3"),
    (["study", "envelope", "--specimen", S, "--confining", "0,5,5MPa", "-o", OUT + "/st"], "twice"),
    (["study", "envelope", "--specimen", S, "--confining", "-1,5,10MPa", "-o", OUT + "/st"], "confining"),
    (["study", "envelope", "--specimen", S, "--confining", "0,5MPa,2GPa", "-o", OUT + "/st"], "too large"),
    (["study", "envelope", "--specimen", S, "--confining", "0,5,10mm", "-o", OUT + "/st"], "confining"),
    (["study", "envelope", "--specimen", "{inputs}/disk.h5", "--confining", "0,5,10MPa", "-o", OUT + "/st"],
     "rectangular"),
    (["study", "envelope", "--preset", "thesis-calibration-disk", "--confining", "0,5,10MPa", "-o", OUT + "/st"],
     "rectangular"),
    (["study", "envelope", "--confining", "0,5,10MPa", "-o", OUT + "/st"], "--specimen"),
    (["study", "envelope", "--specimen", S, "--seeds", "1,2", "--confining", "0,5,10MPa", "-o", OUT + "/st"],
     "--preset"),
    (["study", "envelope", "--specimen", S, "--confining", "0,5,10MPa", "-s", "confining=1MPa", "-o", OUT + "/st"],
     "--confining"),
    (["study", "envelope", "--specimen", S, "--confining", "0,5,10MPa", "-s", "fj_ten=-1MPa", "-o", OUT + "/st"],
     "fj_ten"),
    (["study", "envelope", "--specimen", S, "--confining", "0,5,10MPa", "--material", "{inputs}/unknown.toml", "-o",
      OUT + "/st"], "fj_strength"),
    # study parametric
    (["study", "parametric", "--tests", "bogus", "-o", OUT + "/st"], "--tests"),
    (["study", "parametric", "--grid", "{inputs}/missing.toml", "-o", OUT + "/st"], "does not exist"),
    (["study", "parametric", "--grid", "{inputs}/grid_unknown.toml", "--specimen", S, "-o", OUT + "/st"], "fj_tenn"),
    (["study", "parametric", "--grid", "{inputs}/grid_huge.toml", "--specimen", S, "-o", OUT + "/st"],
     "combinations"),
    (["study", "parametric", "--specimen", S, "--preset", "small", "-o", OUT + "/st"], "not both"),
    (["study", "parametric", "--specimen", "{inputs}/missing.h5", "-o", OUT + "/st"], "does not exist"),
    (["study", "parametric", "--quick", "-o", "{inputs}/afile"], "not a directory"),
    (["study", "parametric", "--preset", "granite", "-o", OUT + "/st"], "unknown preset"),
    (["study", "parametric", "--quick", "--seed", "99999999999999999999999", "-o", OUT + "/st"], "seed"),
    (["study", "parametric", "--quick", "--executor", "bogus", "-o", OUT + "/st"], "executor"),
    (["study", "parametric", "--quick", "--workers", "0", "-o", OUT + "/st"], "workers"),
    (["study", "parametric", "--quick", "--seeds", "1,1", "-o", OUT + "/st"], "repeats"),
    (["study", "parametric", "--specimen", S, "--seeds", "1,2", "-o", OUT + "/st"], "--seeds"),
    # studies over the specimen
    (["study", "heterogeneous", "--fractions", "120", "-o", OUT + "/st"], "--fractions"),
    (["study", "heterogeneous", "--fractions", "a,b", "-o", OUT + "/st"], "--fractions"),
    (["study", "heterogeneous", "--grid", "{inputs}/grid_fractions.toml", "-o", OUT + "/st"], "sum to 1"),
    (["study", "heterogeneous", "--seeds", "2,2", "-o", OUT + "/st"], "repeats"),
    (["study", "lineation", "--angles", "95", "-o", OUT + "/st"], "--angles"),
    (["study", "lineation", "--quick", "--grid", "{inputs}/grid_long_rods.toml", "-o", OUT + "/st"], "fit"),
    (["study", "lineation", "--tests", "bogus", "-o", OUT + "/st"], "--tests"),
    (["study", "run", "{inputs}/grid_unknown_key.toml", "-o", OUT + "/st"], "spacing"),
    (["study", "run", "{inputs}/grid_no_base.toml", "-o", OUT + "/st"], "[study]"),
    (["study", "run", "{inputs}/missing.toml", "-o", OUT + "/st"], "does not exist"),
    (["study", "run", "{inputs}/grid_gap_ratio.toml", "-o", OUT + "/st"], "negative"),
    # calibrate
    (["calibrate", "--specimen", S, "-o", OUT + "/c"], "give at least one target"),
    (["calibrate", "--ucs", "20MPa", "--tensile", "50MPa", "--specimen", S, "-o", OUT + "/c"], "must exceed"),
    (["calibrate", "--ucs", "20MPa", "--set", "fj_coh=5MPa", "--specimen", S, "-o", OUT + "/c"], "fixes"),
    (["calibrate", "--ucs", "20MPa", "--lab-compression", "{inputs}/lab_ok.csv", "--specimen", S, "-o",
      OUT + "/c"], "both give"),
    (["calibrate", "--poisson", "0.7", "--specimen", S, "-o", OUT + "/c"], "poisson"),
    (["calibrate", "--ucs", "abc", "--specimen", S, "-o", OUT + "/c"], "ucs"),
    (["calibrate", "--ucs", "20MPa", "--mode", "bogus", "--specimen", S, "-o", OUT + "/c"], "mode"),
    (["calibrate", "--ucs", "20MPa", "--specimen", S, "-o", "{inputs}/afile"], "not a directory"),
    (["calibrate", "--ucs", "20MPa", "-o", OUT + "/c"], "one of them"),
    (["calibrate", "--ucs", "20MPa", "--tol", "0.9", "--specimen", S, "-o", OUT + "/c"], "tol"),
    (["calibrate", "--ucs", "20MPa", "--max-sims", "0", "--specimen", S, "-o", OUT + "/c"], "max-sims"),
    (["calibrate", "--lab-compression", "{inputs}/missing.csv", "--specimen", S, "-o", OUT + "/c"], "does not exist"),
    (["calibrate", "--lab-compression", "{inputs}/lab.csv", "--specimen", S, "-o", OUT + "/c"], "number"),
    (["calibrate", "--ucs", "20MPa", "--specimen", "{inputs}/missing.h5", "-o", OUT + "/c"], "does not exist"),
    # demo
    (["demo", "-o", "{inputs}/afile"], "not a directory"),
    (["demo", "--threads", "0", "-o", OUT + "/d"], "threads"),
]


def _fill(args, files, out, cut_runs):
    cut, flipped = cut_runs
    subs = {"{spec}": str(files / "spec.h5"), "{out}": str(out), "{inputs}": str(files), "{cut}": str(cut),
            "{flipped}": str(flipped)}  # fmt: skip
    filled = []
    for a in args:
        for k, v in subs.items():
            a = a.replace(k, v)
        filled.append(a)
    return filled


def _listing(folder):
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*"))


def test_there_are_enough_cases():
    assert len(CASES) >= 60 and {c[0][0] for c in CASES} >= {"specimen", "ucs", "tension", "resume", "report",
                                                                "vtk", "study", "calibrate", "demo"}  # fmt: skip


@pytest.mark.parametrize("args, word", CASES, ids=[f"{i}-{' '.join(c[0][:3])}" for i, c in enumerate(CASES)])
def test_bad_input_is_one_line_exit_2_and_leaves_nothing(files, cut_runs, tmp_path, args, word):
    out = tmp_path / "out"
    out.mkdir()
    before_inputs, before_cut = _listing(files), _listing(cut_runs[0].parent)
    r = invoke(*_fill(args, files, out, cut_runs))
    lines = r.stderr.strip().splitlines()
    assert r.exit_code == 2, (r.exit_code, r.output)
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    assert word in lines[0], lines[0]
    assert r.stdout == ""
    assert _listing(out) == [], "output left behind"
    assert _listing(files) == before_inputs and _listing(cut_runs[0].parent) == before_cut


def test_a_second_resume_of_a_locked_run_is_refused(cut_runs, tmp_path):
    """While one process holds a run file's lock, ``rockdem resume`` of it exits 2 and runs nothing."""
    from rockdem.io.locks import output_lock

    run = tmp_path / "locked.h5"
    shutil.copy(cut_runs[0], run)
    with output_lock(run):
        r = invoke("resume", run, "--json")
    assert r.exit_code == 2 and "another process" in r.stderr and r.stdout == ""
    with h5py.File(run) as f:
        assert f.attrs["status"] == "running"  # untouched
    r = invoke("resume", run, "--json", "--threads", 1)
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["stop_reason"] in ("post_peak", "max_strain")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["locked.h5"]  # no lock or temporary file left
