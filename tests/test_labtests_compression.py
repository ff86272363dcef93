"""Unconfined compression (docs/model.md 7.1, 2.4, 2.5, 3, 4).

Loading speed: the tests use 10 mm/s on 20 mm tall specimens (step strain rate
about 4e-8, against the thesis's 1.1e-8 on a 100 mm specimen). What keeps a
test quasi-static is the strain applied while a wave crosses the specimen: a
20 mm specimen is crossed in ~150 steps, a 100 mm one in ~750, so 4e-8 per step
here applies the same strain per crossing (~6e-6) as 1.1e-8 on the thesis
specimen. The tests check that it is quasi-static: kinetic/strain energy ratio
and platen force mismatch stay small before the peak. Measured on this
specimen, the UCS is 17.1 MPa at 10 mm/s, 17.8 at 5, 16.9 at 2.5 and 16.8 at
1.25 mm/s (brittle failure of 460 balls is noisy at the +-5% level); the tensile
strength 1.90 MPa at 10 mm/s and 1.85 at 5, 2.5 and 1.25 mm/s. These tests check
measurements and rules, not the converged strength.

Numba runs on one thread here: results do not depend on the thread count, and
tiny systems only lose from thread synchronisation (badly so on a busy machine).
"""

import numpy as np
import pytest
from labtest_specimens import flat_specimen, hex_specimen

from rockdem.io.runfile import read_run
from rockdem.labtests import compression_test

SQ3 = np.sqrt(3.0)


pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture(scope="module")
def specimen():
    return flat_specimen(0.01, 0.02)  # ~460 balls, 14 across


@pytest.fixture(scope="module")
def ucs(specimen):
    return compression_test(specimen, speed="10mm/s")


def _pre_peak(series, lo=0.25):
    s = series["stress_axial"]
    ip = int(np.argmax(s))
    return (np.arange(s.size) <= ip) & (s >= lo * s[ip])


def test_summary_keys_and_plausible_values(ucs):
    out = ucs.summary()
    assert list(out) == ["ucs_pa", "young_pa", "young_secant_pa", "poisson", "young_circle_pa", "poisson_circle",
                         "young_elastic_pa", "poisson_elastic", "strain_at_peak", "sigma_ci_pa", "sigma_cd_pa",
                         "cracks_tension", "cracks_shear", "fragments", "steps", "seconds", "max_step_strain_rate",
                         "stop_reason", "valid", "not_valid_because"]  # fmt: skip
    assert out["stop_reason"] == "post_peak" and out["valid"]["ucs_pa"]
    assert 5e6 < out["ucs_pa"] < 1e8
    assert 5e9 < out["young_pa"] < 5e10 and 5e9 < out["young_circle_pa"] < 5e10
    assert 0 < out["sigma_ci_pa"] < out["sigma_cd_pa"] < out["ucs_pa"]
    assert 0 < out["poisson_circle"] < 0.5
    assert out["cracks_tension"] > 0 and out["fragments"] >= 1
    assert out["max_step_strain_rate"] == pytest.approx(2 * 0.01 * ucs.main.sim.dt / ucs.main.geom["h0"], rel=0.2)


def test_platen_and_circle_stress_agree_before_the_peak(ucs):
    s = ucs.main.series_arrays()
    sel = _pre_peak(s)
    assert sel.sum() > 50
    ratio = s["stress_circle_axial"][sel] / s["stress_axial"][sel]
    assert np.all(np.abs(ratio - 1) < 0.05), (ratio.min(), ratio.max())
    # and both platens carry the same force (quasi-static), the kinetic energy is small
    assert np.all(s["force_mismatch"][sel] < 0.05)
    assert np.nanmax(s["energy_ratio"][sel]) < 1e-2


def test_stops_at_the_post_peak_fraction(ucs):
    s = ucs.main.series_arrays()["stress_axial"]
    ip = int(np.argmax(s))
    assert ucs.main.state.stop_reason == "post_peak"
    assert s[-1] <= 0.9 * s[ip]
    assert np.all(s[ip + 1 : -1] > 0.9 * s[ip])  # it stopped at the first sample below


def test_crack_counts_equal_records_and_one_fragment_before_the_first_crack(ucs):
    t = ucs.main
    s = t.series_arrays()
    cracks = t.sim.cracks
    assert s["cracks_total"][-1] == cracks["step"].size
    assert np.array_equal(s["cracks_tension"] + s["cracks_shear"], s["cracks_total"])
    assert s["cracks_tension"][-1] == np.count_nonzero(cracks["mode"] == 1)
    assert s["cracks_shear"][-1] == np.count_nonzero(cracks["mode"] == 2)
    assert t.result["crack_counts_check"]
    intact = s["cracks_total"] == 0
    assert intact.sum() > 10 and np.all(s["fragments"][intact] == 1)
    assert np.all(np.diff(s["cracks_total"]) >= 0)
    # the bonds lost equal the cracks
    assert s["bonds_intact"][0] - s["bonds_intact"][-1] == cracks["step"].size
    # crack records carry the test's state (at most one sample old)
    assert np.all(np.diff(cracks["step"]) >= 0)
    assert np.all(cracks["stress"] <= s["stress_axial"].max())


def test_stages_are_ordered_and_start_at_the_first_crack(ucs):
    r = ucs.main.result
    st = r["stages"]
    b = [x["strain_start"] for x in st] + [st[-1]["strain_end"]]
    assert b == sorted(b)
    assert st[0]["strain_end"] == pytest.approx(r["macro"].strain_ci)
    assert st[3]["strain_start"] == pytest.approx(r["macro"].strain_at_peak)
    assert st[0]["cracks_end"] == 0


def test_stage_names(ucs):
    """docs/model.md 9: the five crack-development stages of a compression test, in order."""
    assert [x["name"] for x in ucs.main.result["stages"]] == ["undamaged", "micro-cracking (linear elastic)",
                                                             "strain hardening", "fragmentation", "collapse"]


def test_force_mismatch_and_stress_are_the_platen_forces(ucs):
    """stress_axial = (F_top + F_bottom) / (2 W t), force_mismatch = |F_top - F_bottom| / mean (docs/run-file.md);
    the last sample's platen stresses are the walls' reactions at the end of the run."""
    t = ucs.main
    s, g, w = t.series_arrays(), t.geom, t.geom["width"]
    ft, fb = s["stress_top"] * w, s["stress_bottom"] * w
    assert ft[-1] == pytest.approx(t.sim.walls.force[g["top_wall"], 1], rel=1e-14)
    assert fb[-1] == pytest.approx(-t.sim.walls.force[g["bottom_wall"], 1], rel=1e-14)
    mean = 0.5 * (ft + fb)
    assert np.allclose(s["stress_axial"], mean / w, rtol=1e-12, atol=0)
    loaded = mean > 0
    assert loaded.sum() > 50 and np.all(s["force_mismatch"][~loaded] == 0.0)
    # (F = stress x W is rounded: a mismatch is good to a few ulp of 1, not of itself)
    assert np.allclose(s["force_mismatch"][loaded], np.abs(ft - fb)[loaded] / mean[loaded], rtol=1e-9, atol=1e-13)
    assert s["force_mismatch"][loaded].max() > 1e-3  # the start-up makes the platens differ: not all zeros


def test_each_platen_moves_at_the_speed(ucs):
    """Each platen moves v t toward the centre (10 mm/s), so strain_axial = 2 v t / H0 at every sample."""
    t = ucs.main
    g, sim, v = t.geom, t.sim, 0.01
    move = v * sim.time
    yb, yt = sim.walls.p0[g["bottom_wall"], 1], sim.walls.p0[g["top_wall"], 1]
    # positions accumulate v dt every step, each addition rounded to the spacing of the coordinates
    roundoff = max(1e-12, sim.step * np.spacing(np.abs(g["bounds"]).max()) / move)
    assert yb - g["y0"][0] == pytest.approx(move, rel=roundoff)
    assert g["y0"][1] - yt == pytest.approx(move, rel=roundoff)
    s = t.series_arrays()
    assert np.allclose(s["strain_axial"][1:], 2 * v * s["time"][1:] / g["h0"], rtol=roundoff, atol=0)


def test_snapshots_in_the_order_taken_when_the_stop_falls_on_a_snapshot_step(specimen, tmp_path):
    """The last periodic snapshot, the peak and the end all at step 400: listed by step, then as taken
    (in the run file too)."""
    job = compression_test(specimen, out=tmp_path / "run.h5", speed="10mm/s", max_steps=400, sample_every=100,
                           snapshot_every=200)  # fmt: skip
    t = job.main
    assert t.state.stop_reason == "max_steps"
    order = t.snapshot_order()
    assert order[0] == "start" and order[-1] == "end"
    assert order.index("step_000000200") < order.index("step_000000400") < order.index("end")
    steps = [t.snapshots[k]["step"] for k in order]
    assert steps == sorted(steps) and steps[-1] == 400 == t.snapshots["step_000000400"]["step"]
    assert [x["attrs"]["label"] for x in t.record().snapshots] == order
    assert read_run(tmp_path / "run.h5").main.labels == order


def test_snapshots_start_peak_end(ucs):
    t = ucs.main
    assert set(t.snapshots) == {"start", "peak", "end"}
    peak = t.snapshot_record("peak")
    assert peak["attrs"]["sample"] == int(np.argmax(t.series_arrays()["stress_axial"]))
    assert peak["positions"].shape == (t.sim.n, 2) and peak["fragment_id"].shape == (t.sim.n,)
    assert np.all(t.snapshot_record("start")["fragment_id"][t.geom["eligible"]] == 0)


def test_circle_and_side_ball_poisson_ratios_agree():
    """An elastic run (strengths out of reach): both lateral strains measure the same thing.

    On a specimen 28 balls wide; on narrower ones the looser outer layers of
    balls make the side-ball value differ from the circle's (14 wide: by ~15%).
    With cracks in the 40-60% window the two also differ (the side balls see
    the spalling of the free surface, the circle does not).
    """
    job = compression_test(flat_specimen(0.02, 0.02), speed="10mm/s", max_strain=4e-4, fj_ten="1GPa", fj_coh="1GPa")
    out = job.summary()
    assert job.main.state.stop_reason == "max_strain"
    assert out["cracks_tension"] + out["cracks_shear"] == 0
    assert out["poisson"] == pytest.approx(out["poisson_circle"], rel=0.05)
    assert out["young_pa"] == pytest.approx(out["young_circle_pa"], rel=0.15)  # platens add the wall compliance
    s = job.main.series_arrays()["strain_axial"]
    assert s[-1] >= 4e-4 > s[-2]  # stopped at the first sample past the maximum strain


def test_hex_lattice_elastic_constants():
    """Circle E and nu of a triangular lattice within 2% of the lattice-spring values.

    K_n = k_n 2Rbar t = E* t (Rbar = R, L = 2R), K_s = K_n / kappa*;
    nu = (K_n - K_s) / (3 K_n + K_s), E = 2 sqrt(3) K_n (K_n + K_s) / ((3 K_n + K_s) t)
    (Griffiths & Mustoe 2001; derived in tests/test_lattice_elastic.py).
    """
    sp = hex_specimen(16, 30)
    job = compression_test(sp, speed="10mm/s", max_strain=5e-4, fj_ten="1GPa", fj_coh="1GPa")
    kn = 20e9
    ks = kn / 2.0
    e_ref = 2 * SQ3 * kn * (kn + ks) / (3 * kn + ks)
    nu_ref = (kn - ks) / (3 * kn + ks)
    out = job.summary()
    assert out["young_circle_pa"] == pytest.approx(e_ref, rel=0.02)
    assert out["poisson_circle"] == pytest.approx(nu_ref, rel=0.02)
    # the circle stress's scale: the platen stress F / W (W = nx 2R) averages the interior with the edges, where
    # every other row ends in a ball with one bonded neighbour above and below instead of two, about half a
    # column lost: the interior carries nx / (nx - 1/2) x F / W (1.032 here; 1.067 at nx = 8, 1.016 at nx = 32)
    s = job.main.series_arrays()
    sel = _pre_peak(s)
    ratio = s["stress_circle_axial"][sel] / s["stress_axial"][sel]
    assert sel.sum() > 20 and np.all(np.abs(ratio - 16 / 15.5) < 0.02), (ratio.min(), ratio.max())


def test_max_steps_stop(specimen):
    job = compression_test(specimen, speed="10mm/s", max_steps=250, sample_every=100)
    assert job.main.state.stop_reason == "max_steps"
    assert job.main.sim.step == 250
    assert job.main.series_arrays()["step"].tolist() == [0, 100, 200, 250]


def test_rerun_is_bit_identical(specimen):
    a = compression_test(specimen, speed="50mm/s", max_steps=3000)
    b = compression_test(specimen, speed="50mm/s", max_steps=3000)
    sa, sb = a.main.series_arrays(), b.main.series_arrays()
    assert a.main.sim.n_cracks > 0
    for k in sa:
        assert np.array_equal(sa[k], sb[k], equal_nan=True), k
    ca, cb = a.main.sim.cracks, b.main.sim.cracks
    for k in ca:
        assert np.array_equal(ca[k], cb[k]), k


def test_specimen_is_left_unchanged(specimen):
    h = specimen.content_hash()
    compression_test(specimen, speed="50mm/s", max_steps=300, fj_ten="2MPa")
    assert specimen.content_hash() == h
