"""Direct tension (docs/model.md 7.2). Speed and threads as in test_labtests_compression."""

import numpy as np
import pytest
from labtest_specimens import flat_specimen

from rockdem.labtests import tension_test


pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture(scope="module")
def specimen():
    return flat_specimen(0.01, 0.02)


@pytest.fixture(scope="module")
def tension(specimen):
    return tension_test(specimen, speed="10mm/s")


def test_summary(tension):
    out = tension.summary()
    assert list(out) == ["tensile_pa", "tensile_grip_pa", "strain_at_peak", "cracks_tension", "cracks_shear",
                         "fragments", "steps", "seconds", "max_step_strain_rate", "stop_reason", "valid",
                         "not_valid_because"]  # fmt: skip
    assert out["stop_reason"] in ("split", "bridged") and out["valid"] == {k: True for k in out["valid"]}
    assert 0.5e6 < out["tensile_pa"] < 4e6  # below the bond strength fj_ten = 4 MPa
    assert out["tensile_grip_pa"] == pytest.approx(out["tensile_pa"], rel=0.1)
    assert out["cracks_tension"] > 0


def test_grip_and_circle_stress_agree_before_the_peak(tension):
    s = tension.main.series_arrays()
    c, g = s["stress_axial"], s["stress_grip"]
    assert np.array_equal(c, s["circle_stress"][:, 1, 1])  # the tensile stress is the circle's sigma_yy
    ip = int(np.argmax(c))
    sel = (np.arange(c.size) <= ip) & (c >= 0.25 * c[ip])
    assert sel.sum() >= 10
    ratio = c[sel] / g[sel]
    assert np.all(np.abs(ratio - 1) < 0.05), (ratio.min(), ratio.max())


def test_stage_names(tension):
    """The five bounds of docs/model.md 9 read on a tension curve carry the tension names, in order."""
    assert [x["name"] for x in tension.main.result["stages"]] == ["undamaged", "micro-cracking (linear elastic)",
                                                                 "pre-peak crack growth", "post-peak softening",
                                                                 "residual (separated)"]  # fmt: skip


def test_force_mismatch_and_grip_stress_are_the_grip_forces(tension):
    """stress_grip = (F_top + F_bottom) / (2 W t), force_mismatch = |F_top - F_bottom| / mean (docs/run-file.md);
    the last sample's grip forces are the sums of the contact forces on the grip balls at the end."""
    t = tension.main
    s, g, w = t.series_arrays(), t.geom, t.geom["width"]
    ft, fb = s["stress_grip_top"] * w, s["stress_grip_bottom"] * w
    f = t.sim.balls.force
    assert ft[-1] == pytest.approx(-f[g["grip_top"], 1].sum(), rel=1e-9)
    assert fb[-1] == pytest.approx(f[g["grip_bottom"], 1].sum(), rel=1e-9)
    mean = 0.5 * (ft + fb)
    assert np.allclose(s["stress_grip"], mean / w, rtol=1e-12, atol=0)
    loaded = mean > 0
    assert loaded.sum() > 20 and np.all(s["force_mismatch"][~loaded] == 0.0)
    assert np.allclose(s["force_mismatch"][loaded], np.abs(ft - fb)[loaded] / mean[loaded], rtol=1e-9, atol=1e-13)
    assert s["force_mismatch"][loaded].max() > 1e-3


def test_circle_and_side_ball_poisson_ratios_agree():
    """An elastic run (strengths out of reach): the circle's and the side balls' lateral strains measure the same
    nu (as tests/test_labtests_compression.py checks for compression), contraction read as a positive nu."""
    job = tension_test(flat_specimen(0.02, 0.02), speed="10mm/s", max_strain=4e-4, fj_ten="1GPa", fj_coh="1GPa")
    t = job.main
    assert t.state.stop_reason == "max_strain" and t.sim.n_cracks == 0
    m, c = t.result["macro"], t.result["macro_circle"]
    assert m.young_method == c.young_method == "regression"
    assert 0.05 < c.poisson < 0.5
    assert m.poisson == pytest.approx(c.poisson, rel=0.05)
    s = t.series_arrays()
    assert np.array_equal(s["strain_circle_lateral"], s["circle_strain"][:, 0, 0])
    assert np.array_equal(s["strain_lateral"], s["side_strain_xx"])


def test_grips_move_apart_rigidly(tension):
    t = tension.main
    g, sim = t.geom, t.sim
    top, bot = g["grip_top"], g["grip_bottom"]
    h = g["height"]
    assert np.all(g["pos0"][top, 1] >= g["bounds"][3] - 0.05 * h)
    assert np.all(g["pos0"][bot, 1] <= g["bounds"][1] + 0.05 * h)
    d = sim.balls.pos - g["pos0"]
    move = 0.01 * sim.time
    assert np.allclose(d[top, 1], move, rtol=1e-6) and np.allclose(d[bot, 1], -move, rtol=1e-6)
    theta0 = t.snapshots["start"]["theta"]
    assert np.array_equal(sim.balls.theta[top], theta0[top]) and np.array_equal(sim.balls.theta[bot], theta0[bot])
    s = t.series_arrays()
    # positions accumulate v dt every step, each addition rounded to the spacing of the coordinates
    roundoff = sim.step * np.spacing(np.abs(sim.balls.pos).max()) / (2 * move)
    assert s["strain_axial"][-1] == pytest.approx(2 * move / g["h0"], rel=max(1e-12, roundoff))


def test_runs_until_the_specimen_is_split(specimen, monkeypatch):
    """The split rule stops a tension test at the first sample where no fragment holds balls of both grips
    (the bridged form out of the way: this lattice is bridged from ~1.2 x the peak strain, split at ~12 x)."""
    from rockdem.analysis.fragments import system_fragments
    from rockdem.labtests import recorders as R

    monkeypatch.setattr(R, "BRIDGE_STRAIN", float("inf"))
    t = tension_test(specimen, speed="10mm/s").main
    s = t.series_arrays()
    assert t.state.stop_reason == "split"
    end = t.snapshot_record("end")["fragment_id"]
    g = t.geom
    top, bottom = set(end[g["grip_top"]]) - {-1}, set(end[g["grip_bottom"]]) - {-1}
    assert top and bottom and top.isdisjoint(bottom)
    assert s["fragments"][-1] >= 2 and s["cracks_total"][-1] == t.sim.n_cracks
    assert np.all(s["fragments"][s["cracks_total"] == 0] == 1)
    # the sampler counts again only when a joint lost its last bonded element: the last count is the end state's
    assert s["fragments"][-1] == system_fragments(t.sim, g["eligible"]).count
    # the sample before the stop was still in one piece between the grips: the stop is the first split
    assert t.state.peak_sample < len(s["step"]) - 1


def test_post_peak_stop_rule(specimen):
    job = tension_test(specimen, speed="10mm/s", stop_rule="post_peak")
    t = job.main
    c = t.series_arrays()["stress_axial"]
    ip = int(np.argmax(c))
    assert t.state.stop_reason == "post_peak"
    assert c[-1] <= 0.9 * c[ip] and np.all(c[ip + 1 : -1] > 0.9 * c[ip])


def test_rerun_is_bit_identical(specimen):
    """Same input, same result (fast loading: a short run through the peak). The engine's results do not
    depend on the thread count (tests/test_determinism.py); timing a 2-thread run of a tiny system here would
    only measure how busy the machine is."""
    a = tension_test(specimen, speed="50mm/s")
    b = tension_test(specimen, speed="50mm/s")
    assert a.main.state.stop_reason in ("split", "bridged") and a.main.sim.n_cracks > 0
    sa, sb = a.main.series_arrays(), b.main.series_arrays()
    for k in sa:
        assert np.array_equal(sa[k], sb[k], equal_nan=True), k
    ca, cb = a.main.sim.cracks, b.main.sim.cracks
    for k in ca:
        assert np.array_equal(ca[k], cb[k]), k
    assert a.summary() | {"seconds": 0} == b.summary() | {"seconds": 0}


def test_check_rate_reports_the_change(specimen):
    job = tension_test(specimen, speed="20mm/s", check_rate=True)
    out = job.summary()
    assert job.rate.params["speed"] == pytest.approx(0.01)
    assert out["tensile_half_speed_pa"] == job.rate.result["summary"]["tensile_pa"]
    assert out["rate_change"] == pytest.approx((out["tensile_half_speed_pa"] - out["tensile_pa"]) / out["tensile_pa"])
    assert abs(out["rate_change"]) < 0.1


def _fake(strain, stress, grip, cracks, peak_sample):
    from types import SimpleNamespace

    series = {"step": list(range(len(strain))), "strain_axial": strain, "stress_axial": stress, "stress_grip": grip,
              "cracks_total": cracks}  # fmt: skip
    return SimpleNamespace(series=series, state=SimpleNamespace(peak=max(stress), peak_sample=peak_sample),
                           last=lambda k: series[k][-1])  # fmt: skip


@pytest.mark.parametrize(
    "strain_end, stress_end, grip_end, cracks, expected",
    [
        (2.0e-4, 0.05, 0.05, 10, True),  # twice the peak strain, 5% of the peak: bridged
        (1.9e-4, 0.05, 0.05, 10, False),  # not yet twice the peak strain
        (2.0e-4, 0.2, 0.05, 10, False),  # the circle still carries 20% of the peak
        (2.0e-4, 0.05, 0.2, 10, False),  # the grips still pull 20% of the peak
        (2.0e-4, 0.05, 0.05, 0, False),  # no crack: an intact specimen is never bridged
    ],
)
def test_bridged_rule(strain_end, stress_end, grip_end, cracks, expected):
    """Broken across but for a bridge: >= 2 x the strain at the peak and <= 10% of the peak, circle and grips."""
    from rockdem.labtests import recorders as R

    t = _fake([0.0, 1e-4, strain_end], [0.0, 1.0, stress_end], [0.0, 1.0, grip_end], [0, cracks, cracks], 1)
    assert R.bridged(t) is expected


def test_a_bridged_specimen_stops_with_its_peak_valid():
    """A crack across the gauge length can leave a chain of balls bonded from grip to grip (this packing: the
    mortar at g_i = 0.57 R_mean, W / R_mean = 30): the split rule never holds while the chain carries ~1% of
    the peak. The test stops as ``bridged`` at twice the peak strain, the peak valid (before the fix it ran to
    max_strain and its tensile strength was 'not valid')."""
    from rockdem.genesis import make_specimen

    r = 0.35e-3
    over = {"rmin": r * 6 / 7, "rmax": r * 8 / 7, "width": 30 * r, "height": 60 * r, "gap": "0.57R",
            "fj_emod": "8.1GPa", "fj_kratio": 2.5, "fj_ten": "4.52MPa", "fj_coh": "14.6MPa", "density": 2245}  # fmt: skip
    job = tension_test(make_specimen("small", seed=1, overrides=over), speed="5mm/s", max_strain=3e-3)
    out, t = job.summary(), job.main
    s = t.series_arrays()
    assert out["stop_reason"] == "bridged" and all(out["valid"].values())
    labels, g = t.fragment_labels(), t.geom
    assert set(labels[g["grip_top"]]) & set(labels[g["grip_bottom"]]) - {-1}  # still one piece from grip to grip
    ip = t.state.peak_sample
    assert s["strain_axial"][-1] >= 2 * s["strain_axial"][ip] and s["strain_axial"][-2] < 2 * s["strain_axial"][ip]
    assert max(s["stress_axial"][-1], s["stress_grip"][-1]) <= 0.1 * out["tensile_pa"]
    assert out["tensile_pa"] == s["stress_axial"][ip] and out["strain_at_peak"] < 1e-3
