"""Errors and warnings raised by gearvib.

Every wrong parameter raises :class:`ParameterError`, a ``ValueError`` whose message names the
parameter, the value given and the allowed range, so that the CLI can print it as one line.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from typing import Any

__all__ = [
    "GearvibError",
    "ParameterError",
    "FittedRangeWarning",
    "check_range",
    "given_with_unit",
    "values_with_units",
    "check_integer",
]


class GearvibError(Exception):
    """Base class of gearvib's own errors."""


class ParameterError(GearvibError, ValueError):
    """A parameter is outside its allowed range.

    Parameters
    ----------
    name : str
        The parameter's name, as the user wrote it (``"pinion.teeth"``, ``"face_width"``).
    value : object
        The value given.
    allowed : str
        The allowed range or set, in words (``"an integer >= 5"``, ``"(0, 45) deg"``).
    """

    def __init__(self, name: str, value: Any, allowed: str):
        self.name = name
        self.value = value
        self.allowed = allowed
        shown = name if str(name).isprintable() else str(name).encode("unicode_escape").decode()
        super().__init__(f"{shown} = {value!r} is not allowed: expected {allowed}")


class FittedRangeWarning(UserWarning):
    """A fitted formula is used outside the range of arguments it was fitted on."""


#: SI values that the user wrote with a unit (``"100mm"``) while reading a command line or a
#: configuration (:func:`values_with_units`): a range error on one of them gets no hint that a
#: bare number is SI. None outside such a reading (the API: every number is SI).
_WITH_UNITS: contextvars.ContextVar[set | None] = contextvars.ContextVar("with_units", default=None)


@contextlib.contextmanager
def values_with_units():
    """While reading user input with units: remember which values came with one.

    Yields
    ------
    None
    """
    if _WITH_UNITS.get() is not None:  # already reading: the same record of values
        yield
        return
    token = _WITH_UNITS.set(set())
    try:
        yield
    finally:
        _WITH_UNITS.reset(token)


def given_with_unit(value: float) -> None:
    """Note that ``value`` [SI] was written by the user with its unit (by
    :func:`gearvib.units.parse_quantity`), so that its range error gives no SI hint.

    Parameters
    ----------
    value : float
        The value [SI units].
    """
    seen = _WITH_UNITS.get()
    if seen is not None:
        seen.add(float(value))


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:g}"


def check_range(
    name: str,
    value: Any,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_inclusive: bool = False,
    high_inclusive: bool = False,
    unit: str = "",
    scale: float = 1.0,
) -> float:
    """Return ``float(value)`` if it lies in the interval, else raise :class:`ParameterError`.

    ``scale`` converts the SI value to the unit shown in the message (``1e3`` for mm).

    Parameters
    ----------
    name : str
        The parameter's name, as the user wrote it, for the message (``"pinion.module"``).
    value : object
        The value to check: a real number in SI units (not a string, a bool or None).
    low, high : float
        The bounds of the interval, in the units of ``value`` (SI); open unless
        ``low_inclusive`` or ``high_inclusive``, and unbounded by default.
    low_inclusive, high_inclusive : bool
        Whether ``low`` and ``high`` belong to the interval.
    unit : str
        The unit shown in the message after the scaled bounds (``"mm"``); empty for none.
    scale : float
        Factor from the SI value and bounds to ``unit`` in the message (``1e3`` for mm).

    Returns
    -------
    float
        ``value`` as a float.

    Raises
    ------
    ParameterError
        If ``value`` is not a finite number inside the interval.
    """
    if isinstance(value, (str, bytes, bool)) or value is None:
        raise ParameterError(name, value, "a number (SI units)")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a number (SI units)") from None
    ok = math.isfinite(v)
    if ok:
        ok = (v >= low if low_inclusive else v > low) and (
            v <= high if high_inclusive else v < high
        )
    if not ok:
        lo = "[" if low_inclusive else "("
        hi = "]" if high_inclusive else ")"
        shown = v * scale if math.isfinite(v) else v
        u = f" {unit}" if unit else ""
        allowed = f"a value in {lo}{_fmt(low * scale)}, {_fmt(high * scale)}{hi}{u}"
        if scale != 1.0 and unit and math.isfinite(v) and v not in (_WITH_UNITS.get() or ()):
            # the value is in range as a number of the shown unit: given in that unit, not SI
            as_shown = (v >= low * scale if low_inclusive else v > low * scale) and (
                v <= high * scale if high_inclusive else v < high * scale
            )
            if as_shown:
                allowed += f" (a bare number is in SI units: {v:g} {unit} is {v / scale:.6g})"
        raise ParameterError(name, float(f"{shown:.6g}"), allowed)
    return v


def check_integer(name: str, value: Any, low: int, high: int | None = None) -> int:
    """Return ``value`` as an int if it is an integer in ``[low, high]``.

    Parameters
    ----------
    name : str
        The parameter's name, as the user wrote it, for the message (``"pinion.teeth"``).
    value : object
        The value to check: an int, an integral float (``5.0``) or an object with
        ``__index__`` (not a bool).
    low : int
        The smallest value allowed.
    high : int or None
        The largest value allowed; ``None`` for no upper bound.

    Returns
    -------
    int
        ``value`` as an int.

    Raises
    ------
    ParameterError
        If ``value`` is not an integer in ``[low, high]``.
    """
    allowed = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
    if isinstance(value, bool):
        raise ParameterError(name, value, allowed)
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int) and not (hasattr(value, "__index__")):
        raise ParameterError(name, value, allowed)
    v = int(value)
    if v < low or (high is not None and v > high):
        raise ParameterError(name, value, allowed)
    return v
