"""Numbers with units (rockdem.model.units): every unit of the README's table reads as its SI value."""

import math

import pytest

from rockdem.model.units import BARE_PRESSURE_FLOOR, parse_quantity

# (text, dimension, SI value): the definitions (NIST SP 811: 1 in = 0.0254 m, 1 lbf = 4.4482216152605 N)
CASES = [
    ("0.2mm", "length", 2e-4), ("10cm", "length", 0.1), ("2in", "length", 0.0508), ("5um", "length", 5e-6),
    ("10GPa", "pressure", 1e10), ("4.52 MPa", "pressure", 4.52e6), ("100kPa", "pressure", 1e5),
    ("1psi", "pressure", 4.4482216152605 / 0.0254**2), ("4.24ksi", "pressure", 4.24e3 * 4.4482216152605 / 0.0254**2),
    ("1.35Msi", "pressure", 1.35e6 * 4.4482216152605 / 0.0254**2),
    ("30deg", "angle", 30.0), ("0.5rad", "angle", 0.5 * 180 / math.pi),
    ("5mm/s", "speed", 5e-3), ("2245kg/m^3", "density", 2245.0), ("2.7g/cm3", "density", 2700.0),
    ("15%", "dimensionless", 0.15), ("3e6", "pressure", 3e6), ("0", "pressure", 0.0), ("1000", "pressure", 1e3),
    ("0.2", "length", 0.2),
]  # fmt: skip


@pytest.mark.parametrize("text,dimension,si", CASES)
def test_units_read_as_si(text, dimension, si):
    assert parse_quantity(text, dimension) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text,dimension", [("5mm", "pressure"), ("10psi", "length"), ("3 furlongs", "length")])
def test_a_unit_of_the_wrong_dimension_is_refused_naming_it(text, dimension):
    with pytest.raises(ValueError, match="fj_x"):
        parse_quantity(text, dimension, "fj_x")


@pytest.mark.parametrize("text", ["29.24", "20", "-5", "999.9", " 3 "])
def test_a_pressure_without_its_unit_too_small_for_a_rock_is_a_forgotten_unit(text):
    """'--ucs 29.24' or 'fj_emod=20' meant MPa or GPa: text with no unit below 1 kPa is refused, naming the
    option and the fix; 0, larger bare values and numbers (not text) are SI as before."""
    with pytest.raises(ValueError, match=r"^--ucs: .* has no unit, so it would be .* Pa.*give the unit \(e\.g\. '"):
        parse_quantity(text, "pressure", "--ucs")
    assert parse_quantity(float(text), "pressure") == float(text)
    assert parse_quantity(text + "MPa", "pressure") == pytest.approx(float(text) * 1e6)
    assert parse_quantity(str(BARE_PRESSURE_FLOOR), "pressure") == BARE_PRESSURE_FLOOR
