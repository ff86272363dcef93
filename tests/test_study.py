"""Parametric studies end to end: local pool, Dask LocalCluster, resuming after real kills.

Runs are kept short with a test-parameter cap (max_steps) in the grid's [fixed]
table: the study machinery, not the physics, is under test here.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from labtest_specimens import flat_specimen
from rockdem.io.specimen_file import save_specimen
from helpers import invoke as cli

GRID = """[grid]
fj_ten = ["2MPa", "4MPa"]
fj_coh = ["10MPa", "20MPa"]
[fixed]
speed = "50mm/s"
max_steps = {steps}
sample_every = 100
"""


@pytest.fixture(scope="module")
def specimen_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "spec.h5"
    save_specimen(flat_specimen(width=0.006, height=0.012), path)
    return path


def grid_file(tmp_path, steps=1500):
    p = tmp_path / "grid.toml"
    p.write_text(GRID.format(steps=steps))
    return p


def results(d):
    return {p.stem: json.loads(p.read_text()) for p in (Path(d) / "results").glob("*.json")}




def test_local_study_writes_runs_table_figures_and_report(tmp_path, specimen_file):
    out = tmp_path / "study"
    r = cli("study", "parametric", "--specimen", specimen_file, "--grid", grid_file(tmp_path), "--workers", 2,
            "-o", out, "--json")  # fmt: skip
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["total"] == summary["done"] == 8 and summary["failed"] == 0
    res = results(out)
    assert len(res) == 8 and all(v["status"] == "ok" for v in res.values())
    assert all((out / v["run_file"]).exists() for v in res.values())
    rows = (out / "results.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + 4  # one row per material
    header = rows[0].split(",")
    for col in ("material", "fj_ten_pa", "fj_coh_pa", "ucs_pa", "tensile_pa", "ucs_over_tensile", "young_pa", "poisson",
                "ucs_stop_reason", "ucs_pa_valid", "sigma_ci_pa", "sigma_cd_pa", "ucs_status", "tension_status"):
        assert col in header
    assert (out / "report.html").exists() and list((out / "figures").glob("*.png"))
    # same input: a second start runs nothing
    r2 = cli("study", "parametric", "--specimen", specimen_file, "--grid", grid_file(tmp_path), "-o", out, "--json")
    assert r2.exit_code == 0, r2.output
    assert json.loads(r2.stdout.strip().splitlines()[-1])["ran"] == 0
    # another grid in the same directory is refused
    other = tmp_path / "other.toml"
    other.write_text(GRID.format(steps=1600))
    r3 = cli("study", "parametric", "--specimen", specimen_file, "--grid", other, "-o", out)
    assert r3.exit_code == 2 and "different study" in r3.output


def test_dask_local_cluster(tmp_path, specimen_file):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    r = cli("study", "parametric", "--specimen", specimen_file, "--grid", grid_file(tmp_path), "--tests", "ucs",
            "--executor", "dask", "--workers", 2, "-o", out, "--json")  # fmt: skip
    assert r.exit_code == 0, r.output
    res = results(out)
    assert len(res) == 4 and all(v["status"] == "ok" for v in res.values())


def _driver(tmp_path, specimen_file, out, steps):
    cmd = [sys.executable, "-m", "rockdem.cli", "study", "parametric", "--specimen", str(specimen_file), "--grid",
           str(grid_file(tmp_path, steps)), "--workers", "1", "-o", str(out), "--json"]  # fmt: skip
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)


def _children(pid):
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def _wait_for(cond, timeout):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if cond():
            return True
        time.sleep(0.2)
    return False


def test_killed_driver_resumes_without_losing_or_repeating_runs(tmp_path, specimen_file):
    out = tmp_path / "killed"
    p = _driver(tmp_path, specimen_file, out, steps=4000)
    assert _wait_for(lambda: len(results(out)) >= 2, 240), p.stderr.read().decode() if p.poll() is not None else ""
    workers = _children(p.pid)
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    # workers die with the driver (no orphan keeps running a task)
    assert _wait_for(lambda: not any(os.path.exists(f"/proc/{w}") and _is_alive(w) for w in workers), 10)
    before = {k: (v["seconds"], (out / "results" / f"{k}.json").stat().st_mtime_ns) for k, v in results(out).items()}
    assert 2 <= len(before) < 8
    p2 = _driver(tmp_path, specimen_file, out, steps=4000)
    stdout, stderr = p2.communicate(timeout=600)
    assert p2.returncode == 0, stderr.decode()
    summary = json.loads(stdout.decode().strip().splitlines()[-1])
    assert summary["done"] == 8 and summary["ran"] == 8 - len(before)
    after = results(out)
    assert len(after) == 8 and all(v["status"] == "ok" for v in after.values())
    for k, (sec, mtime) in before.items():  # finished runs untouched: not run twice
        assert (out / "results" / f"{k}.json").stat().st_mtime_ns == mtime
    assert not list((out / "runs").glob(".*.tmp")) and not list((out / "results").glob(".*.tmp"))


def _is_alive(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            return "State:\tZ" not in f.read()
    except FileNotFoundError:
        return False


def test_killed_worker_is_replaced_and_its_task_rerun(tmp_path, specimen_file):
    out = tmp_path / "worker"
    p = _driver(tmp_path, specimen_file, out, steps=4000)
    def workers():
        return [w for w in _children(p.pid) if b"spawn_main" in Path(f"/proc/{w}/cmdline").read_bytes()]

    assert _wait_for(lambda: len(results(out)) >= 1 and workers(), 240)
    killed = workers()
    for w in killed:
        os.kill(w, signal.SIGKILL)
    stdout, stderr = p.communicate(timeout=600)
    assert p.returncode == 0, stderr.decode()
    res = results(out)
    assert killed and len(res) == 8 and all(v["status"] == "ok" for v in res.values()), res


def test_bad_input_is_refused_before_any_simulation(tmp_path, specimen_file):
    bad = tmp_path / "bad.toml"
    bad.write_text('[grid]\nfj_tenn = ["2MPa"]\n')
    r = cli("study", "parametric", "--specimen", specimen_file, "--grid", bad, "-o", tmp_path / "a")
    assert r.exit_code == 2 and "fj_tenn" in r.output
    r = cli("study", "parametric", "--specimen", tmp_path / "missing.h5", "-o", tmp_path / "b")
    assert r.exit_code == 2 and "missing.h5" in r.output
    r = cli("study", "parametric", "--specimen", specimen_file, "--tests", "brazil", "-o", tmp_path / "c")
    assert r.exit_code == 2 and "--tests" in r.output
    pytest.importorskip("dask.distributed")
    r = cli("study", "parametric", "--specimen", specimen_file, "--executor", "dask", "--scheduler",
            "tcp://127.0.0.1:9", "-o", tmp_path / "d")  # fmt: skip
    assert r.exit_code == 2 and "does not answer" in r.output
    assert not (tmp_path / "d").exists()
