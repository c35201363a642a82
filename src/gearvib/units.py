"""Quantities with units at the user-facing boundary (CLI flags, TOML configs).

Inside gearvib everything is SI (m, kg, s, N, rad). ``parse_quantity("2mm", "length")`` returns
``0.002``; a bare number is taken as already in SI units of that dimension, except angles, where a
bare number is taken in degrees, and rotational speeds, where it is taken in rpm, as gear
engineers write them (``--speed 1800`` is 1800 rpm).
"""

from __future__ import annotations

import math
import re

from .errors import ParameterError, given_with_unit

__all__ = ["parse_quantity", "UNITS"]

# dimension -> {unit: factor to SI}
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "cm": 1e-2, "in": 0.0254},
    "angle": {"rad": 1.0, "deg": math.pi / 180, "°": math.pi / 180},
    "speed": {"rpm": 2 * math.pi / 60, "rad/s": 1.0, "hz": 2 * math.pi},
    "torque": {"n*m": 1.0, "nm": 1.0, "n.m": 1.0, "n m": 1.0, "kn*m": 1e3},
    "mass": {"kg": 1.0, "g": 1e-3},
    "inertia": {"kg*m^2": 1.0, "kg*m2": 1.0, "kgm2": 1.0, "kg m^2": 1.0},
    "pressure": {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "gpa": 1e9},
    "density": {"kg/m^3": 1.0, "kg/m3": 1.0},
    "time": {"s": 1.0, "ms": 1e-3},
    "frequency": {"hz": 1.0, "khz": 1e3},
    "stiffness": {"n/m": 1.0, "n/um": 1e6, "n/mm": 1e3},
    "damping": {"n*s/m": 1.0, "ns/m": 1.0},
    "none": {"": 1.0},
}

#: Factor to SI of a bare number, where it is not SI: degrees for angles, rpm for speeds.
_BARE = {"angle": math.pi / 180, "speed": 2 * math.pi / 60}

_NUM = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def parse_quantity(value: str | float | int, dimension: str, name: str = "value") -> float:
    """Parse ``value`` (``"1.5mm"``, ``"45deg"``, ``"1800rpm"``, ``3``) into SI units.

    Parameters
    ----------
    value : str or float
        A number, or a number followed by a unit of ``dimension``. A bare number is in the SI
        unit of ``dimension``, except angles (degrees) and rotational speeds (rpm).
    dimension : str
        One of the keys of :data:`UNITS`.
    name : str
        The parameter's name, used in the error message.

    Raises
    ------
    ParameterError
        If the text is not a number with a known unit of that dimension.
    """
    table = UNITS[dimension]
    if isinstance(value, bool):
        raise ParameterError(name, value, f"a number with a unit of {dimension}")
    if isinstance(value, (int, float)):
        return float(value) * _BARE.get(dimension, 1.0)
    m = _NUM.match(str(value))
    if not m:
        units = ", ".join(u for u in table if u)
        raise ParameterError(name, value, f"a number with a unit of {dimension} ({units})")
    number, unit = float(m.group(1)), m.group(2).lower().replace(" ", "") if m.group(2) else ""
    if unit == "":
        return number * _BARE.get(dimension, 1.0)
    norm = {k.replace(" ", ""): f for k, f in table.items()}
    if unit not in norm:
        units = ", ".join(u for u in table if u)
        raise ParameterError(name, value, f"a unit of {dimension} ({units})")
    si = number * norm[unit]
    given_with_unit(si)  # its range error then gets no "a bare number is SI" hint
    return si
