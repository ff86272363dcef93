"""The installation gap as a length or relative to the mean radius (docs/genesis.md, "Resolution and the
installation gap"): one reader (``gap = "0.57R"``), R_mean of mixtures, the reported bond density."""

import json

import h5py
import numpy as np
import pytest
from helpers import invoke

from rockdem.genesis import as_config, make_specimen, preset_config
from rockdem.genesis.config import parse_gap
from rockdem.genesis.presets import PRESETS
from rockdem.io.specimen_file import load_specimen, save_specimen

PHASE = {"density": 2400, "fj_emod": "10GPa", "fj_kratio": 2, "fj_ten": "1MPa", "fj_coh": "1MPa"}
FINE = {"name": "fine", "rmin": "0.3mm", "rmax": "0.4mm", **PHASE}
COARSE = {"name": "coarse", "rmin": "0.7mm", "rmax": "0.9mm", **PHASE}


def test_parse_gap_reads_a_length_or_a_ratio():
    assert parse_gap("0.2mm") == (pytest.approx(0.2e-3), None)
    assert parse_gap(2e-4) == (pytest.approx(2e-4), None)
    assert parse_gap("0.57R") == (None, 0.57)
    assert parse_gap(" 1e-1 R ") == (None, 0.1)
    assert parse_gap("0R") == (None, 0.0)


def test_a_ratio_is_a_multiple_of_the_mean_nominal_radius():
    cfg = preset_config("small", overrides={"gap": "0.5R"})
    assert cfg.mean_radius == pytest.approx(0.35e-3)
    assert cfg.gap == pytest.approx(0.5 * 0.35e-3) and cfg.gap_ratio == pytest.approx(0.5)
    lattice = preset_config("hex-lattice", overrides={"gap": "0.1R"})
    assert lattice.gap == pytest.approx(0.025e-3)  # the lattice's one radius, 0.25 mm


@pytest.mark.parametrize("fractions, r_mean", [([1.0, 0.0], 0.35e-3), ([0.0, 1.0], 0.8e-3),
                                               ([0.25, 0.75], 0.25 * 0.35e-3 + 0.75 * 0.8e-3)])  # fmt: skip
def test_mixtures_weight_the_phases_mean_radii_by_area(fractions, r_mean):
    raw = {"preset": "thesis-calibration", "phases": [FINE, COARSE], "genesis": {"gap": "0.5R"},
           "assignment": {"kind": "random", "fractions": fractions}}  # fmt: skip
    cfg = as_config(raw)
    assert cfg.mean_radius == pytest.approx(r_mean) and cfg.gap == pytest.approx(0.5 * r_mean)


def test_every_preset_states_its_gap():
    for name, raw in PRESETS.items():
        gap = raw["genesis"]["gap"]
        assert isinstance(gap, str) and gap, name
        length, ratio = parse_gap(gap)
        assert (length is None) != (ratio is None), name


def test_the_calibration_specimen_has_the_parametric_specimens_gap_ratio():
    """The preset decision (docs/genesis.md, "Resolution and the installation gap"): thesis-calibration bonds
    at the gap ratio of thesis-parametric (0.2 mm on R_mean 0.35 mm), 0.457 mm on its 0.7-0.9 mm balls."""
    par, cal = preset_config("thesis-parametric"), preset_config("thesis-calibration")
    assert cal.gap / 0.8e-3 == pytest.approx(par.gap / 0.35e-3, rel=1e-3)
    assert cal.gap == pytest.approx(0.457e-3, rel=1e-3)


def test_the_ratio_and_the_equal_length_make_the_same_specimen():
    """``gap = "xR"`` is only another way to write the length x R_mean: the same bonds, the same hash."""
    a = make_specimen("small", seed=2, overrides={"gap": "0.3R"})
    b = make_specimen("small", seed=2, overrides={"gap": 0.3 * 0.35e-3})
    assert a.content_hash() == b.content_hash()
    p, r = a.positions, a.radius
    g = np.hypot(*(p[a.pairs[:, 1]] - p[a.pairs[:, 0]]).T) - r[a.pairs[:, 0]] - r[a.pairs[:, 1]]
    assert g.max() <= 0.3 * 0.35e-3 + 1e-15
    st = a.meta["stats"]
    assert st["gap_ratio"] == pytest.approx(0.3) and st["gap"] == pytest.approx(0.105e-3)
    assert st["bonds_per_ball"] == pytest.approx(2 * a.n_bonds / a.n_balls)


def test_bond_density_rises_with_the_gap_ratio():
    """More of each ball's neighbours lie within a larger gap: 2 F / N grows with g_i / R_mean (from the
    touching pairs, the coordination, at 0R)."""
    bpb = [make_specimen("small", seed=1, overrides={"gap": f"{x}R"}).meta["stats"] for x in (0.0, 0.3, 0.6)]
    assert bpb[0]["bonds_per_ball"] == pytest.approx(bpb[0]["coordination"], rel=0.02)
    assert bpb[0]["bonds_per_ball"] < bpb[1]["bonds_per_ball"] < bpb[2]["bonds_per_ball"]


def test_specimen_file_json_and_summary_report_bonds_per_ball_and_gap_ratio(tmp_path):
    out = tmp_path / "s.h5"
    r = invoke("specimen", "small", "--seed", 1, "--set", "gap=0.4R", "-o", out, "--json")
    assert r.exit_code == 0, r.output
    row = json.loads(r.stdout)
    spec = load_specimen(out)
    assert row["gap_ratio"] == pytest.approx(0.4) and row["bonds_per_ball"] == pytest.approx(
        2 * spec.n_bonds / spec.n_balls)
    with h5py.File(out) as f:
        assert f.attrs["gap_ratio"] == pytest.approx(0.4)
        assert f.attrs["bonds_per_ball"] == pytest.approx(row["bonds_per_ball"])
        assert f["stats"].attrs["gap_ratio"] == pytest.approx(0.4)
    r = invoke("specimen", "small", "--seed", 1, "--set", "gap=0.4R", "-o", tmp_path / "t.h5", "-v")
    assert r.exit_code == 0, r.output
    assert "= 0.400 R_mean" in r.stdout and "per ball" in r.stdout


def test_a_specimen_made_by_hand_has_bonds_per_ball_but_no_gap_ratio(tmp_path):
    from labtest_specimens import flat_specimen

    save_specimen(flat_specimen(0.006, 0.012), tmp_path / "hand.h5")
    with h5py.File(tmp_path / "hand.h5") as f:
        assert f.attrs["bonds_per_ball"] > 0 and "gap_ratio" not in f.attrs
