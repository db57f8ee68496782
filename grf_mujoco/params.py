"""Parameters: the presets, the soles, user overrides and the touchdown state.

Everything here is SI (m, kg, s, N, rad).  Degrees, degrees per second and
km/h exist only at the edges: :func:`make_params` converts the user-facing
units of :data:`PARAMETERS` once, on the way in.  The presets are the single
definition of every default; the MJCF files in ``models/`` are generated from
them (:mod:`grf_mujoco.model`) and a test checks the two against each other.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from grf_mujoco.checks import fmt
from grf_mujoco.errors import ParameterError

KMH = 1.0 / 3.6  # m/s per km/h
DEG = math.pi / 180.0  # rad per degree


@dataclass(frozen=True)
class ParamInfo:
    """How one parameter is written by users and checked on the way in."""

    unit: str  # the unit users write (CLI --set, Python overrides)
    to_si: float  # multiply a user value by this to get SI
    rule: str  # "positive", "nonnegative", "any", "angle", "exponent"
    description: str
    plausible: tuple[float, float]  # user units, inclusive: a running human's bounds


PARAMETERS: dict[str, ParamInfo] = {
    "m1": ParamInfo("kg", 1.0, "positive", "rigid lower-body (foot) mass", (0.1, 150)),
    "m2": ParamInfo("kg", 1.0, "positive", "wobbling lower-body (shank) mass", (0.1, 150)),
    "m3": ParamInfo("kg", 1.0, "positive", "rigid upper-body mass", (0.1, 150)),
    "m4": ParamInfo("kg", 1.0, "positive", "wobbling upper-body mass", (0.1, 150)),
    "I_shank": ParamInfo(
        "kg*m^2", 1.0, "positive", "leg rotational inertia about the foot hinge (5-DOF)", (0.001, 5)
    ),
    "R2": ParamInfo("m", 1.0, "positive", "hinge to m2 along the leg (5-DOF)", (0.01, 1.5)),
    "R3": ParamInfo("m", 1.0, "positive", "hinge to m3, i.e. ankle to hip (5-DOF)", (0.1, 1.5)),
    "R4": ParamInfo("m", 1.0, "nonnegative", "m3 to m4 along the leg (5-DOF)", (0, 1.0)),
    "k1": ParamInfo("N/m", 1.0, "nonnegative", "leg spring, m1-m3", (0, 1e6)),
    "k2": ParamInfo("N/m", 1.0, "nonnegative", "spring m1-m2", (0, 1e6)),
    "k3": ParamInfo("N/m", 1.0, "nonnegative", "spring m2-m3 (no damper)", (0, 1e6)),
    "k4": ParamInfo("N/m", 1.0, "nonnegative", "spring m3-m4 (parallel to k5)", (0, 1e6)),
    "k5": ParamInfo("N/m", 1.0, "nonnegative", "spring m3-m4 (parallel to k4)", (0, 1e6)),
    "c1": ParamInfo("N*s/m", 1.0, "nonnegative", "damper m1-m3", (0, 2e4)),
    "c2": ParamInfo("N*s/m", 1.0, "nonnegative", "damper m1-m2", (0, 2e4)),
    "c4": ParamInfo("N*s/m", 1.0, "nonnegative", "damper m3-m4", (0, 2e4)),
    "ka": ParamInfo(
        "N*m/rad/kg",
        1.0,
        "nonnegative",
        "ankle torsional stiffness per kg body mass (5-DOF)",
        (0, 60),
    ),
    "kk": ParamInfo(
        "N*m/rad/kg",
        1.0,
        "nonnegative",
        "knee torsional stiffness per kg body mass (5-DOF)",
        (0, 60),
    ),
    "Ac": ParamInfo("1", 1.0, "positive", "Cole contact-area factor", (0.1, 20)),
    "a": ParamInfo("N/m^b", 1.0, "nonnegative", "Cole stiffness coefficient", (1e3, 1e8)),
    "b": ParamInfo("1", 1.0, "exponent", "Cole stiffness exponent", (0.5, 3)),
    "c": ParamInfo("N/(m^d*(m/s)^e)", 1.0, "nonnegative", "Cole damping coefficient", (0, 1e7)),
    "d": ParamInfo("1", 1.0, "exponent", "Cole damping penetration exponent", (0.1, 3)),
    "e": ParamInfo("1", 1.0, "exponent", "Cole damping velocity exponent", (0.1, 3)),
    "v1": ParamInfo("m/s", 1.0, "downward", "vertical velocity of m1 at touchdown", (-8, 0)),
    "v2": ParamInfo("m/s", 1.0, "any", "vertical velocity of m2 at touchdown", (-8, 8)),
    "v3": ParamInfo("m/s", 1.0, "any", "vertical velocity of m3 at touchdown", (-8, 8)),
    "v4": ParamInfo("m/s", 1.0, "any", "vertical velocity of m4 at touchdown", (-8, 8)),
    "theta0": ParamInfo(
        "deg", DEG, "angle", "leg angle from vertical at touchdown (5-DOF)", (-80, 80)
    ),
    "omega0": ParamInfo(
        "deg/s", DEG, "any", "leg angular velocity at touchdown (5-DOF)", (-1500, 1500)
    ),
    "v0": ParamInfo(
        "m/s", 1.0, "positive", "running speed; sets omega0 = -v0/R3 (5-DOF)", (0, 12.5)
    ),
    "g": ParamInfo("m/s^2", 1.0, "positive", "gravitational acceleration", (1, 25)),
}

BODY_MASS_KG = (20.0, 250.0)  # m1 + m2 + m3 + m4, plausible for a running human
MAX_THETA0 = 80.0 * DEG  # beyond this the leg is nearly horizontal at touchdown
MAX_EXPONENT = 5.0  # Cole exponents: fitted values are 0.7-1.6; 5 is generous


@dataclass(frozen=True)
class Params:
    """One complete, validated parameter set (SI units throughout).

    ``omega0`` is the leg's angular velocity at touchdown in rad/s; when it is
    ``None`` it follows from the running speed, ``-v0 / R3`` (see
    :attr:`omega0_effective`).  ``theta0`` is in rad.
    """

    m1: float
    m2: float
    m3: float
    m4: float
    I_shank: float
    R2: float
    R3: float
    R4: float
    k1: float
    k2: float
    k3: float
    k4: float
    k5: float
    c1: float
    c2: float
    c4: float
    ka: float
    kk: float
    Ac: float
    a: float
    b: float
    c: float
    d: float
    e: float
    v1: float
    v2: float
    v3: float
    v4: float
    theta0: float
    omega0: float | None
    v0: float | None
    g: float
    preset: str = "custom"
    sole: str = "custom"

    def __post_init__(self) -> None:
        for name in PARAMETERS:
            value = getattr(self, name)
            if value is None and name in ("omega0", "v0"):
                continue
            _check_value(name, value, si=True)
        if self.omega0 is None and self.v0 is None:
            raise ParameterError("omega0 = None deg/s and v0 = None m/s: give one of them")

    # ---- derived quantities (defined once, here) -------------------------
    @property
    def body_mass(self) -> float:
        """m1 + m2 + m3 + m4 in kg."""
        return self.m1 + self.m2 + self.m3 + self.m4

    @property
    def body_weight(self) -> float:
        """BW = (m1 + m2 + m3 + m4)·g in N."""
        return self.body_mass * self.g

    @property
    def k_theta(self) -> float:
        """Absolute torsional stiffness (ka + kk)·M in N·m/rad."""
        return (self.ka + self.kk) * self.body_mass

    @property
    def k45(self) -> float:
        """k4 and k5 act in parallel between m3 and m4."""
        return self.k4 + self.k5

    @property
    def omega0_effective(self) -> float:
        """Touchdown angular velocity (rad/s): explicit omega0, else -v0/R3."""
        if self.omega0 is not None:
            return self.omega0
        return -self.v0 / self.R3

    @property
    def cole(self) -> tuple[float, float, float, float, float, float]:
        """(Ac, a, b, c, d, e) in the order :func:`grf_mujoco.ground.cole_force` takes."""
        return (self.Ac, self.a, self.b, self.c, self.d, self.e)

    def replace(self, **si_values: Any) -> Params:
        """A copy with fields replaced, values in SI (rad, rad/s)."""
        return dataclasses.replace(self, **si_values)

    def changed(self) -> dict[str, float | None]:
        """The parameters (user units) that differ from the preset and sole this set names.

        Empty for a preset run; every parameter when the preset is not a
        built-in one (e.g. read from an MJCF file).
        """
        mine = self.user_values()
        if self.preset not in PRESETS or self.sole not in SOLES[self.preset]:
            return mine
        base = make_params(self.preset, self.sole).user_values()
        return {k: v for k, v in mine.items() if v != base[k]}

    def user_values(self) -> dict[str, float | None]:
        """Every parameter in the units users write (deg, deg/s, ...)."""
        out: dict[str, float | None] = {}
        for name, info in PARAMETERS.items():
            value = getattr(self, name)
            out[name] = None if value is None else value / info.to_si
        return out


def _check_value(name: str, value: Any, *, si: bool) -> None:
    """Raise ParameterError naming ``name``, its value and unit if it is not allowed."""
    info = PARAMETERS[name]
    if isinstance(value, int) and not isinstance(value, bool):
        try:
            float(value)
        except OverflowError:  # e.g. 10**400: an exact int no double holds
            raise ParameterError(
                f"{name} = {fmt(value)} {info.unit}: overflows double precision"
            ) from None
    shown = value if not si or not isinstance(value, (int, float)) else value / info.to_si
    where = f"{name} = {shown} {info.unit}"
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(f"{where}: must be a number")
    if not math.isfinite(value):
        raise ParameterError(f"{where}: must be finite")
    rule = info.rule
    if rule == "positive" and not value > 0:
        raise ParameterError(f"{where}: must be > 0")
    if rule == "nonnegative" and value < 0:
        raise ParameterError(f"{where}: must be >= 0")
    if rule == "downward" and not value < 0:
        raise ParameterError(f"{where}: must be < 0 (the foot moves down at touchdown)")
    if rule == "exponent" and not 0 < value <= MAX_EXPONENT:
        raise ParameterError(
            f"{where}: must be in (0, {MAX_EXPONENT:g}] (the Cole law needs F -> 0 at contact)"
        )
    if rule == "angle":
        limit = MAX_THETA0 if si else MAX_THETA0 / info.to_si
        if abs(value) > limit:
            raise ParameterError(f"{where}: must be within +-{MAX_THETA0 / DEG:g} deg")


# ---- presets -----------------------------------------------------------------

#: Cole (1995) coefficients per preset and sole: (Ac, a, b, c, d, e).
SOLES: dict[str, dict[str, tuple[float, ...]]] = {
    # Andrade et al. (2015) Table 1, a = 0.6e6 for both soles
    "andrade2015": {
        "soft": (2.0, 0.6e6, 1.56, 2.0e4, 0.73, 1.0),
        "hard": (2.0, 0.6e6, 1.38, 2.0e4, 0.75, 1.0),
    },
    # Liu & Nigg (2000) Table 2: same exponents, a = 1.0e6
    "liu_nigg2000": {
        "soft": (2.0, 1.0e6, 1.56, 2.0e4, 0.73, 1.0),
        "hard": (2.0, 1.0e6, 1.38, 2.0e4, 0.75, 1.0),
    },
}

_COMMON = dict(
    m1=6.15,
    m2=6.0,
    m3=12.58,
    m4=50.34,  # Liu & Nigg (2000) Table 1; Andrade et al. (2015) Table 2
    I_shank=0.2488,  # Andrade et al. (2015) Table 2
    R2=0.25,
    R3=0.85,
    R4=0.0,  # model-spec.md: Winter / de Leva for 75 kg, 1.78 m
    c1=300.0,
    c2=650.0,
    c4=1900.0,
    theta0=15.0 * DEG,
    omega0=-150.0 * DEG,
    v0=None,  # Andrade et al. (2015) Table 3
    ka=11.54,
    kk=8.46,  # middle of the ranges Andrade et al. (2015) tested (Mauroy et al. 2014)
    g=9.81,
)

PRESETS: dict[str, dict[str, float | None]] = {
    # Andrade et al. (2015) Tables 1-3 as printed (its stiffness list looks shifted by one
    # place against Liu & Nigg 2000; kept as printed, see models/README.md)
    "andrade2015": dict(
        _COMMON,
        k1=6000.0,
        k2=10000.0,
        k3=10000.0,
        k4=18000.0,
        k5=0.0,
        v1=-0.96,
        v2=-0.96,
        v3=-2.0,
        v4=-2.0,
    ),
    # Liu & Nigg (2000) Tables 1-2, all touchdown velocities -0.6 m/s
    "liu_nigg2000": dict(
        _COMMON,
        k1=6000.0,
        k2=6000.0,
        k3=10000.0,
        k4=10000.0,
        k5=18000.0,
        v1=-0.6,
        v2=-0.6,
        v3=-0.6,
        v4=-0.6,
    ),
}

DEFAULT_PRESET = "andrade2015"
DEFAULT_SOLE = "soft"
DEFAULT_T_MAX = 0.4  # s: end of a run without liftoff (every engine)
PAPER_SPEEDS_KMH = (8.0, 12.0, 16.0, 20.0, 24.0)
PAPER_KA = (7.03, 11.54, 18.66)  # N·m/rad/kg
PAPER_KK = (6.06, 8.46, 13.86)  # N·m/rad/kg


def _check_choice(kind: str, value: str, valid) -> None:
    if value not in valid:
        raise ParameterError(f"{kind} = {value!r}: unknown; valid: {', '.join(valid)}")


def make_params(
    preset: str = DEFAULT_PRESET,
    sole: str = DEFAULT_SOLE,
    *,
    speed_kmh: float | None = None,
    overrides: Mapping[str, float] | None = None,
    **kw_overrides: float,
) -> Params:
    """Build a validated :class:`Params` from a preset, a sole and overrides.

    Args:
      preset: ``"andrade2015"`` (default) or ``"liu_nigg2000"``.
      sole: ``"soft"`` or ``"hard"``: selects the Cole coefficients.
      speed_kmh: running speed in km/h; sets ``v0`` and with it ω0 = −v0/R3
        unless ``omega0`` is given explicitly.
      overrides, **kw_overrides: parameter values in the units of
        :data:`PARAMETERS` (``theta0`` in degrees, ``omega0`` in deg/s, ``v0``
        in m/s, the rest SI).  An explicit ``omega0`` wins over ``v0``.

    Raises:
      ParameterError: an unknown preset, sole or name, or a bad value.
    """
    _check_choice("preset", preset, PRESETS)
    _check_choice("sole", sole, SOLES[preset])
    user = dict(overrides or {})
    user.update(kw_overrides)
    if speed_kmh is not None:
        if "v0" in user:
            raise ParameterError("speed and v0 both given: give the running speed once")
        _check_speed(speed_kmh)
        user["v0"] = speed_kmh * KMH
    values: dict[str, Any] = dict(PRESETS[preset])
    values.update(zip(("Ac", "a", "b", "c", "d", "e"), SOLES[preset][sole]))
    for name, value in user.items():
        if name not in PARAMETERS:
            raise ParameterError(f"{name!r}: unknown parameter; valid: {' '.join(PARAMETERS)}")
        _check_value(name, value, si=False)
        values[name] = float(value) * PARAMETERS[name].to_si
    if "v0" in user and "omega0" not in user:
        values["omega0"] = None  # the speed now sets the touchdown rotation
    return Params(**values, preset=preset, sole=sole)


def _check_speed(speed_kmh: Any) -> None:
    if isinstance(speed_kmh, bool) or not isinstance(speed_kmh, (int, float)):
        raise ParameterError(f"speed = {speed_kmh!r} km/h: must be a number")
    if not (math.isfinite(speed_kmh) and speed_kmh > 0):
        raise ParameterError(f"speed = {speed_kmh} km/h: must be finite and > 0")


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


def parse_assignments(texts) -> dict[str, float]:
    """Parse repeated ``NAME=VALUE`` texts; a name given twice is an error, not a silent override."""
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


# ---- touchdown state -----------------------------------------------------------


def touchdown_velocities(params: Params, kind: str) -> np.ndarray:
    """Generalized velocities at touchdown from the vertical velocities v1..v4.

    Returns shape (nv,): (ẋ1, ṙ2, ṙ3, ṙ4) for ``"4dof"`` and
    (ẋ1, θ̇, ṙ2, ṙ3, ṙ4) for ``"5dof"``.  A mass at distance ρ along the leg
    moves vertically at ẋ1 + ρ̇·cosθ − ρ·θ̇·sinθ; solving that for ρ̇ at
    (θ0, ω0) gives the slide rates (model-spec.md, "Touchdown state").
    """
    p = params
    if kind == "4dof":
        return np.array([p.v1, p.v2 - p.v1, p.v3 - p.v1, p.v4 - p.v3])
    if kind != "5dof":
        raise ParameterError(f"model = {kind!r}: unknown; valid: 4dof, 5dof")
    th, om = p.theta0, p.omega0_effective
    cos, sin = math.cos(th), math.sin(th)

    def rho_dot(v: float, rho: float) -> float:
        return (v - p.v1 + rho * om * sin) / cos

    rho2 = rho_dot(p.v2, p.R2)
    rho3 = rho_dot(p.v3, p.R3)
    rho4 = rho_dot(p.v4, p.R3 + p.R4)
    return np.array([p.v1, om, rho2, rho3, rho4 - rho3])


def touchdown_positions(params: Params, kind: str) -> np.ndarray:
    """Generalized positions at touchdown: all zero except θ = θ0 (5-DOF)."""
    if kind == "4dof":
        return np.zeros(4)
    return np.array([0.0, params.theta0, 0.0, 0.0, 0.0])


#: inputs that act only through the 5-DOF model's leg rotation (the 4-DOF model ignores them)
LEG_ROTATION_INPUTS = ("v0", "omega0", "theta0")


def refuse_leg_rotation(
    speed_kmh: float | None,
    overrides: Mapping[str, float],
    *,
    speed_as: Callable[[float], str],
    value_as: Callable[[str, float], str],
    instead: str,
) -> None:
    """Refuse, for the 4-DOF model, a speed or leg input it has no rotation to take (one line).

    ``speed_as``, ``value_as``: how the caller's user names the input (``--speed``, a field);
    ``instead``: what to do.
    """
    given = [speed_as(speed_kmh)] if speed_kmh is not None else []
    given += [value_as(n, overrides[n]) for n in LEG_ROTATION_INPUTS if n in overrides]
    if given:
        raise ParameterError(
            f"{given[0]}: the 4-DOF model has no leg rotation, so it would be "
            "ignored (the speed sets the 5-DOF leg's angular velocity at "
            f"touchdown); {instead}"
        )


def check_plausible(params: Params) -> None:
    """Refuse a parameter set outside a running human's bounds (``PARAMETERS[...].plausible``).

    The hard rules (finite, signs, exponents) hold for every Params; these
    ranges are looser physics: a set outside them may run but describes no
    runner, so simulate() refuses it unless called with ``allow_unphysical=True``
    (CLI ``--allow-unphysical``).
    """
    hint = "(allow_unphysical=True / --allow-unphysical runs it anyway)"
    for name, value in params.user_values().items():
        lo, hi = PARAMETERS[name].plausible
        if value is not None and not lo <= value <= hi:
            unit = PARAMETERS[name].unit
            raise ParameterError(
                f"{name} = {value:.6g} {unit}: outside the plausible range "
                f"{lo:g}..{hi:g} {unit} {hint}"
            )
    lo, hi = BODY_MASS_KG
    if not lo <= params.body_mass <= hi:
        raise ParameterError(
            f"m1 + m2 + m3 + m4 = {params.body_mass:.6g} kg: outside the "
            f"plausible body mass {lo:g}..{hi:g} kg {hint}"
        )
