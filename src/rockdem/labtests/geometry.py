"""Where a lab test measures: the specimen's outline, the measurement circle, the side balls.

:func:`test_geometry` returns a plain dict (arrays and numbers, stored in the run file's
/geometry): ``bounds`` (xmin, ymin, xmax, ymax of the initial ball outline) [m],
``width`` W (the specimen's nominal width, else the outline's) [m], ``height`` [m],
``center`` [m], ``pos0`` (N, 2) initial centres [m], ``circle_radius`` (circle_fraction
x W / 2) [m]. :func:`add_measurement_sets` adds ``eligible`` (balls bonded at the start,
the ones that can form fragments), ``circle_ids`` (balls whose centres are inside the
circle at the start) and ``left_ids`` / ``right_ids`` (side balls, without the balls in
``fixed_ids``, e.g. grips).
"""

import numpy as np

from ..analysis.fragments import bonded_balls
from ..measure.strain import balls_in_circle, side_balls


def test_geometry(sim, specimen_width, circle_fraction):
    """The outline of ``sim``'s balls and the circle (see the module docstring)."""
    pos, r = sim.balls.pos, sim.balls.radius
    xmin, ymin = float((pos[:, 0] - r).min()), float((pos[:, 1] - r).min())
    xmax, ymax = float((pos[:, 0] + r).max()), float((pos[:, 1] + r).max())
    width = float(specimen_width) if specimen_width and specimen_width > 0 else xmax - xmin
    return {
        "bounds": np.array([xmin, ymin, xmax, ymax]),
        "width": width,
        "height": ymax - ymin,
        "center": np.array([0.5 * (xmin + xmax), 0.5 * (ymin + ymax)]),
        "pos0": pos.copy(),
        "circle_radius": 0.5 * circle_fraction * width,
    }


def add_measurement_sets(g, sim):
    """Add ``eligible``, ``circle_ids``, ``left_ids``, ``right_ids`` to the geometry ``g`` (in place)."""
    fj = sim.fj
    g["eligible"] = bonded_balls(sim.n, fj.a, fj.b, fj.bonded.sum(axis=1))
    g["circle_ids"] = balls_in_circle(g["pos0"], g["center"], g["circle_radius"])
    g["left_ids"], g["right_ids"] = side_balls(g["pos0"], sim.balls.radius, exclude=g.get("fixed_ids"))
    return g
