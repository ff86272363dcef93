"""The strength-envelope figure (docs/model.md 7.3), from plain numbers and the fits of
:mod:`rockdem.analysis.envelope`.

:func:`envelope_plot` draws two panels side by side (a Figure; :func:`envelope_figure` writes it
as one PNG, atomically):

- left, the tau-sigma plane: the Mohr circle of every point (sigma_3, sigma_1), the
  Mohr-Coulomb envelope tau = c + sigma_n tan(phi) and the Hoek-Brown envelope (Balmer's
  tangent points, :meth:`rockdem.analysis.envelope.HoekBrownFit.tau_sigma`);
- right, sigma_1 against sigma_3: the points and both fitted curves.

Stresses in MPa, compression positive.
"""

import numpy as np
from matplotlib.figure import Figure

from ..analysis.envelope import mohr_circles
from .labtest import save_png

MC_COLOR, HB_COLOR = "#1f77b4", "#d62728"


def envelope_figure(path, *args, dpi=130, **kwargs):
    """Write :func:`envelope_plot` (same arguments after ``path``) as a PNG; returns ``path``."""
    return save_png(envelope_plot(*args, **kwargs), path, dpi)


def envelope_plot(mohr_coulomb=None, hoek_brown=None, sigma3=None, sigma1=None, title=""):
    """Mohr circles and both envelopes (left), sigma_1-sigma_3 with both fits (right) (a Figure).

    ``mohr_coulomb``, ``hoek_brown``: fits (either may be None); the points come from a fit, or
    from ``sigma3``, ``sigma1`` [Pa].
    """
    fit = mohr_coulomb or hoek_brown
    s3 = np.asarray(sigma3 if sigma3 is not None else fit.sigma3, float)
    s1 = np.asarray(sigma1 if sigma1 is not None else fit.sigma1, float)
    mpa = 1e-6
    fig = Figure(figsize=(12.5, 5.2))
    ax, bx = fig.subplots(1, 2)
    centres, radii = mohr_circles(s3, s1)
    th = np.linspace(0.0, np.pi, 181)
    for i, (p, r) in enumerate(zip(centres, radii, strict=True)):
        ax.plot((p + r * np.cos(th)) * mpa, r * np.sin(th) * mpa, color="0.35", lw=0.9,
                label="Mohr circles" if i == 0 else None)  # fmt: skip
    smax = float(np.max(s1))
    sn = np.linspace(0.0, smax, 200)
    if mohr_coulomb is not None and np.isfinite(mohr_coulomb.phi_deg):
        m = mohr_coulomb
        ax.plot(sn * mpa, m.tau_at(sn) * mpa, color=MC_COLOR, lw=1.5,
                label=f"Mohr-Coulomb: c = {m.cohesion * mpa:.3g} MPa, phi = {m.phi_deg:.3g} deg")  # fmt: skip
    if hoek_brown is not None and hoek_brown.valid:
        h = hoek_brown
        g3 = np.linspace(0.0, 1.5 * float(np.max(s3)), 200)
        hs, ht = h.tau_sigma(g3)
        ax.plot(hs * mpa, ht * mpa, color=HB_COLOR, lw=1.5, ls="--",
                label=f"Hoek-Brown: m_i = {h.m_i:.3g}, sigma_ci = {h.sigma_ci * mpa:.3g} MPa")  # fmt: skip
    ax.set_xlabel("normal stress sigma_n [MPa]")
    ax.set_ylabel("shear stress tau [MPa]")
    ax.set_xlim(0.0, 1.05 * smax * mpa)
    ax.set_ylim(0.0, 0.75 * smax * mpa)
    ax.set_aspect("equal", adjustable="box")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title("Mohr circles and envelopes")

    bx.plot(s3 * mpa, s1 * mpa, "ko", ms=5, label="tests")
    g3 = np.linspace(min(0.0, float(s3.min())), 1.15 * float(s3.max()), 200)
    if mohr_coulomb is not None:
        m = mohr_coulomb
        bx.plot(g3 * mpa, m.sigma1_at(g3) * mpa, color=MC_COLOR, lw=1.5,
                label=f"Mohr-Coulomb: sigma_1 = {m.c0 * mpa:.3g} MPa + {m.q:.3g} sigma_3 (rms {m.rms * mpa:.2g} MPa)")
    if hoek_brown is not None:
        h = hoek_brown
        bx.plot(g3 * mpa, h.sigma1_at(g3) * mpa, color=HB_COLOR, lw=1.5, ls="--",
                label=f"Hoek-Brown (rms {h.rms * mpa:.2g} MPa)")  # fmt: skip
    bx.set_xlabel("confining stress sigma_3 [MPa]")
    bx.set_ylabel("peak axial stress sigma_1 [MPa]")
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8, loc="upper left")
    bx.set_title("peak strength against confinement")
    if title:
        fig.suptitle(title)
    return fig
