"""``rockdem specimen``: presets, TOML configs, --set with units, --json, bad input (exit 2, no file)."""

import json

import pytest

from rockdem.io.specimen_file import load_specimen
from helpers import invoke

KEYS = {"balls", "porosity", "coordination", "bonds", "bonds_per_ball", "gap_ratio", "bulk_density", "pressure_pa",
        "seconds", "hash"}  # fmt: skip




def test_json_output_and_reproducible_file(tmp_path):
    out = tmp_path / "s.h5"
    r = invoke("specimen", "small", "--seed", 3, "-o", out, "--json")
    assert r.exit_code == 0, r.output
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 1
    row = json.loads(lines[0])
    assert set(row) == KEYS | {"path"} and row["path"] == str(out.resolve()), "the figures and the file written"
    spec = load_specimen(out)
    assert row["hash"] == spec.content_hash() and row["balls"] == spec.n_balls and row["bonds"] == spec.n_bonds
    assert row["pressure_pa"] == pytest.approx(1e5, rel=0.01)
    assert spec.meta["seed"] == 3
    r2 = invoke("specimen", "small", "--seed", 3, "-o", tmp_path / "t.h5", "--json")
    assert json.loads(r2.stdout)["hash"] == row["hash"]


def test_fractures_from_a_config_with_a_csv_next_to_it(tmp_path):
    """docs/genesis.md "Fractures": a relative csv path is read next to the config file; the JSON line and
    the summary count the fractures and smooth joints."""
    d = tmp_path / "cfg"
    d.mkdir()
    (d / "joints.csv").write_text("x,y,dip,length\n5mm,10mm,45,3cm\n")
    (d / "rock.toml").write_text('preset = "small"\nseed = 4\n[smooth_joint]\nsj_kn = "20GPa/mm"\n'
                                 'sj_ks = "10GPa/mm"\n[[fractures]]\ncsv = "joints.csv"\n')
    r = invoke("specimen", d / "rock.toml", "-o", tmp_path / "j.h5", "--json", "--set", "smooth_joint.sj_fric=0.3")
    assert r.exit_code == 0, r.output
    row = json.loads(r.stdout)
    assert set(row) == KEYS | {"fractures", "smooth_joints", "path"}
    assert row["fractures"] == 1 and row["smooth_joints"] > 10
    spec = load_specimen(tmp_path / "j.h5")
    assert spec.n_smooth == row["smooth_joints"] and set(spec.smooth_joints["params"]["sj_fric"]) == {0.3}
    r = invoke("specimen", d / "rock.toml", "-o", tmp_path / "k.h5")
    assert r.exit_code == 0 and "smooth joints" in r.stdout and "1 fractures" in r.stdout


def test_human_summary(tmp_path):
    out = tmp_path / "s.h5"
    r = invoke("specimen", "small", "-o", out, "--set", "fj_emod=30GPa", "--set", "gap=0.1mm")
    assert r.exit_code == 0, r.output
    text = r.stdout
    for word in ("balls", "flat joints", "porosity", "coordination", "radius histogram", "< 2 contacts",
                 "fabric anisotropy", "hash"):  # fmt: skip
        assert word in text
    spec = load_specimen(out)
    assert (spec.fj_params["fj_emod"] == 30e9).all()
    assert spec.meta["generator"]["genesis"]["gap"] == pytest.approx(0.1e-3)


def test_toml_config(tmp_path):
    cfg = tmp_path / "mix.toml"
    cfg.write_text("""
preset = "small"
seed = 4
[set]
height = "1.5cm"

[[phases]]
name = "mixture1"
rmin = "0.3mm"
rmax = "0.4mm"
density = 2245
fj_emod = "8.1GPa"
fj_kratio = 2.5
fj_ten = "4.52MPa"
fj_coh = "14.6MPa"

[[phases]]
name = "mixture2"
rmin = "0.3mm"
rmax = "0.4mm"
density = 2700
fj_emod = "20GPa"
fj_kratio = 2.5
fj_ten = "15MPa"
fj_coh = "20MPa"

[assignment]
kind = "random"
fractions = [0.5, 0.5]
""")
    out = tmp_path / "mix.h5"
    r = invoke("specimen", cfg, "-o", out, "--json", "--set", "mixture2.fj_coh=25MPa")
    assert r.exit_code == 0, r.output
    spec = load_specimen(out)
    assert spec.height == pytest.approx(0.015) and spec.meta["seed"] == 4
    assert set(spec.phase.tolist()) == {0, 1}
    assert spec.phases[1]["fj_coh"] == 25e6
    both2 = (spec.phase[spec.pairs[:, 0]] == 1) & (spec.phase[spec.pairs[:, 1]] == 1)
    assert (spec.fj_params["fj_coh"][both2] == 25e6).all()


@pytest.mark.parametrize(
    "args, message",
    [
        (["nope"], "unknown preset"),
        (["small", "--set", "rmin=0.5mm"], "rmin"),
        (["small", "--set", "porosity=1.2"], "porosity"),
        (["small", "--set", "porosity=0"], "porosity"),
        (["small", "--set", "width=2mm"], "width"),
        (["small", "--set", "fj_bogus=1"], "unknown parameter"),
        (["small", "--set", "noequals"], "name=value"),
        (["small", "--set", "gap=3MPa"], "gap"),
        (["small", "--seed", "-2"], "seed"),
        (["missing.toml"], "does not exist"),
    ],
)
def test_bad_input_exits_2_without_a_file(tmp_path, args, message):
    out = tmp_path / "s.h5"
    r = invoke("specimen", *args, "-o", out, "--json")
    assert r.exit_code == 2, r.output
    assert r.stderr.startswith("error: ") and message in r.stderr
    assert r.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_bad_config_files_and_outputs(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("width = [\n")
    r = invoke("specimen", bad, "-o", tmp_path / "s.h5")
    assert r.exit_code == 2 and "TOML" in r.stderr
    bad.write_text('[specimen]\nwidth = "1cm"\nheight = "2cm"\nlength = 3\n')
    r = invoke("specimen", bad, "-o", tmp_path / "s.h5")
    assert r.exit_code == 2 and "length" in r.stderr
    bad.write_text('[specimen]\nwidth = "1cm"\nheight = "2cm"\n')
    r = invoke("specimen", bad, "-o", tmp_path / "s.h5")
    assert r.exit_code == 2 and "phases" in r.stderr
    r = invoke("specimen", "small", "-o", tmp_path / "no" / "dir" / "s.h5")
    assert r.exit_code == 2 and "does not exist" in r.stderr
    r = invoke("specimen", "small", "-o", tmp_path)
    assert r.exit_code == 2 and "directory" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]
