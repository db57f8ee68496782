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


def check_flag(name: str, value: Any, *, optional: bool = False) -> None:
    """A bool (or None when ``optional``): ``clamp="no"`` must not read as True."""
    if not (isinstance(value, bool) or (optional and value is None)):
        raise TypeError(f"{name} = {fmt(value)}: must be True or False" + (" (or None)" if optional else ""))


def check_run_types(params: Any, model: Any, *, clamp: Any, stop_at_liftoff: Any,
                    allow_unphysical: Any) -> None:
    """The types of simulate()'s arguments, each named when wrong (values are checked later)."""
    from pathlib import Path

    import mujoco

    from grf_mujoco.params import Params

    if params is not None and not isinstance(params, Params):
        raise TypeError(f"params = {fmt(params)[:80]}: must be a Params (grf_mujoco.make_params) "
                        "or None")
    if not isinstance(model, (str, Path, mujoco.MjModel)):
        raise TypeError(f"model = {fmt(model)[:80]}: must be '4dof', '5dof', an MJCF path or an "
                        "MjModel")
    check_flag("clamp", clamp, optional=True)
    check_flag("stop_at_liftoff", stop_at_liftoff)
    check_flag("allow_unphysical", allow_unphysical)
