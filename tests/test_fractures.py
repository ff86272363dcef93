"""Fractures and DFN in genesis (docs/genesis.md, "Fractures"): geometry, sampling, marking, files, config.

Geometry is checked against independent constructions (orientation tests for crossing, explicit
line-box / line-circle intersections for clipping); the stochastic sets against their
distributions (P21 reached to within one fracture, the dips' circular mean and mean resultant
length of the von Mises law, the power-law mean); the marking on a real specimen against a
brute-force pass over its pairs.
"""

import math

import numpy as np
import pytest

from rockdem.genesis import make_specimen
from rockdem.genesis.config import apply_set, validate
from rockdem.genesis.fractures import (
    clip_segment,
    crossed_fracture,
    explicit_network,
    fracture_network,
    mean_power_length,
    network_length,
    power_lengths,
)
from rockdem.genesis.presets import preset_raw
from rockdem.io.specimen_file import load_specimen, save_specimen

SJ = {"sj_kn": "20GPa/mm", "sj_ks": "10GPa/mm", "sj_fric": 0.6}


def _orient(p, q, r):
    return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))


def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]


def _crosses(p0, p1, q0, q1):
    """Proper segment intersection by orientation tests (general position)."""
    return _orient(p0, p1, q0) != _orient(p0, p1, q1) and _orient(q0, q1, p0) != _orient(q0, q1, p1)


def test_crossing_against_orientation_tests():
    rng = np.random.default_rng(0)
    pos = rng.uniform(0, 1, (60, 2))
    radius = np.full(60, 0.05)
    pairs = np.array([(i, j) for i in range(60) for j in range(i + 1, 60) if rng.random() < 0.1])
    seg = rng.uniform(0, 1, (7, 4))
    got = crossed_fracture(pos, radius, pairs, seg, chunk_cells=50)  # small chunks: several passes
    for (a, b), f in zip(pairs, got, strict=True):
        hits = [k for k in range(7) if _crosses(pos[a], pos[b], seg[k, :2], seg[k, 2:])]
        if not hits:
            assert f == -1
            continue
        assert f in hits
        # the crossing nearest the contact point (equal radii: the midpoint)
        mid = 0.5 * (pos[a] + pos[b])

        def dist(k):
            p, r = pos[a], pos[b] - pos[a]
            q, s = seg[k, :2], seg[k, 2:] - seg[k, :2]
            t = _cross(q - p, s) / _cross(r, s)
            return np.linalg.norm(p + t * r - mid)

        assert dist(f) == pytest.approx(min(dist(k) for k in hits), abs=1e-12)
    assert np.sum(got >= 0) > 20 and np.sum(got < 0) > 20


def test_clipping_rectangle_and_disk():
    w, h = 2.0, 1.0
    q0, q1 = clip_segment((-1.0, 0.5), (3.0, 0.5), "rectangle", w, h)
    np.testing.assert_allclose([q0, q1], [[0.0, 0.5], [2.0, 0.5]])
    q0, q1 = clip_segment((0.5, 0.2), (1.0, 0.8), "rectangle", w, h)  # inside: unchanged
    np.testing.assert_allclose([q0, q1], [[0.5, 0.2], [1.0, 0.8]])
    q0, q1 = clip_segment((1.0, -1.0), (1.5, 3.0), "rectangle", w, h)  # y from 0 to 1 along the line
    np.testing.assert_allclose([q0, q1], [[1.125, 0.0], [1.25, 1.0]])
    assert clip_segment((3.0, 3.0), (4.0, 5.0), "rectangle", w, h) is None
    d = 2.0  # a disk of diameter 2 centred at (1, 1): a chord at y = 1.5 spans x = 1 -+ sqrt(0.75)
    q0, q1 = clip_segment((-5.0, 1.5), (5.0, 1.5), "disk", d, d)
    np.testing.assert_allclose([q0, q1], [[1 - math.sqrt(0.75), 1.5], [1 + math.sqrt(0.75), 1.5]])
    assert clip_segment((-1.0, -1.0), (-0.5, 3.0), "disk", d, d) is None


def _set_cfg(**s):
    raw = preset_raw("small")
    raw["smooth_joint"] = dict(SJ)
    raw["fracture_sets"] = [{"dip": 60.0, "kappa": 10.0, "p21": "400/m", "length": "2mm", **s}]
    return validate(raw, seed=3)


def test_set_reaches_p21_within_one_fracture_and_is_reproducible():
    cfg = _set_cfg()
    net = fracture_network(cfg)
    assert abs(network_length(net) / cfg.area - 400.0) <= 0.5 * 2e-3 / cfg.area
    assert np.all(net["set"] == 0)
    again = fracture_network(_set_cfg())
    np.testing.assert_array_equal(net["segments"], again["segments"])
    other = fracture_network(_set_cfg(seed=99))
    assert other["segments"].shape != net["segments"].shape or np.any(other["segments"] != net["segments"])
    inside = (net["segments"][:, [0, 2]] >= -1e-15).all() and (net["segments"][:, [0, 2]] <= cfg.width + 1e-15).all()
    assert inside and (net["segments"][:, [1, 3]] >= -1e-15).all()


def _regular_cfg(**s):
    raw = preset_raw("small")
    raw["smooth_joint"] = dict(SJ)
    raw["fracture_sets"] = [{"dip": 30.0, "spacing": "3mm", **s}]
    return validate(raw, seed=3)


def _line_offsets(net, dip):
    """Each trace's signed distance from the origin along the set's normal, and its position along the line."""
    u = np.array([math.cos(math.radians(dip)), math.sin(math.radians(dip))])
    n = np.array([-u[1], u[0]])
    seg = net["segments"]
    return seg[:, :2] @ n, seg[:, 2:] @ n, seg[:, :2] @ u, seg[:, 2:] @ u


@pytest.mark.parametrize("dip", [0.0, 30.0, 90.0, 135.0])
def test_regular_set_lines_are_parallel_and_spaced(dip):
    """Through-going lines (persistence 1): every trace at the set's dip, both ends on the specimen's edge,
    consecutive lines exactly ``spacing`` apart along their normal, P21 = 1 / spacing up to the end lines."""
    cfg = _regular_cfg(dip=dip)
    net = fracture_network(cfg)
    o0, o1, _, _ = _line_offsets(net, dip)
    np.testing.assert_allclose(o0, o1, atol=1e-12)  # each trace lies along the dip
    np.testing.assert_allclose(net["dip"], dip % 180.0)
    np.testing.assert_allclose(np.diff(np.sort(o0)), 3e-3, rtol=1e-9)
    seg = net["segments"]

    def on_edge(x, y):
        return np.isclose(x, 0) | np.isclose(x, cfg.width) | np.isclose(y, 0) | np.isclose(y, cfg.height)

    assert on_edge(seg[:, 0], seg[:, 1]).all() and on_edge(seg[:, 2], seg[:, 3]).all()
    if dip in (0.0, 90.0):  # a line across the whole specimen: P21 = (lines x its length) / area exactly
        across = cfg.width if dip == 0.0 else cfg.height
        assert network_length(net) == pytest.approx(len(seg) * across, rel=1e-12)
        assert len(seg) == pytest.approx((cfg.height if dip == 0.0 else cfg.width) / 3e-3, abs=1)


@pytest.mark.parametrize("persistence", [0.25, 0.6])
def test_regular_set_persistence_is_the_jointed_fraction_of_each_line(persistence):
    """On each line the traces are ``length`` long with rock bridges of length (1 - p) / p between them
    (the end traces clipped by the edges), so the jointed fraction of the line is p."""
    L = 2e-3
    cfg = _regular_cfg(dip=0.0, persistence=persistence, length="2mm")
    net = fracture_network(cfg)
    o0, _, a, b = _line_offsets(net, 0.0)
    lines = np.unique(np.round(o0, 12))
    assert len(lines) >= 5
    for o in lines:
        on = np.isclose(o0, o)
        lo, hi = np.sort(np.minimum(a[on], b[on])), np.sort(np.maximum(a[on], b[on]))
        inner = (lo > 1e-12) & (hi < cfg.width - 1e-12)
        np.testing.assert_allclose((hi - lo)[inner], L, rtol=1e-9)
        np.testing.assert_allclose(lo[1:] - hi[:-1], L * (1 - persistence) / persistence, rtol=1e-9)
    # P21 = p / spacing, up to the clipped ends (one trace per line at most)
    assert network_length(net) / cfg.area == pytest.approx(persistence / 3e-3, abs=len(lines) * L / cfg.area)
    again = fracture_network(_regular_cfg(dip=0.0, persistence=persistence, length="2mm"))
    np.testing.assert_array_equal(net["segments"], again["segments"])  # same seed, same network


@pytest.mark.parametrize("kappa", [2.0, 30.0])
def test_set_dips_follow_the_von_mises_law(kappa):
    from scipy.special import i0e, i1e

    cfg = _set_cfg(kappa=kappa, p21="20000/m", length="0.1mm")  # many short fractures: little clipping
    dips = np.radians(fracture_network(cfg)["dip"])
    n = dips.size
    assert n > 3000
    # the dip is drawn as mean + VM(0, kappa) taken mod 180 deg: back on the circle around the mean
    dev = np.angle(np.exp(1j * (dips - math.radians(60.0))))
    dev = np.where(dev > math.pi / 2, dev - math.pi, np.where(dev < -math.pi / 2, dev + math.pi, dev))
    if kappa >= 10:  # concentrated: the deviations are the VM draws themselves
        r = np.abs(np.mean(np.exp(1j * dev)))
        assert r == pytest.approx(i1e(kappa) / i0e(kappa), abs=4 / math.sqrt(n))
    assert abs(np.mean(np.sin(2 * dev))) < 4 / math.sqrt(n)  # symmetric about the mean dip


def test_power_law_lengths():
    rng = np.random.default_rng(1)
    for a in (1.0, 2.5):
        x = power_lengths(rng, 200000, 1e-3, 2e-2, a)
        assert x.min() >= 1e-3 and x.max() <= 2e-2
        assert x.mean() == pytest.approx(mean_power_length(1e-3, 2e-2, a), rel=0.01)
        # the density falls as l^-a: counts in two equal log-bins
        lo = np.sum((x > 2e-3) & (x < 2.2e-3)) / (math.log(2.2e-3) - math.log(2e-3))
        hi = np.sum((x > 1e-2) & (x < 1.1e-2)) / (math.log(1.1e-2) - math.log(1e-2))
        assert lo / hi == pytest.approx(5.0 ** (a - 1.0), rel=0.15)


@pytest.fixture(scope="module")
def jointed(tmp_path_factory):
    raw = {
        "preset": "small", "seed": 2, "smooth_joint": dict(SJ),
        "fractures": [{"x": "5mm", "y": "9mm", "dip": 40, "length": "3cm", "sj_bonded": True, "sj_ten": "3MPa",
                       "sj_coh": "4MPa", "sj_fa": 25}],
        "fracture_sets": [{"dip": 120, "kappa": 20, "length_min": "2mm", "length_max": "6mm", "exponent": 2.0,
                           "p21": "80/m", "sj_fric": 0.3}],
    }  # fmt: skip
    spec = make_specimen(raw)
    path = tmp_path_factory.mktemp("jointed") / "j.h5"
    save_specimen(spec, path)
    return spec, path


def test_every_crossing_contact_is_a_smooth_joint_with_its_fracture(jointed):
    spec, _ = jointed
    sj, fr = spec.smooth_joints, spec.fractures
    assert spec.n_smooth > 20 and np.any(fr["set"] == -1) and np.any(fr["set"] == 0)
    pos, seg = spec.positions, fr["segments"]
    # no smooth-joint pair keeps a flat joint
    key = lambda p: set((p[:, 0] * spec.n_balls + p[:, 1]).tolist())  # noqa: E731
    assert not key(sj["pairs"]) & key(spec.pairs)
    # every remaining flat joint crosses no fracture
    for a, b in spec.pairs:
        assert not any(_crosses(pos[a], pos[b], s[:2], s[2:]) for s in seg)
    for (a, b), f, nv, bonded in zip(sj["pairs"], sj["fracture"], sj["normal"], sj["bonded"], strict=True):
        assert _crosses(pos[a], pos[b], seg[f, :2], seg[f, 2:])
        d = math.radians(fr["dip"][f])
        assert abs(abs(nv @ [-math.sin(d), math.cos(d)]) - 1.0) < 1e-12  # the fracture's plane
        assert nv @ (pos[b] - pos[a]) > 0  # oriented a -> b
        assert bonded == (fr["set"][f] == -1)  # the explicit one is bonded, the set's are not
    p = sj["params"]
    exp = fr["set"][sj["fracture"]] == -1
    assert np.all(p["sj_coh"][exp] == 4e6) and np.all(p["sj_fric"][~exp] == 0.3) and np.all(p["sj_kn"] == 2e13)
    st = spec.meta["stats"]
    assert st["smooth_joints"] == spec.n_smooth and st["fractures"] == seg.shape[0]
    assert st["smooth_joints_bonded"] == int(sj["bonded"].sum())


def test_jointed_specimen_file_round_trip_and_system(jointed):
    import h5py

    spec, path = jointed
    with h5py.File(path) as f:
        assert f.attrs["format_version"] == 2 and "smooth_joints" in f and "fractures" in f
    back = load_specimen(path)
    assert back.content_hash() == spec.content_hash()
    for k in ("pairs", "normal", "un", "fracture", "bonded"):
        np.testing.assert_array_equal(back.smooth_joints[k], spec.smooth_joints[k])
    np.testing.assert_array_equal(back.fractures["segments"], spec.fractures["segments"])
    sim = back.to_system()
    np.testing.assert_array_equal(np.column_stack([sim.sj.a, sim.sj.b]), spec.smooth_joints["pairs"])
    np.testing.assert_array_equal(sim.sj.normal, spec.smooth_joints["normal"])
    np.testing.assert_array_equal(sim.sj_tag, spec.smooth_joints["fracture"])
    sim.run(5)  # installed at zero force, the specimen is still at rest
    assert np.abs(sim.sj.out).max() < 1e-6 * np.abs(sim.fj.out).max() + 1e-9
    # the smooth joints' parameters change like the flat joints'
    weak = back.with_params(sj_fric=0.1, fj_ten="1MPa").to_system()
    assert np.all(weak.sj.fric == 0.1) and np.all(weak.fj.ten == 1e6)


def test_specimen_without_fractures_is_format_1(tmp_path):
    import h5py

    spec = make_specimen("small", seed=1)
    assert spec.n_smooth == 0 and not spec.fractures
    save_specimen(spec, tmp_path / "s.h5")
    with h5py.File(tmp_path / "s.h5") as f:
        assert f.attrs["format_version"] == 1 and "smooth_joints" not in f


def test_fracture_keys_are_plain_config_keys():
    raw = preset_raw("small")
    raw["smooth_joint"] = dict(SJ)
    raw["fractures"] = [{"x": "5mm", "y": "10mm", "dip": 30, "length": "1cm"}]
    raw["fracture_sets"] = [{"dip": 0, "kappa": 5, "length": "2mm", "p21": "10/m"}]
    apply_set(raw, "fractures.0.dip", "55deg")
    apply_set(raw, "fracture_sets.0.p21", "50/m")
    apply_set(raw, "fracture_sets.0.sj_fric", 0.2)
    apply_set(raw, "smooth_joint.sj_kn", "5GPa/mm")
    cfg = validate(raw)
    assert cfg.fractures[0]["dip"] == 55.0 and cfg.fracture_sets[0]["p21"] == 50.0
    assert cfg.fracture_sets[0]["params"]["sj_fric"] == 0.2 and cfg.fractures[0]["params"]["sj_kn"] == 5e12
    for name, msg in (("fractures.1.dip", "has 1 fractures"), ("fractures.0.bogus", "keys are"),
                      ("fracture_sets.x.p21", "INDEX"), ("smooth_joint.sj_bogus", "smooth_joint keys")):  # fmt: skip
        with pytest.raises(ValueError, match=msg):
            apply_set(raw, name, 1)


def test_fractures_from_csv(tmp_path):
    (tmp_path / "f.csv").write_text("x,y,dip,length,sj_fric\n5mm,5mm,10,4mm,0.2\n0.004,0.015,170deg,0.01,\n")
    raw = preset_raw("small")
    raw["fractures"] = [{"csv": str(tmp_path / "f.csv"), **SJ}]
    cfg = validate(raw)
    assert [f["dip"] for f in cfg.fractures] == [10.0, 170.0]
    assert [f["params"]["sj_fric"] for f in cfg.fractures] == [0.2, 0.6]  # the row's value, else the table's


BAD = [
    ({"fractures": [{"x": "2cm", "y": "1cm", "dip": 0, "length": "1mm", **SJ}]}, "outside the specimen"),
    ({"fractures": [{"x": "5mm", "y": "1cm", "dip": 0, "length": 0, **SJ}]}, "length"),
    ({"fractures": [{"x": "5mm", "y": "1cm", "dip": 0, "length": "1mm"}]}, "sj_kn: missing"),
    ({"fractures": [{"x": "5mm", "y": "1cm", "dip": 0, "length": "1mm", "sj_bonded": 1, **SJ}]}, "sj_ten: missing"),
    ({"fractures": [{"x": "5mm", "y": "1cm", "dip": 0, "length": "1mm", **SJ, "sj_fa": 95}]}, "sj_fa"),
    ({"fractures": [{"x": "5mm", "y": "1cm", "dip": 0, "length": "1mm", **SJ, "sj_kn": -1}]}, "sj_kn"),
    ({"fractures": [{"x": "5mm", "y": "1cm", "dip": 0, "length": "1mm", "bogus": 1, **SJ}]}, "bogus"),
    ({"fractures": [{"csv": "/nonexistent/f.csv", **SJ}]}, "does not exist"),
    ({"fracture_sets": [{"dip": 0, "kappa": 5, "length": "1mm", "p21": "-1/m", **SJ}]}, "p21"),
    ({"fracture_sets": [{"dip": 0, "kappa": 0, "length": "1mm", "p21": "10/m", **SJ}]}, "kappa"),
    ({"fracture_sets": [{"dip": 0, "kappa": -2, "length": "1mm", "p21": "10/m", **SJ}]}, "kappa"),
    ({"fracture_sets": [{"dip": 0, "kappa": 5, "p21": "10/m", **SJ}]}, "length: missing"),
    ({"fracture_sets": [{"dip": 0, "kappa": 5, "length_min": "2mm", "length_max": "1mm", "exponent": 2,
                         "p21": "10/m", **SJ}]}, "length_min"),  # fmt: skip
    ({"fracture_sets": [{"dip": 0, "kappa": 5, "length": "1um", "p21": "1e9/m", **SJ}]}, "fractures of mean"),
    ({"fracture_sets": [{"dip": 0, "kappa": 5, "length": "1mm", "p21": "10/m"}]}, "sj_kn: missing"),
    ({"smooth_joint": {"sj_kk": 1}, "fractures": []}, "sj_kk"),
    ({"fracture_sets": [{"dip": 0, "spacing": "2mm", "p21": "10/m", **SJ}]}, "not both"),
    ({"fracture_sets": [{"dip": 0, "spacing": "-2mm", **SJ}]}, "spacing"),
    ({"fracture_sets": [{"dip": 0, "spacing": "2mm", "persistence": 0, "length": "1mm", **SJ}]}, "persistence"),
    ({"fracture_sets": [{"dip": 0, "spacing": "2mm", "persistence": 1.5, "length": "1mm", **SJ}]}, "persistence"),
    ({"fracture_sets": [{"dip": 0, "spacing": "2mm", "persistence": 0.5, **SJ}]}, "length: missing"),
    ({"fracture_sets": [{"dip": 0, "spacing": "2mm", "kappa": 5, **SJ}]}, "kappa"),
    ({"fracture_sets": [{"dip": 0, "kappa": 5, "length": "1mm", "persistence": 0.5, "p21": "10/m", **SJ}]},
     "only for a regular set"),
    ({"fracture_sets": [{"dip": 0, "kappa": 5, "length": "1mm", **SJ}]}, "p21: missing"),
    ({"fracture_sets": [{"dip": 0, "length": "1mm", "p21": "10/m", **SJ}]}, "kappa: missing"),
    ({"fracture_sets": [{"dip": 0, "spacing": "1um", "persistence": 0.5, "length": "1um", **SJ}]}, "traces"),
]


@pytest.mark.parametrize("extra,msg", BAD)
def test_bad_fracture_input_is_refused_naming_the_field(extra, msg):
    raw = {**preset_raw("small"), **extra}
    with pytest.raises(ValueError, match=msg):
        validate(raw)


def test_explicit_network_in_python():
    net = explicit_network([{"x": 0.5, "y": 0.5, "dip": 30.0, "length": 10.0, "sj_kn": 1e13, "sj_ks": 1e13}],
                           "rectangle", 1.0, 1.0)  # fmt: skip
    s = net["segments"][0]
    assert np.hypot(s[2] - s[0], s[3] - s[1]) == pytest.approx(1.0 / math.cos(math.radians(30.0)))
    assert net["params"]["sj_fric"][0] == 0.5 and net["set"][0] == -1
