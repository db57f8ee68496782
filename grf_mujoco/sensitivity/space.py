"""The input space of a sensitivity analysis: which parameters vary, over which ranges.

A :class:`Space` is names, bounds and units, nothing else: SALib's
``problem``.  :func:`model_space` builds one for the GRF models and owns
the default ranges (:func:`default_range`):

* the paper's tested ranges (Andrade et al. 2015): the running speed
  8-24 km/h (``speed``, or ``v0`` in m/s), ka 7.03-18.66 and kk 6.06-13.86
  N·m/rad/kg;
* the sole: its Cole stiffness ``a`` from Andrade et al. 2015 (0.6e6) to
  Liu & Nigg 2000 (1.0e6), the exponents ``b`` and ``d`` between the soft
  and the hard sole (the paper's two soles);
* every other parameter ±30 % around the preset's value, clipped to the
  plausible range of :data:`grf_mujoco.params.PARAMETERS`.

Each range is checked like a ``--set`` value (both ends, and every point
between, are values :func:`~grf_mujoco.params.make_params` accepts, and
plausible unless ``allow_unphysical``), so a sample never fails validation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from grf_mujoco.errors import ParameterError
from grf_mujoco.params import (
    KMH,
    PAPER_KA,
    PAPER_KK,
    PAPER_SPEEDS_KMH,
    PARAMETERS,
    SOLES,
    SPEED,
    Params,
    check_plausible,
    check_used,
    make_params,
    parse_number,
)

SPEED_UNIT = "km/h"
#: the default range of a parameter without a tested one: the preset's value ± this share
SPREAD = 0.30


def _sole_range(index: int) -> tuple[float, float]:
    values = [coefs[index] for soles in SOLES.values() for coefs in soles.values()]
    return (min(values), max(values))


#: ranges the sources tested (user units); the rest: :data:`SPREAD` around the preset
TESTED_RANGES: dict[str, tuple[float, float]] = {
    SPEED: (min(PAPER_SPEEDS_KMH), max(PAPER_SPEEDS_KMH)),
    "v0": (min(PAPER_SPEEDS_KMH) * KMH, max(PAPER_SPEEDS_KMH) * KMH),
    "ka": (min(PAPER_KA), max(PAPER_KA)),
    "kk": (min(PAPER_KK), max(PAPER_KK)),
    "a": _sole_range(1),
    "b": _sole_range(2),
    "d": _sole_range(4),
}


@dataclass(frozen=True)
class Space:
    """Names, bounds (lo < hi) and units of the inputs; uniform over the box."""

    names: tuple[str, ...]
    bounds: tuple[tuple[float, float], ...]
    units: tuple[str, ...]

    def __post_init__(self) -> None:
        if not self.names:
            raise ParameterError("--params: none given")
        if len(set(self.names)) != len(self.names):
            twice = next(n for n in self.names if self.names.count(n) > 1)
            raise ParameterError(f"--params {twice}: given twice")
        if not len(self.names) == len(self.bounds) == len(self.units):
            raise ValueError("Space: names, bounds and units differ in length")

    @property
    def problem(self) -> dict:
        """SALib's problem dictionary."""
        return {
            "num_vars": len(self.names),
            "names": list(self.names),
            "bounds": [list(b) for b in self.bounds],
        }

    def label(self, name: str) -> str:
        """``"ka [N*m/rad/kg]"``."""
        return f"{name} [{self.units[self.names.index(name)]}]"


def unit_of(name: str) -> str:
    """The user unit of a space name (``speed``: km/h)."""
    return SPEED_UNIT if name == SPEED else PARAMETERS[name].unit


def default_range(name: str, *, preset: str, sole: str) -> tuple[float, float]:
    """The default range of ``name`` (user units), see the module docstring."""
    if name in TESTED_RANGES:
        return TESTED_RANGES[name]
    info = PARAMETERS[name]
    value = make_params(preset, sole).user_values()[name]
    if value is None or value == 0:
        raise ParameterError(
            f"--params {name}: its preset value is {value} {info.unit}, so ±30 % "
            f"is no range; give one with --ranges {name}=LO:HI"
        )
    lo, hi = sorted((value * (1 - SPREAD), value * (1 + SPREAD)))
    low, high = info.plausible
    return (max(lo, low), min(hi, high))


def parse_range(text: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LO:HI`` -> (name, (lo, hi)), numbers in the name's unit; one-line errors."""
    name, sep, rest = text.partition("=")
    name = name.strip()
    lo_text, colon, hi_text = rest.partition(":")
    if not sep or not colon or not name:
        raise ParameterError(f"--ranges {text!r}: expected NAME=LO:HI")
    check_name(name)
    unit = unit_of(name)
    return name, (parse_number(name, lo_text, unit), parse_number(name, hi_text, unit))


def check_name(name: str) -> None:
    """A name a space may vary: ``speed`` or a parameter of :data:`PARAMETERS`."""
    if name != SPEED and name not in PARAMETERS:
        raise ParameterError(f"--params {name!r}: unknown; valid: {SPEED} " + " ".join(PARAMETERS))


def model_space(
    names: Sequence[str],
    *,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    model: str = "5dof",
    preset: str,
    sole: str,
    fixed: Mapping[str, float] | None = None,
    speed_kmh: float | None = None,
    allow_unphysical: bool = False,
) -> Space:
    """The checked space of ``names`` for the GRF model (defaults: :func:`default_range`).

    ``ranges``: name -> (lo, hi) in user units, replacing defaults (each name
    must be in ``names``); ``fixed``, ``speed_kmh``: the ``--set`` values and
    speed of the base case, which must not name a varied parameter.
    """
    names = [n.strip() for n in names]
    for name in names:
        check_name(name)
    ranges = dict(ranges or {})
    extra = sorted(set(ranges) - set(names))
    if extra:
        raise ParameterError(f"--ranges {extra[0]}: not among --params ({','.join(names)})")
    _check_base(names, model, fixed or {}, speed_kmh)
    bounds = []
    for name in names:
        lo, hi = ranges[name] if name in ranges else default_range(name, preset=preset, sole=sole)
        _check_bounds(name, lo, hi, preset=preset, sole=sole, allow_unphysical=allow_unphysical)
        bounds.append((float(lo), float(hi)))
    return Space(tuple(names), tuple(bounds), tuple(unit_of(n) for n in names))


def _check_base(
    names: Sequence[str], model: str, fixed: Mapping[str, float], speed_kmh: float | None
) -> None:
    if SPEED in names and "v0" in names:
        raise ParameterError("--params speed and v0: both set the running speed; give one")
    given = set(fixed) | ({SPEED, "v0"} if speed_kmh is not None else set())
    clash = [n for n in names if n in given or (n == SPEED and "v0" in fixed)]
    if clash:
        raise ParameterError(f"--params {clash[0]}: also fixed by --set or --speed; give it once")
    check_used(model, {**({SPEED: speed_kmh} if speed_kmh is not None else {}), **fixed})
    check_used(model, dict.fromkeys(names, "varied (--params)"))


def _check_bounds(
    name: str, lo: float, hi: float, *, preset: str, sole: str, allow_unphysical: bool
) -> None:
    """Both ends valid (and plausible) with the rest at the base: the rules are intervals,
    so every point between is too."""
    where = f"--ranges {name}={lo:g}:{hi:g} {unit_of(name)}"
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ParameterError(f"{where}: the ends must be finite")
    if not lo < hi:
        raise ParameterError(f"{where}: needs LO < HI")
    for end in (lo, hi):
        try:
            p = params_at({name: end}, preset=preset, sole=sole)
            if not allow_unphysical:
                check_plausible(p)
        except ParameterError as exc:
            raise ParameterError(f"{where}: {exc}") from None


def params_at(
    values: Mapping[str, float],
    *,
    preset: str,
    sole: str,
    fixed: Mapping[str, float] | None = None,
    speed_kmh: float | None = None,
) -> Params:
    """The Params of one point of the space (user units; ``speed`` in km/h)."""
    over = dict(fixed or {})
    speed = speed_kmh
    for name, value in values.items():
        if name == SPEED:
            speed = float(value)
        else:
            over[name] = float(value)
    return make_params(preset, sole, speed_kmh=speed, overrides=over)


def params_of_samples(
    space: Space,
    X: np.ndarray,
    *,
    preset: str,
    sole: str,
    fixed: Mapping[str, float] | None = None,
    speed_kmh: float | None = None,
) -> list[Params]:
    """One Params per row of ``X`` (shape (n, len(space.names)), user units)."""
    return [
        params_at(
            dict(zip(space.names, row)), preset=preset, sole=sole, fixed=fixed, speed_kmh=speed_kmh
        )
        for row in np.asarray(X, dtype=float)
    ]
