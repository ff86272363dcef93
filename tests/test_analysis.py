"""Analysis functions on synthetic curves with known answers (docs/model.md 8-9)."""

import itertools

import numpy as np
import pytest

from rockdem.analysis import crack_counts, crack_stages, fragments, macro_properties, rosette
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


def test_rosette():
    edges, counts = rosette([0.0, 5.0, 179.0, 185.0, 90.0, -10.0], bins=18)
    assert edges[0] == 0.0 and edges[-1] == 180.0 and counts.size == 18
    assert counts[0] == 3  # 0, 5 and 185 (= 5)
    assert counts[17] == 2  # 179 and -10 (= 170)
    assert counts[9] == 1
    assert counts.sum() == 6
