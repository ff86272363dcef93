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

import numpy as np

from .driver import COMMON_COLUMNS, LabTest, common_summary

COLUMNS = COMMON_COLUMNS + ("strain_axial", "stress_axial", "stress_top", "stress_bottom", "force_mismatch",
                            "stress_circle_axial", "strain_circle_axial", "strain_circle_lateral", "strain_lateral",
                            "step_strain_rate")  # fmt: skip


class CompressionTest(LabTest):
    """Unconfined compression of a specimen; see the module docstring and :class:`LabTest`."""

    test = "ucs"
    columns = COLUMNS

    def setup(self):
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
        return {
            "ucs_pa": m.peak,
            "young_pa": m.young,
            "young_secant_pa": m.young_secant,
            "poisson": m.poisson,
            "young_circle_pa": c.young,
            "poisson_circle": c.poisson,
            "strain_at_peak": m.strain_at_peak,
            "sigma_ci_pa": m.sigma_ci,
            "sigma_cd_pa": m.sigma_cd,
            **common_summary(a, rec),
        }
