"""The thesis's studies as designs over the general mechanism (docs/studies.md sections 1, 3, 4).

- :func:`parametric`: Table 3.1, 108 flat-joint materials on the thesis-parametric packing;
- :func:`heterogeneous`: Tables 4.1-4.2, seven two-phase mixtures (percent of mixture 1 by
  area 100, 94.44, 72.22, 50, 27.78, 5.56, 0), compression to 50% post-peak;
- :func:`lineation`: Tables 4.3-4.4, weak rod inclusions at 0, 10, ..., 90 degrees to the
  loading axis, compression to 70% post-peak.

Each takes ``quick`` (a small specimen for a smoke test in a few minutes), the seeds, and
its own overridable list (fractions, angles). The specimens are the thesis's 10 cm x 20 cm
with radii 0.7-0.9 mm; decisions the thesis does not state are marked below.
"""

from .design import StudyDesign
from .grid import QUICK_GRID, THESIS_GRID, Grid

# the calibration specimen's material and gap (rockdem.genesis.presets "thesis-calibration")
_COMMON = {"fj_kratio": 2.5, "fj_fa": 30.0, "fj_fric": 0.5, "fj_nr": 4, "fj_rmul": 1.0, "rmin": "0.70mm",
           "rmax": "0.90mm"}  # fmt: skip
# Thesis Table 4.1
MIXTURE_1 = {"name": "mixture1", "density": 2245.0, "fj_emod": "8.1GPa", "fj_ten": "4.52MPa", "fj_coh": "14.6MPa",
             **_COMMON}  # fmt: skip
MIXTURE_2 = {"name": "mixture2", "density": 2700.0, "fj_emod": "20GPa", "fj_ten": "15MPa", "fj_coh": "20MPa", **_COMMON}
HETEROGENEOUS_PERCENT = (100.0, 94.44, 72.22, 50.0, 27.78, 5.56, 0.0)  # Table 4.2, % of mixture 1 by area
# Thesis Table 4.3
MATRIX = {"name": "matrix", "density": 2245.0, "fj_emod": "8.1GPa", "fj_ten": "2.0MPa", "fj_coh": "8.0MPa",
          **_COMMON}  # fmt: skip
INCLUSION = {"name": "inclusion", "density": 2700.0, "fj_emod": "81GPa", "fj_ten": "0.5MPa", "fj_coh": "0.3MPa",
             **{**_COMMON, "fj_fric": 0.57}}  # fmt: skip
LINEATION_ANGLES = tuple(float(a) for a in range(0, 91, 10))  # Table 4.4, degrees to the loading axis
# Decision (the thesis gives neither): rods 0.4 W long and 3 mean ball diameters wide (genesis's defaults for
# rods: 40 mm x 4.8 mm on the thesis specimen), covering 15% of the area
RODS = {"kind": "rods", "phase": "inclusion", "fraction": 0.15}

_SPECIMEN = {"shape": "rectangle", "width": "10cm", "height": "20cm"}
_GENESIS = {"porosity": 0.10, "pressure": "0.1MPa", "gap": "0.2mm"}
# --quick: 3 cm x 6 cm with the same radii (about 1,000 balls): a smoke test, not the thesis's numbers
_QUICK = {"specimen": {"shape": "rectangle", "width": "3cm", "height": "6cm"}}


def _base(phases, assignment, quick):
    base = {"method": "pack", "specimen": dict(_SPECIMEN), "genesis": dict(_GENESIS), "phases": phases,
            "assignment": assignment}  # fmt: skip
    if quick:
        base.update(_QUICK)
    return base


def heterogeneous(percent=HETEROGENEOUS_PERCENT, seeds=(1,), quick=False, tests=("ucs",), fixed=None):
    """Seven mixtures of two phases at random by area (``percent`` of mixture 1), compression to 50% post-peak."""
    values = []
    for p in percent:
        f = float(p)
        if not 0.0 <= f <= 100.0:
            raise ValueError(f"--fractions: {p!r} is outside [0, 100] (percent of mixture 1 by area)")
        values.append([round(f / 100.0, 12), round(1.0 - f / 100.0, 12)])
    base = _base([MIXTURE_1, MIXTURE_2], {"kind": "random", "fractions": [1.0, 0.0]}, quick)
    grid = Grid({"assignment.fractions": values}, {"stop_fraction": 0.5, **(fixed or {})})
    return StudyDesign("heterogeneous", grid, tests, base=base, seeds=list(seeds), x="assignment.fractions")


def lineation(angles=LINEATION_ANGLES, seeds=(1,), quick=False, tests=("ucs",), fixed=None):
    """Weak rods at ``angles`` degrees to the loading axis in the matrix, compression to 70% post-peak."""
    for a in angles:
        if not 0.0 <= float(a) <= 90.0:
            raise ValueError(f"--angles: {a!r} is outside [0, 90] (degrees between the rods and the loading axis)")
    base = _base([MATRIX, INCLUSION], dict(RODS), quick)
    grid = Grid({"assignment.angle": [float(a) for a in angles]}, {"stop_fraction": 0.7, **(fixed or {})})
    return StudyDesign("lineation", grid, tests, base=base, seeds=list(seeds), x="assignment.angle")


def parametric(quick=False, seeds=None, preset=None, tests=("ucs", "tension")):
    """Table 3.1 on the thesis-parametric packing (``preset``), or the 2x2x2x2 grid on the small one (``quick``)."""
    grid = Grid(QUICK_GRID if quick else THESIS_GRID)
    base = preset or ("small" if quick else "thesis-parametric")
    return StudyDesign("parametric", grid, tests, base=base, seeds=list(seeds) if seeds else [1])
