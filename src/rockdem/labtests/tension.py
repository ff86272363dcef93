"""Direct tension test (docs/model.md 7.2).

No walls. Grip zones: the balls whose centres lie within t_g = grip_fraction x H
of the top and of the bottom of the outline; each grip moves outward at
``speed`` with its rotation fixed (its lateral velocity is held at zero too).
Series (tension and extension positive):

- strain_axial = (grip separation - initial) / H0, H0 the outline height;
- stress_axial = the central measurement circle's sigma_yy (diameter
  circle_fraction x W): the tensile stress of the test;
- stress_grip = (F_top + F_bottom) / (2 W t): the grip reaction forces (the
  pull of the rest of the specimen on each grip) over the width
  (stress_grip_top, stress_grip_bottom; force_mismatch between the two);
- strain_circle_axial, strain_circle_lateral, strain_lateral (side balls
  outside the grips): extension positive, so a necking specimen has negative
  lateral strain;
- step_strain_rate = 2 v dt / H0.
"""

import numpy as np

from ..measure.strain import mean_displacement
from ..measure.stress import force_sum
from . import recorders as R
from .driver import COMMON_COLUMNS, LabTest, common_summary, with_validity

COLUMNS = COMMON_COLUMNS + ("strain_axial", "stress_axial", "stress_grip", "stress_grip_top", "stress_grip_bottom",
                            "force_mismatch", "stress_circle_axial", "strain_circle_axial", "strain_circle_lateral",
                            "strain_lateral", "step_strain_rate")  # fmt: skip


class TensionTest(LabTest):
    """Direct tension of a specimen; see the module docstring and :class:`LabTest`."""

    test = "tension"
    columns = COLUMNS
    default_stop_rule = R.SPLIT

    def setup(self):
        g, sim, v = self.geom, self.sim, self.params["speed"]
        _, ymin, _, ymax = g["bounds"]
        h = g["height"]
        tg = self.params["grip_fraction"] * h
        y = sim.balls.pos[:, 1]
        top = np.flatnonzero(y >= ymax - tg).astype(np.int64)
        bot = np.flatnonzero(y <= ymin + tg).astype(np.int64)
        if top.size == 0 or bot.size == 0:
            raise ValueError(f"grip_fraction {self.params['grip_fraction']}: a grip zone holds no ball")
        sim.fix_balls(top, velocity=(0.0, v))
        sim.fix_balls(bot, velocity=(0.0, -v))
        g["grip_top"], g["grip_bottom"] = top, bot
        g["fixed_ids"] = np.concatenate([top, bot])
        g["grip_thickness"] = tg
        g["h0"] = h
        pos = sim.balls.pos
        g["separation0"] = float(pos[top, 1].mean() - pos[bot, 1].mean())

    def measure(self, row):
        g, sim = self.geom, self.sim
        pos = sim.balls.pos
        dt_top = mean_displacement(g["pos0"], pos, g["grip_top"])[1]
        dt_bot = mean_displacement(g["pos0"], pos, g["grip_bottom"])[1]
        ft = -float(force_sum(sim.balls.force, g["grip_top"])[1])
        fb = float(force_sum(sim.balls.force, g["grip_bottom"])[1])
        w = g["width"]
        mean = 0.5 * (ft + fb)
        row["strain_axial"] = (dt_top - dt_bot) / g["h0"]
        row["stress_axial"] = row["circle_stress"][1, 1]
        row["stress_grip"] = mean / w
        row["stress_grip_top"] = ft / w
        row["stress_grip_bottom"] = fb / w
        row["force_mismatch"] = abs(ft - fb) / mean if mean > 0 else 0.0
        row["stress_circle_axial"] = row["circle_stress"][1, 1]
        row["strain_circle_axial"] = row["circle_strain"][1, 1]
        row["strain_circle_lateral"] = row["circle_strain"][0, 0]
        row["strain_lateral"] = row["side_strain_xx"]
        row["step_strain_rate"] = 2.0 * self.params["speed"] * row["dt"] / g["h0"]

    @staticmethod
    def summary(a, rec):
        m, s = a["macro"], rec.series
        out = {
            "tensile_pa": m.peak,
            "tensile_grip_pa": float(np.asarray(s["stress_grip"]).max()),
            "strain_at_peak": m.strain_at_peak,
            **common_summary(a, rec),
        }
        reason = rec.state["stop_reason"]
        peak = (reason in (R.POST_PEAK, R.SPLIT, R.BRIDGED),
                f"stopped by {reason or 'nothing'} before the specimen split or softened")  # fmt: skip
        return with_validity(out, {"tensile_pa": peak, "tensile_grip_pa": peak, "strain_at_peak": peak})
