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
  same installation gap g_i = 0.2 mm as thesis-calibration (so both specimens share one
  bond rule and the calibrated material applies to both).
- ``small``: 1 cm x 2 cm, radii 0.30-0.40 mm (about 470 balls), the thesis-parametric
  material: for tests, the demo and quick runs.
- ``hex-lattice``: a regular triangular lattice of equal disks (R = 0.25 mm) in 1 cm x 2 cm,
  every touching pair bonded; the thesis-parametric material.
"""

import copy

from .config import apply_set, merge_raw, validate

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
        "genesis": {"porosity": 0.10, "pressure": "0.1MPa", "gap": "0.2mm"},
        "phases": [_rock("0.30mm", "0.40mm", 2400.0)],
        "assignment": {"kind": "single"},
    },
    "thesis-calibration": {
        "method": "pack",
        "specimen": {"shape": "rectangle", "width": "10cm", "height": "20cm"},
        "genesis": {"porosity": 0.10, "pressure": "0.1MPa", "gap": "0.2mm"},
        "phases": [_rock("0.70mm", "0.90mm", 2245.0, fj_kratio=2.5)],
        "assignment": {"kind": "single"},
    },
    "thesis-calibration-disk": {
        "method": "pack",
        "specimen": {"shape": "disk", "width": "101.9mm", "height": "101.9mm"},
        "genesis": {"porosity": 0.10, "pressure": "0.1MPa", "gap": "0.2mm"},  # the gap of thesis-calibration
        "phases": [_rock("0.70mm", "0.90mm", 2245.0, fj_kratio=2.5)],
        "assignment": {"kind": "single"},
    },
    "small": {
        "method": "pack",
        "specimen": {"shape": "rectangle", "width": "1cm", "height": "2cm"},
        "genesis": {"porosity": 0.10, "pressure": "0.1MPa", "gap": "0.2mm"},
        "phases": [_rock("0.30mm", "0.40mm", 2400.0)],
        "assignment": {"kind": "single"},
    },
    "hex-lattice": {
        "method": "hex-lattice",
        "specimen": {"shape": "rectangle", "width": "1cm", "height": "2cm"},
        "genesis": {"gap": "0.01mm"},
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
