"""Small specimens for the lab-test tests, built in-process (no genesis needed).

``flat_specimen``: rockdem.genesis.lattice.flat_lattice_specimen, a jittered
triangular lattice of disks of random radii (the engine benchmark's stand-in
packing) with flat top and bottom rows, as a vessel would leave them; width =
the lattice period. ``hex_specimen``: a perfect triangular lattice of equal
touching disks, width = nx x 2R.
"""

import numpy as np

from rockdem.genesis.lattice import STANDIN_MATERIAL as FULL_MATERIAL
from rockdem.genesis.lattice import flat_lattice_specimen
from rockdem.engine import System
from rockdem.genesis.lattice import hex_lattice, lattice_pairs
from rockdem.specimen import Specimen

MATERIAL = FULL_MATERIAL


def flat_specimen(width=0.01, height=0.02, rmin=0.3e-3, rmax=0.4e-3, seed=1, gap=0.2e-3, material=MATERIAL):
    return flat_lattice_specimen(width, height, rmin, rmax, seed=seed, gap=gap, material=material)


def hex_specimen(nx=16, ny=30, radius=0.5e-3, material=MATERIAL):
    pos = hex_lattice(nx, ny, radius)
    sim = System(pos, radius, 2400.0, lin_emod=material["fj_emod"], lin_kratio=material["fj_kratio"],
                 lin_fric=material["fj_fric"])  # fmt: skip
    sim.add_flat_joints(lattice_pairs(pos, radius, 1e-9 * radius), **material)
    width = nx * 2.0 * radius  # the lattice period (odd rows stick out by R)
    height = (ny - 1) * np.sqrt(3.0) * radius + 2.0 * radius
    return Specimen.from_system(sim, width=float(width), height=float(height), meta={"seed": 0, "kind": "hex-test"})
