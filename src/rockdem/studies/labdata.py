"""Lab stress-strain data (CSV) as calibration targets, read with the same
definitions as simulated curves (rockdem.analysis.macro).

CSV format: a header row, then numbers. Columns, by name (case-insensitive; a
unit in brackets or after an underscore is honoured):

- ``axial_strain`` (or ``strain``): [-], or ``[%]``;
- ``axial_stress`` (or ``stress``): [Pa] unless a unit is given (``axial_stress [MPa]``,
  ``stress_MPa``); compression positive for a compression test, tension
  positive for a tension test;
- ``lateral_strain`` (optional, compression tests): [-] or [%], negative when
  the specimen bulges.

A compression file gives UCS, E (tangent at 50% UCS over 40-60%) and, with a
lateral strain, nu; a tension file gives sigma_t (the peak).

Brazilian files (:func:`brazilian_targets`): a ``force`` column ([N] unless a unit is given:
``force [kN]``, ``force_kN``, ``lbf``; compression positive) and, optionally, ``displacement``
(a length unit: m, mm, cm, um, in); the disk's diameter D and thickness t are not in the file
(``rockdem calibrate --lab-diameter 54mm --lab-thickness 27mm``): the splitting strength is
2 F_max / (pi D t) of the peak force F_max.

Biaxial files (:func:`biaxial_point`): ``axial_strain`` and either ``axial_stress`` (sigma_1,
the total axial stress) or ``deviatoric_stress`` (q = sigma_1 - sigma_3), both stress units as
above, compression positive; the confinement sigma_3 is given after the file name
(``FILE@5MPa``, :func:`split_confinement`) or by a ``confining_stress`` column (one of them).
The point of the file is (sigma_3, sigma_1) at the peak of q, as for a simulated biaxial test
(rockdem.labtests.biaxial); three or more points (a UCS counts as the sigma_3 = 0 point) give a
Mohr-Coulomb friction angle and cohesion (:func:`envelope_targets`, rockdem.analysis.envelope).
"""

import csv
import math
import re
from pathlib import Path

import numpy as np

from ..analysis.macro import macro_properties
from ..model.units import parse_quantity

_STRESS_UNITS = {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "gpa": 1e9, "psi": 6894.757293168}
_FORCE_UNITS = {"n": 1.0, "kn": 1e3, "lbf": 4.4482216152605}  # lbf: the pound-force, exactly
_LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "in": 0.0254}
_STRAIN_UNITS = {"%": 0.01, "pct": 0.01}


def _parse_header(name):
    m = re.match(r"^\s*([A-Za-z_ ]+?)\s*(?:\[(.*?)\]|\((.*?)\))?\s*$", name)
    if not m:
        return name.strip().lower(), ""
    base = m.group(1).strip().lower().replace(" ", "_")
    unit = (m.group(2) or m.group(3) or "").strip()
    for u in list(_STRESS_UNITS) + list(_FORCE_UNITS) + list(_LENGTH_UNITS) + list(_STRAIN_UNITS):
        if not unit and base.endswith("_" + u):
            base, unit = base[: -len(u) - 1], u
    return base, unit


# column kind -> (units {lower-case text: factor to SI}, the units named in an error, SI with no unit)
_KINDS = {
    "stress": (_STRESS_UNITS, "Pa, kPa, MPa, GPa, psi"),
    "strain": (_STRAIN_UNITS, "- or %"),
    "force": (_FORCE_UNITS, "N, kN, lbf"),
    "length": (_LENGTH_UNITS, "m, mm, cm, um, in"),
}
_ALIASES = {"strain": "axial_strain", "stress": "axial_stress"}


def read_columns(path, kinds, required):
    """{column: array in SI} of the columns of ``kinds`` ({name: "stress" | "strain" | "force" |
    "length"}) that a lab CSV has; ValueError (one line, naming the file) when one of ``required``
    is missing, a cell is not a finite number or a unit is unknown."""
    path = Path(path)
    try:
        text = path.read_text()
    except (FileNotFoundError, IsADirectoryError):
        raise ValueError(f"lab data {str(path)!r} does not exist") from None
    except UnicodeDecodeError:
        raise ValueError(f"lab data {str(path)!r} is not a text (CSV) file") from None
    rows = [r for r in csv.reader(text.splitlines()) if r and any(c.strip() for c in r)]
    if len(rows) < 3:
        raise ValueError(f"lab data {str(path)!r}: needs a header row and at least 2 rows of numbers")
    cols = {}
    for j, name in enumerate(rows[0]):
        base, unit = _parse_header(name)
        cols[_ALIASES.get(base, base)] = (j, unit.lower())
    for need in required:
        if need not in cols:
            raise ValueError(f"lab data {str(path)!r}: no {need} column (header: {rows[0]})")
    out = {}
    for key, (j, unit) in cols.items():
        if key not in kinds:
            continue
        vals = []
        for i, r in enumerate(rows[1:], start=2):
            try:
                v = float(r[j])
            except (IndexError, ValueError):
                raise ValueError(f"lab data {str(path)!r} line {i}: {key} is not a number: {r}") from None
            if not math.isfinite(v):
                raise ValueError(f"lab data {str(path)!r} line {i}: {key} is not finite")
            vals.append(v)
        table, known = _KINDS[kinds[key]]
        if unit and unit not in table:
            raise ValueError(f"lab data {str(path)!r}: unknown {kinds[key]} unit {unit!r} for {key} (use {known})")
        out[key] = np.array(vals) * table.get(unit, 1.0)
    return out


def read_curve(path):
    """{"axial_strain", "axial_stress" [Pa], "lateral_strain" (or absent)} arrays from a lab CSV."""
    kinds = {"axial_strain": "strain", "axial_stress": "stress", "lateral_strain": "strain"}
    return read_columns(path, kinds, ("axial_strain", "axial_stress"))


def compression_targets(path):
    """{"ucs", "young"[, "poisson"]} [Pa, -] from a lab compression curve."""
    c = read_curve(path)
    m = macro_properties(c["axial_strain"], c["axial_stress"], c.get("lateral_strain"))
    out = {"ucs": float(m.peak), "young": float(m.young)}
    if "lateral_strain" in c and math.isfinite(m.poisson):
        out["poisson"] = float(m.poisson)
    bad = {k: v for k, v in out.items() if not (math.isfinite(v) and v > 0)}
    if bad:
        raise ValueError(f"lab data {str(path)!r}: cannot read {sorted(bad)} from the curve (is it compression positive?)")
    return out


def tension_targets(path):
    """{"tensile"} [Pa] from a lab tension curve (the peak)."""
    c = read_curve(path)
    peak = float(np.max(c["axial_stress"]))
    if not peak > 0:
        raise ValueError(f"lab data {str(path)!r}: the tensile stress never rises above 0 (tension positive?)")
    return {"tensile": peak}


def brazilian_targets(path, diameter, thickness):
    """{"brazilian"} [Pa]: the splitting strength 2 F_max / (pi D t) of a lab force-displacement CSV (a
    ``force`` column, compression positive), ``diameter`` D and ``thickness`` t of the disk [m]."""
    for what, v in (("diameter", diameter), ("thickness", thickness)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"lab data {str(path)!r}: the disk's {what} must be a positive length, got {v!r}")
    c = read_columns(path, {"force": "force", "displacement": "length"}, ("force",))
    peak = float(np.max(c["force"]))
    if not peak > 0:
        raise ValueError(f"lab data {str(path)!r}: the force never rises above 0 (compression positive?)")
    return {"brazilian": 2.0 * peak / (math.pi * diameter * thickness)}


def split_confinement(text):
    """(path, sigma_3 [Pa] or None) of ``FILE@5MPa`` (the text after the last ``@``; a file name
    with ``@`` in it and no confinement is taken whole when it exists)."""
    text = str(text)
    if "@" not in text:
        return Path(text), None
    head, tail = text.rsplit("@", 1)
    if Path(text).exists() and not Path(head).exists():
        return Path(text), None
    s3 = parse_quantity(tail.strip(), "pressure", f"--lab-biaxial {text!r}: the confinement after @")
    if not (math.isfinite(s3) and s3 >= 0):
        raise ValueError(f"--lab-biaxial {text!r}: the confinement after @ must be >= 0")
    return Path(head), s3


def biaxial_point(path, confining=None):
    """(sigma_3, sigma_1) [Pa] at the peak of q = sigma_1 - sigma_3 of a lab biaxial (or triaxial) CSV:
    ``axial_strain`` and ``axial_stress`` (sigma_1) or ``deviatoric_stress`` (q); sigma_3 from
    ``confining`` [Pa] (``FILE@5MPa``) or the file's ``confining_stress`` column (one of them)."""
    kinds = {"axial_strain": "strain", "axial_stress": "stress", "deviatoric_stress": "stress",
             "confining_stress": "stress"}  # fmt: skip
    c = read_columns(path, kinds, ("axial_strain",))
    if ("axial_stress" in c) == ("deviatoric_stress" in c):
        raise ValueError(f"lab data {str(path)!r}: give an axial_stress (sigma_1) or a deviatoric_stress (q) column, "
                         "one of them")  # fmt: skip
    if (confining is None) == ("confining_stress" not in c):
        raise ValueError(f"lab data {str(path)!r}: give the confinement as FILE@5MPa or as a confining_stress column, "
                         "one of them")  # fmt: skip
    s3 = c["confining_stress"] if confining is None else np.full(c["axial_strain"].shape, float(confining))
    if np.any(s3 < 0):
        raise ValueError(f"lab data {str(path)!r}: a negative confining stress (compression positive)")
    q = c["deviatoric_stress"] if "deviatoric_stress" in c else c["axial_stress"] - s3
    i = int(np.argmax(q))
    if not q[i] > 0:
        raise ValueError(f"lab data {str(path)!r}: the deviatoric stress never rises above 0 (compression positive?)")
    return float(s3[i]), float(q[i] + s3[i])


def envelope_targets(points, ucs=None, where="--lab-biaxial"):
    """{"friction_angle" [deg], "cohesion" [Pa]} of the Mohr-Coulomb fit (rockdem.analysis.envelope) of the
    lab points (sigma_3, sigma_1), with (0, ``ucs``) as the sigma_3 = 0 point when a UCS is given."""
    from ..analysis.envelope import MIN_CONFINEMENTS, mohr_coulomb_fit

    pts = list(points) + ([(0.0, float(ucs))] if ucs is not None else [])
    n = len({p[0] for p in pts})
    if n < MIN_CONFINEMENTS:
        raise ValueError(f"{where}: {n} confinement(s); a Mohr-Coulomb fit needs at least {MIN_CONFINEMENTS} (the UCS "
                         "of --ucs or --lab-compression counts as sigma_3 = 0)")  # fmt: skip
    fit = mohr_coulomb_fit(pts)
    if not fit.valid:
        raise ValueError(f"{where}: the lab points give no Mohr-Coulomb envelope: {fit.not_valid_because}")
    return {"friction_angle": fit.phi_deg, "cohesion": fit.cohesion}


def target_value(text, prop):
    """A target given on the command line ("29.24MPa", "9.3GPa", "0.2", "35deg": friction angles in degrees)."""
    dim = {"poisson": "dimensionless", "friction_angle": "angle"}.get(prop, "pressure")
    opt = f"--{prop.replace('_', '-')}"
    v = parse_quantity(text, dim, opt)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{opt}: {text!r} must be > 0")
    if prop == "poisson" and not v < 0.5:
        raise ValueError(f"--poisson: {text!r} must be below 0.5")
    if prop == "friction_angle" and not v < 90.0:
        raise ValueError(f"{opt}: {text!r} must be below 90 deg")
    return v
