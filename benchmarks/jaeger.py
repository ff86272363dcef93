"""UCS against joint dip on the thesis-calibration specimen with one joint, compared with Jaeger's curve.

    python benchmarks/jaeger.py [--dips 0,15,30,40,45,50,55,60] [--speed 5mm/s] [--kn clearance|scaled|100GPa/m]
                                [--coh 2.7MPa] [--stiff] [--preset thesis-calibration] [--seeds 1,2]

The specimen (seed 1, its preset material) is cut through its centre by one bonded smooth joint at
each dip b (the angle between the load and the joint normal): sj_fa 20 deg, residual friction
tan 20 deg, sj_ten = sj_coh, sj_ks = sj_kn / 2. The two conditions of the comparison (docs/model.md 6,
item 9) fix sj_coh and sj_kn from what tests/test_jaeger.py holds on the 1 x 2 cm ``small`` specimen
(sj_coh 3 MPa, sj_kn 100 GPa/m), each a dimensionless number kept the same:

The joint's strength: Jaeger's min(joint, intact) treats the blocks as intact (elastic) up to the
joint's slip; a joint whose curve lies near the intact strength makes the specimen fail through the
rock below both (tests/test_jaeger.py). The test's curve is least at 0.47-0.49 of its intact UCS; by
default sj_coh is chosen (after the intact run) so that the curve's least value,
2 c_j (sqrt(1 + mu_j^2) + mu_j), is the same fraction of this specimen's intact UCS (2.71 MPa on the
thesis-calibration specimen, whose intact UCS is 29.5 MPa against the small specimen's 31 MPa);
``--coh`` gives it instead (``--coh 3MPa``: the earlier setup, the curve at 0.8-0.9 of the intact).

The joint's stiffness (docs/model.md 2.3, "The joint as a rock joint"): Jaeger's criterion assumes
the joint's strength is mobilised along the whole plane at once, which needs a joint compliant
against the blocks on either side, k_j W / E << 1 (k_j = sj_kn sum A / (L t) the joint's normal
stiffness per unit area, W the specimen width, E the rock's modulus), and it assumes a smooth plane,
which needs a joint stiff enough that the blocks do not move so far against each other that balls
across the plane touch for the first time: such a pair meets the linear model (docs/model.md 2.3,
decision 3) and locks the joint. The unjoined pairs across the plane are at least the installation
gap g_i apart (closer ones were bonded, so they became smooth joints), so the default, ``--kn
clearance`` (:func:`clearance_kn`), takes the most compliant sj_kn whose relative displacement of
the blocks at the curve's stress, |u| = sqrt((sigma_c / k_n)^2 + (tau_c / k_s)^2) with the contacts'
stresses sigma_c, tau_c, stays within g_i at every dip compared: 24.4 GPa/m on thesis-calibration
(g_i 0.457 mm), k_j W / E 0.20. Measured 2026-12-15: seed 1, 0.918 / 0.963 / 0.896 / 0.942 / 0.919
of the curve at b = 40 / 45 / 50 / 55 / 60 deg (largest deviation 10.4%, at 50 deg), weakest dip
55.8 deg (predicted 55); seed 2, 0.976 / 0.966 / 0.953 / 0.950 / 0.924, 56.5 deg; the mean of the
two within 7.8% at every dip (``--seeds 1,2`` prints it). The two bounds leave room between them only on a specimen many balls wide
(their ratio is about sigma W / (E g_i)); here the clearance bound already sits at k_j W / E 0.20.
Other choices: ``--kn 100GPa/m`` (k_j W / E 0.8,
too stiff to mobilise the plane: 0.85-0.91 of the curve), ``--kn scaled`` (100 GPa/m x 1 cm / W, 10
GPa/m, the k_j W / E of tests/test_jaeger.py, 0.08: 0.948 at 55 deg but 1.12 at 45 deg, where the
blocks would move about 2.2 g_i against each other at the curve's stress, and the rock failed first
with the joint intact), any other sj_kn, and
``--stiff`` adds runs with the stiffness of the rock's contacts, sj_kn = fj_emod / (2 R_mean).

Jaeger's strength 2 c_j / ((1 - mu_j cot b) sin 2b) uses c_j = sj_coh sum A / L (the joint's contacts'
strength per unit trace length) and mu_j = tan(sj_fa) (rockdem.analysis.jaeger). It describes two
blocks free to slide along the joint: where the trace runs from platen to platen (tan b > H / W, b >
63.4 deg on a 1:2 specimen) each block bears on both platens and cannot slide without shortening
against them, so such dips are reported (``trace``: "platens") but not compared.

Rows: one JSON object per run (with wall and CPU seconds), then a summary (intact UCS, the dips where
the joint governs, the largest relative deviation there, the weakest dip simulated (vertex of a
parabola through the three lowest) and predicted, wall and CPU time).
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from timing import machine_load  # noqa: E402

from rockdem.analysis.jaeger import joint_slip_stress, weakest_angle  # noqa: E402
from rockdem.genesis import make_preset_specimen  # noqa: E402
from rockdem.genesis.fractures import explicit_network, joint_area_per_length, with_fractures  # noqa: E402
from rockdem.labtests import run_labtest  # noqa: E402
from rockdem.model.params import SMOOTH_JOINT  # noqa: E402

FA = 20.0
MU = math.tan(math.radians(FA))
KN_REF, W_REF = 1e11, 0.01  # tests/test_jaeger.py: sj_kn 100 GPa/m on the 1 cm wide small specimen
JOINT_SHARE = 0.49  # tests/test_jaeger.py: the curve's least value / the intact UCS (sum A / L at 45 deg)


def joint(kn, ks, coh):
    return dict(sj_kn=kn, sj_ks=ks, sj_bonded=1, sj_ten=coh, sj_coh=coh, sj_fa=FA, sj_fric=MU)


def jointed(base, dip, kn, ks, coh):
    """The specimen cut through its centre by one through-going joint at ``dip`` [deg]."""
    w, h = base.width, base.height
    return with_fractures(base, explicit_network([dict(x=w / 2, y=h / 2, dip=float(dip), length=10 * h,
                                                       **joint(kn, ks, coh))], "rectangle", w, h))  # fmt: skip


def scaled_coh(base, intact_ucs):
    """sj_coh [Pa] whose Jaeger curve is least at JOINT_SHARE x ``intact_ucs`` (sum A / L of a 45 deg joint)."""
    apl = joint_area_per_length(jointed(base, 45.0, KN_REF, KN_REF, 1.0))
    return JOINT_SHARE * intact_ucs / (2.0 * apl * (math.sqrt(1.0 + MU * MU) + MU))


def scaled_kn(width):
    """sj_kn [Pa/m] with the k_j W / E of tests/test_jaeger.py on a specimen of width ``width`` [m]."""
    return KN_REF * W_REF / width


def clearance_kn(base, coh, dips, intact_ucs):
    """sj_kn [Pa/m] at which the blocks' relative displacement at the joint's strength equals the clearance.

    At the curve's stress sigma_1(b) the joint's contacts carry sigma_c = sigma_1 cos^2 b / (sum A / L)
    and tau_c = sigma_1 sin b cos b / (sum A / L), so the two blocks have moved against each other by
    |u| = sqrt((sigma_c / k_n)^2 + (tau_c / k_s)^2) (k_s = k_n / 2 here). Balls across the plane that are
    not joined by a smooth joint are at least the installation gap g_i apart (closer pairs were bonded,
    and became smooth joints); a pair that closes it touches for the first time across the plane and
    meets the linear model (docs/model.md 2.3, decision 3), which locks the joint. The least k_n with
    |u| <= g_i at every dip compared is the most compliant joint that stays smooth up to its strength.
    """
    g_i = float(base.meta["stats"]["gap"])
    worst = 0.0
    for dip in dips:
        apl = joint_area_per_length(jointed(base, dip, KN_REF, 0.5 * KN_REF, coh))
        curve = joint_slip_stress(float(dip), coh * apl, MU)
        if governs(dip, curve, intact_ucs, base.width, base.height) != "joint":
            continue
        b = math.radians(float(dip))
        sig, tau = curve * math.cos(b) ** 2 / apl, curve * math.sin(b) * math.cos(b) / apl
        worst = max(worst, math.hypot(sig, 2.0 * tau))  # k_n |u| [Pa]
    return worst / g_i if worst > 0 else KN_REF


def trace_exit(dip, width, height):
    """"sides" where the trace through the centre leaves through the free sides, "platens" where it does not."""
    return "platens" if math.tan(math.radians(dip)) * width > height else "sides"


def governs(dip, curve, intact_ucs, width, height):
    """"joint" where the comparison applies (the curve below the intact strength, the trace through the sides),
    "intact" where the rock governs, "not compared (platens)" where the trace runs from platen to platen."""
    if trace_exit(float(dip), width, height) != "sides":
        return "not compared (platens)"
    return "joint" if curve < intact_ucs else "intact"


def run_one(spec, params):
    load = machine_load()
    t0, c0 = time.perf_counter(), time.process_time()
    job = run_labtest("ucs", spec, params)
    s = job.summary()
    modes = job.main.sim.cracks["mode"]
    return {"ucs_pa": s["ucs_pa"], "sigma_ci_pa": s["sigma_ci_pa"], "valid": s["valid"]["ucs_pa"],
            "stop_reason": s["stop_reason"],
            "young_pa": s["young_pa"], "steps": s["steps"], "seconds": round(time.perf_counter() - t0, 1),
            "cpu_seconds": round(time.process_time() - c0, 1),
            "smooth_joint_cracks": int(np.sum(modes >= 3)), "flat_joint_cracks": int(np.sum(modes < 3)),
            **machine_load(load, 2)}  # fmt: skip


def jaeger_benchmark(preset="thesis-calibration", dips=(0, 15, 30, 40, 45, 50, 55, 60), speed="5mm/s", kn=None,
                     coh=None, stiff=False, seed=1):  # fmt: skip
    t_all, c_all = time.perf_counter(), time.process_time()
    base = make_preset_specimen(preset, seed=seed)
    w, h = base.width, base.height
    params = {"speed": speed}
    intact = run_one(base, params)
    yield {"run": "intact", **intact}
    coh = scaled_coh(base, intact["ucs_pa"]) if coh is None else coh
    if kn in (None, "clearance"):
        kn = clearance_kn(base, coh, dips, intact["ucs_pa"])
    kn = scaled_kn(w) if kn == "scaled" else kn
    stiffnesses = [("joint", kn, 0.5 * kn)]
    if stiff:
        p = base.fj_params
        k = float(np.mean(p["fj_emod"]) / (2.0 * np.mean(base.radius)))
        stiffnesses.append(("stiff", k, k / float(np.mean(p["fj_kratio"]))))
    summary = {"preset": preset, "seed": seed, "balls": base.n_balls, "intact_ucs_pa": intact["ucs_pa"],
               "young_pa": intact["young_pa"], "speed": speed, "sj_coh": coh,
               "installation_gap_m": float(base.meta["stats"]["gap"])}  # fmt: skip
    for label, k_n, k_s in stiffnesses:
        rows = []
        for dip in dips:
            spec = jointed(base, dip, k_n, k_s, coh)
            apl = joint_area_per_length(spec)
            c_j = coh * apl
            curve = joint_slip_stress(float(dip), c_j, MU)
            r = run_one(spec, params)
            trace = trace_exit(float(dip), w, h)
            row = {"run": label, "dip": dip, "sj_kn": k_n, "sj_coh": coh,
                   "kjW_over_E": k_n * apl * w / intact["young_pa"], "trace": trace,
                   "c_j_pa": c_j, "curve_pa": curve, **r,
                   "governs": governs(dip, curve, intact["ucs_pa"], w, h),
                   "ratio": r["ucs_pa"] / curve if math.isfinite(curve) else None,
                   "joint_broken": r["smooth_joint_cracks"] / spec.n_smooth}  # fmt: skip
            rows.append(row)
            yield row
        gov = [r for r in rows if r["governs"] == "joint"]
        low = sorted((r for r in rows if r["trace"] == "sides"), key=lambda r: r["ucs_pa"])[:3]
        vertex = None
        if len(low) == 3 and len({r["dip"] for r in low}) == 3:
            a, b, _ = np.polyfit([r["dip"] for r in low], [r["ucs_pa"] for r in low], 2)
            vertex = -b / (2 * a) if a > 0 else None
        summary[label] = {"sj_kn": k_n, "joint_governs_at": [r["dip"] for r in gov],
                          "ratios": {str(r["dip"]): round(r["ratio"], 3) for r in gov},
                          "max_deviation": max((abs(r["ratio"] - 1) for r in gov), default=None),
                          "weakest_dip_simulated": vertex, "weakest_dip_predicted": weakest_angle(FA)}  # fmt: skip
    summary["wall_seconds"] = round(time.perf_counter() - t_all, 1)
    summary["cpu_seconds"] = round(time.process_time() - c_all, 1)
    yield summary


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="thesis-calibration")
    ap.add_argument("--dips", default="0,15,30,40,45,50,55,60")
    ap.add_argument("--speed", default="5mm/s")
    ap.add_argument("--kn", default=None, help="sj_kn, 'clearance' (the default) or 'scaled': 100GPa/m x 1cm / W "
                    "(see the docstring)")
    ap.add_argument("--coh", default=None, help="sj_coh (default: scaled with the intact UCS, see the docstring)")
    ap.add_argument("--stiff", action="store_true")
    ap.add_argument("--seeds", default="1", help="the packings, e.g. 1,2: each runs the whole comparison; with "
                    "several, a last row compares the mean ratio over them with the curve")
    a = ap.parse_args(argv)
    dips = [float(d) for d in a.dips.split(",")]
    try:
        kn = a.kn if a.kn in (None, "scaled", "clearance") else SMOOTH_JOINT["sj_kn"].parse(a.kn, "--kn ")
        coh = None if a.coh is None else SMOOTH_JOINT["sj_coh"].parse(a.coh, "--coh ")
        seeds = [int(x) for x in a.seeds.split(",")]
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    summaries = []
    for seed in seeds:
        for row in jaeger_benchmark(a.preset, dips, a.speed, kn, coh, a.stiff, seed):
            print(json.dumps(row), flush=True)
        summaries.append(row)
    if len(seeds) > 1:
        print(json.dumps(mean_over_seeds(summaries)), flush=True)


def mean_over_seeds(summaries):
    """The packings' mean ratio (simulated / curve) at each dip where the joint governed in every packing."""
    ratios = [s["joint"]["ratios"] for s in summaries]
    common = [d for d in ratios[0] if all(d in r for r in ratios)]
    mean = {d: round(float(np.mean([r[d] for r in ratios])), 3) for d in common}
    return {"seeds": [s.get("seed") for s in summaries], "mean_ratios": mean,
            "spread": {d: round(float(np.ptp([r[d] for r in ratios])), 3) for d in common},
            "max_deviation_of_mean": max((abs(v - 1) for v in mean.values()), default=None),
            "weakest_dip_simulated": [s["joint"]["weakest_dip_simulated"] for s in summaries]}  # fmt: skip


if __name__ == "__main__":
    main()
