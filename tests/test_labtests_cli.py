"""``rockdem ucs | tension | resume``: output contract, bad input, resume in a fresh process."""

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numba
import numpy as np
import pytest
from labtest_specimens import flat_specimen

from helpers import invoke

COMMON_KEYS = ["cracks_tension", "cracks_shear", "fragments", "steps", "seconds", "max_step_strain_rate", "stop_reason",
               "valid", "not_valid_because"]  # fmt: skip
UCS_KEYS = ["ucs_pa", "young_pa", "young_secant_pa", "poisson", "young_circle_pa", "poisson_circle", "young_elastic_pa",
            "poisson_elastic", "strain_at_peak", "sigma_ci_pa", "sigma_cd_pa", *COMMON_KEYS]  # fmt: skip
TENSION_KEYS = ["tensile_pa", "tensile_grip_pa", "strain_at_peak", *COMMON_KEYS]
ROCKDEM = [sys.executable, "-m", "rockdem.cli"]




@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    sf = pytest.importorskip("rockdem.io.specimen_file")
    path = tmp_path_factory.mktemp("spec") / "spec.h5"
    sf.save_specimen(flat_specimen(0.006, 0.012), path)
    return path


def _digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize("test", ["ucs", "tension"])
@pytest.mark.parametrize(
    "extra, message",
    [
        (["--set", "fj_bogus=1"], "unknown parameter"),
        (["--set", "noequals"], "name=value"),
        (["--stop-fraction", "0"], "stop_fraction"),
        (["--stop-fraction", "1"], "stop_fraction"),
        (["--stop-fraction", "1.5"], "stop_fraction"),
        (["--speed", "0"], "speed"),
        (["--speed", "-5mm/s"], "speed"),
        (["--speed", "5MPa"], "speed"),
        (["--set", "fj_ten=-1MPa"], "fj_ten"),
    ],
)
def test_bad_parameters_exit_2_without_output(tmp_path, test, extra, message):
    out = tmp_path / "run.h5"
    r = invoke(test, tmp_path / "missing.h5", "-o", out, "--json", *extra)
    assert r.exit_code == 2
    assert r.stderr.startswith("error: ") and message in r.stderr
    assert r.stdout == ""
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_missing_and_foreign_specimen_files(tmp_path):
    out = tmp_path / "run.h5"
    r = invoke("ucs", tmp_path / "missing.h5", "-o", out)
    assert r.exit_code == 2 and "does not exist" in r.stderr
    text = tmp_path / "notes.h5"
    text.write_text("not a specimen")
    r = invoke("ucs", text, "-o", out, "--json")
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and r.stdout == ""
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.arange(3)
    r = invoke("tension", other, "-o", out)
    assert r.exit_code == 2 and r.stderr.startswith("error: ")
    r = invoke("ucs", tmp_path, "-o", out)
    assert r.exit_code == 2 and r.stderr.startswith("error: ")
    assert not out.exists()


def test_bad_material_file_and_output(tmp_path, spec_file):
    out = tmp_path / "run.h5"
    mat = tmp_path / "m.toml"
    mat.write_text('fj_emod = "20GPa"\nfj_strength = 3\n')
    r = invoke("ucs", spec_file, "--material", mat, "-o", out)
    assert r.exit_code == 2 and "fj_strength" in r.stderr
    mat.write_text("fj_emod = [\n")
    r = invoke("ucs", spec_file, "--material", mat, "-o", out)
    assert r.exit_code == 2 and "TOML" in r.stderr
    r = invoke("ucs", spec_file, "--material", tmp_path / "none.toml", "-o", out)
    assert r.exit_code == 2 and "does not exist" in r.stderr
    r = invoke("ucs", spec_file, "-o", tmp_path / "no" / "dir" / "run.h5")
    assert r.exit_code == 2 and "does not exist" in r.stderr
    before = _digest(spec_file)
    r = invoke("ucs", spec_file, "-o", spec_file)
    assert r.exit_code == 2 and "specimen" in r.stderr
    assert _digest(spec_file) == before
    assert not out.exists()


def test_resume_bad_files(tmp_path):
    r = invoke("resume", tmp_path / "missing.h5", "--json")
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and r.stdout == ""
    p = tmp_path / "x.h5"
    p.write_text("x")
    r = invoke("resume", p)
    assert r.exit_code == 2 and "HDF5" in r.stderr


# ----------------------------------------------------------------- real runs
def _run(args, cwd):
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    return subprocess.run(ROCKDEM + [str(a) for a in args], capture_output=True, text=True, cwd=cwd, env=env,
                          timeout=600, check=False)  # fmt: skip


def test_ucs_json_contract_and_run_file(tmp_path, spec_file):
    before = _digest(spec_file)
    mat = tmp_path / "m.toml"
    mat.write_text('[material]\nname = "test"\nfj_ten = "3MPa"\nfj_coh = "9 MPa"\n')
    out = tmp_path / "ucs.h5"
    p = _run(["ucs", spec_file, "--material", mat, "--set", "fj_coh=8MPa", "--speed", "50mm/s", "--set",
              "max_steps=1500", "-o", out, "--json"], tmp_path)  # fmt: skip
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert len(lines) == 1
    res = json.loads(lines[0])
    assert list(res) == [*UCS_KEYS, "path"] and res["path"] == str(out.resolve()), "the results and the file written"
    assert res["steps"] == 1500
    assert "warning: step strain rate" in p.stderr  # 50 mm/s on 12 mm: far above 1.1e-8
    with h5py.File(out, "r") as f:
        assert f.attrs["status"] == "complete"
        assert f["parameters/material"].attrs["fj_ten"] == 3e6 and f["parameters/material"].attrs["fj_coh"] == 8e6
        assert json.loads(f.attrs["summary"])["ucs_pa"] == res["ucs_pa"]
        assert f.attrs["specimen_path"] == str(spec_file.resolve())
    assert _digest(spec_file) == before
    # human-readable form
    p = _run(["ucs", spec_file, "--set", "max_steps=300", "-o", tmp_path / "h.h5"], tmp_path)
    assert p.returncode == 0 and "UCS" in p.stdout


def test_tension_json_contract(tmp_path, spec_file):
    out = tmp_path / "t.h5"
    p = _run(["tension", spec_file, "--speed", "10mm/s", "--grip-fraction", "0.6mm", "--circle-fraction", "0.7",
              "-o", out, "--json"], tmp_path)  # fmt: skip
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    assert list(res) == [*TENSION_KEYS, "path"] and res["tensile_pa"] > 0 and res["path"] == str(out.resolve())
    with h5py.File(out, "r") as f:
        h = f["specimen"].attrs["height"]
        assert f["parameters"].attrs["grip_fraction"] == pytest.approx(0.6e-3 / h)
        assert f["parameters"].attrs["circle_fraction"] == 0.7


def test_resume_in_a_fresh_process_is_bit_identical(tmp_path, spec_file):
    from rockdem.io.runfile import read_run
    from rockdem.io.specimen_file import load_specimen
    from rockdem.labtests import run_labtest

    spec = load_specimen(spec_file)
    params = {"speed": "50mm/s", "checkpoint_every": 600, "max_steps": 2000}
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        run_labtest("ucs", spec, params, out=tmp_path / "full.h5")

        class Stop(Exception):
            pass

        def kill(job):
            raise Stop

        with pytest.raises(Stop):
            run_labtest("ucs", spec, params, out=tmp_path / "cut.h5", on_checkpoint=kill)
    finally:
        numba.set_num_threads(n)
    p = _run(["resume", tmp_path / "cut.h5", "--json"], tmp_path)
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    a, b = read_run(tmp_path / "full.h5").main, read_run(tmp_path / "cut.h5").main
    for k in a.series:
        assert np.array_equal(a.series[k], b.series[k], equal_nan=True), k
    for k in a.cracks:
        assert np.array_equal(a.cracks[k], b.cracks[k]), k
    assert res["steps"] == a.analysis["summary"]["steps"] == 2000
    # resuming a complete run prints its result again
    p = _run(["resume", tmp_path / "cut.h5", "--json"], tmp_path)
    assert p.returncode == 0 and json.loads(p.stdout) == res and "already complete" in p.stderr


def test_progress_line():
    """Before the peak no end is promised (no total); after it the progress is the stress drop's share of the
    drop that stops the test, never going back; the final line is written."""
    import io

    from rockdem.cli.common import ProgressLine

    buf = io.StringIO()
    line = ProgressLine(buf, every=0.0)
    info = {"test": "ucs", "step": 1000, "strain": 1e-4, "stress": 5e6, "peak": 5e6, "peak_seconds": 1.0, "cracks": 3,
            "seconds": 2.0, "max_strain": 0.02, "stop_fraction": 0.9, "post_peak": False, "stopped": False}  # fmt: skip
    line(info)
    task = line.progress.tasks[0]
    assert task.total is None and task.completed == 0
    line({**info, "stress": 4.75e6, "post_peak": True, "seconds": 3.0})  # half way down to 90% of the peak
    assert task.total == 1.0 and task.completed == pytest.approx(0.5)
    line({**info, "stress": 4.9e6, "post_peak": True, "seconds": 3.5})  # the stress recovers a little
    assert task.completed == pytest.approx(0.5)
    line({**info, "stress": 4.5e6, "post_peak": True, "stopped": True})
    assert task.completed == task.total == 1.0
    line.close()
    text = buf.getvalue()
    assert "strain 0.0100% 4.500 MPa (peak 5.000) 3 cracks" in text and text.startswith("ucs")


@pytest.mark.parametrize("kratio", [1.5, 3.0])
def test_hex_lattice_poisson_from_the_command_line(tmp_path, kratio):
    """`rockdem ucs` on the hex-lattice preset with unbreakable bonds gives the lattice's nu within 2%.

    Lattice springs per bond K_n = E* t, K_s = K_n / kappa*: nu = (K_n - K_s) / (3 K_n + K_s)
    (docs/model.md 6.5). The elastic nu (no crack ever forms) and the circle's are both checked.
    """
    spec = tmp_path / "hex.h5"
    assert _run(["specimen", "hex-lattice", "-o", spec, "--json"], tmp_path).returncode == 0
    p = _run(["ucs", spec, "--set", "fj_ten=1e15", "--set", "fj_coh=1e15", "--set", f"fj_kratio={kratio}",
              "--max-strain", "0.0005", "--checkpoint-every", "0", "-o", tmp_path / "r.h5", "--json",
              "--threads", "1"], tmp_path)  # fmt: skip
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    nu = (1 - 1 / kratio) / (3 + 1 / kratio)
    assert res["stop_reason"] == "max_strain" and res["cracks_tension"] + res["cracks_shear"] == 0
    assert res["valid"]["poisson_elastic"] and not res["valid"]["ucs_pa"]  # no peak: no UCS, but elastic nu
    assert res["poisson_elastic"] == pytest.approx(nu, rel=0.02)
    assert res["poisson_circle"] == pytest.approx(nu, rel=0.02)
