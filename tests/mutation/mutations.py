"""Deliberate bugs the test suite must notice (run by tests/mutation/run.py).

Each :class:`Mutation` is one bug: exact text edits (``old`` must occur exactly once in its
file; every edit of a mutation is applied together) and the tests that should fail (pytest
node ids or files: the tests that assert the quantity the bug breaks, so that the check
stays fast). A mutation that no listed test notices is a hole in the suite: add a test that
asserts the specified quantity against an independent value, not a bigger test list.

Groups: analysis (the definitions of the macro properties and stages), lab tests (what a
test measures), measurement, calibration, and the contact laws and integration (kernels:
run from a fresh Numba cache, so every kernel is compiled from the mutated source).
"""

from dataclasses import dataclass, field

MACRO = "src/rockdem/analysis/macro.py"
DAMAGE = "src/rockdem/analysis/damage.py"
COMP = "src/rockdem/labtests/compression.py"
TENS = "src/rockdem/labtests/tension.py"
DRIVER = "src/rockdem/labtests/driver.py"
RECORDERS = "src/rockdem/labtests/recorders.py"
LABAN = "src/rockdem/labtests/analysis.py"
STRESS = "src/rockdem/measure/stress.py"
CIRCLE = "src/rockdem/measure/circle.py"
CAL = "src/rockdem/studies/calibrate.py"
PRIOR = "src/rockdem/studies/prior.py"
SERVO = "src/rockdem/kernels/servo.py"
BIAX = "src/rockdem/labtests/biaxial.py"
LAWS = "src/rockdem/kernels/laws.py"
FORCES = "src/rockdem/kernels/forces.py"
INTEGRATE = "src/rockdem/kernels/integrate.py"
TIMESTEP = "src/rockdem/kernels/timestep.py"
CRACKS = "src/rockdem/kernels/cracks.py"
ENGINE = "src/rockdem/engine.py"
BRAZ = "src/rockdem/labtests/brazilian.py"
COMPONENTS = "src/rockdem/kernels/components.py"
FPMODE = "src/rockdem/kernels/fpmode.py"
KMEASURE = "src/rockdem/kernels/measure.py"
NEIGHBORS = "src/rockdem/kernels/neighbors.py"
HEAP = "src/rockdem/heap.py"
THREADCAP = "src/rockdem/threadcap.py"
UNITS = "src/rockdem/model/units.py"

T_ANALYSIS = "tests/test_analysis.py"
T_COMP = "tests/test_labtests_compression.py"
T_TENS = "tests/test_labtests_tension.py"
T_CAL = "tests/test_calibrate.py"
T_PRIOR = "tests/test_prior.py"
T_REF = "tests/test_kernels_reference.py"
T_SJ = "tests/test_smooth_joint.py"
T_CAP = "tests/test_threadcap.py"


@dataclass(frozen=True)
class Mutation:
    """One deliberate bug: ``edits`` [(file, old, new)] applied together; ``tests`` that must fail."""

    name: str
    why: str
    edits: tuple
    tests: tuple
    source: str = field(default="")  # where the idea came from (an issue), optional


MUTATIONS = [
    # ------------------------------------------------------------------ analysis (issue 17's list first)
    Mutation("young-secant", "Young's modulus taken as the secant at 50% instead of the ISRM tangent",
             ((MACRO, "young=float(young),", "young=float(secant),"),),
             (f"{T_ANALYSIS}::test_young_is_the_tangent_and_the_secant_sees_the_toe",), "issue 17"),
    Mutation("stage-names-swapped", "stage labels 'strain hardening' and 'fragmentation' swapped",
             ((DAMAGE, '"strain hardening", "fragmentation"', '"fragmentation", "strain hardening"'),),
             (f"{T_ANALYSIS}::test_stage_names_in_order",), "issue 17"),
    Mutation("e50-from-origin", "E50 secant measured from the origin instead of the curve's first point",
             ((MACRO, "secant = (0.5 * peak - s0) / (e50 - e0) if np.isfinite(e50) and e50 > e0 else np.nan",
               "secant = 0.5 * peak / e50 if np.isfinite(e50) and e50 > 0 else np.nan"),),
             (f"{T_ANALYSIS}::test_secant_is_measured_from_the_first_point_of_an_offset_curve",), "issue 17"),
    Mutation("collapse-without-cracks", "collapse stage allowed with no further cracks (> became >=)",
             ((DAMAGE, "and cc[-1] > cc[j]:", "and cc[-1] >= cc[j]:"),),
             (f"{T_ANALYSIS}::test_collapse_needs_cracks_on_the_plateau",), "issue 17"),
    Mutation("window-widened", "E fit window widened from [0.4, 0.6] to [0.3, 0.7]",
             ((MACRO, "WINDOW = (0.4, 0.6)", "WINDOW = (0.3, 0.7)"),),
             (f"{T_ANALYSIS}::test_young_and_poisson_are_read_in_the_40_60_window_only",), "issue 17"),
    Mutation("poisson-sign", "Poisson's ratio with the sign of the lateral slope kept",
             ((MACRO, "            poisson = -slope\n", "            poisson = slope\n"),), (T_ANALYSIS,)),
    Mutation("elastic-fit-past-the-crack", "elastic E and nu fitted past the first crack",
             ((MACRO, "keep &= strain[pre] < eci", "keep &= strain[pre] < np.inf"),),
             (f"{T_ANALYSIS}::test_elastic_constants_are_read_before_the_first_crack",)),
    # ------------------------------------------------------------------ lab tests
    Mutation("force-mismatch-halved", "compression force_mismatch halved",
             ((COMP, 'row["force_mismatch"] = abs(ft - fb) / mean',
               'row["force_mismatch"] = 0.5 * abs(ft - fb) / mean'),),
             (f"{T_COMP}::test_force_mismatch_and_stress_are_the_platen_forces",), "issue 17"),
    Mutation("bridged-grip-ignored", "the bridged stop rule reads the circle stress only, not the grips' too",
             ((RECORDERS, 'return max(test.last("stress_axial"), test.last("stress_grip")) <= BRIDGE_FRACTION',
               'return test.last("stress_axial") <= BRIDGE_FRACTION'),),
             (f"{T_TENS}::test_bridged_rule",), "issue 16"),
    Mutation("tension-force-mismatch-halved", "tension force_mismatch halved",
             ((TENS, 'row["force_mismatch"] = abs(ft - fb) / mean',
               'row["force_mismatch"] = 0.5 * abs(ft - fb) / mean'),),
             (f"{T_TENS}::test_force_mismatch_and_grip_stress_are_the_grip_forces",)),
    Mutation("tension-circle-lateral-component", "tension circle lateral strain read from the axial component",
             ((TENS, 'row["strain_circle_lateral"] = row["circle_strain"][0, 0]',
               'row["strain_circle_lateral"] = row["circle_strain"][1, 1]'),),
             (f"{T_TENS}::test_circle_and_side_ball_poisson_ratios_agree",), "issue 17"),
    Mutation("platen-half-speed", "the top platen moves at half speed",
             ((COMP, "velocity=(0.0, -v))", "velocity=(0.0, -0.5 * v))"),),
             (f"{T_COMP}::test_each_platen_moves_at_the_speed",), "issue 17"),
    Mutation("grip-half-speed", "the bottom grip moves at half speed",
             ((TENS, "sim.fix_balls(bot, velocity=(0.0, -v))", "sim.fix_balls(bot, velocity=(0.0, -0.5 * v))"),),
             (f"{T_TENS}::test_grips_move_apart_rigidly",)),
    Mutation("snapshots-by-label", "snapshots sorted by (step, label): 'end' before the last step's snapshot",
             ((DRIVER, 'key=lambda k: (self.snapshots[k]["step"], self.snapshots[k]["seq"])',
               'key=lambda k: (self.snapshots[k]["step"], k)'),),
             (f"{T_COMP}::test_snapshots_in_the_order_taken_when_the_stop_falls_on_a_snapshot_step",), "issue 17"),
    Mutation("tension-stage-names", "a tension test labelled with the compression stage names",
             ((LABAN, 'names = TENSION_STAGE_NAMES if rec.test == "tension" else STAGE_NAMES', "names = STAGE_NAMES"),),
             (f"{T_TENS}::test_stage_names",)),
    Mutation("jaw-force-one-segment", "a curved jaw's force read from its first segment only",
             ((BRAZ, "ft, fb = float(np.sum(f[top, 1])), -float(np.sum(f[bottom, 1]))",
               "ft, fb = float(f[top[0], 1]), -float(f[bottom[0], 1])"),),
             ("tests/test_brazilian.py::test_elastic_disk_against_the_hondros_solution",)),
    Mutation("jaw-radius-of-the-disk", "curved jaws of the disk's own radius instead of 1.5 R",
             ((BRAZ, "JAW_RADIUS = 1.5  #", "JAW_RADIUS = 1.0  #"),),
             ("tests/test_brazilian.py::test_curved_jaws_are_the_isrm_arcs",)),
    # ------------------------------------------------------------------ measurement
    Mutation("critical-step-update-one-end", "after a deletion only the first ball of the joint gets a new critical step",
             ((TIMESTEP, "for i in (fa[c], fb[c]):", "for i in (fa[c],):"),),
             (f"{T_REF}::test_critical_step_update_after_deletions_is_the_full_pass",)),
    Mutation("fragments-join-one-way", "the union-find joins two components only when the first root is the smaller",
             ((COMPONENTS, "            elif rb < ra:\n                parent[ra] = rb\n", ""),),
             ("tests/test_analysis.py::test_fragments_match_scipys_connected_components",)),
    Mutation("crack-scan-misses-the-last-joint", "the crack collection's scan of the last F % 8 joints stops one short",
             ((CRACKS, "for c in range(8 * words.shape[0], nf):", "for c in range(8 * words.shape[0], nf - 1):"),),
             (f"{T_REF}::test_scans_8_flags_a_word_reach_every_joint",)),
    Mutation("critical-steps-kept-past-a-rebuild", "the per-ball critical steps outlive a neighbour rebuild",
             ((ENGINE, "        self.sim[S.SIM_WALLDISP] = 0.0\n        self._forget_critical_steps()\n",
               "        self.sim[S.SIM_WALLDISP] = 0.0\n"),),
             ("tests/test_determinism.py::test_kept_critical_steps_are_a_full_pass_between_calls",)),
    Mutation("sample-count-misses-an-element", "the sample's bonded count skips each joint's last element",
             ((KMEASURE, "for e in range(fbonded.shape[1]):", "for e in range(fbonded.shape[1] - 1):"),),
             ("tests/test_measure_reference.py::test_sample_sums_are_the_serial_sums_bit_for_bit",)),
    Mutation("intact-shear-not-spread", "the run's last step leaves the intact joints' element shears stale",
             (("src/rockdem/kernels/loop.py", "                                      spread_last and s == nsteps - 1)",
               "False)"),),
             (f"{T_REF}::test_marking_and_spreading_in_the_loop_are_the_passes_around_it",)),
    Mutation("early-stop-not-spread", "a run that stops before its last step leaves the intact joints' element "
             "shears stale", ((ENGINE, "            if marked:\n                spread_intact(self.fj)\n",
                               "            pass\n"),),
             (f"{T_REF}::test_a_run_that_blows_up_leaves_the_element_shears_whole",)),
    Mutation("marked-at-every-call", "every call of the loop in a run marks the joints again (after each rebuild)",
             ((ENGINE, "first, marked = not marked, True", "first, marked = True, True"),),
             ("tests/test_golden.py", "tests/test_determinism.py")),
    Mutation("fragments-never-recounted", "the sampler counts the fragments once and never again",
             ((RECORDERS, "if self.joined is None or not np.array_equal(keep, self.joined):",
               "if self.joined is None:"),),
             (f"{T_TENS}::test_runs_until_the_specimen_is_split",)),
    Mutation("subnormals-kept", "the step loop keeps the IEEE default: subnormal numbers are not flushed",
             ((FPMODE, "_write_mxcsr(old | FTZ_DAZ)", "_write_mxcsr(old)"),),
             ("tests/test_fpmode.py::test_subnormal_velocities_are_flushed_on_every_thread",)),
    Mutation("gather-share-not-flushed", "the gather's shares run in whatever mode their thread has",
             ((INTEGRATE, "        mode = flush_subnormals()\n", "        mode = np.uint64(0)\n"),
              (INTEGRATE, "        restore_mode(mode)\n        nmoved += nm_t", "        nmoved += nm_t")),
             ("tests/test_fpmode.py::test_subnormal_velocities_are_flushed_on_every_thread",)),
    Mutation("forces-share-not-flushed", "the force loop's shares run in whatever mode their thread has",
             ((FORCES, "        mode = flush_subnormals()  # the step loop's arithmetic on every thread (.fpmode)\n",
               "        mode = np.uint64(0)\n"),
              (FORCES, "        restore_mode(mode)\n        nbreak += nb_t", "        nbreak += nb_t"),
              (ENGINE, "            mode = flush_subnormals()  # this thread's part of the step loop's arithmetic",
               "            mode = flush_subnormals()\n            restore_mode(mode)  #")),
             ("tests/test_fpmode.py::test_a_subnormal_slip_gives_no_shear_force",)),
    Mutation("worker-mode-not-restored", "the force loop's shares leave their thread flushed",
             ((FORCES, "        restore_mode(mode)\n        nbreak += nb_t", "        nbreak += nb_t"),),
             ("tests/test_fpmode.py::test_every_threads_mode_is_put_back",)),
    Mutation("caller-mode-not-restored", "the calling thread stays flushed after a run",
             ((ENGINE, "                    try:\n                        restore_mode(mode)\n",
               "                    try:\n                        pass\n"),),
             ("tests/test_fpmode.py::test_every_threads_mode_is_put_back",)),
    Mutation("workers-born-flushed", "the pool's workers are made inside the flushed call and keep its mode",
             ((ENGINE, "start_threads(asked)  #", "asked + 0  #"),),
             ("tests/test_fpmode.py::test_workers_a_run_starts_keep_the_default_mode",)),
    Mutation("kinetic-energy-without-spin", "the kinetic energy without its rotational part",
             ((ENGINE, " + 0.5 * np.sum(b.inertia * (w * w)))", ")"),),
             ("tests/test_conservation.py::test_kinetic_energy_is_half_m_v2_plus_half_i_omega2",)),
    Mutation("circle-stress-no-area", "the 1/area of the measurement-circle stress dropped (both places)",
             ((STRESS, "s = -s / (np.pi * radius * radius)", "s = -s"),
              (CIRCLE, 's = -(f.T @ c["branch"][inside]) / (np.pi * radius * radius)',
               's = -(f.T @ c["branch"][inside])')),
             (f"{T_COMP}::test_hex_lattice_elastic_constants",), "issue 17"),
    Mutation("circle-stress-square-area", "the circle stress over the circumscribed square 4 r^2 (both places)",
             ((STRESS, "s = -s / (np.pi * radius * radius)", "s = -s / (4.0 * radius * radius)"),
              (CIRCLE, 's = -(f.T @ c["branch"][inside]) / (np.pi * radius * radius)',
               's = -(f.T @ c["branch"][inside]) / (4.0 * radius * radius)')),
             (f"{T_COMP}::test_hex_lattice_elastic_constants",)),
    # ------------------------------------------------------------------ calibration
    Mutation("secant-previous-residual-sign", "calibration secant with the previous residual's sign flipped",
             ((CAL, "y0, y1 = f(ys[-2]), f(ys[-1])", "y0, y1 = 2.0 * f(target) - f(ys[-2]), f(ys[-1])"),),
             (f"{T_CAL}::test_secant_step_lands_on_the_root_of_a_power_law",), "issue 17"),
    Mutation("search-tolerance-absolute", "the 1-D search's tolerance absolute instead of relative",
             ((CAL, "if abs(y - target) <= self.tol * target:", "if abs(y - target) <= self.tol:"),),
             (T_CAL,), "issue 17"),
    Mutation("converged-tolerance-absolute", "the convergence check's tolerance absolute instead of relative",
             ((CAL, "return all(abs(e) <= self.tol for e in self.errors(values).values())",
               "return all(abs(values[k] - self.targets[k]) <= self.tol for k in self.targets)"),),
             (T_CAL,)),
    Mutation("broyden-sign", "Broyden's update with the predicted change added instead of subtracted",
             ((CAL, "J += np.outer(dy - J @ dx, dx) / (dx @ dx)", "J += np.outer(dy + J @ dx, dx) / (dx @ dx)"),),
             (f"{T_CAL}::test_secant_step_lands_on_the_root_of_a_power_law",)),
    Mutation("prior-scale-sign", "the response surface's d ln P / d ln p of a property's own parameter -1 instead of +1",
             ((PRIOR, "                    d += 1.0", "                    d -= 1.0"),),
             (f"{T_PRIOR}::test_calibration_from_the_prior_converges_at_once",)),
    Mutation("prior-slope-sign", "the response surface's slopes with the wrong sign",
             ((PRIOR, "d = (self._interp(prop, up) - self._interp(prop, dn)) / (2 * STEP)",
               "d = (self._interp(prop, dn) - self._interp(prop, up)) / (2 * STEP)"),),
             (f"{T_PRIOR}::test_jacobian_equals_the_analytic_derivatives",)),
    # ------------------------------------------------------------------ contact laws and integration (kernels)
    Mutation("fj-ks-times-kratio", "flat-joint k_s = k_n x kappa instead of k_n / kappa",
             ((LAWS, "return kn, kn / kratio", "return kn, kn * kratio"),),
             ("tests/test_two_balls.py::test_stiffness_and_geometry_from_parameters",)),
    Mutation("shear-spin-sign", "relative shear with the spin term's sign flipped",
             ((LAWS, "return (dvx * tx + dvy * ty - spin) * dt", "return (dvx * tx + dvy * ty + spin) * dt"),),
             ("tests/test_two_balls.py",)),
    Mutation("linear-shear-sign", "linear contact shear increment with the wrong sign",
             ((LAWS, "coulomb_cap(fs_old - ks * ds, mu * fn)", "coulomb_cap(fs_old + ks * ds, mu * fn)"),),
             (f"{T_REF}::test_linear_forces",)),
    Mutation("coulomb-bond-sign", "bond shear strength c + sigma tan(phi) instead of c - sigma tan(phi)",
             ((LAWS, "if tau > coh - sig * tanfa:", "if tau > coh + sig * tanfa:"),), ("tests/test_laws.py",)),
    Mutation("shear-check-joint-average", "the element shear check with the joint-average normal stress",
             ((LAWS, "mode = bonded_breaks(sig, abs(f_e) * inv_le, ten, coh, tanfa)",
               "mode = 1 if sig > ten else bonded_breaks(kn * un, abs(f_e) * inv_le, ten, coh, tanfa)"),),
             ("tests/test_shear_bending.py",)),
    Mutation("unbonded-moment-sign", "unbonded element moment with the tilt term's sign flipped",
             ((LAWS, "- th * (b2 * b - a2 * a) / 3.0)", "+ th * (b2 * b - a2 * a) / 3.0)"),), ("tests/test_laws.py",)),
    Mutation("intact-bending-sign", "an intact joint's bending moment with the wrong sign",
             ((LAWS, "short), -kn * th * (w * w * w) * (1.0 / 12.0)", "short), kn * th * (w * w * w) * (1.0 / 12.0)"),),
             ("tests/test_bending.py",)),
    Mutation("intact-shear-sum-one-more", "an intact joint's shear resultant summed over one element too many",
             ((LAWS, "s = t if e < n else s", "s = t if e <= n else s"),),
             (f"{T_REF}::test_simd_pass_of_the_force_region_is_the_slot_bit_for_bit",)),
    Mutation("simd-moments-swapped", "the SIMD pass storing ball b's moment in a's column",
             ((FORCES, "fout_flat[r + np.uint64(2)] = m_a", "fout_flat[r + np.uint64(2)] = m_b"),),
             (f"{T_REF}::test_simd_pass_of_the_force_region_is_the_slot_bit_for_bit",)),
    Mutation("simd-takes-long-interfaces", "the SIMD pass keeps intact joints of more elements than its sum takes",
             ((FORCES, "& (intact[c] != 0) & (nr <= SHORT_SUM)", "& (intact[c] != 0)"),),
             (f"{T_REF}::test_simd_pass_of_the_force_region_is_the_slot_bit_for_bit",)),
    Mutation("no-friction-after-break", "broken elements without the Coulomb cap",
             ((LAWS, "f_e = coulomb_cap(f_e, fric * -fne)", "f_e = f_e"),), (f"{T_REF}::test_flat_joint_forces",)),
    Mutation("element-length-halved", "flat-joint element length Rbar / N instead of 2 Rbar / N",
             ((LAWS, "return rbar, 2.0 * rbar / nr", "return rbar, rbar / nr"),),
             ("tests/test_two_balls.py::test_stiffness_and_geometry_from_parameters",)),
    Mutation("moment-on-b-sign", "the moment on ball b with the shear lever arm added",
             ((FORCES, "-mc - ra * fs, mc - rb * fs", "-mc - ra * fs, mc + rb * fs"),),
             (f"{T_REF}::test_flat_joint_forces",)),
    Mutation("damping-sign", "local damping that pushes along the velocity",
             ((INTEGRATE, "g = f - d if v > 0.0 else f + d", "g = f + d if v > 0.0 else f - d"),),
             (f"{T_REF}::test_gather_and_integrate",)),
    Mutation("fixed-ball-accelerates", "a ball with a prescribed velocity taking the forces' step all the same",
             ((INTEGRATE, "vx = vx + _damp(fx, vx, alpha) / mass * dt if free else vx",
               "vx = vx + _damp(fx, vx, alpha) / mass * dt"),), (f"{T_REF}::test_gather_and_integrate",)),
    Mutation("smooth-joint-end-sign", "a smooth joint's force added to its ball a and subtracted from b",
             ((INTEGRATE, "sign = 2.0 * np.float64(r) - 1.0", "sign = 1.0 - 2.0 * np.float64(r)"),),
             (f"{T_REF}::test_gather_and_integrate",)),
    Mutation("disk-inertia", "moment of inertia m R^2 instead of m R^2 / 2",
             ((ENGINE, "inertia=heap.copy(0.5 * mass * radius**2),", "inertia=heap.copy(mass * radius**2),"),),
             ("tests/test_after_break.py::test_disk_on_a_frictional_wall_rolls_or_slides",)),
    Mutation("timestep-too-long", "critical step sqrt(2 m / K) instead of sqrt(m / K)",
             ((TIMESTEP, "dt = math.sqrt(mass[i] / kt)", "dt = math.sqrt(2.0 * mass[i] / kt)"),),
             (f"{T_REF}::test_critical_step",)),
    Mutation("wall-stiffness-halved", "ball-wall k_n = E* t instead of 2 E* t",
             ((LAWS, "return 2.0 * emod", "return emod"),),
             ("tests/test_after_break.py::test_ball_bounces_off_a_frictionless_wall",)),
    Mutation("crack-angle-normal", "crack orientation along the normal instead of the crack plane",
             ((CRACKS, "ang = math.degrees(math.atan2(ty, tx)) % 180.0",
               "ang = math.degrees(math.atan2(ny, nx)) % 180.0"),),
             (f"{T_REF}::test_collect_cracks",)),
    # ------------------------------------------------------------------ the smooth-joint law (issue 12)
    Mutation("sj-dilation-sign", "smooth-joint dilation that closes the joint as it slides",
             ((LAWS, "ud += tanda * slip", "ud -= tanda * slip"),),
             (f"{T_SJ}::test_dilation_raises_the_stress_free_opening_by_tan_da_per_unit_slip",), "issue 12"),
    Mutation("sj-residual-friction-is-fa", "an unbonded smooth joint sliding at tan(sj_fa) instead of sj_fric",
             ((LAWS, "cap = -fric * fn", "cap = -tanfa * fn"),),
             (f"{T_SJ}::test_unbonded_block_slides_at_friction_times_normal_force",), "issue 12"),
    Mutation("sj-shear-stiffness-kn", "smooth-joint shear force from sj_kn instead of sj_ks",
             ((LAWS, "f_try = fs - ks * area * ds", "f_try = fs - kn * area * ds"),),
             (f"{T_SJ}::test_joint_stiffness_is_kn_ks_times_the_summed_areas",), "issue 12"),
    # ------------------------------------------------------------------ the servo walls (issue 11)
    Mutation("servo-integral-sign", "a servo integral term that unlearns the velocity the specimen needs",
             ((SERVO, "sv.integ[s] + v / sv.isteps[s]", "sv.integ[s] - v / sv.isteps[s]"),),
             ("tests/test_biaxial.py::test_following_a_moving_specimen",), "issue 11"),
    Mutation("servo-mean-last-step", "the servo's interval mean of the wall stress taken from the last step alone",
             ((SERVO, "sv.stress_sum[s] += sigma", "sv.stress_sum[s] = sigma"),
              (SERVO, "sv.stress_steps[s] += 1.0", "sv.stress_steps[s] = 1.0")),
             ("tests/test_biaxial.py::test_the_interval_mean_of_an_oscillating_wall_stress_is_its_mean",
              "tests/test_biaxial.py::test_biaxial_samples_the_mean_of_every_step_of_each_interval"), "issue 11"),
    Mutation("biaxial-mean-not-reset", "the biaxial sample's wall-stress mean not restarted at each sample",
             ((BIAX, "sim.servo_mean_stress(reset=True)", "sim.servo_mean_stress(reset=False)"),),
             ("tests/test_biaxial.py::test_biaxial_samples_the_mean_of_every_step_of_each_interval",), "issue 11"),
    Mutation("biaxial-rule-on-instant", "the biaxial 1% rule read from the last step's wall stress, not the mean",
             ((BIAX, 'in s else inst\n', 'in s else inst\n        dev = inst\n'),),
             ("tests/test_biaxial.py::test_biaxial_samples_the_mean_of_every_step_of_each_interval",), "issue 11"),
    Mutation("calibration-no-backoff", "a joint-mode calibration that stops at the first invalid simulation",
             ((CAL, "MAX_BACKOFFS = 3 ", "MAX_BACKOFFS = 0 "),),
             (f"{T_CAL}::test_joint_mode_backs_off_from_a_step_that_gave_an_invalid_property",), "issue 11"),
    # ------------------------------------------------------------------ the rebuild and the layout (issue 13)
    Mutation("rebuild-keeps-smooth-joint-pairs", "a rebuild that leaves the smooth joints' pairs among the linear ones",
             ((NEIGHBORS, "if _row_index(ex1_start, ex1_b, i, j) >= 0 or _row_index(ex2_start, ex2_b, i, j) >= 0:",
               "if _row_index(ex1_start, ex1_b, i, j) >= 0:"),),
             (f"{T_REF}::test_unjointed_pairs_are_the_candidates_less_the_joints",), "issue 13"),
    Mutation("arrays-not-staggered", "the state's large arrays where the allocator puts them (mapped: one cache set)",
             ((HEAP, "    if nbytes < STAGGER_FROM or dtype.hasobject:", "    if True:"),),
             ("tests/test_heap.py::test_staggered_zeros_are_zeros_at_successive_lines",
              "tests/test_heap.py::test_mapped_joint_arrays_are_staggered_and_give_the_same_results"), "issue 13"),
    # ------------------------------------------------------------------ shared cores and units (session 16)
    Mutation("capped-count-not-set", "a capped stretch that splits its work in fewer shares but runs every thread",
             ((ENGINE, "                    set_threads(nthreads)  #", "                    pass  #"),),
             (f"{T_CAP}::test_a_capped_run_cut_in_stretches_is_the_same_run_on_one_thread_per_stretch",), "issue 13"),
    Mutation("cut-run-never-spread", "a run cut in stretches that never spreads the intact joints' shear",
             ((ENGINE, "nthreads, first, done + todo == nsteps,", "nthreads, first, False,"),),
             (f"{T_CAP}::test_a_capped_run_cut_in_stretches_is_the_same_run_on_one_thread_per_stretch",), "issue 13"),
    Mutation("cap-never-lifted", "a cap that stays after the full count got its cores again",
             ((THREADCAP, "self.cap, self.backoff = None, BACKOFF_S", "self.backoff = BACKOFF_S"),),
             (f"{T_CAP}::test_threads_that_shared_their_cores_are_capped_then_tried_again_with_a_doubling_back_off",),
             "issue 13"),
    Mutation("cap-on-idle-cores", "a cap that reads a stretch's cores against one thread, not all of them",
             ((THREADCAP, "if got >= SHARED * used:", "if got >= SHARED:"),),
             (f"{T_CAP}::test_threads_that_shared_their_cores_are_capped_then_tried_again_with_a_doubling_back_off",),
             "issue 13"),
    Mutation("cap-kept-though-slower", "a cap kept when fewer threads ran no faster (threads short of work)",
             ((THREADCAP, "if self._set_by is not None and rate < PAYS * self._set_by:", "if False:"),),
             (f"{T_CAP}::test_a_cap_that_does_not_pay_is_lifted_and_not_set_again_for_a_while",), "issue 13"),
    Mutation("bare-pressure-accepted", "a pressure typed without its unit read as a few Pa",
             ((UNITS, "0.0 < abs(number) < BARE_PRESSURE_FLOOR", "False"),),
             ("tests/test_units.py",), "issue 13"),
]
