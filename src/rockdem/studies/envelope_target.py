"""Friction-angle and cohesion targets of a calibration: the "envelope" evaluation (docs/studies.md section 2).

``rockdem calibrate --friction-angle 35deg --ucs 29.24MPa`` (or ``--cohesion 7MPa`` instead of
``--ucs``) matches the Mohr-Coulomb envelope of the calibration's own specimen. One envelope
evaluation at parameters p is

- the compression test at p: its UCS is the sigma_3 = 0 point (the same task, so the same run
  file and result, as the one a UCS target runs: it is simulated once);
- one biaxial test (rockdem.labtests.biaxial) at p at every confinement sigma_3 of ``--confining``
  (default :data:`DEFAULT_CONFINING`, 2, 5 and 10 MPa: with the UCS point four points over
  sigma_3 / UCS of about 0 to 0.3 for a rock of 30 MPa), each its own task (resumable, cached by
  parameters, run in parallel on the executor: rockdem.studies.calibration_run);
- the Mohr-Coulomb fit (rockdem.analysis.envelope) of the points (sigma_3, sigma_1): (0, UCS)
  and (the target sigma_3, sigma_1 at the peak of q) of each biaxial test, as in the envelope
  study (rockdem.studies.envelope): ``friction_angle_deg`` phi = asin((q - 1) / (q + 1)) and
  ``cohesion_pa`` c = C_0 / (2 sqrt q) of sigma_1 = C_0 + q sigma_3.

The envelope is valid only when every one of its points is (the UCS's validity, the biaxial
peak's: the post-peak drop, a consolidated specimen, the lateral stress within 1% of sigma_3 up
to the peak) and the fit is (q > 1, C_0 >= 0). Unlike the envelope study, which leaves an
invalid point out, a calibration compares its iterations, so each must be fitted to the same
confinements: one invalid point makes the envelope invalid (the calibration stops and says why;
e.g. the side walls' servo lagging the crack bursts of a dilating specimen, docs/model.md 7.3).

Over several packings (``--seeds``) each packing has its own envelope and the calibration
matches the mean of their friction angles (and cohesions) (calibration_run.mean_properties).
"""

import math

from ..analysis.envelope import MIN_CONFINEMENTS, mohr_coulomb_fit

DEFAULT_CONFINING = (2e6, 5e6, 10e6)  # [Pa]; the UCS test is the fourth point, sigma_3 = 0
FRICTION_KEY, COHESION_KEY = "friction_angle_deg", "cohesion_pa"


def parse_calibration_confinements(text):
    """The confinements [Pa] of ``--confining`` for an envelope target: positive (the UCS test is the
    sigma_3 = 0 point), no repeats, at least MIN_CONFINEMENTS - 1 (with the UCS point: enough for a fit)."""
    from .envelope import parse_confinements

    values = parse_confinements(text, "--confining", minimum=MIN_CONFINEMENTS - 1)
    if any(v == 0 for v in values):
        raise ValueError(f"--confining: {text!r} lists 0; the compression (UCS) test is the sigma_3 = 0 point of the "
                         "calibration's envelope: give the positive confinements")  # fmt: skip
    return values


def envelope_properties(ucs_props, biaxial_props):
    """The envelope of one packing: ``ucs_props`` the compression test's summary, ``biaxial_props``
    {sigma_3 [Pa]: biaxial summary}; {friction_angle_deg, cohesion_pa, envelope_c0_pa, envelope_q,
    envelope_rms_pa, envelope_points [[sigma_3, sigma_1]], valid, not_valid_because}."""
    points, why = [], ""
    u = ucs_props.get("ucs_pa")
    if ucs_props.get("valid", {}).get("ucs_pa") is False or u is None or not math.isfinite(u):
        why = f"the UCS point (sigma_3 = 0): {ucs_props.get('not_valid_because', {}).get('ucs_pa') or 'no UCS'}"
    else:
        points.append((0.0, float(u)))
    for s3, p in sorted(biaxial_props.items()):
        s1 = p.get("sigma1_at_peak_pa")
        if p.get("valid", {}).get("sigma1_at_peak_pa") is False or s1 is None or not math.isfinite(s1):
            reason = p.get("not_valid_because", {}).get("sigma1_at_peak_pa") or "no sigma_1 at the peak"
            why = why or f"the biaxial test at sigma_3 = {s3 / 1e6:g} MPa: {reason}"
        else:
            points.append((float(s3), float(s1)))
    out = {FRICTION_KEY: math.nan, COHESION_KEY: math.nan, "envelope_c0_pa": math.nan, "envelope_q": math.nan,
           "envelope_rms_pa": math.nan, "envelope_points": [list(p) for p in points]}  # fmt: skip
    if not why and len({p[0] for p in points}) < MIN_CONFINEMENTS:
        why = f"{len(points)} point(s); the Mohr-Coulomb fit needs {MIN_CONFINEMENTS}"
    if not why:
        fit = mohr_coulomb_fit(points)
        out.update({FRICTION_KEY: fit.phi_deg, COHESION_KEY: fit.cohesion, "envelope_c0_pa": fit.c0,
                    "envelope_q": fit.q, "envelope_rms_pa": fit.rms})  # fmt: skip
        if not fit.valid:
            why = f"the Mohr-Coulomb fit: {fit.not_valid_because}"
    out["valid"] = {FRICTION_KEY: not why, COHESION_KEY: not why}
    out["not_valid_because"] = {FRICTION_KEY: why, COHESION_KEY: why} if why else {}
    return out
