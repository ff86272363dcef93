"""Ball size at a fixed gap ratio (docs/genesis.md, "Resolution and the installation gap").

The model has no length scale of its own: in 2D with unit thickness a contact's stiffness is
E* t whatever the radii, a ball's mass scales with R^2, the time step with R, a flat joint's
strength with its area ~ R, and the tests' platens and grips move at a fixed speed (so the step
strain rate 2 v dt / H and the strain per wave crossing 2 v / c stay the same when every length is
scaled). A specimen with balls twice as large, twice as wide and twice as tall, and the gap at the
same ratio to the radius, is the same specimen at another scale: E / fj_emod (and every other
dimensionless result) must carry over. Dimensional analysis says exactly; with a factor of 2 the
floating-point numbers scale exactly too, seed by seed. The issue's criterion is the weaker one,
equality within the replicate spread of three packing seeds; both are checked. Breaking it on
purpose (an absolute gap instead of the ratio) is caught by the same comparison: the bond density
and E fall for the larger balls (tests below).
"""

import numpy as np
import pytest

from rockdem.genesis import make_specimen
from rockdem.labtests import compression_test

pytestmark = pytest.mark.usefixtures("one_thread")

MORTAR = {"fj_emod": "8.1GPa", "fj_kratio": 2.5, "fj_ten": "4.52MPa", "fj_coh": "14.6MPa", "density": 2245}
SEEDS = (1, 2, 3)
E_STAR = 8.1e9


def specimen(scale, seed, gap="0.57R"):
    """The ``small`` preset (1 x 2 cm, radii 0.3-0.4 mm: W / R_mean = 28.6, ~470 balls), every length x scale."""
    over = {"rmin": 0.3e-3 * scale, "rmax": 0.4e-3 * scale, "width": 0.01 * scale, "height": 0.02 * scale,
            "gap": gap, **MORTAR}  # fmt: skip
    return make_specimen("small", seed=seed, overrides=over)


def elastic_ratio(spec):
    """E / fj_emod of an elastic compression (strengths out of reach, to 0.05% strain: no crack)."""
    out = compression_test(spec, max_strain=5e-4, fj_ten="1GPa", fj_coh="1GPa").summary()
    assert out["cracks_tension"] + out["cracks_shear"] == 0
    return out["young_pa"] / E_STAR


@pytest.fixture(scope="module")
def ratios():
    """{scale: (E / fj_emod per seed, bonds per ball per seed)} at g_i = 0.57 R_mean."""
    out = {}
    for scale in (1, 2):
        specs = [specimen(scale, s) for s in SEEDS]
        out[scale] = (np.array([elastic_ratio(s) for s in specs]),
                      np.array([s.meta["stats"]["bonds_per_ball"] for s in specs]))  # fmt: skip
    return out


def test_e_carries_over_to_balls_twice_as_large_within_the_replicate_spread(ratios):
    (e1, b1), (e2, b2) = ratios[1], ratios[2]
    spread = min(e1.std(ddof=1), e2.std(ddof=1))  # the smaller of the two replicate spreads (the stricter)
    assert spread > 0  # three different packings
    assert abs(e1.mean() - e2.mean()) <= spread
    assert 0.8 < e1.mean() < 1.4  # E / fj_emod of a flat-joint packing at 5-6 bonds per ball (not a unit mix-up)
    assert np.array_equal(b1, b2)  # the same bonds: g_i follows the radius


def test_the_scaled_specimen_is_the_same_seed_by_seed(ratios):
    """Dimensional analysis: no length scale in the packing, the contact laws or the tests."""
    np.testing.assert_allclose(ratios[2][0], ratios[1][0], rtol=1e-9)


def test_an_absolute_gap_does_not_carry_over():
    """The issue's premise: the same gap as a length bonds fewer neighbours of larger balls, and the specimen
    is softer (the comparison above fails when the gap does not follow the radius)."""
    small, large = specimen(1, 1, gap="0.2mm"), specimen(2, 1, gap="0.2mm")
    bs, bl = small.meta["stats"]["bonds_per_ball"], large.meta["stats"]["bonds_per_ball"]
    assert small.meta["stats"]["gap_ratio"] == pytest.approx(2 * large.meta["stats"]["gap_ratio"])
    assert bl < bs - 0.3
    assert elastic_ratio(large) < elastic_ratio(small) - 0.05
