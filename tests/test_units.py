"""Quantities with units at the user-facing boundary."""

from __future__ import annotations

import math

import pytest

from gearvib.errors import ParameterError
from gearvib.units import parse_quantity


@pytest.mark.parametrize(
    ("text", "dimension", "si"),
    [
        ("2mm", "length", 2e-3),
        ("20 um", "length", 20e-6),
        (0.02, "length", 0.02),
        ("45deg", "angle", math.radians(45)),
        ("45", "angle", math.radians(45)),  # bare angles are degrees
        (20, "angle", math.radians(20)),
        ("1800rpm", "speed", 60 * math.pi),
        ("1800", "speed", 60 * math.pi),  # bare speeds are rpm
        (1800, "speed", 60 * math.pi),
        ("30Hz", "speed", 60 * math.pi),
        ("188.5rad/s", "speed", 188.5),
        ("20N*m", "torque", 20.0),
        ("51.2kHz", "frequency", 51_200.0),
        ("1e-5s", "time", 1e-5),
        ("5ms", "time", 5e-3),
    ],
)
def test_quantities_in_si(text, dimension, si):
    assert parse_quantity(text, dimension) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "dimension"), [("2kg", "length"), ("fast", "speed"), (True, "time")]
)
def test_bad_quantities_name_the_parameter_and_the_units(text, dimension):
    with pytest.raises(ParameterError, match="--thing") as info:
        parse_quantity(text, dimension, "--thing")
    assert dimension in str(info.value)
