"""The strength-envelope study (docs/studies.md section 8): one biaxial test per confinement, the fits.

``rockdem study envelope --specimen FILE --confining 0,2,5,10,20MPa -o DIR`` is a study whose grid
is the one test parameter ``confining`` (sigma_3) and whose test is ``biaxial``, on one saved
packing or on a preset's packings (``--seeds``): the general study machinery (rockdem.studies.study)
runs it on the local pool or Dask, resumable. This module adds what an envelope needs:

- :func:`parse_confinements`: ``"0,2,5,10,20MPa"`` (a unit after the last value applies to the
  values written without one) -> [Pa], each checked against the test schema's range
  (rockdem.labtests.params ``confining``: [0, 1 GPa]), at least three different values;
- :func:`envelope_design`: the :class:`~rockdem.studies.design.StudyDesign`;
- :func:`fit_points`: the points of the fit from the study's rows: (sigma_3, sigma_1) =
  (the target confinement, the measured sigma_1 at the peak of q). The target, not the measured
  lateral stress, is sigma_3: a valid biaxial test held its lateral stress within 1% of it up
  to the peak (rockdem.labtests.biaxial), and one sigma_3 per confinement lets several seeds share
  it. Only tests whose peak is valid enter the fit; the others are listed with the reason;
- :func:`envelope_result`: the Mohr-Coulomb and Hoek-Brown fits (rockdem.analysis.envelope) as a
  JSON-ready dict (``mohr_coulomb``: c0 = the fitted UCS, q, phi, cohesion; ``hoek_brown``: m_i,
  sigma_ci; residuals, rms, r2; ``by_confinement``; ``excluded``), or ``{"error": ...}`` when fewer
  than three confinements have a valid test;
- :func:`add_fit_columns`: each row's fitted sigma_1 and residual (measured - fitted) for both
  fits, for results.csv and the dashboard;
- :func:`envelope_outputs`: DIR/envelope.json, figures/envelope.png (the Mohr circles and both
  envelopes; sigma_1 against sigma_3 with both fits) and figures/curves.png (q and the crack count
  against the axial strain at each confinement).
"""

import dataclasses
import json
import math

from ..analysis.envelope import MIN_CONFINEMENTS, hoek_brown_fit, mohr_coulomb_fit
from ..io.atomic import atomic_write_text
from ..labtests.params import TEST
from ..model.units import unit_of
from .design import StudyDesign
from .grid import Grid



def parse_confinements(text, where="--confining", minimum=MIN_CONFINEMENTS):
    """The confining stresses [Pa] of ``text`` ("0,2,5,10,20MPa" or a list), checked, in the order given;
    at least ``minimum`` of them (a calibration's envelope adds its UCS point: rockdem.studies.envelope_target)."""
    raw = text.replace(";", ",").split(",") if isinstance(text, str) else list(text)
    items = [t.strip() if isinstance(t, str) else t for t in raw if str(t).strip()]
    if not items:
        raise ValueError(f"{where}: give the confining stresses, e.g. 0,2,5,10,20MPa")
    unit = unit_of(str(items[-1])) or ""  # the last item's unit, where it has a number, for the bare ones
    param = dataclasses.replace(TEST["confining"], name=where)  # its messages name the option, once
    values = []
    for it in items:
        given = f"{it}{unit}" if unit and isinstance(it, str) and unit_of(it) == "" else it
        values.append(param.parse(given))
    if len(set(values)) != len(values):
        raise ValueError(f"{where}: {text!r} lists a confinement twice")
    if len(values) < minimum:
        raise ValueError(f"{where}: {text!r} gives {len(values)} confinement(s); a strength envelope needs at least "
                         f"{minimum}" + (" (e.g. 0,5,10MPa)" if minimum == MIN_CONFINEMENTS else
                                         " besides the UCS point (e.g. 2,5,10MPa)"))  # fmt: skip
    return values


def envelope_design(confining, fixed=None, base=None, seeds=None):
    """The envelope study: the grid ``confining`` [Pa], the ``fixed`` material and test values, biaxial tests."""
    fixed = dict(fixed or {})
    if "confining" in fixed:
        raise ValueError("--set confining: the envelope study sets the confinement itself (give --confining)")
    grid = Grid({"confining": list(confining)}, fixed)
    return StudyDesign("envelope", grid, ("biaxial",), base=base, seeds=seeds or [None])


def fit_points(rows):
    """(points [(sigma_3, sigma_1)], seeds, rows used, excluded [{material, seed, confining_pa, why}])."""
    points, seeds, used, excluded = [], [], [], []
    for r in rows:
        s3, s1 = r.get("confining_pa"), r.get("sigma1_at_peak_pa")
        why = None
        if r.get("biaxial_status") != "ok":
            why = f"biaxial test {r.get('biaxial_status', 'missing')}" + (f": {r['biaxial_error']}"
                                                                          if r.get("biaxial_error") else "")
        elif s1 is None or not math.isfinite(s1):
            why = "no sigma_1 at the peak"
        elif r.get("sigma1_at_peak_pa_valid") is False:
            why = r.get("sigma1_at_peak_pa_not_valid_because") or "not valid"
        if why is not None:
            excluded.append({"material": r["material"], "seed": r.get("seed"), "confining_pa": s3, "why": why})
            continue
        points.append((float(s3), float(s1)))
        seeds.append(r.get("seed"))
        used.append(r)
    return points, seeds, used, excluded


def _fits(rows):
    points, seeds, used, excluded = fit_points(rows)
    n_conf = len({p[0] for p in points})
    if n_conf < MIN_CONFINEMENTS:
        return None, None, used, excluded, (f"only {n_conf} confinement(s) have a valid biaxial test; the fit needs "
                                            f"{MIN_CONFINEMENTS}")  # fmt: skip
    return mohr_coulomb_fit(points, seeds), hoek_brown_fit(points, seeds), used, excluded, ""


def envelope_result(rows):
    """The fits of the study's rows as a JSON-ready dict (module docstring)."""
    mc, hb, used, excluded, error = _fits(rows)
    if mc is None:
        return {"error": error, "excluded": excluded}
    by = []
    for v in sorted({float(x) for x in mc.sigma3}):
        sel = [float(s1) for s3, s1 in zip(mc.sigma3, mc.sigma1) if s3 == v]
        mean = sum(sel) / len(sel)
        std = math.sqrt(sum((x - mean) ** 2 for x in sel) / (len(sel) - 1)) if len(sel) > 1 else None
        by.append({"sigma3_pa": v, "sigma1_mean_pa": mean, "sigma1_std_pa": std, "n": len(sel),
                   "sigma1_mohr_coulomb_pa": float(mc.sigma1_at(v)), "sigma1_hoek_brown_pa": float(hb.sigma1_at(v))})
    return {"mohr_coulomb": mc.to_dict(), "hoek_brown": hb.to_dict(), "by_confinement": by, "excluded": excluded,
            "sigma3_is": "the target confinement (the servo held the lateral stress within 1% of it up to the peak)",
            "sigma1_is": "the measured platen stress sigma_1 at the peak of q = sigma_1 - sigma_3"}  # fmt: skip


def add_fit_columns(rows):
    """Add ``sigma1_mohr_coulomb_pa``, ``residual_mohr_coulomb_pa``, ``sigma1_hoek_brown_pa``,
    ``residual_hoek_brown_pa`` (measured - fitted) to the rows in the fit (in place)."""
    mc, hb, used, _, _ = _fits(rows)
    if mc is None:
        return rows
    for r in used:
        s3, s1 = float(r["confining_pa"]), float(r["sigma1_at_peak_pa"])
        for name, fit in (("mohr_coulomb", mc), ("hoek_brown", hb)):
            pred = float(fit.sigma1_at(s3))
            r[f"sigma1_{name}_pa"], r[f"residual_{name}_pa"] = pred, s1 - pred
    return rows


def summary_lines(result):
    """The fit in a few lines of text (the command line's output)."""
    lines = []
    if "error" in result:
        lines.append(f"no envelope: {result['error']}")
    else:
        m, h = result["mohr_coulomb"], result["hoek_brown"]
        lines += [f"Mohr-Coulomb: sigma_1 = {m['c0_pa'] / 1e6:.4g} MPa + {m['q']:.4g} sigma_3; phi = "
                  f"{m['phi_deg']:.3g} deg, c = {m['cohesion_pa'] / 1e6:.4g} MPa (rms residual "
                  f"{m['rms_pa'] / 1e6:.3g} MPa)" + ("" if m["valid"] else f" [not valid: {m['not_valid_because']}]"),
                  f"Hoek-Brown (intact): m_i = {h['m_i']:.4g}, sigma_ci = {h['sigma_ci_pa'] / 1e6:.4g} MPa "
                  f"(rms residual {h['rms_pa'] / 1e6:.3g} MPa)" + ("" if h["valid"] else
                                                                    f" [not valid: {h['not_valid_because']}]")]  # fmt: skip
    for e in result["excluded"]:
        lines.append(f"left out: {e['material']} (sigma_3 = {e['confining_pa'] / 1e6:g} MPa, seed {e['seed']}): "
                     f"{e['why']}")  # fmt: skip
    return lines


def envelope_outputs(study, rows, fig_dir):
    """Write DIR/envelope.json and the envelope figures; returns [(path, caption)]."""
    from ..io.runfile import read_run
    from ..plot.envelope import envelope_figure
    from ..plot.study import curves_figure

    result = envelope_result(rows)
    atomic_write_text(study.dir / "envelope.json", json.dumps(result, indent=1))
    out = []
    mc, hb, _, _, _ = _fits(rows)
    if mc is not None:
        p = envelope_figure(fig_dir / "envelope.png", mc, hb, title="strength envelope: biaxial tests")
        out.append((p, f"Left: the Mohr circle of every valid biaxial test (sigma_3 the confinement, sigma_1 at the peak "
                       f"of q) with the Mohr-Coulomb envelope (phi = {mc.phi_deg:.3g} deg, c = {mc.cohesion / 1e6:.3g} "
                       f"MPa) and the Hoek-Brown envelope (m_i = {hb.m_i:.3g}, sigma_ci = {hb.sigma_ci / 1e6:.3g} MPa, "
                       "Balmer's tangent points). Right: sigma_1 against sigma_3 with both fits; the residuals are in "
                       "the table and envelope.json."))  # fmt: skip
    curves, first = [], {}
    for r in rows:
        first.setdefault(r["material"], r)
    for r in first.values():
        rf = r.get("biaxial_run_file")
        if not rf or r.get("biaxial_status") != "ok":
            continue
        try:
            rec = read_run(study.dir / rf, snapshots=False)
        except ValueError:
            continue
        s = rec.main.series
        curves.append((f"{r['confining_pa'] / 1e6:g} MPa", s["strain_axial"], s["stress_axial"], s["cracks_total"]))
    if curves:
        p = curves_figure(curves, fig_dir / "curves.png", stress_label="deviatoric stress q [MPa]")
        out.append((p, "Deviatoric stress q = sigma_1 - sigma_3 (left) and the cumulative crack count (right) against "
                       f"the axial strain at each confinement (seed {next(iter(first.values())).get('seed')})."))
    return out
