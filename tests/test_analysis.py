"""Analysis functions on synthetic curves with known answers (docs/model.md 8-9)."""

import itertools

import numpy as np
import pytest

from rockdem.analysis import crack_counts, crack_stages, fragments, macro_properties, rosette
from rockdem.analysis.damage import TENSION_STAGE_NAMES
from rockdem.analysis.macro import first_crossing, linear_fit, value_at

E = 20e9
E1 = 0.002  # end of the linear part
A = 1e13  # curvature after it: peak at E1 + E / (2A) = 0.003
NU = 0.25
B = 750.0  # lateral dilation after E1: volumetric reversal at E1 + (1 - NU) / (2B) = 0.0025


def synthetic(n=4001, post=True):
    """Linear to E1, then a parabola to the peak at 0.003 (50 MPa), then a drop and a plateau."""
    eps = np.linspace(0.0, 0.004 if post else 0.003, n)
    s = np.where(eps < E1, E * eps, E * eps - A * (eps - E1) ** 2)
    lat = np.where(eps < E1, -NU * eps, -NU * eps - B * (eps - E1) ** 2)
    if post:
        peak = E * 0.003 - A * 1e-6
        drop = (eps > 0.003) & (eps <= 0.0035)
        s[drop] = peak * (1.0 - 0.7 * (eps[drop] - 0.003) / 0.0005)
        s[eps > 0.0035] = 0.3 * peak
    return eps, s, lat


def test_macro_properties_linear_parabolic_curve():
    eps, s, lat = synthetic()
    m = macro_properties(eps, s, lat, crack_strain=[0.0015, 0.0021])
    assert m.peak == pytest.approx(5e7, rel=1e-9)
    assert m.strain_at_peak == pytest.approx(0.003, rel=1e-9)
    assert m.young_method == "regression"
    assert m.young == pytest.approx(E, rel=1e-9)
    assert m.young_secant == pytest.approx(E, rel=1e-9)  # 50% of UCS lies on the line through the origin
    assert m.poisson == pytest.approx(NU, rel=1e-9)
    # the window is 40-60% of UCS on the pre-peak curve
    w = np.asarray(m.window_indices)
    assert s[w].min() >= 0.4 * m.peak and s[w].max() <= 0.6 * m.peak and w.max() <= m.peak_index
    assert m.sigma_ci == pytest.approx(E * 0.0015, rel=1e-9)
    # leaves the line by 2% of UCS: A (eps - E1)^2 = 0.02 * 5e7
    ecd = E1 + np.sqrt(0.02 * 5e7 / A)
    assert m.strain_cd_linear == pytest.approx(ecd, abs=1.1e-6)
    # volumetric-strain reversal (2D: eps_a + eps_l)
    assert m.strain_cd_volumetric == pytest.approx(E1 + (1 - NU) / (2 * B), abs=1.1e-6)
    assert m.sigma_cd_method == "volumetric"
    assert m.sigma_cd == m.sigma_cd_volumetric
    # 3D (cylinder) volumetric strain eps_a + 2 eps_l reverses elsewhere: (1 - 2 NU) = 4 B (eps - E1)
    m3 = macro_properties(eps, s, lat, lateral_dims=2)
    assert m3.strain_cd_volumetric == pytest.approx(E1 + (1 - 2 * NU) / (4 * B), abs=1.1e-6)


def test_macro_without_lateral_uses_the_linear_departure():
    eps, s, _ = synthetic()
    m = macro_properties(eps, s)
    assert np.isnan(m.poisson) and np.isnan(m.sigma_cd_volumetric)
    assert m.sigma_cd_method == "linear" and m.sigma_cd == m.sigma_cd_linear
    assert np.isnan(m.sigma_ci)  # no crack information


def test_macro_crack_count_gives_sigma_ci():
    eps, s, _ = synthetic()
    cc = (eps >= 0.0012).astype(int)
    m = macro_properties(eps, s, crack_count=cc)
    assert m.sigma_ci == pytest.approx(E * eps[np.argmax(eps >= 0.0012)], rel=1e-12)


def test_macro_coarse_curve_uses_the_chord():
    eps = np.array([0.0, 0.001, 0.002, 0.003, 0.004])
    s = np.array([0.0, 20e6, 40e6, 50e6, 30e6])
    lat = -0.2 * eps
    m = macro_properties(eps, s, lat)
    assert m.young_method == "chord"
    assert m.young == pytest.approx(20e9, rel=1e-12)  # 20 MPa and 30 MPa both on the first line
    assert m.poisson == pytest.approx(0.2, rel=1e-12)
    assert m.young_secant == pytest.approx(20e9, rel=1e-12)


def test_macro_noisy_lab_curve_and_offset_start():
    rng = np.random.default_rng(3)
    eps, s, lat = synthetic(post=False)
    s_noisy = s + rng.normal(0, 0.002 * s.max(), s.size)
    m = macro_properties(eps + 1e-4, s_noisy, lat)
    assert m.young == pytest.approx(E, rel=0.01)
    assert m.poisson == pytest.approx(NU, rel=1e-6)


def test_macro_window_index_from_another_curve():
    eps, s, lat = synthetic()
    m = macro_properties(eps, s, lat)
    m2 = macro_properties(2 * eps, s, 2 * lat, window_index=m.window_indices)
    assert m2.window_indices == m.window_indices
    assert m2.young == pytest.approx(E / 2, rel=1e-9)
    assert m2.poisson == pytest.approx(NU, rel=1e-9)


@pytest.mark.parametrize(
    "args, match",
    [
        (([0, 1, np.nan], [0, 1, 2]), "strain_axial"),
        (([0, 1, 2], [0, 1]), "strain_axial"),
        (([0], [0]), "at least 2"),
        (([[0, 1]], [[0, 1]]), "1-D"),
    ],
)
def test_macro_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        macro_properties(*args)


def test_helpers():
    assert linear_fit([0, 1, 2], [1, 3, 5]) == pytest.approx((2.0, 1.0))
    assert np.isnan(linear_fit([1], [1])[0])
    assert first_crossing([0, 1, 2], [0, 10, 20], 15) == pytest.approx(1.5)
    assert np.isnan(first_crossing([0, 1], [0, 1], 5))
    assert value_at([0, 1, 2], [0, 10, 20], 0.5) == pytest.approx(5.0)


def test_crack_counts_by_mode():
    steps = np.array([5, 5, 9, 20, 20, 21])
    modes = np.array([1, 2, 1, 1, 2, 2])
    c = crack_counts(steps, modes, [0, 5, 6, 10, 21, 22])
    # a crack at step s is counted once s + 1 steps are done
    assert c[1].tolist() == [0, 0, 1, 2, 3, 3]
    assert c[2].tolist() == [0, 0, 1, 1, 2, 3]


def test_crack_stages_bounds():
    eps, s, lat = synthetic()
    cc = np.where(eps >= 0.0015, np.round((eps - 0.0015) * 1e6), 0).astype(int)  # cracks keep forming
    m = macro_properties(eps, s, lat, crack_strain=[0.0015])
    st = crack_stages(eps, s, cc, m)
    assert [x["stage"] for x in st] == [1, 2, 3, 4, 5]
    assert all(x["present"] for x in st)
    b = [x["strain_start"] for x in st] + [st[-1]["strain_end"]]
    assert b[0] == 0.0 and b[1] == pytest.approx(0.0015)
    # stage 2 ends at the reported sigma_cd (one definition for both): here the volumetric reversal
    assert m.sigma_cd_method == "volumetric" and b[2] == pytest.approx(m.strain_cd) and b[3] == pytest.approx(0.003)
    assert st[1]["stress_end"] == pytest.approx(m.sigma_cd)
    # collapse: the plateau at 0.3 UCS, entered within 5% of UCS of it (at 0.35 UCS on the drop)
    assert b[4] == pytest.approx(0.003 + 0.0005 * 0.65 / 0.7, abs=1.1e-6)
    assert b[5] == pytest.approx(0.004)
    assert all(x["strain_end"] == y["strain_start"] for x, y in itertools.pairwise(st))
    assert st[0]["cracks_end"] == 0 and st[4]["cracks_end"] == cc[-1]
    assert st[3]["stress_start"] == pytest.approx(m.peak)


def test_crack_stages_without_cracks_or_collapse():
    eps, s, lat = synthetic(post=False)
    m = macro_properties(eps, s, lat)
    st = crack_stages(eps, s, np.zeros(eps.size, int), m)
    assert st[0]["present"] and not any(x["present"] for x in st[1:])
    m = macro_properties(eps, s, lat, crack_strain=[0.0025])  # first crack after the departure from the line
    st = crack_stages(eps, s, (eps >= 0.0025).astype(int), m)
    assert st[0]["strain_end"] == pytest.approx(0.0025)
    assert not st[1]["present"] and st[2]["present"] and not st[4]["present"]


def test_fragments_components_sizes_and_eligibility():
    # 0-1-2 bonded chain, 3-4 bonded, 5-6 joined only by a broken contact, 7 never bonded
    a = np.array([0, 1, 3, 5, 2])
    b = np.array([1, 2, 4, 6, 3])
    bonded = np.array([4, 1, 2, 0, 0])
    eligible = np.array([1, 1, 1, 1, 1, 1, 1, 0], bool)
    f = fragments(8, a, b, bonded, eligible)
    assert f.count == 4
    assert f.sizes.tolist() == [3, 2, 1, 1]
    assert f.labels.tolist() == [0, 0, 0, 1, 1, 2, 3, -1]
    sizes, counts = f.histogram()
    assert sizes.tolist() == [1, 2, 3] and counts.tolist() == [2, 1, 1]
    assert fragments(3, [0, 1], [1, 2], [1, 1]).count == 1
    # edge cases: no balls, no pairs (every ball its own fragment), a self-pair, per-element bool flags
    assert fragments(0, [], [], []).count == 0
    assert fragments(3, [], [], []).sizes.tolist() == [1, 1, 1]
    assert fragments(2, [1], [1], [3]).sizes.tolist() == [1, 1]
    two_d = fragments(8, a, b, np.array([[1, 0], [0, 1], [1, 1], [0, 0], [0, 0]], bool), eligible)
    assert two_d.labels.tolist() == f.labels.tolist()
    for bad in ((8, a, b[:-1], bonded), (8, a, b, bonded[:-1]), (5, a, b, bonded), (8, a - 1, b, bonded),
                (8, a, b, bonded, eligible[:-1])):
        with pytest.raises(ValueError, match="fragments"):
            fragments(*bad)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fragments_match_scipys_connected_components(seed):
    """The union-find (rockdem.kernels.components) against SciPy's connected components, the reference: the
    same partition of a random graph (from the per-element (K, R) flags as from the per-pair counts), hence
    the same canonical labels and sizes."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    rng = np.random.default_rng(seed)
    n, k = 400, 500  # below the percolation of a random graph: many components
    a, b = rng.integers(0, n, k), rng.integers(0, n, k)
    per_element = (rng.random((k, 4)) < 0.3).astype(np.uint8)
    keep = per_element.any(axis=1)
    _, ref = connected_components(coo_matrix((np.ones(keep.sum()), (a[keep], b[keep])), shape=(n, n)),
                                  directed=False)  # fmt: skip
    eligible = rng.random(n) < 0.9
    f = fragments(n, a, b, per_element, eligible)
    assert 10 < f.count < n
    g = fragments(n, a, b, per_element.sum(axis=1), eligible)
    assert f.labels.tolist() == g.labels.tolist() and f.sizes.tolist() == g.sizes.tolist()
    lab = f.labels
    for i in rng.integers(0, n, 200):  # same fragment in one exactly when in the same SciPy component
        for j in rng.integers(0, n, 20):
            if eligible[i] and eligible[j]:
                assert (lab[i] == lab[j]) == (ref[i] == ref[j])
    assert np.all(lab[~eligible] == -1)
    assert sorted(f.sizes.tolist()) == sorted(np.bincount(ref[eligible])[np.unique(ref[eligible])].tolist())


def test_rosette():
    edges, counts = rosette([0.0, 5.0, 179.0, 185.0, 90.0, -10.0], bins=18)
    assert edges[0] == 0.0 and edges[-1] == 180.0 and counts.size == 18
    assert counts[0] == 3  # 0, 5 and 185 (= 5)
    assert counts[17] == 2  # 179 and -10 (= 170)
    assert counts[9] == 1
    assert counts.sum() == 6


# ------------------------------------------------------------------ definitions that other curves cannot tell apart


def toe_curve(n=6001):
    """A crack-closure toe (concave up: the slope rises from 0 to E over strain ET), then the line of slope E,
    then a parabola to the peak; stress E eps^2 / (2 ET) on the toe, E (eps - ET/2) on the line."""
    et, e1, a = 0.0006, 0.0026, 1e13
    eps = np.linspace(0.0, e1 + E / (2 * a), n)
    s = np.where(eps < et, E * eps**2 / (2 * et), E * (eps - et / 2))
    s = np.where(eps > e1, s - a * (eps - e1) ** 2, s)
    return eps, s, et


def test_young_is_the_tangent_and_the_secant_sees_the_toe():
    """ISRM tangent over 40-60% of the peak = the line's slope E; the secant at 50% runs from the first point
    through the toe: E50 = 0.5 P / (0.5 P / E + ET / 2) (0.5 P on the line, which is offset by ET / 2)."""
    eps, s, et = toe_curve()
    m = macro_properties(eps, s)
    assert s[m.window_indices].min() > E * et / 2  # the window lies on the line, above the toe
    assert m.young_method == "regression" and m.young == pytest.approx(E, rel=1e-9)
    e50 = 0.5 * m.peak / E + et / 2
    assert m.young_secant == pytest.approx(0.5 * m.peak / e50, rel=1e-9)
    assert m.young_secant < 0.85 * m.young  # the two definitions differ here by 18%


def test_secant_is_measured_from_the_first_point_of_an_offset_curve():
    """A linear curve starting at (eps0, s0) (seating strain and stress): the secant from the first point is E,
    from the origin it would be (0.5 P) / (eps0 + (0.5 P - s0) / E)."""
    eps0, s0 = 5e-4, 1e6
    eps = np.linspace(eps0, 0.003, 2001)
    s = s0 + E * (eps - eps0)
    s = np.concatenate([s, [0.5 * s[-1]]])  # a drop after the peak
    eps = np.concatenate([eps, [eps[-1] + 1e-5]])
    m = macro_properties(eps, s)
    assert m.peak == pytest.approx(s0 + E * (0.003 - eps0), rel=1e-12)
    assert m.young == pytest.approx(E, rel=1e-9)
    assert m.young_secant == pytest.approx(E, rel=1e-9)
    from_origin = 0.5 * m.peak / (eps0 + (0.5 * m.peak - s0) / E)
    assert abs(from_origin / E - 1) > 0.2  # (14.8 GPa): the two readings are far apart here


def three_slopes(n=3001):
    """Stress in three straight pieces with breaks at exactly 0.4 and 0.6 x peak (peak 50 MPa): slope E / 2 below,
    E in the window, E / 4 above; the lateral strain has -2 NU, -NU and -3 NU slopes on the same pieces."""
    p = 50e6
    k = np.array([E / 2, E, E / 4])
    ds = np.array([0.4 * p, 0.2 * p, 0.4 * p])
    knots = np.concatenate([[0.0], np.cumsum(ds / k)])  # strains of the breaks
    eps = np.linspace(0.0, knots[-1], n)
    s = np.interp(eps, knots, np.concatenate([[0.0], np.cumsum(ds)]))
    lat_slope = np.array([-2 * NU, -NU, -3 * NU])
    lat = np.interp(eps, knots, np.concatenate([[0.0], np.cumsum(lat_slope * ds / k)]))
    return eps, s, lat, p


def test_young_and_poisson_are_read_in_the_40_60_window_only():
    eps, s, lat, p = three_slopes()
    m = macro_properties(eps, s, lat)
    assert m.peak == pytest.approx(p, rel=1e-12) and m.window == (0.4, 0.6)
    expected = np.flatnonzero((s >= 0.4 * p) & (s <= 0.6 * p))
    assert m.window_indices == expected.tolist()
    assert m.young == pytest.approx(E, rel=1e-9)
    assert m.poisson == pytest.approx(NU, rel=1e-9)
    # a wider window would mix in the other slopes
    wide = macro_properties(eps, s, lat, window=(0.3, 0.7))
    assert abs(wide.young / E - 1) > 0.05 and abs(wide.poisson / NU - 1) > 0.05


def test_stage_names_in_order():
    """docs/model.md 9: the five stages of a compression test; a tension test reads the same bounds."""
    eps, s, lat = synthetic()
    cc = np.where(eps >= 0.0015, np.round((eps - 0.0015) * 1e6), 0).astype(int)
    m = macro_properties(eps, s, lat, crack_strain=[0.0015])
    names = [x["name"] for x in crack_stages(eps, s, cc, m)]
    assert names == ["undamaged", "micro-cracking (linear elastic)", "strain hardening", "fragmentation", "collapse"]
    names = [x["name"] for x in crack_stages(eps, s, cc, m, names=TENSION_STAGE_NAMES)]
    assert names == ["undamaged", "micro-cracking (linear elastic)", "pre-peak crack growth", "post-peak softening",
                     "residual (separated)"]  # fmt: skip


def test_collapse_needs_cracks_on_the_plateau():
    """Collapse: stress roughly constant *while damage goes on*; a plateau without new cracks is still stage 4."""
    eps, s, lat = synthetic()
    m = macro_properties(eps, s, lat, crack_strain=[0.0015])
    plateau = 0.003 + 0.0005 * 0.65 / 0.7  # where the stress enters the plateau band (test_crack_stages_bounds)
    rising = np.where(eps >= 0.0015, np.round((eps - 0.0015) * 1e6), 0).astype(int)
    flat = np.minimum(rising, rising[np.searchsorted(eps, 0.0033)])  # no crack after 0.0033 (< plateau entry)
    st = crack_stages(eps, s, rising, m)
    assert st[4]["present"] and st[4]["strain_start"] == pytest.approx(plateau, abs=1.1e-6)
    st = crack_stages(eps, s, flat, m)
    assert not st[4]["present"] and st[3]["strain_end"] == pytest.approx(eps[-1])


def test_elastic_constants_are_read_before_the_first_crack():
    """young_elastic / poisson_elastic: fit over [0.1 x peak, first crack) (docs/model.md 8): with the first crack
    at the end of three_slopes' first piece, they are that piece's E / 2 and 2 NU, not the window's E and NU."""
    eps, s, lat, p = three_slopes()
    knot = 0.4 * p / (E / 2)
    m = macro_properties(eps, s, lat, crack_strain=[knot, 1.5 * knot])
    idx = np.asarray(m.elastic_indices)
    assert idx.size > 100 and np.all(eps[idx] < knot) and np.all(s[idx] >= 0.1 * p)
    assert m.young_elastic == pytest.approx(E / 2, rel=1e-9)
    assert m.poisson_elastic == pytest.approx(2 * NU, rel=1e-9)
    assert m.young == pytest.approx(E, rel=1e-9)  # the ISRM tangent is still the window's


def _numpy_labels(comp, ok):
    """The NumPy labelling canonical_labels replaced (np.unique, lexsort): the reference."""
    comp = np.where(ok, comp, -1)
    ids, first, sizes = np.unique(comp[ok], return_index=True, return_counts=True)
    order = np.lexsort((np.flatnonzero(ok)[first], -sizes))
    remap = np.full(int(comp.max()) + 1 if comp.size and comp.max() >= 0 else 1, -1, np.int64)
    remap[ids[order]] = np.arange(order.size)
    return np.where(comp >= 0, remap[np.maximum(comp, 0)], -1), sizes[order]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_canonical_labels_match_the_numpy_labelling(seed):
    """Fragment ids by size, ties by first eligible ball: the Numba kernel against np.unique / lexsort on random
    partitions with many ties, ineligible balls (also as a component's smallest id) and the empty case."""
    from rockdem.kernels.components import canonical_labels, components

    rng = np.random.default_rng(seed)
    n, k = 300, 200
    a, b = rng.integers(0, n, k), rng.integers(0, n, k)
    comp = components(n, a, b, rng.random(k) < 0.8)
    ok = rng.random(n) < 0.85
    labels, sizes = canonical_labels(comp, ok)
    want_labels, want_sizes = _numpy_labels(comp, ok)
    assert labels.tolist() == want_labels.tolist() and sizes.tolist() == want_sizes.tolist()
    assert np.count_nonzero(sizes == 1) > 10 and np.unique(sizes).size > 2  # ties and several sizes
    empty_labels, empty_sizes = canonical_labels(np.zeros(0, np.int64), np.zeros(0, bool))
    assert empty_labels.size == 0 and empty_sizes.size == 0
