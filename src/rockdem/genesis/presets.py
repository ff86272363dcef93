"""Named specimen presets (docs/genesis.md, "Presets").

- ``thesis-parametric``: the parametric study's specimen (thesis Table 3.2): 5 cm x 10 cm,
  radii 0.30-0.40 mm, density 2400 kg/m^3, g_i = 0.2 mm, fj_fric 0.5, fj_fa 30 deg, fj_nr 4.
  The thesis does not give one material for it (it varies four parameters), so fj_emod
  20 GPa, fj_kratio 2, fj_ten 4 MPa, fj_coh 10 MPa are *placeholders* (the middle of the
  study's grid); lab tests override them with ``Specimen.with_params``.
- ``thesis-calibration``: the calibration specimen (thesis 3.4): 10 cm x 20 cm, radii
  0.70-0.90 mm, density 2245 kg/m^3, fj_kratio 2.5, the rest as thesis-parametric.
- ``thesis-calibration-disk``: the mortar's Brazilian (splitting) cylinders as a disk of diameter
  101.9 mm, with the thesis-calibration radii, density and material (fj_kratio 2.5) and the
  same installation gap as thesis-calibration (0.5714 R_mean, so both specimens share one
  bond rule and the calibrated material applies to both).
- ``small``: 1 cm x 2 cm, radii 0.30-0.40 mm (about 470 balls), the thesis-parametric
  material: for tests, the demo and quick runs.
- ``hex-lattice``: a regular triangular lattice of equal disks (R = 0.25 mm) in 1 cm x 2 cm,
  every touching pair bonded; the thesis-parametric material.

The installation gap (docs/genesis.md, "Resolution and the installation gap"): thesis-parametric and
small give it as a length, the thesis's 0.2 mm (0.2 / 0.35 = 0.571 R_mean); hex-lattice 0.01 mm (0.04 R:
touching pairs only). thesis-calibration and thesis-calibration-disk give it as a ratio, ``THESIS_GAP_RATIO`` = 0.5714 R_mean
(0.457 mm). *Decision*: the thesis states the gap only for the parametric specimen; the resolution
study shows that the bond density, E / fj_emod and UCS / fj_coh follow the gap ratio, not its length,
so the calibration specimen takes the parametric specimen's ratio (0.2 mm as a length would be 0.25
R_mean: 5.07 bonds per ball instead of 5.6, E / fj_emod 0.99 instead of 1.1, and strength ratios that
do not carry over from the parametric study).
"""

import copy

from .config import apply_set, merge_raw, validate

THESIS_GAP_RATIO = "0.5714R"  # 0.2 mm / 0.35 mm: the thesis-parametric specimen's g_i / R_mean

THESIS_MATERIAL = {
    "fj_emod": "20GPa",  # placeholder (middle of the parametric grid)
    "fj_kratio": 2.0,  # placeholder
    "fj_ten": "4MPa",  # placeholder
    "fj_coh": "10MPa",  # placeholder
    "fj_fa": 30.0,
    "fj_fric": 0.5,
    "fj_nr": 4,
    "fj_rmul": 1.0,
}


def _rock(rmin, rmax, density, **over):
    return {"name": "rock", "rmin": rmin, "rmax": rmax, "density": density, **THESIS_MATERIAL, **over}


PRESETS = {
    "thesis-parametric": {
        "method": "pack",
        "specimen": {"shape": "rectangle", "width": "5cm", "height": "10cm"},
        "genesis": {"porosity": 0.10, "pressure": "0.1MPa", "gap": "0.2mm"},  # a length (thesis): 0.571 R_mean
        "phases": [_rock("0.30mm", "0.40mm", 2400.0)],
        "assignment": {"kind": "single"},
    },
    "thesis-calibration": {
        "method": "pack",
        "specimen": {"shape": "rectangle", "width": "10cm", "height": "20cm"},
        "genesis": {"porosity": 0.10, "pressure": "0.1MPa", "gap": THESIS_GAP_RATIO},  # 0.457 mm (decision, above)
        "phases": [_rock("0.70mm", "0.90mm", 2245.0, fj_kratio=2.5)],
        "assignment": {"kind": "single"},
    },
    "thesis-calibration-disk": {
        "method": "pack",
        "specimen": {"shape": "disk", "width": "101.9mm", "height": "101.9mm"},
        "genesis": {"porosity": 0.10, "pressure": "0.1MPa", "gap": THESIS_GAP_RATIO},  # as thesis-calibration
        "phases": [_rock("0.70mm", "0.90mm", 2245.0, fj_kratio=2.5)],
        "assignment": {"kind": "single"},
    },
    "small": {
        "method": "pack",
        "specimen": {"shape": "rectangle", "width": "1cm", "height": "2cm"},
        "genesis": {"porosity": 0.10, "pressure": "0.1MPa", "gap": "0.2mm"},  # a length: 0.571 R_mean
        "phases": [_rock("0.30mm", "0.40mm", 2400.0)],
        "assignment": {"kind": "single"},
    },
    "hex-lattice": {
        "method": "hex-lattice",
        "specimen": {"shape": "rectangle", "width": "1cm", "height": "2cm"},
        "genesis": {"gap": "0.01mm"},  # a length: 0.04 R, the touching pairs only
        "phases": [_rock("0.25mm", "0.25mm", 2400.0)],
        "assignment": {"kind": "single"},
    },
}

THESIS_BALLS = 11606  # thesis-parametric ball count reported by the thesis


def preset_names():
    return sorted(PRESETS)


def preset_raw(name):
    """The raw configuration of preset ``name`` (a deep copy: edit freely)."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; known presets: {', '.join(preset_names())}")
    return copy.deepcopy(PRESETS[name])


def preset_config(name, seed=None, overrides=None):
    """Validated :class:`~rockdem.genesis.config.GenesisConfig` of a preset with ``--set``-style overrides."""
    raw = preset_raw(name)
    for k, v in (overrides or {}).items():
        apply_set(raw, k, v)
    return validate(merge_raw(None, raw), seed=seed, preset=name)
