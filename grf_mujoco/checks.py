"""The argument validators, written once: each raises a one-line
:class:`~grf_mujoco.errors.ParameterError` naming the argument, its value and unit.
"""

from __future__ import annotations

import math
from typing import Any, Iterable

from grf_mujoco.errors import ParameterError


def fmt(value: Any) -> str:
    """A value as a message shows it: as typed, but never a number hundreds of digits long."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        return f"{value:.6g}"
    return repr(value) if isinstance(value, str) else str(value)


def check_number(name: str, value: Any, unit: str = "", *, upper: float | None = None) -> float:
    """A real number, finite and > 0 (and <= ``upper`` when given), as float."""
    unit_text = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{name} = {fmt(value)}{unit_text}: must be a number")
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} = {fmt(value)}{unit_text}: must be finite and > 0")
    if upper is not None and value > upper:
        raise ParameterError(f"{name} = {fmt(value)}{unit_text}: must be <= {upper:g}{unit_text}")
    return float(value)


check_positive = check_number  # the common case reads better under this name


def check_choice(name: str, value: Any, valid: Iterable[str]) -> str:
    """One of ``valid``, or an error listing them."""
    valid = tuple(valid)
    if value not in valid:
        raise ParameterError(f"{name} = {fmt(value)}: unknown; valid: {', '.join(valid)}")
    return value
