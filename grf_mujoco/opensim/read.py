"""Parameters read back from an OpenSim model built as :func:`~.build.build_osim`.

Every value the mechanism holds is read from its component (masses, the
leg's inertia, the lever arms from the joints' frames, the springs, the k3
bushing, the Cole expression, gravity, the touchdown state from the default
coordinate values and speeds), so an edit made in OpenSim counts; the rest
(preset and sole, the running speed behind ω0, the 4-DOF's unused leg
parameters) comes from the JSON record in ``credits``, or from the default
preset where a file has none.
"""

from __future__ import annotations

import json
import math
from typing import Any

from grf_mujoco.errors import ParameterError
from grf_mujoco.model import COLE_NAMES, JOINTS
from grf_mujoco.opensim.build import (
    COLE_FORCE,
    FOOT,
    K3_FORCE,
    POINT_BODIES,
    RECORD_KEY,
    SPRINGS,
    cole_pattern,
    joint_name,
    model_kind,
)
from grf_mujoco.params import PARAMETERS, PRESETS, SOLES, Params, make_params

#: relative difference below which a value read from the mechanism equals the record's
SAME = 1e-12


def params_from_osim(m) -> tuple[Params, str, bool]:
    """(Params, kind, clamp) of an ``opensim.Model`` of ours (see the module docstring)."""
    kind = model_kind(m)
    record, preset, sole = _record(m)
    si = dict(record)
    mech = _mechanics(m, kind)
    cole, clamp = _cole(m)
    mech.update(cole)
    mech.update(_touchdown(m, kind, mech))
    omega = mech.pop("omega0", None)
    for name, value in mech.items():
        if not _same(si.get(name), value):
            si[name] = value
    if omega is not None:
        v0 = si.get("v0")
        if si.get("omega0") is not None or v0 is None or not _same(-v0 / si["R3"], omega):
            si["omega0"] = omega  # the file's own rotation; a running speed only if it gives it
    return Params(**si, preset=preset, sole=sole), kind, clamp


def _same(a: float | None, b: float) -> bool:
    return a is not None and abs(a - b) <= SAME * max(abs(a), abs(b))


def _record(m) -> tuple[dict[str, Any], str, str]:
    """SI values, preset and sole of the credits' record (the default preset without one)."""
    text = m.get_credits()
    if RECORD_KEY not in text:
        p = make_params()
        return {n: getattr(p, n) for n in PARAMETERS}, "custom", "custom"
    try:
        rec = json.loads(text.split(RECORD_KEY, 1)[1].strip())
        user = rec["params"]
        si = {
            n: None if user[n] is None else float(user[n]) * PARAMETERS[n].to_si for n in PARAMETERS
        }
    except (ValueError, KeyError, TypeError) as exc:
        raise ParameterError(
            f"OpenSim model {m.getName()!r}: its credits' parameter record cannot be read ({exc})"
        ) from None
    preset, sole = str(rec.get("preset", "custom")), str(rec.get("sole", "custom"))
    if preset not in PRESETS or sole not in SOLES.get(preset, ()):
        preset = sole = "custom"
    return si, preset, sole


def _mechanics(m, kind: str) -> dict[str, float]:
    bodies, joints = m.getBodySet(), m.getJointSet()
    out = {"g": -m.getGravity().get(1)}
    foot = bodies.get(FOOT).getMass()
    if kind == "5dof":
        leg = bodies.get("leg")
        foot += leg.getMass()
        out["I_shank"] = leg.getInertia().getMoments().get(2)
    out["m1"] = foot
    out.update(zip(("m2", "m3", "m4"), (bodies.get(n).getMass() for n in POINT_BODIES)))

    def along(coord: str) -> float:
        return joints.get(joint_name(coord)).get_frames(0).get_translation().get(1)

    out.update(R2=along("r2"), R3=along("r3"), R4=along("r4"))
    body_mass = sum(bodies.get(i).getMass() for i in range(bodies.getSize()))
    forces = m.getForceSet()
    for name, (coord, k, c) in SPRINGS.items():
        if coord not in JOINTS[kind]:
            continue
        spring = _force(m, forces, name, "SpringGeneralizedForce")
        out[k] = spring.getStiffness() / (body_mass if coord == "theta" else 1.0)
        if c is not None:
            out[c] = spring.getViscosity()
    out["k3"] = _force(m, forces, K3_FORCE, "BushingForce").get_translational_stiffness().get(1)
    return out


def _force(m, forces, name: str, class_name: str):
    import opensim

    if not forces.contains(name):
        raise ParameterError(
            f"OpenSim model {m.getName()!r}: no force {name!r} (not a grf_mujoco model)"
        )
    return getattr(opensim, class_name).safeDownCast(forces.get(name))


def _cole(m) -> tuple[dict[str, float], bool]:
    force = _force(m, m.getForceSet(), COLE_FORCE, "ExpressionBasedCoordinateForce")
    text = "".join(force.get_expression().split())
    match = cole_pattern().match(text)
    if match is None:
        raise ParameterError(
            f"OpenSim force {COLE_FORCE!r}: expression {text!r} is not the "
            "Cole law grf_mujoco writes"
        )
    groups = match.groups()
    clamp = groups[0] is not None
    values = groups[:6] if clamp else groups[6:]
    return {n: float(v) for n, v in zip(COLE_NAMES, values)}, clamp


def _touchdown(m, kind: str, mech: dict[str, float]) -> dict[str, float]:
    """v1..v4 (and θ0, ω0) from the coordinates' default values and speeds (touchdown inverted)."""
    coords = m.getCoordinateSet()
    u = {n: coords.get(n).getDefaultSpeedValue() for n in JOINTS[kind]}
    v1 = u["x1"]
    if kind == "4dof":
        v3 = v1 + u["r3"]
        return dict(v1=v1, v2=v1 + u["r2"], v3=v3, v4=v3 + u["r4"])
    th, om = coords.get("theta").getDefaultValue(), u["theta"]
    cos, sin = math.cos(th), math.sin(th)

    def vertical(rho_dot: float, rho: float) -> float:
        return v1 + rho_dot * cos - rho * om * sin

    return dict(
        v1=v1,
        v2=vertical(u["r2"], mech["R2"]),
        v3=vertical(u["r3"], mech["R3"]),
        v4=vertical(u["r3"] + u["r4"], mech["R3"] + mech["R4"]),
        theta0=th,
        omega0=om,
    )
