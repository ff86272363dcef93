"""Small helpers shared by the test modules."""

from typer.testing import CliRunner

from rockdem.cli import app


def invoke(*args):
    """Run ``rockdem ARGS`` in-process (arguments converted to text); returns the CliRunner result."""
    return CliRunner().invoke(app, [str(a) for a in args])


def platen_lattice_system(width=0.01, height=0.02, rmin=0.3e-3, rmax=0.4e-3, gap=0.2e-3, seed=0, speed=0.5):
    """A jittered-lattice specimen bonded on gaps <= ``gap`` between two platens closing at ``speed`` [m/s] each.

    The thesis-parametric material (fj_emod 20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa).
    """
    from rockdem import System
    from rockdem.genesis.lattice import STANDIN_MATERIAL, jittered_lattice, lattice_pairs

    mat = STANDIN_MATERIAL
    pos, radius = jittered_lattice(width, height, rmin, rmax, seed=seed)
    sim = System(pos, radius, 2400.0, lin_emod=mat["fj_emod"], lin_kratio=mat["fj_kratio"], lin_fric=0.5)
    sim.add_flat_joints(lattice_pairs(pos, radius, gap), **mat)
    lo, hi = pos[:, 1].min() - radius.max(), pos[:, 1].max() + radius.max()
    x0, x1 = pos[:, 0].min() - width, pos[:, 0].max() + width
    sim.add_wall((x0, lo), (x1, lo), velocity=(0.0, speed))
    sim.add_wall((x1, hi), (x0, hi), velocity=(0.0, -speed))
    return sim
