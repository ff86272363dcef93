"""Parameter grids: the thesis grid, TOML files, validation before anything runs."""

import pytest

from rockdem.labtests import split_parameters
from rockdem.studies.grid import QUICK_GRID, THESIS_GRID, Grid


def test_thesis_grid_is_table_3_1():
    g = Grid(THESIS_GRID)
    mats = g.points()
    assert len(g) == len(mats) == 108
    assert {m["fj_emod"] for m in mats} == {10e9, 20e9, 30e9, 40e9}
    assert {m["fj_kratio"] for m in mats} == {1.0, 2.0, 3.0}
    assert {m["fj_coh"] for m in mats} == {5e6, 10e6, 15e6}
    assert {m["fj_ten"] for m in mats} == {2e6, 4e6, 6e6}
    assert len({tuple(sorted(m.items())) for m in mats}) == 108  # full factorial, no repeats
    assert mats[0] == {"fj_emod": 10e9, "fj_kratio": 1.0, "fj_coh": 5e6, "fj_ten": 2e6}
    assert mats[1]["fj_ten"] == 4e6  # the last name varies fastest


def test_quick_grid_is_2x2x2x2():
    assert len(Grid(QUICK_GRID)) == 16


def test_grid_file_with_units_fixed_and_test_parameters(tmp_path):
    p = tmp_path / "g.toml"
    p.write_text('[grid]\nfj_emod = ["10GPa", "20GPa"]\nspeed = ["5mm/s", "2.5mm/s"]\n[fixed]\nfj_fa = "25deg"\n')
    g = Grid.from_toml(p)[0]
    mats = g.points()
    assert len(mats) == 4
    assert mats[0] == {"fj_fa": 25.0, "fj_emod": 10e9, "speed": 5e-3}
    test, fj = split_parameters(mats[3])
    assert dict(fj) == {"fj_fa": 25.0, "fj_emod": 20e9} and test == {"speed": 2.5e-3}


@pytest.mark.parametrize(
    "axes, fixed, words",
    [
        ({"fj_emodd": [1e9]}, None, ["unknown parameter", "fj_emodd"]),
        ({"fj_emod": []}, None, ["fj_emod", "empty"]),
        ({"fj_emod": ["-1GPa"]}, None, ["fj_emod", "-1GPa", "too small", "(0, 1e+13]"]),
        ({"fj_emod": ["10 furlongs"]}, None, ["fj_emod", "furlongs"]),
        ({"speed": ["0mm/s"]}, None, ["speed"]),
        ({"stop_fraction": [1.5]}, None, ["stop_fraction"]),
        ({"fj_ten": ["2MPa", "2MPa"]}, None, ["twice"]),
        ({"fj_ten": "2MPa"}, None, ["list"]),
        ({"fj_ten": ["2MPa"]}, {"fj_ten": "3MPa"}, ["both"]),
        ({}, None, ["no parameters"]),
    ],
)
def test_bad_grids_are_refused_with_the_field_named(axes, fixed, words):
    with pytest.raises(ValueError) as e:
        Grid(axes, fixed)
    for w in words:
        assert w in str(e.value)


def test_bad_grid_files(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        Grid.from_toml(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid\nfj_emod = 1")
    with pytest.raises(ValueError, match="not valid TOML"):
        Grid.from_toml(bad)
    other = tmp_path / "other.toml"
    other.write_text("[materials]\nfj_emod = [1]\n")
    with pytest.raises(ValueError, match=r"\[grid\]"):
        Grid.from_toml(other)


def test_gap_as_ratio_gets_its_own_column_and_mixing_is_refused():
    """gap = ["0.25R", "0.57R"] is tabulated as gap_ratio (the ratio itself), lengths as gap_m (SI);
    one grid cannot mix them (one column per name)."""
    from rockdem.studies.table import grid_column, si_value

    g = Grid({"gap": ["0.25R", "0.57R"]})
    assert grid_column(g, "gap") == "gap_ratio" and si_value("gap", "0.57R") == 0.57
    g = Grid({"fj_ten": ["2MPa"]}, {"gap": "0.5R"})
    assert grid_column(g, "gap") == "gap_ratio"
    g = Grid({"gap": ["0.2mm", "0.4mm"]})
    assert grid_column(g, "gap") == "gap_m" and si_value("gap", "0.2mm") == pytest.approx(2e-4)
    with pytest.raises(ValueError, match="mixes lengths and ratios"):
        Grid({"gap": ["0.2mm", "0.5R"]})
