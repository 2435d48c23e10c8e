"""Checks of scalar arguments shared by every layer.

A bool is not a number here (``E=True`` is a slip, not 1.0) and neither is
a string (``dmax="3.5"``): both are refused with the argument's name.
"""

from __future__ import annotations

from numbers import Integral, Real
from typing import Any

import numpy as np


def real_number(value: Any, name: str) -> float:
    """``value`` as a float; ValueError naming ``name`` for a bool, a
    string, or anything that is not a real scalar."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (Real, np.ndarray)) \
            or (isinstance(value, np.ndarray) and (value.ndim != 0 or value.dtype.kind
                                                    not in "iuf")):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    return float(value)


def positive_number(value: Any, name: str) -> float:
    """``value`` as a finite float > 0 (see :func:`real_number`)."""
    v = real_number(value, name)
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a positive number, got {v}")
    return v


def positive_integer(value: Any, name: str) -> int:
    """``value`` as an int >= 1: an integer, or a float equal to one; not a
    bool or a string."""
    ok = not isinstance(value, (bool, np.bool_)) and isinstance(value, (Integral, Real)) \
        and np.isfinite(value) and int(value) == value and value >= 1
    if not ok:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)
