"""What the runner assumes of an MJCF, checked before it runs one.

:mod:`grf_mujoco.model.read` recovers the parameters from a few named
fields; anything else in a user's file that changes the dynamics would be
silently ignored by that reading, and the MuJoCo run and the reference run
(which uses only the parameters) would then disagree, or both be wrong.  So a
file must be the mechanism and nothing more: one ground force on the foot
(the native plugin whose configuration repeats the ``<custom>`` Cole
numerics exactly, or none and the callback), no mass outside the mechanism's
bodies (extra bodies with mass are refused, not counted, so the body weight
is the model's total mass), no actuators, constraints, native contact,
fluid or plastic forces, and joints of the right types along the right axes.
Each refusal is one ParameterError line naming the element and what was
expected.
"""

from __future__ import annotations

import functools
from typing import NoReturn

import mujoco
import numpy as np

from grf_mujoco import mjstate as plugin
from grf_mujoco.errors import ParameterError
from grf_mujoco.mjstate import compiling
from grf_mujoco.model.build import COLE_NAMES, FOOT_BODY, JOINTS
from grf_mujoco.params import Params, touchdown_positions

#: cole_plugin.c's kAttributes, in its order: MuJoCo stores the config values so
PLUGIN_KEYS = (*COLE_NAMES, "clamp", "joint")
#: each mechanism body and the body it hangs from, per model kind
PARENTS = {
    "4dof": {
        FOOT_BODY: "world",
        "shank_wobble": FOOT_BODY,
        "upper_rigid": FOOT_BODY,
        "upper_wobble": "upper_rigid",
    },
    "5dof": {
        FOOT_BODY: "world",
        "leg": FOOT_BODY,
        "shank_wobble": "leg",
        "upper_rigid": "leg",
        "upper_wobble": "upper_rigid",
    },
}
#: the body each joint moves
JOINT_BODIES = {
    "x1": FOOT_BODY,
    "theta": "leg",
    "r2": "shank_wobble",
    "r3": "upper_rigid",
    "r4": "upper_wobble",
}
_UP, _PITCH = (0.0, 0.0, 1.0), (0.0, -1.0, 0.0)
#: world axis of each joint at qpos0 (θ = 0: the leg upright)
JOINT_AXES = {"x1": _UP, "theta": _PITCH, "r2": _UP, "r3": _UP, "r4": _UP}
_AXIS_WHY = {
    "x1": "the foot's vertical slide",
    "theta": "the pitch hinge, the builder's sign",
    "r2": "along the leg",
    "r3": "along the leg",
    "r4": "along the leg",
}
_TOL = 1e-9  # m, or relative: round-off of MuJoCo's frame arithmetic is ~1e-16


def fmt(x: float) -> str:
    """A number as short as it can be written and still read back exactly."""
    return repr(float(x) + 0.0).removesuffix(".0")  # + 0.0: no "-0"


def _derived(x: float) -> str:
    """A computed number: 12 digits show any difference the checks refuse (1e-9)."""
    return f"{float(x):.12g}"


def _vector(v) -> str:
    return ", ".join(fmt(round(float(x), 12)) for x in v)


def _refuse(message: str) -> NoReturn:
    raise ParameterError(f"MJCF: {message}")


def check_mechanism(model: mujoco.MjModel, kind: str, params: Params) -> None:
    """Refuse ``model`` unless it is exactly the mechanism ``params`` describes (see module doc).

    Call after :func:`check_options` and after reading ``params`` from the
    model (the reader names what is missing first).
    """
    _check_sizes(model, kind)
    _check_bodies(model, kind)
    _check_joints(model, kind)
    _check_tendon(model)
    _check_plugin(model)
    _check_agreement(model, kind, params)
    _check_frames(model, kind, params)


def _check_sizes(m: mujoco.MjModel, kind: str) -> None:
    n = len(JOINTS[kind])
    if m.njnt != n or m.nv != n:
        _refuse(
            f"the model has {m.njnt} joints and {m.nv} degrees of freedom; expected {n} "
            f"({', '.join(JOINTS[kind])})"
        )
    for count, what, where in (
        (m.nu, "actuators", "<actuator>"),
        (m.neq, "equality constraints", "<equality>"),
        (m.nflex, "flexes", "<flexcomp>/<flex>"),
        (m.nplastic, "plastic spring states", "springyield"),
    ):
        if count:
            _refuse(f"the model has {what} ({count}, from {where}); the mechanism has none")
    if m.ntendon != 1:
        _refuse(f"the model has {m.ntendon} tendons; expected exactly one, the fixed tendon 'k3'")
    if m.nplugin > 1:
        _refuse(
            f"the model has {m.nplugin} plugin instances; expected at most one, the "
            f"{plugin.PLUGIN_NAME} ground force (two ground forces would add up)"
        )


def check_options(m: mujoco.MjModel) -> None:
    """Refuse options the mechanism cannot have (contact, gravity, fluid forces, sleep)."""
    opt = m.opt
    if not opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT:
        _refuse(
            '<flag contact="disable"/> missing: native contact must stay off '
            "(the Cole force is the only ground force)"
        )
    for bit, name in (
        (mujoco.mjtDisableBit.mjDSBL_GRAVITY, "gravity"),
        (mujoco.mjtDisableBit.mjDSBL_SPRING, "spring"),
        (mujoco.mjtDisableBit.mjDSBL_DAMPER, "damper"),
    ):
        if opt.disableflags & bit:
            _refuse(f'<flag {name}="disable"/>: expected enabled (the mechanism needs it)')
    if opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP:
        _refuse('<flag sleep="enable"/>: expected disabled (a sleeping body stops moving)')
    g = opt.gravity
    if g[0] != 0.0 or g[1] != 0.0 or not g[2] < 0.0:
        _refuse(
            f'<option gravity="{" ".join(fmt(v) for v in g)}">: expected along -z, '
            "(0 0 -g) with g > 0"
        )
    if opt.density != 0.0 or opt.viscosity != 0.0:
        _refuse(
            f'<option density="{fmt(opt.density)}" viscosity="{fmt(opt.viscosity)}">: '
            "expected 0 and 0 (fluid forces are not part of the mechanism)"
        )


def _body_name(m: mujoco.MjModel, i: int) -> str:
    return m.body(i).name if i else "world"


def _check_bodies(m: mujoco.MjModel, kind: str) -> None:
    parents = PARENTS[kind]
    for i in range(1, m.nbody):
        name = _body_name(m, i)
        if name in parents:
            parent = _body_name(m, int(m.body_parentid[i]))
            if parent != parents[name]:
                _refuse(f"body {name!r} hangs from {parent!r}; expected {parents[name]!r}")
        elif m.body_mass[i] != 0.0:
            _refuse(
                f"body {name or f'#{i}'!r} has mass {fmt(m.body_mass[i])} kg; only "
                f"{', '.join(parents)} may carry mass (extra bodies are refused, not "
                "counted: the body weight is the mechanism's mass)"
            )
        if m.body_gravcomp[i] != 0.0:
            _refuse(
                f"body {name or f'#{i}'!r} has gravcomp = {fmt(m.body_gravcomp[i])}; "
                "expected 0 (every mass feels gravity)"
            )


def _check_joints(m: mujoco.MjModel, kind: str) -> None:
    for name in JOINTS[kind]:
        j = m.joint(name).id
        dof, adr = int(m.jnt_dofadr[j]), int(m.jnt_qposadr[j])
        want = mujoco.mjtJoint.mjJNT_HINGE if name == "theta" else mujoco.mjtJoint.mjJNT_SLIDE
        if m.jnt_type[j] != want:
            _refuse(
                f"joint {name!r} is a {mujoco.mjtJoint(int(m.jnt_type[j])).name[6:].lower()}"
                f"; expected a {want.name[6:].lower()}"
            )
        body = _body_name(m, int(m.jnt_bodyid[j]))
        if body != JOINT_BODIES[name]:
            _refuse(f"joint {name!r} is in body {body!r}; expected body {JOINT_BODIES[name]!r}")
        if m.jnt_limited[j]:
            limits = " ".join(fmt(v) for v in m.jnt_range[j])
            _refuse(
                f"joint {name!r} is limited (range {limits}); "
                "expected unlimited (a limit adds a constraint force)"
            )
        zeros = [
            ("ref", m.qpos0[adr]),
            ("springref", m.qpos_spring[adr]),
            ("armature", m.dof_armature[dof]),
            ("frictionloss", m.dof_frictionloss[dof]),
            ("nonlinear stiffness", *m.jnt_stiffnesspoly[j]),
            ("nonlinear damping", *m.dof_dampingpoly[dof]),
        ]
        if name == "x1":
            zeros += [("stiffness", m.jnt_stiffness[j]), ("damping", m.dof_damping[dof])]
        elif name == "theta":
            zeros += [("damping", m.dof_damping[dof])]
        _zeros(f"joint {name!r}", zeros)


def _zeros(element: str, fields: list[tuple]) -> None:
    """Refuse the first field (label, value, ...) with a non-zero value."""
    for label, *values in fields:
        if any(v != 0.0 for v in values):
            _refuse(
                f"{element} has {label} = {' '.join(fmt(v) for v in values)}; expected 0 "
                "(the parameters do not hold it)"
            )


def _check_tendon(m: mujoco.MjModel) -> None:
    t = m.tendon("k3")
    if m.tendon_limited[t.id]:
        _refuse("tendon 'k3' is limited; expected unlimited (a limit adds a constraint force)")
    _zeros(
        "tendon 'k3'",
        [
            ("springlength", *m.tendon_lengthspring[t.id]),
            ("damping", m.tendon_damping[t.id]),
            ("armature", m.tendon_armature[t.id]),
            ("frictionloss", m.tendon_frictionloss[t.id]),
            ("nonlinear stiffness", *m.tendon_stiffnesspoly[t.id]),
            ("nonlinear damping", *m.tendon_dampingpoly[t.id]),
        ],
    )
    adr, num = int(m.tendon_adr[t.id]), int(m.tendon_num[t.id])
    wraps = {}
    for w in range(adr, adr + num):
        if m.wrap_type[w] == mujoco.mjtWrap.mjWRAP_JOINT:
            wraps[m.joint(int(m.wrap_objid[w])).name] = float(m.wrap_prm[w])
    coefs = (wraps.get("r3"), wraps.get("r2"))
    if num != 2 or len(wraps) != 2 or coefs not in ((1.0, -1.0), (-1.0, 1.0)):
        found = ", ".join(f"{k} coef {fmt(v)}" for k, v in wraps.items()) or "no joints"
        _refuse(
            f"tendon 'k3' is over {found}; expected a fixed tendon over r3 (coef 1) "
            "and r2 (coef -1), the spring k3 on r3 - r2"
        )


@functools.cache
def _cole_slot() -> int:
    """The plugin slot MuJoCo gave grf_mujoco.cole in this process (from a probe model)."""
    plugin.load()
    spec = mujoco.MjSpec()
    spec.activate_plugin(plugin.PLUGIN_NAME)
    probe = spec.add_plugin(name="probe", plugin_name=plugin.PLUGIN_NAME, active=True)
    probe.config = {**{k: "1" for k in COLE_NAMES}, "joint": "x1"}
    body = spec.worldbody.add_body(mass=1.0, inertia=[1.0, 1.0, 1.0])
    body.add_joint(name="x1", type=mujoco.mjtJoint.mjJNT_SLIDE)
    with compiling():
        return int(spec.compile().plugin[0])


def plugin_config(m: mujoco.MjModel) -> dict[str, str] | None:
    """The config of the model's grf_mujoco.cole instance (key → text), None without one.

    MuJoCo keeps an instance's config as one NUL-terminated string per
    attribute, in the plugin's attribute order (an absent key is empty).
    """
    if m.nplugin == 0:
        return None
    if int(m.plugin[0]) != _cole_slot():
        _refuse(
            f"plugin instance {_instance(m)!r} is not {plugin.PLUGIN_NAME}; the ground "
            "force is the only plugin the mechanism has"
        )
    end = int(m.plugin_attradr[1]) if m.nplugin > 1 else int(m.npluginattr)
    texts = bytes(m.plugin_attr[int(m.plugin_attradr[0]) : end]).split(b"\0")
    return {k: t.decode(errors="replace") for k, t in zip(PLUGIN_KEYS, texts)}


def _instance(m: mujoco.MjModel) -> str:
    return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_PLUGIN, 0) or "#0"


def _check_plugin(m: mujoco.MjModel) -> None:
    config = plugin_config(m)
    if config is not None and (config["joint"] or "x1") != "x1":
        _refuse(
            f"plugin instance {_instance(m)!r} acts on joint {config['joint']!r}; expected "
            "joint 'x1' (the foot's vertical slide)"
        )


def _check_agreement(m: mujoco.MjModel, kind: str, p: Params) -> None:
    """The plugin's config, the hinge spring and the keyframe say what the numerics say."""
    config = plugin_config(m)
    if config is not None:
        where = f"plugin instance {_instance(m)!r} config"
        for name, numeric in zip(COLE_NAMES, p.cole):
            if _config_number(where, name, config[name]) != numeric:
                _refuse(
                    f"{where} {name} = {config[name]} but <custom> numeric cole_{name} = "
                    f"{fmt(numeric)}; they must be equal (the plugin reads the numerics, a "
                    "reader of the file its configuration)"
                )
        clamp = _config_number(where, "clamp", config["clamp"] or "1") != 0.0
        numeric = m.numeric("cole_clamp").data[0] != 0.0 if _has_clamp(m) else True
        if clamp != numeric:
            _refuse(
                f"{where} clamp = {config['clamp']!r} but <custom> numeric cole_clamp says "
                f"{int(numeric)}; they must agree"
            )
    if kind == "5dof":
        stiffness = float(m.jnt_stiffness[m.joint("theta").id])
        if not np.isclose(stiffness, p.k_theta, rtol=_TOL, atol=0.0):
            _refuse(
                f"joint 'theta' stiffness = {fmt(stiffness)} N·m/rad but <custom> ka + kk = "
                f"{_derived(p.ka + p.kk)} N·m/(rad·kg) times the mass "
                f"{_derived(p.body_mass)} kg is {_derived(p.k_theta)}; they must agree"
            )
    _check_keyframe(m, kind, p)


def _config_number(where: str, key: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        _refuse(f"{where} {key!r} = {text!r} is not a number")


def _has_clamp(m: mujoco.MjModel) -> bool:
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_NUMERIC, "cole_clamp") >= 0


def _check_keyframe(m: mujoco.MjModel, kind: str, p: Params) -> None:
    key = m.key("touchdown").id
    if m.key_time[key] != 0.0:
        _refuse(f"keyframe 'touchdown' time = {fmt(m.key_time[key])} s; expected 0")
    want = touchdown_positions(p, kind)
    for i, (got, expected) in enumerate(zip(m.key_qpos[key], want)):
        if got != expected:
            _refuse(
                f"keyframe 'touchdown' qpos of joint {JOINTS[kind][i]!r} = {fmt(got)}; "
                "expected 0 (positions are displacements from touchdown; only theta "
                "holds theta0)"
            )


def _check_frames(m: mujoco.MjModel, kind: str, p: Params) -> None:
    """Axes and mass positions in the world at qpos0 (θ = 0), from MuJoCo's own kinematics."""
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    for name in JOINTS[kind]:
        axis = d.xaxis[m.joint(name).id]
        if not np.allclose(axis, JOINT_AXES[name], rtol=0.0, atol=_TOL):
            _refuse(
                f"joint {name!r} axis is ({_vector(axis)}) in "
                f"the world at qpos0; expected ({', '.join(fmt(v) for v in JOINT_AXES[name])})"
                f", {_AXIS_WHY[name]}"
            )
    if kind == "4dof":
        return  # no rotation: where the masses sit does not enter the dynamics
    hinge = d.xanchor[m.joint("theta").id]
    for body, height in (
        ("leg", 0.0),
        ("shank_wobble", p.R2),
        ("upper_rigid", p.R3),
        ("upper_wobble", p.R3 + p.R4),
    ):
        i = m.body(body).id
        offset = d.xipos[i] - hinge
        if not np.allclose(offset, (0.0, 0.0, height), rtol=0.0, atol=_TOL):
            _refuse(
                f"body {body!r} has its mass at ({_vector(offset)}) m from the hinge; "
                f"expected (0, 0, {_derived(height)}) on the leg axis"
            )
        rot = d.ximat[i].reshape(3, 3)  # principal axes of inertia, in the world
        about_hinge = float(np.sum(rot[1] ** 2 * m.body_inertia[i]))
        if not np.isclose(about_hinge, m.body_inertia[i][1], rtol=_TOL, atol=0.0):
            _refuse(
                f"body {body!r} inertia about the hinge axis is {_derived(about_hinge)} "
                f"kg·m², not its principal inertia[1] = {_derived(m.body_inertia[i][1])}; "
                "expected principal axes along the body's (diaginertia, no inertial quat)"
            )
