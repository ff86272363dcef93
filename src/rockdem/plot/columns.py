"""How a study's table columns are shown: a short name, the display unit and the factor from SI.

One table for the study dashboard's headers (:mod:`rockdem.studies.dashboard`) and the
study figures' axes and legends (:mod:`rockdem.plot.study`). The tables themselves
(results.csv, summary.csv) stay in SI, with the unit in the column name
(rockdem.studies.table: ``fj_emod_pa``, ``assignment.angle_deg``); a column not listed here
is shown by that suffix (``_pa`` in MPa, ``_m`` in mm, ``_deg`` in degrees, ...).
"""

# column: (short name, display unit, display value = SI value x factor)
COLUMNS = {
    "fj_emod_pa": ("fj_emod", "GPa", 1e-9),
    "fj_kratio": ("fj_kratio", "-", 1.0),
    "fj_ten_pa": ("fj_ten", "MPa", 1e-6),
    "fj_coh_pa": ("fj_coh", "MPa", 1e-6),
    "fj_fa_deg": ("fj_fa", "deg", 1.0),
    "fj_fric": ("fj_fric", "-", 1.0),
    "fj_nr": ("fj_nr", "", 1.0),
    "fj_rmul": ("fj_rmul", "-", 1.0),
    "speed_m_per_s": ("speed", "mm/s", 1e3),
    "stop_fraction": ("stop fraction", "-", 1.0),
    "max_strain": ("max strain", "%", 100.0),
    "grip_fraction": ("grip fraction", "-", 1.0),
    "circle_fraction": ("circle fraction", "-", 1.0),
    "seed": ("seed", "", 1.0),
    "assignment.angle_deg": ("rod angle to the load", "deg", 1.0),
    "gap_ratio": ("gap / R_mean", "-", 1.0),
    "ucs_pa": ("UCS", "MPa", 1e-6),
    "tensile_pa": ("sigma_t", "MPa", 1e-6),
    "tensile_grip_pa": ("sigma_t (grips)", "MPa", 1e-6),
    "ucs_over_tensile": ("UCS / sigma_t", "-", 1.0),
    "young_pa": ("E", "GPa", 1e-9),
    "young_secant_pa": ("E secant (to half the peak)", "GPa", 1e-9),
    "young_circle_pa": ("E (circle)", "GPa", 1e-9),
    "young_elastic_pa": ("E before cracking", "GPa", 1e-9),
    "poisson": ("Poisson's ratio", "-", 1.0),
    "poisson_circle": ("Poisson's ratio (circle)", "-", 1.0),
    "poisson_elastic": ("nu before cracking", "-", 1.0),
    "sigma_ci_pa": ("sigma_ci", "MPa", 1e-6),
    "sigma_cd_pa": ("sigma_cd", "MPa", 1e-6),
    "ucs_strain_at_peak": ("strain at peak (ucs)", "%", 100.0),
    "tension_strain_at_peak": ("strain at peak (tension)", "%", 100.0),
    "confining_pa": ("sigma_3 (confinement)", "MPa", 1e-6),
    "brazilian_pa": ("Brazilian sigma_t", "MPa", 1e-6),
    "peak_deviatoric_pa": ("peak q", "MPa", 1e-6),
    "sigma1_at_peak_pa": ("sigma_1 at peak", "MPa", 1e-6),
    "sigma3_at_peak_pa": ("sigma_3 at peak (measured)", "MPa", 1e-6),
    "biaxial_young_pa": ("E at confinement", "GPa", 1e-9),
    "biaxial_poisson": ("nu at confinement", "-", 1.0),
    "lateral_stress_error_pre_peak": ("lateral stress error to the peak", "%", 100.0),
    "sigma1_mohr_coulomb_pa": ("sigma_1 Mohr-Coulomb fit", "MPa", 1e-6),
    "residual_mohr_coulomb_pa": ("residual Mohr-Coulomb", "MPa", 1e-6),
    "sigma1_hoek_brown_pa": ("sigma_1 Hoek-Brown fit", "MPa", 1e-6),
    "residual_hoek_brown_pa": ("residual Hoek-Brown", "MPa", 1e-6),
    "ucs_seconds": ("ucs run time", "s", 1.0),
    "tension_seconds": ("tension run time", "s", 1.0),
}

# unit suffix of a column name -> (display unit, factor), for columns not listed above
SUFFIXES = (("_m_per_s", "mm/s", 1e3), ("_kg_per_m3", "kg/m^3", 1.0), ("_pa", "MPa", 1e-6), ("_deg", "deg", 1.0),
            ("_m", "mm", 1e3), ("_s", "s", 1.0))  # fmt: skip

# long names for sentences (figure captions)
WORDS = {
    "fj_emod_pa": "the joints' effective modulus fj_emod", "fj_kratio": "the stiffness ratio fj_kratio",
    "fj_ten_pa": "the joints' tensile strength fj_ten", "fj_coh_pa": "the joints' cohesion fj_coh",
    "fj_fa_deg": "the friction angle fj_fa", "fj_fric": "the friction coefficient fj_fric",
    "ucs_pa": "the unconfined compressive strength UCS", "tensile_pa": "the direct tensile strength sigma_t",
    "young_pa": "Young's modulus E", "poisson": "Poisson's ratio", "ucs_over_tensile": "the ratio UCS / sigma_t",
    "sigma_ci_pa": "the crack initiation stress sigma_ci", "sigma_cd_pa": "the crack damage stress sigma_cd",
    "young_elastic_pa": "Young's modulus before the first crack", "ucs_strain_at_peak": "the axial strain at the peak",
    "assignment.angle_deg": "the rods' angle to the loading axis",
}  # fmt: skip


def _entry(name):
    if name in COLUMNS:
        return COLUMNS[name]
    for suffix, u, f in SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)], u, f
    return name, "", 1.0


def unit(name):
    """Display unit of column ``name`` ("" when it has none or is unknown)."""
    return _entry(name)[1]


def short(name):
    """Short name of column ``name`` (without the unit)."""
    return _entry(name)[0]


def label(name):
    """Header text: short name with the unit in brackets, e.g. ``UCS [MPa]``."""
    s, u, _ = _entry(name)
    return f"{s} [{u}]" if u else s


def shown(name, value):
    """``value`` (SI) in the display unit of ``name``; non-numbers unchanged."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return value * _entry(name)[2]


def words(name):
    """The column in words, for captions."""
    return WORDS.get(name, label(name))
