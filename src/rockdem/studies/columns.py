"""How a study's columns are shown: a short name, the display unit and the factor from SI.

One table for the dashboard's headers (:mod:`rockdem.studies.dashboard`) and the study
figures' axes and legends (:mod:`rockdem.plot.study`). The results table itself
(results.csv) stays in SI: Pa, m/s, degrees for angles; strains as fractions.
"""

# name: (short name, display unit, display value = SI value x factor)
COLUMNS = {
    "fj_emod": ("fj_emod", "GPa", 1e-9),
    "fj_kratio": ("fj_kratio", "-", 1.0),
    "fj_ten": ("fj_ten", "MPa", 1e-6),
    "fj_coh": ("fj_coh", "MPa", 1e-6),
    "fj_fa": ("fj_fa", "deg", 1.0),
    "fj_fric": ("fj_fric", "-", 1.0),
    "fj_nr": ("fj_nr", "", 1.0),
    "fj_rmul": ("fj_rmul", "-", 1.0),
    "speed": ("speed", "mm/s", 1e3),
    "stop_fraction": ("stop fraction", "-", 1.0),
    "max_strain": ("max strain", "%", 100.0),
    "grip_fraction": ("grip fraction", "-", 1.0),
    "circle_fraction": ("circle fraction", "-", 1.0),
    "seed": ("seed", "", 1.0),
    "ucs_pa": ("UCS", "MPa", 1e-6),
    "tensile_pa": ("sigma_t", "MPa", 1e-6),
    "tensile_grip_pa": ("sigma_t (grips)", "MPa", 1e-6),
    "ucs_over_tensile": ("UCS / sigma_t", "-", 1.0),
    "young_pa": ("E", "GPa", 1e-9),
    "young_secant_pa": ("E secant", "GPa", 1e-9),
    "young_circle_pa": ("E (circle)", "GPa", 1e-9),
    "poisson": ("Poisson's ratio", "-", 1.0),
    "poisson_circle": ("Poisson's ratio (circle)", "-", 1.0),
    "sigma_ci_pa": ("sigma_ci", "MPa", 1e-6),
    "sigma_cd_pa": ("sigma_cd", "MPa", 1e-6),
    "ucs_strain_at_peak": ("strain at peak (ucs)", "%", 100.0),
    "tension_strain_at_peak": ("strain at peak (tension)", "%", 100.0),
    "ucs_seconds": ("ucs run time", "s", 1.0),
    "tension_seconds": ("tension run time", "s", 1.0),
}

# long names for sentences (figure captions)
WORDS = {
    "fj_emod": "the joints' effective modulus fj_emod", "fj_kratio": "the stiffness ratio fj_kratio",
    "fj_ten": "the joints' tensile strength fj_ten", "fj_coh": "the joints' cohesion fj_coh",
    "fj_fa": "the friction angle fj_fa", "fj_fric": "the friction coefficient fj_fric",
    "ucs_pa": "the unconfined compressive strength UCS", "tensile_pa": "the direct tensile strength sigma_t",
    "young_pa": "Young's modulus E", "poisson": "Poisson's ratio", "ucs_over_tensile": "the ratio UCS / sigma_t",
    "sigma_ci_pa": "the crack initiation stress sigma_ci", "sigma_cd_pa": "the crack damage stress sigma_cd",
}  # fmt: skip


def unit(name):
    """Display unit of column ``name`` ("" when it has none or is unknown)."""
    return COLUMNS.get(name, (name, "", 1.0))[1]


def label(name):
    """Header text: short name with the unit in brackets, e.g. ``UCS [MPa]``."""
    short, u, _ = COLUMNS.get(name, (name, "", 1.0))
    return f"{short} [{u}]" if u else short


def shown(name, value):
    """``value`` (SI) in the display unit of ``name``; non-numbers unchanged."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return value * COLUMNS.get(name, (name, "", 1.0))[2]


def words(name):
    """The column in words, for captions."""
    return WORDS.get(name, label(name))
