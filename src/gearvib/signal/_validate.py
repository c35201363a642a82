"""Argument checks shared by the signal-analysis modules (private)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError, check_range


def as_signal(x: Any, name: str = "signal", min_length: int = 2) -> np.ndarray:
    """Return ``x`` as a finite 1-D float array of at least ``min_length`` samples."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, type(x).__name__, "a 1-D array of numbers") from None
    if a.ndim == 2 and 1 in a.shape:
        a = a.ravel()
    if a.ndim != 1:
        raise ParameterError(name, f"array of shape {a.shape}", "a 1-D array (one channel)")
    if a.size < min_length:
        raise ParameterError(name, f"{a.size} samples", f"at least {min_length} samples")
    if not np.all(np.isfinite(a)):
        raise ParameterError(name, "an array with NaN or inf", "finite values")
    return a


def check_fs(fs: Any) -> float:
    """Sampling rate [Hz], strictly positive and finite."""
    return check_range("fs", fs, 0.0, unit="Hz")


def check_teeth(teeth: Any) -> int:
    from ..errors import check_integer

    return check_integer("teeth", teeth, 1)


def check_variances(name: str, values: Any) -> list[float]:
    """A sequence of variances (>= 0, finite), named ``name[i]`` in errors."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ParameterError(name, values, "a sequence of variances (a list, even of one)")
    return [check_range(f"{name}[{i}]", v, 0.0, low_inclusive=True) for i, v in enumerate(values)]
