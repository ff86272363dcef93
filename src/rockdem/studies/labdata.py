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
"""

import csv
import math
import re
from pathlib import Path

import numpy as np

from ..analysis.macro import macro_properties
from ..model.units import parse_quantity

_STRESS_UNITS = {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "gpa": 1e9, "psi": 6894.757293168}


def _parse_header(name):
    m = re.match(r"^\s*([A-Za-z_ ]+?)\s*(?:\[(.*?)\]|\((.*?)\))?\s*$", name)
    if not m:
        return name.strip().lower(), ""
    base = m.group(1).strip().lower().replace(" ", "_")
    unit = (m.group(2) or m.group(3) or "").strip()
    for u in list(_STRESS_UNITS) + ["%", "pct"]:
        if not unit and base.endswith("_" + u):
            base, unit = base[: -len(u) - 1], u
    return base, unit


def read_curve(path):
    """{"axial_strain", "axial_stress" [Pa], "lateral_strain" (or absent)} arrays from a lab CSV."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ValueError(f"lab data {str(path)!r} does not exist") from None
    except UnicodeDecodeError:
        raise ValueError(f"lab data {str(path)!r} is not a text (CSV) file") from None
    rows = [r for r in csv.reader(text.splitlines()) if r and any(c.strip() for c in r)]
    if len(rows) < 3:
        raise ValueError(f"lab data {str(path)!r}: needs a header row and at least 2 rows of numbers")
    cols = {}
    for j, name in enumerate(rows[0]):
        base, unit = _parse_header(name)
        key = {"strain": "axial_strain", "stress": "axial_stress"}.get(base, base)
        cols[key] = (j, unit.lower())
    for need in ("axial_strain", "axial_stress"):
        if need not in cols:
            raise ValueError(f"lab data {str(path)!r}: no {need} column (header: {rows[0]})")
    out = {}
    for key, (j, unit) in cols.items():
        if key not in ("axial_strain", "axial_stress", "lateral_strain"):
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
        arr = np.array(vals)
        if key == "axial_stress":
            if unit and unit not in _STRESS_UNITS:
                raise ValueError(f"lab data {str(path)!r}: unknown stress unit {unit!r} (use Pa, kPa, MPa, GPa, psi)")
            arr = arr * _STRESS_UNITS.get(unit, 1.0)
        elif unit in ("%", "pct"):
            arr = arr / 100.0
        elif unit:
            raise ValueError(f"lab data {str(path)!r}: unknown strain unit {unit!r} (use - or %)")
        out[key] = arr
    return out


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


def target_value(text, prop):
    """A target given on the command line ("29.24MPa", "9.3GPa", "0.2")."""
    dim = "dimensionless" if prop == "poisson" else "pressure"
    v = parse_quantity(text, dim, f"--{prop}")
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"--{prop}: {text!r} must be > 0")
    if prop == "poisson" and not v < 0.5:
        raise ValueError(f"--poisson: {text!r} must be below 0.5")
    return v
