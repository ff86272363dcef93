"""Reading numbers with units: ``"0.2mm"``, ``"10GPa"``, ``"30deg"``, ``"5 mm/s"``.

A value's dimension is fixed by the parameter it is given for; the text may use
any unit of that dimension, or none (then it is read in SI, degrees for angles).
Text with no unit that would be a pressure between 0 and :data:`BARE_PRESSURE_FLOOR` (1 kPa) is refused
as a forgotten unit: no rock's stress, strength or modulus is that small, and "--ucs 29.24" or
"fj_emod=20" meant MPa or GPa. A number (not text) is SI whatever its size.
"""

import math
import re

_PREFIX = {"": 1.0, "k": 1e3, "M": 1e6, "G": 1e9, "T": 1e12, "m": 1e-3, "u": 1e-6, "µ": 1e-6, "c": 1e-2, "n": 1e-9}

# dimension -> {unit text: factor to SI}
UNITS = {
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6, "km": 1e3, "in": 0.0254},
    # psi: the pound-force per square inch, 6894.757293168 Pa exactly (1 lbf = 4.4482216152605 N, 1 in = 0.0254 m)
    "pressure": {**{f"{p}Pa": f for p, f in _PREFIX.items() if p in ("", "k", "M", "G", "T")},
                 "psi": 6894.757293168, "ksi": 6894.757293168e3, "Msi": 6894.757293168e6},
    "angle": {"deg": 1.0, "°": 1.0, "rad": 180.0 / math.pi},  # angles are kept in degrees
    "speed": {"m/s": 1.0, "mm/s": 1e-3, "cm/s": 1e-2, "um/s": 1e-6},
    "density": {"kg/m^3": 1.0, "kg/m3": 1.0, "g/cm^3": 1e3, "g/cm3": 1e3},
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9},
    "stress_per_length": {  # stiffness per area, e.g. a smooth joint's k_n [Pa/m]
        **{f"{p}Pa/m": f for p, f in _PREFIX.items() if p in ("", "k", "M", "G", "T")},
        **{f"{p}Pa/mm": f * 1e3 for p, f in _PREFIX.items() if p in ("", "k", "M", "G", "T")},
    },
    "per_length": {"1/m": 1.0, "/m": 1.0, "m/m^2": 1.0, "m/m2": 1.0, "1/cm": 1e2, "/cm": 1e2, "1/mm": 1e3,
                   "/mm": 1e3},  # e.g. P21 [m/m^2]
    "dimensionless": {"": 1.0, "%": 0.01},
    "count": {"": 1.0},
}

BARE_PRESSURE_FLOOR = 1e3  # [Pa] a pressure given as text without a unit must be 0 or at least this

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def unit_of(text):
    """The unit of ``text`` read as a number with a unit ("" for a bare number, "MPa" for "5 MPa"), or None where
    it does not start with a number."""
    m = _NUMBER.match(text)
    return m.group(2) if m else None


def parse_quantity(value, dimension, name="value"):
    """Return ``value`` in SI (degrees for angles) as a float.

    ``value`` is a number or a string such as ``"0.2mm"``. Raises ValueError naming
    ``name`` when the text is not a number or its unit does not fit ``dimension``.
    """
    if isinstance(value, bool):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"{name}: expected a number or text like '0.2mm', got {value!r}")
    m = _NUMBER.match(value)
    if not m:
        raise ValueError(f"{name}: cannot read {value!r} as a number with a unit")
    number, unit = float(m.group(1)), m.group(2)
    if unit == "":
        if dimension == "pressure" and 0.0 < abs(number) < BARE_PRESSURE_FLOOR:
            raise ValueError(f"{name}: {value!r} has no unit, so it would be {number:g} Pa, too small for a rock: "
                             f"give the unit (e.g. '{value.strip()}MPa')")  # fmt: skip
        return number  # no unit: SI (degrees for angles)
    table = UNITS[dimension]
    if unit not in table:
        known = ", ".join(u for u in table if u) or "none"
        raise ValueError(f"{name}: unit {unit!r} in {value!r} is not a {dimension} unit (use {known})")
    return number * table[unit]
