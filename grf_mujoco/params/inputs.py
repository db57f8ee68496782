"""Inputs as users give them: ``NAME=VALUE`` texts, and the names a model does not use."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

from grf_mujoco.errors import ParameterError
from grf_mujoco.params.table import FIVE_DOF_ONLY, PARAMETERS


def parse_assignment(text: str) -> tuple[str, float]:
    """Parse a CLI ``NAME=VALUE`` into (name, float), with a one-line error."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise ParameterError(f"--set {text!r}: expected NAME=VALUE")
    if name not in PARAMETERS:
        raise ParameterError(f"{name!r}: unknown parameter; valid: {' '.join(PARAMETERS)}")
    return name, parse_number(name, value, PARAMETERS[name].unit)


def parse_number(name: str, text: str, unit: str) -> float:
    """A number as typed, or a one-line error naming it: not a number, overflow, underflow."""
    try:
        number = float(text)
    except ValueError:
        raise ParameterError(f"{name} = {text.strip()!r} {unit}: not a number") from None
    if math.isinf(number) and "inf" not in text.lower():
        raise ParameterError(f"{name} = {text.strip()} {unit}: overflows double precision")
    if number == 0.0 and any(ch in "123456789" for ch in text.lower().partition("e")[0]):
        raise ParameterError(f"{name} = {text.strip()} {unit}: underflows to 0 in double precision")
    return number


def parse_assignments(texts: Iterable[str]) -> dict[str, float]:
    """Parse repeated ``NAME=VALUE`` texts; a name given twice is an error, not an override."""
    out: dict[str, float] = {}
    for text in texts:
        name, number = parse_assignment(text)
        if name in out:
            raise ParameterError(
                f"--set {name}: given twice ({out[name]:g} and {number:g}); "
                "give each parameter once"
            )
        out[name] = number
    return out


SPEED = "speed"  # the running speed as users give it (km/h): it sets v0
#: model -> the names it does not use (an MJCF file's model: none, it holds its own values)
UNUSED: dict[str, tuple[str, ...]] = {"4dof": (SPEED, *FIVE_DOF_ONLY), "5dof": ()}
#: what the 4-DOF model lacks, so that it has no use for a name (default: leg rotation)
_LACKS = {
    "I_shank": "has no leg hinge",
    "ka": "has no ankle spring",
    "kk": "has no knee spring",
    "R2": "has its masses on one vertical line (no leg lengths)",
    "R3": "has its masses on one vertical line (no leg lengths)",
    "R4": "has its masses on one vertical line (no leg lengths)",
    SPEED: "has no leg rotation (the speed sets the 5-DOF leg's turning rate at touchdown)",
    "v0": "has no leg rotation (the speed sets the 5-DOF leg's turning rate at touchdown)",
}


def check_used(model: str, given: Mapping[str, Any]) -> None:
    """Refuse an input ``model`` does not use, in one line naming it, its value and unit.

    The 4-DOF model would silently ignore the running speed, the touchdown leg
    angle and rotation, the hinge springs, the leg's inertia and lengths
    (:data:`UNUSED`); every command resolves its user inputs through this.

    Args:
      model: ``"4dof"``, ``"5dof"`` or an MJCF path (nothing refused: its file holds its values).
      given: name -> value as the user gave it: a name of ``PARAMETERS`` in its
        unit, ``speed`` in km/h; a text value (a range, ``"free"``) is shown as is.
    """
    unused = [n for n in given if n in UNUSED.get(model, ())]
    if not unused:
        return
    name, value = unused[0], given[unused[0]]
    unit = "km/h" if name == SPEED else PARAMETERS[name].unit
    shown = f"{value:g} {unit}" if isinstance(value, (int, float)) else f"{value}"
    lacks = _LACKS.get(name, "has no leg rotation")
    raise ParameterError(
        f"{name} = {shown}: the {model[0]}-DOF model {lacks}, so it does not use {name} "
        "(it would be ignored); use the 5-DOF model, or drop it"
    )
