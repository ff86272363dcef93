"""The servo-controlled walls and the biaxial test (docs/model.md 7.3).

- The servo's gain G = alpha L t / (K dt) (K the wall's contact stiffness): with the balls held,
  one step moves the wall stress by exactly alpha x the error, so the error falls by (1 - alpha)
  per step; the speed limit caps the wall; a wall without contact moves toward its target.
- The interval mean (docs/model.md 7.3, "What the lateral stress is"): a triangle-wave wall force gives its
  mean, not its last step; every biaxial sample is the mean of its interval's steps, and the 1% rule reads
  it (the last step's maximum reported beside it). The side walls' default speed limit is the impedance speed
  sigma_3 / (rho c_p), or 10 x the platen speed when that is larger.
- Biaxial on the hex lattice with unbreakable bonds: with sigma_3 held constant the stress
  increments are uniaxial, so (plane stress) d sigma_1 / d eps_1 = E and d eps_3 / d eps_1 = -nu,
  the lattice constants of docs/model.md 6.5: E = 2 sqrt(3) K_n (K_n + K_s) / (3 K_n + K_s) / t,
  nu = (K_n - K_s) / (3 K_n + K_s), K_n = E* t, K_s = K_n / kappa*. Measured in the central circle
  (the boundary rows of a 20-ball-wide lattice are softer: the platen E is 6% and the wall nu 3%
  lower, docs/labtests.md); within 2% as the compression test's (test_labtests_presets.py).
- On a bonded material (the ``small`` preset): the peak strength rises with confinement, the
  Mohr-Coulomb fit has a positive friction angle and its intercept C_0 lies within 15% of the
  UCS of the same packing (two seeds of this specimen differ by 6% in UCS; Hoek-Brown's
  sigma_ci too). At 10 mm/s on this 1 x 2 cm specimen the lateral stress of the dilating specimen strays
  near the peak by 5-10% of sigma_3 (0.05-0.2 MPa, reported and flagged), which moves sigma_1
  by less than q x 0.2 MPa, about 1%.
- Resume is bit-identical from a checkpoint in the consolidation and in the axial loading.
- Bad input: a disk, a missing, negative or too large confining stress, a confining stress for
  another test.
"""

import math

import h5py
import numpy as np
import pytest
from helpers import invoke

from rockdem import System
from rockdem.analysis.envelope import hoek_brown_fit, mohr_coulomb_fit
from rockdem.genesis import make_preset_specimen
from rockdem.io.runfile import read_run
from rockdem.labtests import biaxial_test, compression_test, resume, run_labtest
from rockdem.labtests.job import make_job

pytestmark = pytest.mark.usefixtures("one_thread")
SQ3 = math.sqrt(3.0)


# ------------------------------------------------------------------ the servo
def held_row(alpha, target=1e6, overlap=5e-8, max_speed=1.0):
    """Ten balls held in place under a wall that overlaps them by ``overlap``, servo-controlled."""
    r = 1e-3
    pos = np.column_stack([np.arange(10) * 2 * r, np.zeros(10)])
    sim = System(pos, r, 2500.0, lin_emod=10e9, timestep=1e-7)
    sim.fix_balls(np.arange(10), velocity=(0.0, 0.0))
    sim.add_wall((-r, r - overlap), (20 * r, r - overlap))
    sim.set_servo(0, 1, target, length=0.02, alpha=alpha, max_speed=max_speed)
    return sim


@pytest.mark.parametrize("alpha", [0.5, 0.8])
def test_one_step_corrects_alpha_of_the_error(alpha):
    sim = held_row(alpha)
    k = 10 * 2 * 10e9  # ten ball-wall contacts, k_n = 2 E* t each
    errs = []
    for _ in range(6):
        sim.run(1)
        errs.append(sim.servos.stress[0] - 1e6)
        assert sim.servos.gain[0] == pytest.approx(alpha * 0.02 / (k * 1e-7), rel=1e-12)
    assert errs[0] == pytest.approx(k * 5e-8 / 0.02 - 1e6, rel=1e-9)  # the stress is F / (L t): 0.5 MPa
    for a, b in zip(errs, errs[1:]):
        assert b == pytest.approx((1 - alpha) * a, rel=1e-6)
    assert sim.walls.vel[0, 1] < 0  # below target: toward the balls (down)


@pytest.mark.parametrize("isteps", [0, 20])
def test_following_a_moving_specimen(isteps):
    """Balls receding from the wall at v_b: the wall must follow at v_b. A proportional servo (T_i = 0) settles
    at the error v_b / G that drives the wall at v_b; the integral term (T_i = 20 steps) learns v_b instead and
    the error decays to zero (docs/model.md 7.3)."""
    vb = 1e-3
    sim = held_row(0.5, overlap=1e-7)  # sigma = K overlap / L = the target 1 MPa at the start
    sim.set_servo(0, 1, 1e6, length=0.02, alpha=0.5, max_speed=1.0, integral_steps=isteps)
    sim.fix_balls(np.arange(10), velocity=(0.0, -vb))
    sim.run(600)
    g = 0.5 * 0.02 / (10 * 2 * 10e9 * 1e-7)
    assert sim.servos.gain[0] == pytest.approx(g, rel=1e-12)
    err = sim.servos.stress[0] - 1e6
    assert sim.walls.vel[0, 1] == pytest.approx(-vb, rel=1e-9)  # the wall follows
    if isteps == 0:
        assert err == pytest.approx(-vb / g, rel=1e-9)  # the proportional lag: 2 kPa, 0.2% of sigma_3
        assert sim.servos.integ[0] == 0.0
    else:
        assert abs(err) < 1e-6 * vb / g
        assert sim.servos.integ[0] == pytest.approx(-vb, rel=1e-6)  # the learnt velocity (outward positive)


def test_speed_limit_and_a_wall_without_contact():
    sim = held_row(0.5, max_speed=1e-4)
    y0 = sim.walls.p0[0, 1]
    sim.run(3)
    assert sim.walls.p0[0, 1] == pytest.approx(y0 - 3 * 1e-4 * 1e-7, rel=1e-12)  # capped at max_speed
    free = held_row(0.5, overlap=-1e-4, max_speed=0.02)  # 0.1 mm above the balls: no contact
    free.run(2)
    assert free.servos.gain[0] == math.inf and free.walls.vel[0, 1] == -0.02
    over = held_row(0.5, target=1e3, overlap=1e-6)  # far above its target: the wall backs off
    over.run(1)
    assert over.walls.vel[0, 1] > 0
    over.servo_off(0, (0.0, 0.0))
    over.run(1)
    assert over.walls.vel[0, 1] == 0.0


def test_servo_checks_and_state():
    sim = held_row(0.5)
    for kw, word in ((dict(axis=2), "axis"), (dict(target=-1.0), "target"), (dict(alpha=0.0), "alpha"),
                     (dict(max_speed=0.0), "max_speed"), (dict(length=None), "between"),
                     (dict(integral_steps=0.5), "integral_steps"), (dict(integral_steps=-1), "integral_steps"),
                     (dict(between=(0, 0), length=None), "between"), (dict(wall=3), "wall")):  # fmt: skip
        args = {"wall": 0, "axis": 1, "target": 1e6, "length": 0.02, "alpha": 0.5, "max_speed": 1.0, **kw}
        with pytest.raises(ValueError, match=word):
            sim.set_servo(args.pop("wall"), args.pop("axis"), args.pop("target"), **args)
    extra = held_row(0.5)
    extra.add_wall((0.0, -0.01), (0.02, -0.01))  # wall 1
    extra.set_servo(1, 1, 1e5, length=0.02, max_speed=1.0)
    extra.remove_walls([0])  # the servo follows its wall to index 0; the removed wall's servo goes
    assert extra.servos.wall.tolist() == [0] and extra.servos.target.tolist() == [1e5]
    extra.remove_walls()
    assert extra.servos.wall.size == 0
    sim.run(2)
    again = System.from_state_dict(sim.state_dict())
    sim.run(3)
    again.run(3)
    np.testing.assert_array_equal(again.walls.p0, sim.walls.p0)
    np.testing.assert_array_equal(again.servos.stress, sim.servos.stress)


def test_the_interval_mean_of_an_oscillating_wall_stress_is_its_mean():
    """Balls held and driven in a triangle wave against a (nearly) still servo wall: the wall stress is K d / L,
    d the overlap, so over whole periods its mean is the stress at the mean overlap, while the last step's stress
    is at one end of the swing. The kernel's interval sums give the mean of the per-step stresses; the reset starts
    a new interval (docs/model.md 7.3, "What the lateral stress is")."""
    k, length, d0, amp, half = 10 * 2 * 10e9, 0.02, 1e-7, 4e-8, 25  # K [N/m], L [m], overlaps [m], steps
    sim = held_row(0.5, overlap=d0 - amp, max_speed=1e-12)  # the wall moves < 1e-17 m in the whole test
    vb = 2 * amp / (half * 1e-7)  # balls up and down by 2 amp over each half period
    sim.servo_mean_stress()  # no steps yet: the last stress (0), and the interval starts here
    per_step = []
    for _ in range(4):  # two periods, starting at the bottom of the swing
        for v in (vb, -vb):
            sim.fix_balls(np.arange(10), velocity=(0.0, v))
            for _ in range(half):
                sim.run(1)
                per_step.append(sim.servos.stress[0])
    mean = sim.servo_mean_stress()[0]
    assert mean == pytest.approx(np.mean(per_step), rel=1e-12)  # the sums are of every step
    assert mean == pytest.approx(k * d0 / length, rel=1e-6)  # the mean overlap d0 (a whole number of periods)
    last = k * (d0 - amp + 2 * amp / half) / length  # the last step's force: one step above the swing's bottom
    assert per_step[-1] == pytest.approx(last, rel=1e-6) and abs(mean / last - 1) > 0.5
    assert sim.servos.stress_steps[0] == 0.0 and sim.servos.stress_sum[0] == 0.0  # reset by the read
    sim.run(3)
    sim.servo_mean_stress(reset=False)
    assert sim.servos.stress_steps[0] == 3.0  # not reset


def test_biaxial_samples_the_mean_of_every_step_of_each_interval():
    """The series' side-wall means are the means of the servo's per-step stresses over each sample interval (read
    one step at a time), the first interval starting at the end of the consolidation; the instantaneous columns
    are the last step's."""
    spec = make_preset_specimen("hex-lattice", overrides={"width": "3mm", "height": "6mm"})
    job = make_job("biaxial", spec, {"confining": "1MPa", "speed": "20mm/s", "sample_every": 7, "max_steps": 3000},
                   {"fj_ten": "1GPa", "fj_coh": "1GPa"})  # fmt: skip
    t = job.main
    sim, run, steps = t.sim, t.sim.run, []

    def one_at_a_time(n):
        for _ in range(int(n)):
            run(1)
            if t.series["step"]:  # the axial loading (consolidation: no samples yet)
                steps.append((sim.step, *(sim.servo_stress[t.geom[k]] for k in ("left_wall", "right_wall"))))

    sim.run = one_at_a_time
    job.run()
    s, per = t.series_arrays(), np.array(steps)
    assert s["step"].size > 50 and s["step"][0] == t.geom["consolidation_steps"]
    assert s["stress_left_mean"][0] == s["stress_left"][0]  # row 0: nothing averaged yet
    for i in range(1, s["step"].size):
        block = per[(per[:, 0] > s["step"][i - 1]) & (per[:, 0] <= s["step"][i])]
        assert block.shape[0] == s["step"][i] - s["step"][i - 1]
        assert s["stress_left_mean"][i] == pytest.approx(block[:, 1].mean(), rel=1e-12)
        assert s["stress_right_mean"][i] == pytest.approx(block[:, 2].mean(), rel=1e-12)
        assert s["stress_left"][i] == block[-1, 1] and s["stress_right"][i] == block[-1, 2]
    dev = np.maximum(abs(s["stress_left_mean"] - 1e6), abs(s["stress_right_mean"] - 1e6))
    np.testing.assert_array_equal(s["lateral_stress_deviation_mean"], dev)
    out, inst = job.summary(), np.maximum(abs(s["stress_left"] - 1e6), abs(s["stress_right"] - 1e6))
    assert out["lateral_stress_error_max"] == dev.max() / 1e6  # the 1% rule reads the interval means
    assert out["lateral_stress_error_max_instant"] == inst.max() / 1e6  # and the last steps' are reported


# ------------------------------------------------------------------ elastic biaxial on the lattice
def test_hex_lattice_biaxial_elastic_constants():
    spec = make_preset_specimen("hex-lattice")
    job = biaxial_test(spec, "2MPa", speed="10mm/s", max_strain=3e-4, fj_ten="1GPa", fj_coh="1GPa")
    out = job.summary()
    kn = float(spec.fj_params["fj_emod"][0])
    ks = kn / float(spec.fj_params["fj_kratio"][0])
    assert job.main.sim.n_cracks == 0 and out["consolidated"]
    assert out["lateral_stress_error_max"] < 0.01 and out["valid"]["lateral_stress_error_max"]
    assert out["lateral_stress_error_max_instant"] < 0.01  # elastic: the last step's stress is held as well
    s = job.main.series_arrays()
    np.testing.assert_allclose(s["stress_deviatoric"], s["stress_platen"] - s["stress_lateral"], rtol=0, atol=1.0)
    assert abs(s["stress_lateral"][0] / 2e6 - 1) <= 0.01  # consolidated to sigma_3 within 1%
    assert abs(s["stress_platen"][0] / 2e6 - 1) <= 0.01 and abs(s["stress_axial"][0]) < 0.02 * 2e6
    assert out["young_circle_pa"] == pytest.approx(2 * SQ3 * kn * (kn + ks) / (3 * kn + ks), rel=0.02)
    assert out["poisson_circle"] == pytest.approx((kn - ks) / (3 * kn + ks), rel=0.02)
    assert out["poisson"] == pytest.approx(out["poisson_circle"], rel=0.05)  # the side walls agree
    g = job.main.geom
    assert g["consolidation_stress"].shape == (g["consolidation_step"].size, 4)
    assert np.all(np.abs(g["consolidation_stress"][-3:] / 2e6 - 1) <= 0.01)


# ------------------------------------------------------------------ a bonded material
def test_strength_rises_with_confinement_and_the_envelope_meets_the_ucs():
    spec = make_preset_specimen("small", seed=1)
    ucs = compression_test(spec, speed="10mm/s").summary()["ucs_pa"]
    points = []
    for s3 in (0.5e6, 1e6, 2e6):
        out = biaxial_test(spec, s3, speed="10mm/s").summary()
        assert out["stop_reason"] == "post_peak" and out["consolidated"]
        assert out["sigma3_at_peak_pa"] == pytest.approx(s3, rel=0.25)
        points.append((s3, out["sigma1_at_peak_pa"]))
    s1 = [p[1] for p in points]
    assert ucs < s1[0] < s1[1] < s1[2]
    mc, hb = mohr_coulomb_fit(points), hoek_brown_fit(points)
    assert mc.valid and mc.phi_deg > 0
    assert mc.c0 == pytest.approx(ucs, rel=0.15)
    assert hb.valid and hb.sigma_ci == pytest.approx(ucs, rel=0.15)


def test_zero_confinement_is_the_unconfined_test():
    """sigma_3 = 0: no consolidation; side walls that only back off leave the specimen unconfined (UCS within 5%)."""
    spec = make_preset_specimen("small", seed=1, overrides={"width": "6mm", "height": "12mm"})
    ucs = compression_test(spec, speed="20mm/s").summary()["ucs_pa"]
    out = biaxial_test(spec, 0.0, speed="20mm/s").summary()
    assert out["consolidated"] and out["consolidation_steps"] == 0 and out["stop_reason"] == "post_peak"
    assert out["peak_deviatoric_pa"] == pytest.approx(ucs, rel=0.05)
    assert 0 <= out["lateral_stress_error_max"] < 0.05  # the side walls' stress over the peak q


def test_the_side_walls_speed_limit_is_the_impedance_speed_or_ten_platen_speeds():
    """Default limit max(10 v, sigma_3 / (rho c_p)), rho c_p = sqrt(E* rho): the speed at which a wall meeting the
    specimen launches a wave of amplitude sigma_3 (docs/model.md 7.3); given, it is the given one."""
    spec = make_preset_specimen("hex-lattice", overrides={"width": "3mm", "height": "6mm"})
    emod, rho = float(np.mean(spec.fj_params["fj_emod"])), 2400.0  # the preset's density
    for s3, want in ((20e6, 20e6 / math.sqrt(emod * rho)), (0.0, 10 * 5e-3), (1e3, 10 * 5e-3)):
        assert make_job("biaxial", spec, {"confining": s3}).main.servo_speed() == pytest.approx(want, rel=1e-12)
    assert make_job("biaxial", spec, {"confining": 20e6, "servo_max_speed": "3mm/s"}).main.servo_speed() == 3e-3


def test_max_steps_counts_the_consolidation():
    spec = make_preset_specimen("hex-lattice", overrides={"width": "3mm", "height": "6mm"})
    job = biaxial_test(spec, "1MPa", max_steps=200)
    out = job.summary()
    assert job.main.sim.step == 200 and out["stop_reason"] == "max_steps"
    assert not out["consolidated"] and "consolidate" in out["not_valid_because"]["consolidated"]


# ------------------------------------------------------------------ resume
class Interrupt(Exception):
    pass


def test_resume_in_consolidation_and_in_loading_is_bit_identical(tmp_path):
    from labtest_specimens import flat_specimen

    spec = flat_specimen(0.006, 0.012)
    p = {"speed": "20mm/s", "checkpoint_every": 1000, "confining": "4MPa", "max_steps": 16000}
    ref = run_labtest("biaxial", spec, p, out=tmp_path / "a.h5")
    assert ref.main.geom["consolidation_steps"] > 2000  # the first checkpoint falls in the consolidation
    for n_kill, name in ((1, "b.h5"), (ref.main.geom["consolidation_steps"] // 1000 + 2, "c.h5")):
        seen = []

        def kill(job, seen=seen, n_kill=n_kill):
            seen.append(job.main.sim.step)
            if len(seen) == n_kill:
                raise Interrupt

        with pytest.raises(Interrupt):
            run_labtest("biaxial", spec, p, out=tmp_path / name, on_checkpoint=kill)
        with h5py.File(tmp_path / name) as f:
            assert f.attrs["status"] == "running"
            assert (f["series/step"].size == 0) == (n_kill == 1)  # killed while consolidating: no samples yet
        resume(tmp_path / name)
        a, b = read_run(tmp_path / "a.h5"), read_run(tmp_path / name)
        for k in a.main.series:
            assert np.array_equal(a.main.series[k], b.main.series[k], equal_nan=True), k
        for k in a.main.cracks:
            assert np.array_equal(a.main.cracks[k], b.main.cracks[k]), k
        for k in ("consolidation_stress", "consolidation_ratio", "pos0"):
            assert np.array_equal(a.main.geometry[k], b.main.geometry[k]), k
        sa, sb = dict(a.summary), dict(b.summary)
        sa.pop("seconds"), sb.pop("seconds")
        assert sa == sb


# ------------------------------------------------------------------ bad input
def test_bad_input(tmp_path):
    from labtest_specimens import flat_specimen

    from rockdem.io.specimen_file import save_specimen

    rect = flat_specimen(0.006, 0.012)
    disk = make_preset_specimen("hex-lattice", overrides={"diameter": "5mm"})
    for params, word in (({}, "confining"), ({"confining": "-1MPa"}, "confining"),
                         ({"confining": "2GPa"}, "confining"), ({"confining": "5mm"}, "confining"),
                         ({"confining": "1MPa", "servo_alpha": 1.5}, "servo_alpha"),
                         ({"confining": "1MPa", "stop_rule": "split"}, "split")):  # fmt: skip
        with pytest.raises(ValueError, match=word):
            make_job("biaxial", rect, params)
    with pytest.raises(ValueError, match="rectangular"):
        make_job("biaxial", disk, {"confining": "1MPa"})
    with pytest.raises(ValueError, match="confining"):
        make_job("ucs", rect, {"confining": "1MPa"})
    save_specimen(rect, tmp_path / "rect.h5")
    save_specimen(disk, tmp_path / "disk.h5")
    for args, word in ((["biaxial", tmp_path / "rect.h5"], "confining"),
                       (["biaxial", tmp_path / "rect.h5", "--confining", "-3MPa"], "confining"),
                       (["biaxial", tmp_path / "rect.h5", "--confining", "1.5GPa"], "confining"),
                       (["biaxial", tmp_path / "disk.h5", "--confining", "1MPa"], "rectangular"),
                       (["ucs", tmp_path / "rect.h5", "--confining", "1MPa"], "biaxial")):  # fmt: skip
        res = invoke(*args, "-o", tmp_path / "r.h5")
        assert res.exit_code == 2 and word in res.output, (args, res.output)
        assert res.output.count("\n") == 1 and res.output.startswith("error:")
        assert not (tmp_path / "r.h5").exists()
