"""The sums of one lab-test sample, read from the contact slots of the last step, side by side.

The strain energy (:func:`rockdem.measure.energy.strain_energy`), the measurement circle's stress
(:func:`rockdem.measure.stress.circle_stress_slots`) and the bonded-element count are serial
sums; :func:`rockdem.kernels.measure.sample_slot_sums` runs the first on one thread and the other two
on the second, so each keeps its order (the same values, bit for bit) and a sample costs about
the longest of them instead of their total.
"""

import numpy as np

from ..kernels.measure import sample_slot_sums
from .stress import circle_stress_from_sum


def sample_sums(sim, center, radius):
    """(strain energy [J], circle stress (2, 2) [Pa], tension positive, bonded elements) of ``sim`` now.

    ``center`` (2,) and ``radius`` [m]: the measurement circle. Before the first neighbour build
    (no contact slots yet): 0.0, zeros and the bonded count.
    """
    if sim.lin is None:  # as strain_energy and circle_stress_slots (the count: the kernel's, in NumPy)
        return 0.0, np.zeros((2, 2)), int(sim.fj.bonded.sum())
    energy, branch, bonded = np.zeros(1), np.zeros((2, 2)), np.zeros(1, np.int64)
    sample_slot_sums(sim.balls, sim.fj, sim.lin, sim.sj, sim.wc, float(center[0]), float(center[1]), float(radius),
                     energy, branch, bonded)  # fmt: skip
    return float(energy[0]), circle_stress_from_sum(branch, radius), int(bonded[0])
