"""Energies for the quasi-static check (docs/model.md 7.5)."""

from ..kernels.measure import contact_strain_energy


def strain_energy(sim):
    """Elastic energy in the contact springs [J] from the last step's forces.

    See :func:`rockdem.kernels.measure.contact_strain_energy` (flat joints
    normal, shear and bending; linear, smooth-joint and ball-wall contacts normal and shear).
    """
    b, fj, lin, sj, wc = sim.balls, sim.fj, sim.lin, sim.sj, sim.wc
    if lin is None:
        return 0.0
    return float(contact_strain_energy(b.pos, b.radius, fj.a, fj.b, fj.active, fj.kn, fj.ks, fj.rbar, fj.lkn, fj.lks,
                                       fj.out, lin.a, lin.b, lin.kn, lin.ks, lin.out, sj.normal, sj.kn, sj.ks, sj.area,
                                       sj.out, wc.kn, wc.ks, wc.out))  # fmt: skip
