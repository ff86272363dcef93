"""Studies over the specimen itself (docs/studies.md sections 3, 4, 6, 7): genesis keys in the grid,
packing replicates, the mixture and lineation presets. Small specimens (1 cm x 2 cm, radii
0.3-0.4 mm) and fast loading: the machinery and the physics checks that hold at this size.
"""

import csv
import json
import math

from pathlib import Path

import numpy as np
import pytest
from helpers import invoke

from rockdem.studies import presets
from rockdem.studies.design import StudyDesign
from rockdem.studies.grid import Grid

SMALL = {"width": "1cm", "height": "2cm", "rmin": "0.3mm", "rmax": "0.4mm"}
FAST = {"speed": "50mm/s", "sample_every": 50, "stop_fraction": 0.8}


def small(design, **fixed):
    """The design on the small specimen with fast loading (genesis keys and test parameters as fixed values)."""
    grid = Grid(design.grid.axes, {**design.grid.fixed, **SMALL, **FAST, **fixed})
    return StudyDesign(design.kind, grid, design.tests, base=design.base, seeds=design.seeds, x=design.x)


@pytest.mark.parametrize("percent, pure", [(100.0, presets.MIXTURE_1), (0.0, presets.MIXTURE_2)])
def test_end_members_are_the_pure_phases(percent, pure):
    """A 100% (0%) mixture-1 specimen is, ball for ball and joint for joint, the homogeneous specimen of
    mixture 1 (2): same packing, same parameters; so every test on it gives the homogeneous result."""
    from rockdem.genesis import make_specimen

    d = small(presets.heterogeneous([percent]))
    (p,) = d.points()
    mixed = make_specimen(d.genesis_config(p.genesis, p.seed))
    raw = d.genesis_raw({k: v for k, v in p.genesis.items() if k != "assignment.fractions"}, p.seed)
    raw["phases"] = [{**pure, **{k: SMALL[k] for k in ("rmin", "rmax")}}]
    raw["assignment"] = {"kind": "single"}
    homo = make_specimen(raw)
    assert np.array_equal(mixed.positions, homo.positions) and np.array_equal(mixed.radius, homo.radius)
    assert np.array_equal(mixed.pairs, homo.pairs) and np.array_equal(mixed.density, homo.density)
    for k in homo.fj_params:
        assert np.array_equal(np.asarray(mixed.fj_params[k]), np.asarray(homo.fj_params[k])), k


def test_rods_lie_at_their_angle():
    """Each rod's inclusion balls (a cluster of touching ones) have their principal axis at the rod angle
    from the loading (y) axis (the median over the rods that stand alone)."""
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    from rockdem.genesis import make_specimen

    d = small(presets.lineation([30.0]), width="2cm", height="4cm")
    (p,) = d.points()
    spec = make_specimen(d.genesis_config(p.genesis, p.seed))
    inc = spec.positions[spec.phase == 1]
    pairs = cKDTree(inc).query_pairs(2.05 * spec.radius.max(), output_type="ndarray")
    from scipy.sparse import coo_matrix

    n, labels = connected_components(coo_matrix((np.ones(len(pairs)), pairs.T), shape=(len(inc),) * 2))
    angles = []
    for k in range(n):
        pts = inc[labels == k]
        if len(pts) < 10:
            continue
        dev = pts - pts.mean(axis=0)
        w, v = np.linalg.eigh(dev.T @ dev)
        if w[1] > 4 * w[0]:  # a rod (two rods that touch make one cluster: left out)
            angles.append(math.degrees(math.atan2(abs(v[0, 1]), abs(v[1, 1]))))  # long axis from the y axis
    assert len(angles) >= 3
    assert np.median(angles) == pytest.approx(30.0, abs=3.0), angles


def _run_study(tmp_path, design, name="st", workers=1):
    from rockdem.studies.executors import make_executor
    from rockdem.studies.report import write_study_outputs
    from rockdem.studies.study import Study

    design.check()
    study = Study(tmp_path / name, design)
    ex = make_executor("local", workers)
    summary = study.run(ex)
    write_study_outputs(study)
    return study, summary


def _csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def mixture_study(tmp_path_factory):
    d = small(presets.heterogeneous([100.0, 50.0, 0.0], seeds=[1, 2]))
    return _run_study(tmp_path_factory.mktemp("mix"), d, workers=2)


def test_mixture_properties_rise_towards_the_stronger_phase(mixture_study):
    """Mixture 2 is stiffer and stronger (Table 4.1). The elastic modulus lies between the pure phases'
    and rises from 100% to 0% of mixture 1 beyond the packing scatter (mean +- std over two seeds); the
    pure mixture 2 is the strongest. (Whether the UCS of the mixtures is monotonic is a finding of the
    full-size study, benchmarks/studies.py: at this size the weak interfaces of a 50% mixture can make it
    weaker than either phase.)"""
    study, summary = mixture_study
    assert summary["failed"] == 0 and summary["total"] == 3 * 2 + 3 * 2  # 6 specimens, 6 compression tests
    rows = {r["material"]: r for r in _csv(study.dir / "summary.csv")}
    m = [float(rows[k]["young_elastic_pa_mean"]) for k in ("m000", "m001", "m002")]
    s = [float(rows[k]["young_elastic_pa_std"] or 0) for k in ("m000", "m001", "m002")]
    assert m[0] + s[0] < m[1] - s[1] and m[1] + s[1] < m[2] - s[2], (m, s)
    u = [float(rows[k]["ucs_pa_mean"]) for k in ("m000", "m001", "m002")]
    su = [float(rows[k]["ucs_pa_std"] or 0) for k in ("m000", "m001", "m002")]
    assert u[2] - su[2] > max(u[0] + su[0], u[1] + su[1]), (u, su)


def test_summary_is_the_mean_and_spread_of_the_seed_rows(mixture_study):
    study, _ = mixture_study
    runs = _csv(study.dir / "results.csv")
    summ = {r["material"]: r for r in _csv(study.dir / "summary.csv")}
    assert {r["seed"] for r in runs} == {"1", "2"} and len(runs) == 6
    for mid, s in summ.items():
        vals = [float(r["ucs_pa"]) for r in runs if r["material"] == mid and r["ucs_pa_valid"] == "True"]
        assert int(s["ucs_pa_n"]) == len(vals) == 2
        assert float(s["ucs_pa_mean"]) == pytest.approx(np.mean(vals), rel=1e-12)
        assert float(s["ucs_pa_std"]) == pytest.approx(np.std(vals, ddof=1), rel=1e-12)
    # two seeds make two different packings of the same material
    a, b = [r for r in runs if r["material"] == "m001"]
    assert a["ucs_pa"] != b["ucs_pa"]


def test_study_outputs_and_resume_of_a_lost_specimen(mixture_study):
    """Figures and tables are written; a specimen whose file and result are lost is made again (only it),
    and a second run of the study redoes nothing else."""
    from rockdem.studies.executors import make_executor

    study, _ = mixture_study
    for name in ("trend", "curves", "phases", "fragments", "rosettes"):
        assert (study.dir / "figures" / f"{name}.png").exists(), name
    html = (study.dir / "report.html").read_text()
    assert "summary.csv" in html and "mean" in html
    # a run file keeps each ball's phase (its report needs no specimen file)
    from rockdem.io.runfile import read_run
    from rockdem.io.specimen_file import load_specimen as _load

    lab = next(t for t in study.lab_tasks() if Path(t["run_file"]).exists() and _load(t["specimen"]).phase.max() == 1)
    phase = read_run(lab["run_file"]).specimen["phase"]
    assert np.array_equal(phase, _load(lab["specimen"]).phase)
    g = study.genesis_tasks()[0]
    stamp = {t["id"]: (study.dir / "results" / f"{t['id']}.json").stat().st_mtime_ns for t in study.lab_tasks()}
    (study.dir / "results" / f"{g['id']}.json").unlink()
    from rockdem.io.specimen_file import load_specimen

    spec = study.dir / "specimens" / f"{g['id']}.h5"
    old = load_specimen(spec).content_hash()
    spec.unlink()
    summary = study.run(make_executor("local", 1))
    assert summary["ran"] == 1 and load_specimen(spec).content_hash() == old  # the same specimen, bit for bit
    assert all((study.dir / "results" / f"{k}.json").stat().st_mtime_ns == v for k, v in stamp.items())


def test_study_run_grid_file_with_genesis_and_material_axes(tmp_path):
    """`rockdem study run GRID.toml`: a genesis key and a flat-joint parameter varied together."""
    grid = tmp_path / "g.toml"
    grid.write_text('[study]\npreset = "small"\ntests = ["ucs"]\nseeds = [3]\n\n[grid]\ngap = ["0.1mm", "0.2mm"]\n'
                    'fj_coh = ["10MPa", "20MPa"]\n\n[fixed]\nspeed = "20mm/s"\nsample_every = 50\n')
    r = invoke("study", "run", grid, "-o", tmp_path / "st", "--json", "--workers", 1)
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["total"] == 2 + 4 and out["failed"] == 0  # two specimens (gaps), four materials
    rows = _csv(tmp_path / "st" / "results.csv")
    pts = [(float(r["gap_m"]), float(r["fj_coh_pa"])) for r in rows]
    assert pts == [(1e-4, 1e7), (1e-4, 2e7), (2e-4, 1e7), (2e-4, 2e7)]  # SI, the last name fastest
    # more bonds (larger gap) and a larger cohesion both strengthen
    u = dict(zip(pts, (float(r["ucs_pa"]) for r in rows)))
    assert u[(2e-4, 2e7)] > u[(1e-4, 1e7)]
    specs = list((tmp_path / "st" / "specimens").glob("*.h5"))
    assert len(specs) == 2
