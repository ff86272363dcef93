"""Unconfined (uniaxial) compression test (docs/model.md 7.1).

Two frictionless platens (walls) touch the top and bottom of the specimen's ball
outline; there are no side walls. Each platen moves toward the centre at ``speed``.
Series (compression positive unless said otherwise):

- strain_axial = (total platen approach) / H0, H0 the initial platen gap;
- stress_axial = (F_top + F_bottom) / (2 W t), W the specimen width, t = 1 m
  (also stress_top, stress_bottom; force_mismatch = |F_top - F_bottom| / mean);
- stress_circle_axial, strain_circle_axial, strain_circle_lateral: from the
  central measurement circle (diameter circle_fraction x W);
- strain_lateral: from the mean lateral displacement of the side balls;
- step_strain_rate = 2 v dt / H0.
"""

import math

import numpy as np

from ..analysis.macro import NU_2D_BOUND
from . import recorders as R
from .driver import COMMON_COLUMNS, LabTest, common_summary, with_validity

COLUMNS = COMMON_COLUMNS + ("strain_axial", "stress_axial", "stress_top", "stress_bottom", "force_mismatch",
                            "stress_circle_axial", "strain_circle_axial", "strain_circle_lateral", "strain_lateral",
                            "step_strain_rate")  # fmt: skip


class CompressionTest(LabTest):
    """Unconfined compression of a specimen; see the module docstring and :class:`LabTest`."""

    test = "ucs"
    columns = COLUMNS

    def setup(self):
        if self.stop_rule() == R.SPLIT:
            raise ValueError("stop_rule: split needs grips (direct tension); a compression test stops post_peak")
        g, sim, v = self.geom, self.sim, self.params["speed"]
        xmin, ymin, xmax, ymax = g["bounds"]
        w = g["width"]
        g["bottom_wall"] = sim.add_wall((xmin - w, ymin), (xmax + w, ymin), velocity=(0.0, v))
        g["top_wall"] = sim.add_wall((xmax + w, ymax), (xmin - w, ymax), velocity=(0.0, -v))
        g["h0"] = ymax - ymin
        g["y0"] = np.array([ymin, ymax])

    def measure(self, row):
        g, sim = self.geom, self.sim
        p0 = sim.walls.p0
        yb, yt = float(p0[g["bottom_wall"], 1]), float(p0[g["top_wall"], 1])
        approach = (yb - g["y0"][0]) - (yt - g["y0"][1])
        f = sim.walls.force
        ft = float(f[g["top_wall"], 1])
        fb = -float(f[g["bottom_wall"], 1])
        w = g["width"]
        mean = 0.5 * (ft + fb)
        row["strain_axial"] = approach / g["h0"]
        row["stress_axial"] = mean / w
        row["stress_top"] = ft / w
        row["stress_bottom"] = fb / w
        row["force_mismatch"] = abs(ft - fb) / mean if mean > 0 else 0.0
        row["stress_circle_axial"] = -row["circle_stress"][1, 1]
        row["strain_circle_axial"] = -row["circle_strain"][1, 1]
        row["strain_circle_lateral"] = -row["circle_strain"][0, 0]
        row["strain_lateral"] = -row["side_strain_xx"]
        row["step_strain_rate"] = 2.0 * self.params["speed"] * row["dt"] / g["h0"]

    @staticmethod
    def summary(a, rec):
        m, c = a["macro"], a["macro_circle"]
        out = {"ucs_pa": m.peak, **curve_summary(m, c), **common_summary(a, rec)}
        return with_validity(out, validity(m, c, rec.state["stop_reason"]))


def window_validity(m, peak_ok):
    """(holds, why not) for an ISRM tangent over the 40-60% window of curve ``m``."""
    if not peak_ok[0]:
        return peak_ok
    if m.young_method != "regression":
        return False, "fewer than 3 samples in the 40-60% window (sample more often)"
    if math.isfinite(m.sigma_cd) and m.window[1] * m.peak > m.sigma_cd:
        return False, (f"the 40-60% window reaches past the crack damage stress ({m.sigma_cd / 1e6:.3g} MPa): "
                       "cracking, not elasticity; see young_elastic_pa / poisson_elastic")  # fmt: skip
    return True, ""


def poisson_validity(value, base):
    if not base[0]:
        return base
    if not math.isfinite(value):
        return False, "no lateral strain measured"
    if abs(value) >= NU_2D_BOUND:
        return False, f"{value:.3g} is outside the 2D elastic bound |nu| < {NU_2D_BOUND:g} (plane stress)"
    return True, ""


def validity(m, c, stop_reason):
    """{summary key: (valid, why not)} of a compression test (docs/labtests.md, "Is a number valid?").

    UCS, strain at peak, the secant and sigma_cd need the post-peak drop (stop reason
    post_peak); the ISRM E and nu also a regression window below sigma_cd; nu inside the 2D
    elastic bound; the elastic E and nu at least 3 samples before the first crack.
    """
    peak = (stop_reason == R.POST_PEAK, f"stopped by {stop_reason or 'nothing'} before the post-peak drop")
    elastic = (math.isfinite(m.young_elastic), "fewer than 3 samples before the first crack (sample more often)")
    return {"ucs_pa": peak, **curve_validity(m, c, peak, elastic)}


def curve_summary(m, c):
    """The summary values a loading curve to a peak yields (compression, biaxial); units in the keys.

    ``m``, ``c``: the platen and circle measurements (rockdem.analysis.macro). Their validity:
    :func:`curve_validity`.
    """
    return {
        "young_pa": m.young,
        "young_secant_pa": m.young_secant,
        "poisson": m.poisson,
        "young_circle_pa": c.young,
        "poisson_circle": c.poisson,
        "young_elastic_pa": m.young_elastic,
        "poisson_elastic": m.poisson_elastic,
        "strain_at_peak": m.strain_at_peak,
        "sigma_ci_pa": m.sigma_ci,
        "sigma_cd_pa": m.sigma_cd,
    }


def curve_validity(m, c, peak, elastic):
    """{key: (valid, why not)} of what a loading curve to a peak yields (compression, biaxial).

    ``m``, ``c``: the platen and circle measurements; ``peak``: the peak's (valid, why not);
    ``elastic``: that of the part before the first crack. E and nu need the peak and their
    40-60% window below sigma_cd, nu the 2D elastic bound, the secant and strain at peak the peak.
    """
    return {
        "young_pa": window_validity(m, peak),
        "young_secant_pa": peak,
        "poisson": poisson_validity(m.poisson, window_validity(m, peak)),
        "young_circle_pa": window_validity(c, peak),
        "poisson_circle": poisson_validity(c.poisson, window_validity(c, peak)),
        "young_elastic_pa": elastic,
        "poisson_elastic": poisson_validity(m.poisson_elastic, elastic),
        "strain_at_peak": peak,
        "sigma_ci_pa": (math.isfinite(m.sigma_ci), "no crack"),
        "sigma_cd_pa": peak if not peak[0] or math.isfinite(m.sigma_cd) else (False, "no departure from the line"),
    }
