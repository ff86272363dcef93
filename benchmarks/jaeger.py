"""UCS against joint dip on the thesis-calibration specimen with one joint, compared with Jaeger's curve.

    python benchmarks/jaeger.py [--dips 0,15,30,40,45,50,55,60] [--speed 5mm/s] [--stiff] [--preset thesis-calibration]

The specimen (seed 1, its preset material) is cut through its centre by one bonded smooth joint at
each dip b (the angle between the load and the joint normal): sj_coh 3 MPa, sj_fa 20 deg, residual
friction tan 20 deg, sj_ten 3 MPa and a rock joint's stiffness sj_kn 100 GPa/m, sj_ks 50 GPa/m
(``--stiff``: also with the stiffness of the rock's contacts, sj_kn = fj_emod / (2 R_mean), which
fails progressively below the curve; tests/test_jaeger.py explains why). Jaeger's strength
2 c_j / ((1 - mu_j cot b) sin 2b) uses c_j = sj_coh sum A / L (the joint's contacts' strength per
unit trace length) and mu_j = tan(sj_fa) (rockdem.analysis.jaeger). Rows: one JSON object per run,
then a summary (intact UCS, the dips where the joint governs, the largest relative deviation there,
the weakest dip simulated (vertex of a parabola through the three lowest) and predicted, wall time).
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

COH, FA = 3e6, 20.0
MU = math.tan(math.radians(FA))


def joint(kn, ks):
    return dict(sj_kn=kn, sj_ks=ks, sj_bonded=1, sj_ten=COH, sj_coh=COH, sj_fa=FA, sj_fric=MU)


def run_one(spec, params):
    t0 = time.perf_counter()
    load = machine_load()
    job = run_labtest("ucs", spec, params)
    s = job.summary()
    modes = job.main.sim.cracks["mode"]
    return {"ucs_pa": s["ucs_pa"], "valid": s["valid"]["ucs_pa"], "stop_reason": s["stop_reason"],
            "steps": s["steps"], "seconds": round(time.perf_counter() - t0, 1),
            "smooth_joint_cracks": int(np.sum(modes >= 3)), "flat_joint_cracks": int(np.sum(modes < 3)),
            **machine_load(load, 2)}  # fmt: skip


def jaeger_benchmark(preset="thesis-calibration", dips=(0, 15, 30, 40, 45, 50, 55, 60), speed="5mm/s", stiff=False,
                     seed=1):  # fmt: skip
    t_all = time.perf_counter()
    base = make_preset_specimen(preset, seed=seed)
    w, h = base.width, base.height
    params = {"speed": speed}
    intact = run_one(base, params)
    yield {"run": "intact", **intact}
    stiffnesses = [("compliant", 1e11, 5e10)]
    if stiff:
        p = base.fj_params
        kn = float(np.mean(p["fj_emod"]) / (2.0 * np.mean(base.radius)))
        stiffnesses.append(("stiff", kn, kn / float(np.mean(p["fj_kratio"]))))
    summary = {"preset": preset, "balls": base.n_balls, "intact_ucs_pa": intact["ucs_pa"], "speed": speed}
    for label, kn, ks in stiffnesses:
        rows = []
        for dip in dips:
            spec = with_fractures(base, explicit_network([dict(x=w / 2, y=h / 2, dip=float(dip), length=10 * h,
                                                               **joint(kn, ks))], "rectangle", w, h))  # fmt: skip
            c_j = COH * joint_area_per_length(spec)
            curve = joint_slip_stress(float(dip), c_j, MU)
            r = run_one(spec, params)
            row = {"run": label, "dip": dip, "sj_kn": kn, "c_j_pa": c_j, "curve_pa": curve, **r,
                   "governs": "joint" if curve < intact["ucs_pa"] else "intact",
                   "ratio": r["ucs_pa"] / curve if math.isfinite(curve) else None,
                   "joint_broken": r["smooth_joint_cracks"] / spec.n_smooth}  # fmt: skip
            rows.append(row)
            yield row
        gov = [r for r in rows if r["governs"] == "joint"]
        low = sorted(rows, key=lambda r: r["ucs_pa"])[:3]
        vertex = None
        if len(low) == 3 and len({r["dip"] for r in low}) == 3:
            a, b, _ = np.polyfit([r["dip"] for r in low], [r["ucs_pa"] for r in low], 2)
            vertex = -b / (2 * a) if a > 0 else None
        summary[label] = {"joint_governs_at": [r["dip"] for r in gov],
                          "max_deviation": max((abs(r["ratio"] - 1) for r in gov), default=None),
                          "weakest_dip_simulated": vertex, "weakest_dip_predicted": weakest_angle(FA)}  # fmt: skip
    summary["wall_seconds"] = round(time.perf_counter() - t_all, 1)
    yield summary


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="thesis-calibration")
    ap.add_argument("--dips", default="0,15,30,40,45,50,55,60")
    ap.add_argument("--speed", default="5mm/s")
    ap.add_argument("--stiff", action="store_true")
    a = ap.parse_args(argv)
    dips = [float(d) for d in a.dips.split(",")]
    for row in jaeger_benchmark(a.preset, dips, a.speed, a.stiff):
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
