"""Studies over jointed specimens (docs/studies.md section 6, "Jointed rock"): the fracture keys of the
genesis configuration (``fractures.I.key``, ``fracture_sets.I.key``, ``smooth_joint.key``) are grid axes
like any genesis key, so "UCS versus joint dip" with replicates is one command. Small specimens and
fast loading, the joint of tests/test_jaeger.py."""

import csv
import json
import math

import numpy as np
import pytest
from helpers import invoke

from rockdem.genesis import make_specimen
from rockdem.genesis.fractures import network_length
from rockdem.studies.design import grid_design

JOINT = ('[smooth_joint]\nsj_kn = "100GPa/m"\nsj_ks = "50GPa/m"\nsj_bonded = true\nsj_ten = "3MPa"\n'
         'sj_coh = "3MPa"\nsj_fa = "20deg"\nsj_fric = 0.364\n')  # fmt: skip
ONE_JOINT = 'preset = "small"\n\n' + JOINT + '\n[[fractures]]\nx = "3mm"\ny = "6mm"\ndip = 0\nlength = "10cm"\n'


def _csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_ucs_versus_joint_dip_with_replicates_from_one_command(tmp_path):
    """Two dips x two packings: one specimen per dip and seed (the joint cut into each), the dip in degrees
    in the tables, and the physics of a single plane of weakness: at b = 15 deg (below the joint's
    friction angle 20 deg) the joint cannot slide and the rock fails through the intact material; at
    b = 55 deg (Jaeger's weakest angle 45 + 20 / 2) it slides at a much lower stress, on every seed."""
    (tmp_path / "joint.toml").write_text(ONE_JOINT)
    (tmp_path / "dip.toml").write_text('[study]\nconfig = "joint.toml"\ntests = ["ucs"]\nseeds = [1, 2]\n\n'
                                       '[grid]\n"fractures.0.dip" = ["15deg", "55deg"]\n\n'
                                       '[fixed]\nspeed = "50mm/s"\nsample_every = 50\nstop_fraction = 0.8\n'
                                       'width = "6mm"\nheight = "12mm"\n')  # fmt: skip
    r = invoke("study", "run", tmp_path / "dip.toml", "-o", tmp_path / "st", "--json", "--workers", 1)
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["total"] == 4 + 4 and out["failed"] == 0  # four specimens (2 dips x 2 seeds), four tests
    rows = _csv(tmp_path / "st" / "results.csv")
    assert [(float(r["fractures.0.dip_deg"]), r["seed"]) for r in rows] == [(15.0, "1"), (15.0, "2"),
                                                                           (55.0, "1"), (55.0, "2")]  # fmt: skip
    ucs = {(float(r["fractures.0.dip_deg"]), r["seed"]): float(r["ucs_pa"]) for r in rows}
    assert all(r["ucs_pa_valid"] == "True" for r in rows)
    for seed in ("1", "2"):
        assert ucs[(55.0, seed)] < 0.75 * ucs[(15.0, seed)], ucs
    summary = _csv(tmp_path / "st" / "summary.csv")
    assert [int(s["ucs_pa_n"]) for s in summary] == [2, 2]  # mean and spread over the two packings
    assert (tmp_path / "st" / "figures" / "trend.png").exists()  # UCS against the dip
    from rockdem.io.specimen_file import load_specimen

    specs = [load_specimen(p) for p in sorted((tmp_path / "st" / "specimens").glob("*.h5"))]
    assert len(specs) == 4 and all(s.n_smooth > 0 for s in specs)
    assert sorted(round(float(s.fractures["dip"][0])) for s in specs) == [15, 15, 55, 55]


def test_a_grid_over_spacing_and_persistence_makes_one_specimen_each(tmp_path):
    """A regular set's spacing and persistence as grid axes: each point's specimen carries the network its
    values give (P21 = persistence / spacing up to the clipped ends); more joint, more smooth joints."""
    (tmp_path / "set.toml").write_text('preset = "small"\n\n' + JOINT + '\n[[fracture_sets]]\ndip = 30\n'
                                       'spacing = "4mm"\nlength = "3mm"\n')  # fmt: skip
    (tmp_path / "g.toml").write_text('[study]\nconfig = "set.toml"\ntests = ["ucs"]\n\n[grid]\n'
                                     '"fracture_sets.0.spacing" = ["3mm", "6mm"]\n'
                                     '"fracture_sets.0.persistence" = [0.5, 1.0]\n')  # fmt: skip
    design, _ = grid_design(tmp_path / "g.toml")
    design.check()
    points = design.points()
    assert len(points) == 4 and len({p.specimen for p in points}) == 4
    smooth = {}
    for p in points:
        spec = make_specimen(design.genesis_config(p.genesis, p.seed))
        sp = float(p.genesis["fracture_sets.0.spacing"][:-2]) * 1e-3  # "3mm" -> 0.003
        per = float(p.genesis["fracture_sets.0.persistence"])
        lines = math.hypot(spec.width, spec.height) / sp + 1
        assert network_length(spec.fractures) / (spec.width * spec.height) == pytest.approx(
            per / sp, abs=lines * 3e-3 / (spec.width * spec.height))  # fmt: skip
        smooth[(sp, per)] = spec.n_smooth
    assert smooth[(3e-3, 1.0)] > smooth[(6e-3, 1.0)] and smooth[(3e-3, 1.0)] > smooth[(3e-3, 0.5)]
    assert np.all(np.array(list(smooth.values())) > 0)


@pytest.mark.parametrize("axis, words", [('"fractures.3.dip" = [10, 20]', ["fractures.3.dip", "has 1 fractures"]),
                                         ('"fractures.0.sj_fa" = ["95deg"]', ["sj_fa"]),
                                         ('"fractures.0.length" = ["0mm"]', ["length"]),
                                         ('"smooth_joint.sj_kn" = ["-1GPa/m"]', ["sj_kn"])])  # fmt: skip
def test_bad_joint_axes_are_refused_before_any_work(tmp_path, axis, words):
    (tmp_path / "joint.toml").write_text(ONE_JOINT)
    (tmp_path / "g.toml").write_text(f'[study]\nconfig = "joint.toml"\ntests = ["ucs"]\n\n[grid]\n{axis}\n')
    r = invoke("study", "run", tmp_path / "g.toml", "-o", tmp_path / "st")
    assert r.exit_code == 2, r.output
    assert r.output.startswith("error:") and all(w in r.output for w in words), r.output
    assert not (tmp_path / "st" / "runs").exists()
