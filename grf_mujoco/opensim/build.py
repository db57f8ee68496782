"""The two mechanisms as OpenSim models, and their parameters read back from one.

The same mechanism as :mod:`grf_mujoco.model.build`, in OpenSim's frame
(X forward, Y up, Z to the runner's right; MuJoCo's x, z, −y):

* ``foot`` on a ``SliderJoint`` ``x1_slider`` (coordinate ``x1``) along ground Y;
* 5-DOF: ``leg`` on a ``PinJoint`` ``theta_pin`` about +Z at the foot (coordinate
  ``theta``): the leg's Y axis is then e(θ) = (−sin θ, cos θ), no sign change;
* ``shank_wobble`` (``r2``) and ``upper_rigid`` (``r3``) on sliders R2, R3 up the
  leg's (4-DOF: the foot's) Y axis, ``upper_wobble`` (``r4``) R4 above
  ``upper_rigid``.  A slider moves along its frames' X axis, so both its
  frames are turned +90° about Z: it moves along the parent's Y and the child
  keeps the parent's orientation.

Forces: ``SpringGeneralizedForce`` ``k1`` (on r3, viscosity c1), ``k2`` (r2, c2),
``k4`` (r4, c4), ``k5`` (r4) and, 5-DOF, ``ka`` and ``kk`` (θ, stiffness ka·M and
kk·M: ankle and knee in parallel); ``k3`` a ``BushingForce`` between frames on
m2 and m3 that coincide at touchdown, stiff along the leg only (its
deflection is r3 − r2, its line of action the leg axis through the hinge, so it
is exactly ½k3(r3 − r2)²); the Cole force ``cole_ground``, an
``ExpressionBasedCoordinateForce`` on x1 (:func:`cole_expression`).  The
touchdown state is the coordinates' default values and speeds.

OpenSim resets the inertia of a body without mass, so the leg gets a tiny
mass at the hinge, taken off the foot (both move alike), as in the MJCF.  The
parameters the mechanism does not hold (the preset and sole names, the
running speed behind ω0, and the 4-DOF's unused leg parameters) are kept as
one JSON line in the model's ``credits``; :func:`params_from_osim` reads the
mechanism's own values first and takes only those from it.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

from grf_mujoco.errors import ParameterError
from grf_mujoco.model import JOINTS, check_kind
from grf_mujoco.model.build import TITLES
from grf_mujoco.params import Params, touchdown_positions, touchdown_velocities
from grf_mujoco.version import __version__

EPS_MASS = 1e-6  # kg: the leg's mass at the hinge (see the module docstring)
FOOT = "foot"
POINT_BODIES = ("shank_wobble", "upper_rigid", "upper_wobble")  # m2, m3, m4
COLE_FORCE = "cole_ground"
K3_FORCE = "k3"
#: SpringGeneralizedForce name -> (coordinate, stiffness field, viscosity field or None)
SPRINGS = {
    "k1": ("r3", "k1", "c1"),
    "k2": ("r2", "k2", "c2"),
    "k4": ("r4", "k4", "c4"),
    "k5": ("r4", "k5", None),
    "ka": ("theta", "ka", None),
    "kk": ("theta", "kk", None),
}
RECORD_KEY = "grf_mujoco parameters: "
_NUMBER = r"([-+0-9.eE]+|inf|nan)"


def joint_name(coord: str) -> str:
    """The OpenSim joint that carries ``coord``: ``theta_pin``, else ``<coord>_slider``."""
    return "theta_pin" if coord == "theta" else f"{coord}_slider"


def opensim_module():
    """The ``opensim`` module, or a one-line ParameterError saying how to install it."""
    try:
        import opensim
    except ImportError as exc:
        raise ParameterError(
            f"OpenSim is not installed ({exc}): pip install "
            "'grf_mujoco[opensim]' (the PyPI package opensim)"
        ) from None
    opensim.Logger.setLevelString("warn")  # not a Manager report per run on stdout
    opensim.Logger.removeFileSink()  # no opensim.log left in the user's working directory
    return opensim


def cole_expression(params: Params, *, clamp: bool = True) -> str:
    """The Cole law of :func:`grf_mujoco.ground.cole_force` in OpenSim's expression syntax.

    q is x1 (m), qdot ẋ1 (m/s).  s(−ẋ1) = sign(−ẋ1)·abs(ẋ1)^e is written with
    ``step`` (the parser has no ``sign``); every number keeps all its digits.
    """
    Ac, a, b, c, d, e = (repr(float(v)) for v in params.cole)
    raw = f"{Ac}*({a}*max(-q,0)^{b}+{c}*max(-q,0)^{d}*(step(-qdot)-step(qdot))*abs(qdot)^{e})"
    return f"max(0,{raw})" if clamp else raw  # no blanks: OpenSim stores it without


def cole_pattern() -> re.Pattern:
    """:func:`cole_expression`'s text as a pattern; groups: Ac..e clamped (6), Ac..e raw (6)."""
    n = _NUMBER
    raw = (
        rf"{n}\*\({n}\*max\(-q,0\)\^{n}\+{n}\*max\(-q,0\)\^{n}\*"
        rf"\(step\(-qdot\)-step\(qdot\)\)\*abs\(qdot\)\^{n}\)"
    )
    return re.compile(rf"^(?:max\(0,{raw}\)|{raw})$")


def build_osim(params: Params, kind: str = "5dof", *, clamp: bool = True):
    """The ``opensim.Model`` of one mechanism with these parameters (not yet initialised)."""
    osim = opensim_module()
    check_kind(kind)
    m = osim.Model()
    m.setName(f"grf_{kind}")
    m.setGravity(osim.Vec3(0.0, -params.g, 0.0))
    m.set_credits(
        f"Exported by grf_mujoco {__version__}. " + RECORD_KEY + _record(params, kind, clamp)
    )
    m.set_publications(
        f"{TITLES[kind]} running model; ground force: Cole et al. (1995). "
        "Positions are displacements from touchdown (the default coordinate "
        "values and speeds are the touchdown state)."
    )
    leg = _bodies(osim, m, params, kind)
    _forces(osim, m, params, kind, leg, clamp)
    coords = m.getCoordinateSet()
    for name, q, u in zip(
        JOINTS[kind], touchdown_positions(params, kind), touchdown_velocities(params, kind)
    ):
        coord = coords.get(name)
        coord.setDefaultValue(float(q))
        coord.setDefaultSpeedValue(float(u))
        coord.setRangeMin(-math.pi if name == "theta" else -10.0)  # wide: the runner checks limits
        coord.setRangeMax(math.pi if name == "theta" else 10.0)
    m.finalizeConnections()
    return m


def _record(p: Params, kind: str, clamp: bool) -> str:
    return json.dumps(
        {
            "model": kind,
            "preset": p.preset,
            "sole": p.sole,
            "clamp": clamp,
            "params": p.user_values(),
        },
        separators=(",", ":"),
    )


def _bodies(osim, m, p: Params, kind: str):
    """foot → [leg] → shank_wobble, upper_rigid → upper_wobble; returns the sliders' parent."""
    turn = osim.Vec3(0.0, 0.0, math.pi / 2)  # a slider's X onto its parent's Y

    def body(name: str, mass: float, inertia: float = 0.0):
        b = osim.Body(name, mass, osim.Vec3(0.0), osim.Inertia(inertia, inertia, inertia))
        m.addBody(b)
        return b

    def slider(coord: str, parent, child, along: float) -> None:
        j = osim.SliderJoint(
            joint_name(coord), parent, osim.Vec3(0.0, along, 0.0), turn, child, osim.Vec3(0.0), turn
        )
        j.upd_coordinates(0).setName(coord)
        m.addJoint(j)

    foot = body(FOOT, p.m1 - EPS_MASS if kind == "5dof" else p.m1)
    slider("x1", m.getGround(), foot, 0.0)
    leg = foot
    if kind == "5dof":
        leg = body("leg", EPS_MASS, p.I_shank)
        pin = osim.PinJoint(
            joint_name("theta"),
            foot,
            osim.Vec3(0.0),
            osim.Vec3(0.0),
            leg,
            osim.Vec3(0.0),
            osim.Vec3(0.0),
        )
        pin.upd_coordinates(0).setName("theta")
        m.addJoint(pin)
    m2, m3, m4 = (body(name, mass) for name, mass in zip(POINT_BODIES, (p.m2, p.m3, p.m4)))
    slider("r2", leg, m2, p.R2)
    slider("r3", leg, m3, p.R3)
    slider("r4", m3, m4, p.R4)
    return leg


def _forces(osim, m, p: Params, kind: str, leg, clamp: bool) -> None:
    for name, (coord, k, c) in SPRINGS.items():
        if coord == "theta" and kind != "5dof":
            continue
        spring = osim.SpringGeneralizedForce(coord)
        spring.setName(name)
        per_kg = coord == "theta"  # ka, kk are per kilogram of body mass
        spring.setStiffness(getattr(p, k) * (p.body_mass if per_kg else 1.0))
        spring.setRestLength(0.0)
        spring.setViscosity(0.0 if c is None else getattr(p, c))
        m.addForce(spring)
    bodies = m.getBodySet()
    on_m2 = osim.PhysicalOffsetFrame(
        "k3_on_shank_wobble", bodies.get(POINT_BODIES[0]), osim.Transform()
    )
    on_m3 = osim.PhysicalOffsetFrame(
        "k3_on_upper_rigid",
        bodies.get(POINT_BODIES[1]),
        osim.Transform(osim.Vec3(0.0, -(p.R3 - p.R2), 0.0)),
    )
    bodies.get(POINT_BODIES[0]).addComponent(on_m2)
    bodies.get(POINT_BODIES[1]).addComponent(on_m3)
    zero = osim.Vec3(0.0)
    m.addForce(
        osim.BushingForce(K3_FORCE, on_m2, on_m3, osim.Vec3(0.0, p.k3, 0.0), zero, zero, zero)
    )
    cole = osim.ExpressionBasedCoordinateForce("x1", cole_expression(p, clamp=clamp))
    cole.setName(COLE_FORCE)
    m.addForce(cole)


def write_osim(params: Params, kind: str, path: str | Path, *, clamp: bool = True) -> None:
    """Write :func:`build_osim`'s ``.osim`` to ``path`` (callers stage it: :mod:`grf_mujoco.io`)."""
    if not build_osim(params, kind, clamp=clamp).printToXML(str(path)):
        raise OSError(f"OpenSim could not write {str(path)!r}")


def load_osim(path: str | Path):
    """An ``.osim`` file as an ``opensim.Model``; a ParameterError if OpenSim cannot read it."""
    osim = opensim_module()
    if not Path(path).is_file():
        raise ParameterError(f"model = {str(path)!r}: no such .osim file")
    try:
        return osim.Model(str(path))
    except RuntimeError as exc:
        raise ParameterError(
            f"model = {str(path)!r}: OpenSim cannot read it: {' '.join(str(exc).split())[:200]}"
        ) from None


def model_kind(m) -> str:
    """ "5dof" when the model has the coordinate theta, else "4dof" (refused if not ours)."""
    names = {m.getCoordinateSet().get(i).getName() for i in range(m.getCoordinateSet().getSize())}
    for kind in ("5dof", "4dof"):
        if names == set(JOINTS[kind]):
            return kind
    raise ParameterError(
        f"OpenSim model {m.getName()!r}: coordinates {sorted(names)}, expected "
        f"{', '.join(JOINTS['4dof'])} (and theta): not a grf_mujoco model"
    )
