"""Input checks shared by the physics modules: one clear error that names the field and range."""

from __future__ import annotations

import math

import numpy as np


class InputError(ValueError):
    """A user-supplied value is outside its allowed range (names the field and the range)."""

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r} is not allowed: expected {allowed}")


class InfeasibleDesignError(ValueError):
    """The design routines cannot produce a hull for these free variables."""


class NonFiniteResultError(ValueError):
    """A numerical solver returned NaN or infinite values (e.g. a panel solve on a degenerate
    mesh): reported, never passed on or cached."""


def check_range(
    field: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    unit: str = "",
) -> float:
    """Return ``float(value)`` if it is a finite number inside [low, high], else raise InputError."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "a number") from None
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    # an infinite end is never inside the range of finite values
    bracket = ("[" if low_inclusive and low is not None else "(") + f"{lo}, {hi}" + (
        "]" if high_inclusive and high is not None else ")")
    allowed = f"a finite value in {bracket}" + (f" {unit}" if unit else "")
    if not math.isfinite(number):
        raise InputError(field, value, allowed)
    if low is not None and (number < low or (number == low and not low_inclusive)):
        raise InputError(field, value, allowed)
    if high is not None and (number > high or (number == high and not high_inclusive)):
        raise InputError(field, value, allowed)
    return number


def check_count(field: str, value: object, low: int, high: int) -> int:
    """Return ``value`` if it is a whole number (an int, not a bool) in [low, high], else raise
    InputError (iteration limits and the like)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise InputError(field, value, f"a whole number in [{low}, {high}]")
    return int(value)


def check_seed(value: object, field: str = "seed") -> int:
    """Return a random seed as ``int`` if it is a whole number >= 0, else raise InputError."""
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int beyond any float
        raise InputError(field, value, "a whole number >= 0") from None
    if not math.isfinite(number) or number < 0 or number != int(number):
        raise InputError(field, value, "a whole number >= 0")
    return int(number)
