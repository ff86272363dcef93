"""Energies for the quasi-static check (docs/model.md 7.5)."""

from ..kernels.measure import contact_strain_energy


def strain_energy(sim):
    """Elastic energy in the contact springs [J] from the last step's forces.

    See :func:`rockdem.kernels.measure.contact_strain_energy` (flat joints
    normal, shear and bending; linear and ball-wall contacts normal and shear).
    """
    b, fj, lin, wc = sim.balls, sim.fj, sim.lin, sim.wc
    if lin is None:
        return 0.0
    return float(contact_strain_energy(b.pos, b.radius, fj.a, fj.b, fj.active, fj.kn, fj.ks, fj.rbar, fj.lkn, fj.lks,
                                       fj.out, lin.a, lin.b, lin.kn, lin.ks, lin.out, wc.kn, wc.ks, wc.out))  # fmt: skip
