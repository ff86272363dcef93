"""Specimen genesis (docs/genesis.md, docs/genesis.md): cloud, packing quality,
reproducibility, bonds, phases, presets, bad input. Small specimens only."""

import math

import numba
import numpy as np
import pytest

from rockdem.engine import System
from rockdem.genesis import apply_set, make_specimen, preset_config, validate
from rockdem.genesis.cloud import (STRIP_BALLS, bonded_order, make_cloud, measurement_circles, morton_order,
                                   strip_order, vessel_walls)
from rockdem.genesis.config import merge_raw
from rockdem.genesis.phases import in_rods, pair_params
from rockdem.genesis.presets import THESIS_BALLS, preset_raw

TWO = [
    {"name": "m1", "rmin": "0.3mm", "rmax": "0.4mm", "density": 2245, "fj_emod": "8.1GPa", "fj_kratio": 2.5,
     "fj_ten": "4.52MPa", "fj_coh": "14.6MPa", "fj_fric": 0.5},
    {"name": "m2", "rmin": "0.3mm", "rmax": "0.4mm", "density": 2700, "fj_emod": "20GPa", "fj_kratio": 2.5,
     "fj_ten": "15MPa", "fj_coh": "20MPa", "fj_fric": 0.57},
]  # fmt: skip


@pytest.fixture(scope="module")
def small():
    return make_specimen("small", seed=1)


def gaps(spec, pairs):
    p, r = spec.positions, spec.radius
    return np.hypot(*(p[pairs[:, 1]] - p[pairs[:, 0]]).T) - r[pairs[:, 0]] - r[pairs[:, 1]]


# ------------------------------------------------------------------ cloud
@pytest.mark.parametrize("seed", [0, 1, 7])
def test_thesis_parametric_cloud_has_the_thesis_ball_count(seed):
    cfg = preset_config("thesis-parametric", seed=seed)
    pos, r, phase = make_cloud(cfg)
    assert abs(r.size - THESIS_BALLS) / THESIS_BALLS < 0.01
    assert 1.0 - np.sum(np.pi * r * r) / (0.05 * 0.10) == pytest.approx(0.10, abs=1e-12)
    assert r.min() >= 0.3e-3 * (1 - 1e-3) and r.max() <= 0.4e-3 * (1 + 1e-3)
    assert np.all((pos - r[:, None] >= -1e-12) & (pos + r[:, None] <= np.array([0.05, 0.10]) + 1e-12))
    assert np.all(phase == 0)


def test_cloud_is_reproducible_and_seeded():
    cfg = preset_config("small", seed=3)
    a, b = make_cloud(cfg), make_cloud(cfg)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    c = make_cloud(preset_config("small", seed=4))
    assert not np.array_equal(a[0][:10], c[0][:10])


def test_calibration_cloud_count():
    _, r, _ = make_cloud(preset_config("thesis-calibration", seed=1))
    expected = 0.9 * 0.1 * 0.2 / (np.pi * (0.7**2 + 0.7 * 0.9 + 0.9**2) / 3 * 1e-6)
    assert abs(r.size - expected) / expected < 0.02


def test_phases_with_different_radii_keep_their_ranges():
    raw = {"preset": "small", "phases": [TWO[0], {**TWO[1], "rmin": "0.2mm", "rmax": "0.25mm"}],
           "assignment": {"kind": "random", "fractions": [0.6, 0.4]}}  # fmt: skip
    from rockdem.genesis import as_config

    cfg = as_config(raw, seed=1)
    _, r, ph = make_cloud(cfg)
    assert r[ph == 0].min() >= 0.3e-3 * 0.999 and r[ph == 0].max() <= 0.4e-3 * 1.001
    assert r[ph == 1].min() >= 0.2e-3 * 0.999 and r[ph == 1].max() <= 0.25e-3 * 1.001
    area = np.bincount(ph, weights=np.pi * r * r) / np.sum(np.pi * r * r)
    assert area[1] == pytest.approx(0.4, abs=np.pi * 0.4e-3**2 / np.sum(np.pi * r * r) * 2)


def test_morton_order_is_a_stable_permutation():
    rng = np.random.default_rng(0)
    pos = rng.random((500, 2))
    o = morton_order(pos, 0.05)
    assert np.array_equal(np.sort(o), np.arange(500))
    cells = np.floor((pos[o] - pos.min(axis=0)) / 0.05).astype(int)
    # consecutive balls are mostly in the same or a neighbouring cell
    assert np.mean(np.abs(np.diff(cells, axis=0)).max(axis=1) <= 1) > 0.8


@pytest.mark.parametrize("tall", [True, False])
def test_strip_order_numbers_strips_across_the_long_side(tall):
    """Strips of the given width across the longer side, each ordered along the shorter one: a permutation, the
    strip index never decreases and within a strip the shorter coordinate increases (balls closer than a strip
    width are then at most two strips' balls apart in the numbering)."""
    rng = np.random.default_rng(1)
    pos = rng.random((3000, 2)) * ([0.01, 0.04] if tall else [0.04, 0.01])
    o = strip_order(pos, 0.001)
    assert np.array_equal(np.sort(o), np.arange(3000))
    across, along = (1, 0) if tall else (0, 1)
    strip = np.floor((pos[o, across] - pos[:, across].min()) / 0.001).astype(int)
    assert np.all(np.diff(strip) >= 0)
    same = np.diff(strip) == 0
    assert np.all(np.diff(pos[o, along])[same] > 0)


def test_bonded_order_is_morton_below_the_strip_size_and_strips_from_it():
    """Small specimens keep their Morton numbering (and every result reported for them); large ones are numbered
    in strips."""
    rng = np.random.default_rng(2)
    small = rng.random((1000, 2))
    assert np.array_equal(bonded_order(small, 0.05), morton_order(small, 0.05))
    large = rng.random((STRIP_BALLS, 2)) * [0.5, 1.0]
    assert np.array_equal(bonded_order(large, 0.002), strip_order(large, 0.002))


def test_vessel_and_circles():
    cfg = preset_config("small")
    p0, p1 = vessel_walls(cfg)
    assert p0.shape == (4, 2) and np.allclose(p1, np.roll(p0, -1, axis=0))
    circ = measurement_circles(cfg)
    assert len(circ) == 2 and all(rc == pytest.approx(0.004) for _, rc in circ)
    disk = preset_config("small", overrides={"diameter": "1.2cm"})
    p0, p1 = vessel_walls(disk)
    assert p0.shape[0] >= 24 and np.allclose(np.hypot(*(p0 - 0.006).T), 0.006)
    assert len(measurement_circles(disk)) == 1


# --------------------------------------------------------- packing quality
def test_small_packing_quality(small):
    st = small.meta["stats"]
    assert st["balls"] == small.n_balls and 300 < st["balls"] < 700
    assert abs(st["pressure_error"]) <= 0.01  # isotropic stress within 1% of P_m before bonding (engine check)
    assert st["pressure_pa"] == pytest.approx(1e5, rel=0.01)
    assert st["packing_ratio"] <= 8e-3
    assert 0.12 < st["porosity"] < 0.22
    assert 3.2 < st["coordination"] < 4.0
    assert st["few_contacts"] < 0.12 * st["balls"]
    assert st["fabric_anisotropy"] < 6.0 / math.sqrt(st["fabric_contacts"])  # isotropic to sampling noise
    assert st["few_bonds"] <= 2
    assert sum(st["radius_hist_counts"]) == st["balls"]
    assert st["bulk_density"] == pytest.approx(2400 * (1 - st["porosity"]), rel=1e-9)


def test_larger_packing_fabric_is_isotropic():
    spec = make_specimen("small", seed=2, overrides={"width": "2cm"})
    st = spec.meta["stats"]
    assert st["fabric_contacts"] > 700
    assert st["fabric_anisotropy"] < 0.1 and st["fabric_anisotropy"] < 6.0 / math.sqrt(st["fabric_contacts"])
    assert abs(st["pressure_error"]) <= 0.01 and st["packing_ratio"] <= 8e-3


def test_radii_are_scaled_below_the_nominal_range(small):
    s = small.meta["stats"]["radius_scale"]
    assert 0.93 < s < 0.99  # the cloud (area fraction 0.9) is denser than any packing
    assert small.radius.min() >= 0.3e-3 * s * (1 - 1e-9) and small.radius.max() <= 0.4e-3 * s * (1 + 1e-9)


def test_bonds_are_every_pair_within_the_installation_gap(small):
    g = gaps(small, small.pairs)
    assert g.max() <= 0.2e-3 + 1e-15
    n = small.n_balls
    i, j = np.triu_indices(n, 1)
    allg = np.hypot(*(small.positions[j] - small.positions[i]).T) - small.radius[i] - small.radius[j]
    want = {(a, b) for a, b, gg in zip(i, j, allg) if gg <= 0.2e-3}
    assert want == {tuple(p) for p in small.pairs.tolist()}
    assert np.all(small.bonded == 1) and small.bonded.shape[1] == 4
    assert np.allclose(small.gc0, g, atol=1e-15)  # installed in the relaxed state: stress free
    assert np.all(small.fse == 0) and np.all(small.theta == 0)
    assert np.all(small.pairs[:, 0] < small.pairs[:, 1])
    assert np.all(np.diff(small.pairs[:, 0] * n + small.pairs[:, 1]) > 0)  # sorted


def test_balls_are_spatially_sorted(small):
    d = np.abs(small.pairs[:, 1] - small.pairs[:, 0])
    assert np.median(d) < small.n_balls / 10  # random order would give ~ N/3


def test_material_and_meta(small):
    p = small.fj_params
    assert np.all(p["fj_emod"] == 20e9) and np.all(p["fj_kratio"] == 2.0) and np.all(p["fj_ten"] == 4e6)
    assert np.all(p["fj_coh"] == 10e6) and np.all(p["fj_fa"] == 30.0) and np.all(p["fj_fric"] == 0.5)
    assert np.all(p["fj_nr"] == 4)
    assert np.all(small.density == 2400.0) and np.all(small.lin_emod == 20e9) and np.all(small.lin_fric == 0.5)
    m = small.meta
    assert m["seed"] == 1 and m["preset"] == "small" and m["code_version"]
    assert m["generator"]["genesis"]["gap"] == pytest.approx(0.2e-3)
    assert small.shape == "rectangle" and (small.width, small.height) == (0.01, 0.02)


def test_same_seed_same_specimen_on_one_and_two_threads(small, restore_threads):
    hashes = set()
    for nt in (1, 2):
        numba.set_num_threads(min(nt, numba.config.NUMBA_NUM_THREADS))
        hashes.add(make_specimen("small", seed=1).content_hash())
    assert hashes == {small.content_hash()}
    assert make_specimen("small", seed=2).content_hash() != small.content_hash()


def test_specimen_runs_with_other_parameters(small):
    sim = small.with_params(fj_emod="30GPa", fj_ten="6MPa", fj_kratio=1.5).to_system()
    r = sim.balls.radius
    assert np.allclose(sim.fj.kn, 30e9 / (r[sim.fj.a] + r[sim.fj.b]))
    assert np.allclose(sim.fj.ten, 6e6) and np.allclose(sim.balls.lin_emod, 30e9)
    sim.run(50)
    assert sim.n_cracks == 0
    assert sim.kinetic_energy() < 1e-12  # stress-free: nothing moves
    assert np.abs(sim.balls.pos - small.positions).max() < 1e-12


def test_disk_specimen():
    spec = make_specimen("small", seed=1, overrides={"diameter": "1.2cm"})
    st = spec.meta["stats"]
    assert spec.shape == "disk" and spec.width == spec.height == pytest.approx(0.012)
    dist = np.hypot(*(spec.positions - 0.006).T) + spec.radius
    assert dist.max() <= 0.006 * (1 + 1e-3)
    assert abs(st["pressure_error"]) <= 0.01 and st["packing_ratio"] <= 8e-3
    assert st["porosity"] == pytest.approx(1 - np.sum(np.pi * spec.radius**2) / (np.pi * 0.006**2))


def test_set_radii_updates_mass_inertia_and_joints():
    pos = np.array([[0.0, 0.0], [2e-3, 0.0]])
    sim = System(pos, 1e-3, 2000.0, lin_emod=1e9)
    sim.add_flat_joints([[0, 1]], fj_emod=1e9, fj_kratio=2, fj_ten=1e6, fj_coh=1e6)
    sim.set_radii([0.5e-3, 0.8e-3])
    b = sim.balls
    assert np.allclose(b.mass, 2000 * np.pi * np.array([0.5e-3, 0.8e-3]) ** 2)
    assert np.allclose(b.inertia, 0.5 * b.mass * np.array([0.5e-3, 0.8e-3]) ** 2)
    assert sim.fj.kn[0] == pytest.approx(1e9 / 1.3e-3) and sim.fj.rbar[0] == pytest.approx(0.5e-3)
    with pytest.raises(ValueError, match="radius"):
        sim.set_radii([1e-3, -1.0])


# --------------------------------------------------------------- hex lattice
def test_hex_lattice_preset():
    spec = make_specimen("hex-lattice")
    r = spec.radius
    assert np.all(r == r[0]) and r[0] == pytest.approx(0.25e-3)
    g = gaps(spec, spec.pairs)
    assert np.abs(g).max() < 1e-12  # exactly the touching neighbours
    deg = np.bincount(spec.pairs.ravel(), minlength=spec.n_balls)
    assert deg.max() == 6 and np.mean(deg == 6) > 0.8
    assert spec.bounds()[0] >= 0 and spec.bounds()[2] <= 0.01 + 1e-12 and spec.bounds()[3] <= 0.02 + 1e-12
    st = spec.meta["stats"]
    assert st["coordination"] == pytest.approx(st["bonds_per_ball"])


# -------------------------------------------------------------------- phases
def test_random_two_phase_mixture():
    raw = {"preset": "small", "phases": TWO, "assignment": {"kind": "random", "fractions": [0.7222, 0.2778]}}
    spec = make_specimen(raw, seed=1)
    st = spec.meta["stats"]
    one_ball = np.pi * 0.4e-3**2 / np.sum(np.pi * spec.radius**2)
    assert st["phase_area_fractions"][1] == pytest.approx(0.2778, abs=2 * one_ball)
    ph = spec.phase
    assert np.all(spec.density[ph == 0] == 2245) and np.all(spec.density[ph == 1] == 2700)
    assert np.all(spec.lin_emod[ph == 1] == 20e9) and np.all(spec.lin_fric[ph == 1] == 0.57)
    pa, pb = ph[spec.pairs[:, 0]], ph[spec.pairs[:, 1]]
    mixed = pa != pb
    assert mixed.any()
    p = spec.fj_params
    # default rule "weaker": m1 (fj_ten 4.52 MPa) is weaker; moduli averaged
    assert np.all(p["fj_ten"][mixed] == 4.52e6) and np.all(p["fj_coh"][mixed] == 14.6e6)
    assert np.all(p["fj_fric"][mixed] == 0.5) and np.allclose(p["fj_emod"][mixed], 0.5 * (8.1e9 + 20e9))
    both2 = (pa == 1) & (pb == 1)
    assert np.all(p["fj_ten"][both2] == 15e6) and np.all(p["fj_emod"][both2] == 20e9)
    assert [q["name"] for q in spec.phases] == ["m1", "m2"]


def test_contact_rules():
    a = {"fj_emod": 10e9, "fj_kratio": 2.0, "fj_ten": 2e6, "fj_coh": 8e6, "fj_fa": 30.0, "fj_fric": 0.5,
         "fj_nr": 4, "fj_rmul": 1.0}  # fmt: skip
    b = {"fj_emod": 80e9, "fj_kratio": 3.0, "fj_ten": 0.5e6, "fj_coh": 9e6, "fj_fa": 20.0, "fj_fric": 0.57,
         "fj_nr": 2, "fj_rmul": 0.8}  # fmt: skip
    w = pair_params(a, b, 0, 1, "weaker")
    assert (w["fj_ten"], w["fj_coh"], w["fj_fric"], w["fj_fa"], w["fj_nr"]) == (0.5e6, 9e6, 0.57, 20.0, 2)
    assert w["fj_emod"] == 45e9 and w["fj_kratio"] == 2.5
    m = pair_params(a, b, 0, 1, "min")
    assert (m["fj_ten"], m["fj_coh"], m["fj_fric"], m["fj_fa"]) == (0.5e6, 8e6, 0.5, 20.0)
    mean = pair_params(a, b, 0, 1, "mean")
    assert mean["fj_ten"] == 1.25e6 and mean["fj_nr"] == 4
    assert pair_params(a, b, 0, 0, "weaker") == a
    custom = pair_params(a, b, 0, 1, lambda p, q: {**p, "fj_ten": 1.0})
    assert custom["fj_ten"] == 1.0


def test_rod_inclusions():
    raw = {"preset": "small", "phases": TWO,
           "assignment": {"kind": "rods", "phase": "m2", "angle": "30deg", "fraction": 0.15}}  # fmt: skip
    spec = make_specimen(raw, seed=4)
    rods = np.array(spec.meta["rods"])
    a = spec.meta["generator"]["assignment"]
    L, w = a["length"], a["width"]
    assert L == pytest.approx(0.4 * 0.01) and w == pytest.approx(3 * 0.7e-3)
    assert rods.shape[0] == round(0.15 * 0.01 * 0.02 / (L * w))
    assert np.allclose(rods[:, 2:], [math.sin(math.radians(30)), math.cos(math.radians(30))])
    for i in range(len(rods)):
        for j in range(i):
            d = rods[i, :2] - rods[j, :2]
            u, v = rods[i, 2:], np.array([-rods[i, 3], rods[i, 2]])
            assert abs(d @ u) >= L or abs(d @ v) >= w  # no overlap
    inside = in_rods(spec.positions[:, 0], spec.positions[:, 1], rods, L, w)
    assert np.array_equal(spec.phase == 1, inside)
    frac = spec.meta["stats"]["phase_area_fractions"][1]
    assert 0.08 < frac < 0.25


def test_function_assignment():
    raw = {"preset": "small", "phases": TWO, "assignment": {"kind": "function", "function": lambda x, y: x > 0.005}}
    spec = make_specimen(raw, seed=1)
    assert np.array_equal(spec.phase, (spec.positions[:, 0] > 0.005).astype(int))


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "sets, field",
    [
        ({"rmin": "0.5mm"}, "rmin"),
        ({"porosity": 0}, "porosity"),
        ({"porosity": 1}, "porosity"),
        ({"porosity": 1.5}, "porosity"),
        ({"width": "2mm"}, "width"),
        ({"height": "2mm"}, "height"),
        ({"gap": "-1mm"}, "gap"),
        ({"pressure": "0Pa"}, "pressure"),
        ({"fj_emod": "-1GPa"}, "fj_emod"),
        ({"fj_emod": "3mm"}, "fj_emod"),
        ({"density": 0}, "density"),
        ({"contact_rule": "strongest"}, "contact_rule"),
        ({"shape": "triangle"}, "shape"),
        ({"seed": -1}, "seed"),
    ],
)
def test_bad_parameters_name_the_field(sets, field):
    with pytest.raises(ValueError, match=field):
        preset_config("small", overrides=sets)


def test_unknown_names():
    with pytest.raises(ValueError, match="unknown preset"):
        preset_config("thesis")
    with pytest.raises(ValueError, match="unknown parameter 'fj_bogus'"):
        apply_set(preset_raw("small"), "fj_bogus", 1)
    with pytest.raises(ValueError, match="no phase"):
        apply_set(preset_raw("small"), "granite.fj_emod", 1)
    with pytest.raises(ValueError, match="unknown parameter"):
        validate(merge_raw(None, {**preset_raw("small"), "genesis": {"porosty": 0.1}}))


def test_bad_assignments():
    base = {"preset": "small", "phases": TWO}
    from rockdem.genesis import as_config

    with pytest.raises(ValueError, match="fractions"):
        as_config({**base, "assignment": {"kind": "random", "fractions": [0.5, 0.6]}})
    with pytest.raises(ValueError, match="fractions"):
        as_config({**base, "assignment": {"kind": "random", "fractions": [1.0]}})
    with pytest.raises(ValueError, match="single"):
        as_config({**base, "assignment": {"kind": "single"}})
    with pytest.raises(ValueError, match="rods"):
        as_config({"preset": "small", "assignment": {"kind": "rods"}})
    with pytest.raises(ValueError, match="assignment.function"):
        as_config({**base, "assignment": {"kind": "function", "function": "no.such.module:f"}})
    with pytest.raises(ValueError, match="assignment.fraction"):
        make_specimen({**base, "assignment": {"kind": "rods", "fraction": 0.9, "length": "9mm"}})
