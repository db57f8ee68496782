"""The MJCF models: generated from :class:`Params`, and read back from MJCF.

Both mechanisms of model-spec.md as MuJoCo bodies on joints:

* 4-DOF: ``foot`` (world-vertical slide ``x1``) carries ``shank_wobble``
  (slide ``r2``: k2, c2) and ``upper_rigid`` (slide ``r3``: k1, c1), which
  carries ``upper_wobble`` (slide ``r4``: k4 + k5, c4).  k3 is a fixed tendon
  over r3 − r2.  Coordinates: r2 = x2 − x1, r3 = x3 − x1, r4 = x4 − x3.
* 5-DOF: the same chain hung on ``leg``, a hinge ``theta`` at the foot
  (stiffness (ka + kk)·M), so the slides lie along the leg axis
  e(θ) = (−sin θ, cos θ).

MuJoCo's native contact is disabled; the Cole force is added by
:mod:`grf_mujoco.engine.callback`.  The Cole coefficients, ka and kk are declared as
``<custom>`` numerics so that the file alone says everything.

``models/*.xml`` are the output of :func:`write_models` for the default
preset; ``python -m grf_mujoco.model`` regenerates them and a test checks
that the files, the generator and the presets agree.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from grf_mujoco.engine import plugin
from grf_mujoco.errors import ParameterError
from grf_mujoco.params import (
    DEFAULT_PRESET,
    DEFAULT_SOLE,
    Params,
    make_params,
    touchdown_positions,
    touchdown_velocities,
)

KINDS = ("4dof", "5dof")
DEFAULT_DT = 1e-4  # s; with RK4 the GRF is within 1e-4 BW of a converged run
DEFAULT_INTEGRATOR = "RK4"
MODELS_DIR = Path(__file__).resolve().parents[2] / "models"
MODEL_FILES = {"4dof": "nigg_liu_4dof.xml", "5dof": "andrade2015_5dof.xml"}

#: joint names, in qpos order, per model kind (the runner's contract)
JOINTS = {"4dof": ("x1", "r2", "r3", "r4"), "5dof": ("x1", "theta", "r2", "r3", "r4")}
FOOT_BODY = "foot"
COLE_NAMES = ("Ac", "a", "b", "c", "d", "e")

# MuJoCo refuses moving bodies without mass or inertia.  The hinge body gets a
# tiny mass at the hinge point, taken off the foot (both move exactly alike),
# and the point masses get a tiny inertia, taken off the leg's, so the
# mechanism is exactly the spec's.
_EPS_MASS = 1e-6  # kg
_EPS_INERTIA = 1e-8  # kg·m²


def _f(x: float) -> str:
    return repr(float(x))


def mass_radius(mass: float) -> float:
    """Sphere radius (m) growing with mass, for rendering only."""
    return 0.03 * mass ** (1.0 / 3.0)


def _point_body(name: str, joint: str, pos_z: float, mass: float, stiffness: float,
                damping: float, rgba: str, inner: str = "") -> str:
    return f"""
<body name="{name}" pos="0 0 {_f(pos_z)}">
  <joint name="{joint}" type="slide" axis="0 0 1" stiffness="{_f(stiffness)}" damping="{_f(damping)}"/>
  <inertial pos="0 0 0" mass="{_f(mass)}" diaginertia="{_EPS_INERTIA} {_EPS_INERTIA} {_EPS_INERTIA}"/>
  <geom name="{name}_geom" type="sphere" size="{mass_radius(mass):.4f}" rgba="{rgba}"/>
  <site name="{name}_site"/>{inner}
</body>"""


def _indent(text: str, n: int) -> str:
    pad = " " * n
    return "\n".join(pad + line if line.strip() else line for line in text.splitlines())


def mjcf_string(
    params: Params,
    kind: str = "5dof",
    *,
    dt: float = DEFAULT_DT,
    integrator: str = DEFAULT_INTEGRATOR,
    clamp: bool = True,
    ground: str = "callback",
) -> str:
    """The MJCF text of one model for one parameter set.

    Args:
      params: the parameters (SI).
      kind: ``"4dof"`` or ``"5dof"``.
      dt: the model's time step (s).
      integrator: MuJoCo integrator name (``"RK4"``, ``"Euler"``, ...).
      clamp: written as the ``cole_clamp`` numeric (1 or 0).
      ground: ``"callback"`` (the file loads in plain MuJoCo; grf_mujoco adds
        the force) or ``"plugin"`` (declares the native ``grf_mujoco.cole``
        plugin, which must be loaded first: :func:`grf_mujoco.engine.plugin.load`).
    """
    _check_kind(kind)
    _check_ground(ground)
    p = params
    m4 = _point_body("upper_wobble", "r4", p.R4, p.m4, p.k45, p.c4,
                     "0.85 0.55 0.35 1")
    m3 = _point_body("upper_rigid", "r3", p.R3, p.m3, p.k1, p.c1, "0.75 0.3 0.3 1",
                     _indent(m4, 2))
    m2 = _point_body("shank_wobble", "r2", p.R2, p.m2, p.k2, p.c2, "0.9 0.6 0.6 1")
    leg_geom = (f'<geom name="leg_geom" type="capsule" fromto="0 0 0 0 0 {_f(p.R3)}" '
                f'size="0.018" rgba="0.6 0.6 0.65 0.6"/>')
    if kind == "5dof":
        leg_inertia = p.I_shank - 3 * _EPS_INERTIA
        chain = f"""
<body name="leg">
  <joint name="theta" type="hinge" axis="0 -1 0" stiffness="{_f(p.k_theta)}"/>
  <inertial pos="0 0 0" mass="{_EPS_MASS}" diaginertia="{_f(leg_inertia)} {_f(leg_inertia)} {_f(leg_inertia)}"/>
  {leg_geom}{_indent(m2, 2)}{_indent(m3, 2)}
</body>"""
        foot_mass = p.m1 - _EPS_MASS
    else:
        chain = f"\n{leg_geom}{m2}{m3}"
        foot_mass = p.m1
    qpos = " ".join(_f(v) for v in touchdown_positions(p, kind))
    qvel = " ".join(_f(v) for v in touchdown_velocities(p, kind))
    numerics = "\n".join(
        f'    <numeric name="cole_{n}" data="{_f(v)}"/>' for n, v in zip(COLE_NAMES, p.cole)
    )
    title = "Nigg & Liu (1999) 4-DOF" if kind == "4dof" else "Andrade et al. (2015) 5-DOF"
    extension = plugin.mjcf_extension(p.cole, clamp=clamp) if ground == "plugin" else ""
    return f"""<!-- {title} running model for grf_mujoco.
     Generated by grf_mujoco.model from preset '{p.preset}', sole '{p.sole}':
     regenerate with `python -m grf_mujoco.model`, do not edit by hand.
     Units SI.  Native contact is off: the Cole (1995) ground force declared in
     <custom> is applied to joint x1 by grf_mujoco at every force evaluation.
     Positions are displacements from touchdown; load keyframe 'touchdown'. -->
<mujoco model="grf_{kind}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_f(dt)}" integrator="{integrator}" gravity="0 0 {_f(-p.g)}">
    <flag contact="disable"/>
  </option>
  <size memory="1M"/>
{extension}  <custom>
    <text name="grf_model" data="{kind}"/>
{numerics}
    <numeric name="cole_clamp" data="{1 if clamp else 0}"/>
    <numeric name="ka" data="{_f(p.ka)}"/>
    <numeric name="kk" data="{_f(p.kk)}"/>
  </custom>
  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.84 0.86" rgb2="0.72 0.74 0.76" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0"/>
  </asset>
  <default>
    <geom contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <light name="key" pos="0.5 -2.5 3" dir="-0.2 0.6 -1" directional="true"/>
    <geom name="ground" type="plane" size="3 1 0.05" material="grid"/>
    <camera name="side" pos="0.0 -3.0 0.75" xyaxes="1 0 0 0 0 1" fovy="40"/>
    <body name="foot">
      <joint name="x1" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{_f(foot_mass)}" diaginertia="{_EPS_INERTIA} {_EPS_INERTIA} {_EPS_INERTIA}"/>
      <geom name="foot_geom" type="box" size="0.12 0.05 0.025" pos="0.04 0 0.025" rgba="0.25 0.3 0.7 1"/>
      <site name="foot_site"/>{_indent(chain, 6)}
    </body>
  </worldbody>
  <tendon>
    <fixed name="k3" stiffness="{_f(p.k3)}" springlength="0 0">
      <joint joint="r3" coef="1"/>
      <joint joint="r2" coef="-1"/>
    </fixed>
  </tendon>
  <keyframe>
    <key name="touchdown" qpos="{qpos}" qvel="{qvel}"/>
  </keyframe>
</mujoco>
"""


GROUNDS = ("callback", "plugin")


def _check_ground(ground: str) -> None:
    if ground not in GROUNDS:
        raise ParameterError(f"ground = {ground!r}: unknown; valid: {', '.join(GROUNDS)}")


def uses_plugin(model: mujoco.MjModel) -> bool:
    """True when the model declares the native ground-force plugin."""
    return model.nplugin > 0


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise ParameterError(f"model = {kind!r}: unknown; valid: {', '.join(KINDS)}")


def build_model(params: Params, kind: str = "5dof", **kwargs) -> mujoco.MjModel:
    """Compile :func:`mjcf_string` into an ``MjModel`` (thread-safe, see callback.compiling)."""
    from grf_mujoco.engine.callback import compiling

    text = mjcf_string(params, kind, **kwargs)
    if kwargs.get("ground") == "plugin":
        plugin.load()
    with compiling():
        return mujoco.MjModel.from_xml_string(text)


def load_model(path: str | Path) -> mujoco.MjModel:
    """Compile an MJCF file, registering the native plugin first if it declares it."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"model = {str(path)!r}: no such file (or use 4dof / 5dof)")
    if plugin.PLUGIN_NAME in path.read_text(errors="replace"):
        plugin.load()  # the file declares the native ground force
    from grf_mujoco.engine.callback import compiling

    try:
        with compiling():
            return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        detail = " ".join(str(exc).split()) or "cannot compile"
        raise ParameterError(f"model = {str(path)!r}: malformed MJCF: {detail}") from None


def model_path(kind: str) -> Path:
    """Path of the shipped MJCF file of ``kind``."""
    _check_kind(kind)
    return MODELS_DIR / MODEL_FILES[kind]


def write_models(directory: Path = MODELS_DIR) -> list[Path]:
    """Write the default-preset MJCF of each kind into ``directory``."""
    params = make_params(DEFAULT_PRESET, DEFAULT_SOLE)
    paths = []
    for kind in KINDS:
        path = Path(directory) / MODEL_FILES[kind]
        path.write_text(mjcf_string(params, kind))
        paths.append(path)
    return paths


# ---- reading a model back ----------------------------------------------------


def numeric(model: mujoco.MjModel, name: str) -> float | None:
    """The value of the ``<custom>`` numeric ``name``, or None if the model has none."""
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, name)
    if i < 0:
        return None
    return float(model.numeric_data[model.numeric_adr[i]])


def _text(model: mujoco.MjModel, name: str) -> str | None:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, name)
    if i < 0:
        return None
    adr, size = model.text_adr[i], model.text_size[i]
    return bytes(model.text_data[adr:adr + size]).rstrip(b"\0").decode()


def _id(model: mujoco.MjModel, obj, name: str, what: str) -> int:
    i = mujoco.mj_name2id(model, obj, name)
    if i < 0:
        raise ParameterError(f"MJCF: no {what} named {name!r}; the runner needs it")
    return i


def model_kind(model: mujoco.MjModel) -> str:
    """``"4dof"`` or ``"5dof"``, from the ``grf_model`` text or the joints present."""
    kind = _text(model, "grf_model")
    if kind is None:
        kind = "5dof" if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "theta") >= 0 else "4dof"
    _check_kind(kind)
    for name in JOINTS[kind]:
        j = _id(model, mujoco.mjtObj.mjOBJ_JOINT, name, "joint")
        if model.jnt_qposadr[j] != JOINTS[kind].index(name) or model.nq != len(JOINTS[kind]):
            raise ParameterError(
                f"MJCF: joints must be exactly {', '.join(JOINTS[kind])} in this order"
            )
    _id(model, mujoco.mjtObj.mjOBJ_BODY, FOOT_BODY, "body")
    return kind


def params_from_model(model: mujoco.MjModel) -> tuple[Params, str]:
    """Recover (Params, kind) from an MJCF model built like :func:`mjcf_string`.

    The masses, lever arms, stiffnesses, dampers and gravity are read from the
    compiled model's own fields; the Cole coefficients, ka and kk from its
    ``<custom>`` numerics; the touchdown state from keyframe ``touchdown``.
    """
    kind = model_kind(model)
    body = lambda n: _id(model, mujoco.mjtObj.mjOBJ_BODY, n, "body")  # noqa: E731
    joint = lambda n: _id(model, mujoco.mjtObj.mjOBJ_JOINT, n, "joint")  # noqa: E731
    stiff = lambda n: float(np.ravel(model.jnt_stiffness[joint(n)])[0])  # noqa: E731
    damp = lambda n: float(model.dof_damping[model.jnt_dofadr[joint(n)]])  # noqa: E731
    mass = lambda n: float(model.body_mass[body(n)])  # noqa: E731
    values: dict = {}
    for name in COLE_NAMES:
        v = numeric(model, f"cole_{name}")
        if v is None:
            raise ParameterError(f"MJCF: no <custom> numeric 'cole_{name}' (the Cole coefficient {name})")
        values[name] = v
    t3 = _id(model, mujoco.mjtObj.mjOBJ_TENDON, "k3", "tendon")
    values.update(
        m1=mass("foot"), m2=mass("shank_wobble"), m3=mass("upper_rigid"), m4=mass("upper_wobble"),
        k1=stiff("r3"), k2=stiff("r2"), k3=float(model.tendon_stiffness[t3]),
        c1=damp("r3"), c2=damp("r2"), c4=damp("r4"),
        g=-float(model.opt.gravity[2]),
        R2=float(model.body_pos[body("shank_wobble")][2]),
        R3=float(model.body_pos[body("upper_rigid")][2]),
        R4=float(model.body_pos[body("upper_wobble")][2]),
    )
    # k4 and k5 are in parallel: the file holds their sum, we report it as k4.
    values.update(k4=stiff("r4"), k5=0.0)
    ka, kk = numeric(model, "ka"), numeric(model, "kk")
    if kind == "5dof":
        leg = body("leg")
        values["m1"] += float(model.body_mass[leg])
        values["I_shank"] = float(model.body_inertia[leg][1]) + sum(
            float(model.body_inertia[body(n)][1])
            for n in ("shank_wobble", "upper_rigid", "upper_wobble")
        )
        k_theta = stiff("theta")
        if ka is None or kk is None:
            ka, kk = k_theta / (values["m1"] + values["m2"] + values["m3"] + values["m4"]), 0.0
    else:
        values["I_shank"] = make_params().I_shank
    values.update(ka=ka or 0.0, kk=kk or 0.0)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "touchdown")
    if key < 0:
        raise ParameterError("MJCF: no keyframe named 'touchdown' (the touchdown state)")
    qpos, qvel = model.key_qpos[key], model.key_qvel[key]
    values.update(_vertical_velocities(values, kind, qpos, qvel))
    values.update(v0=None, preset="mjcf", sole="mjcf")
    return Params(**values), kind


def _vertical_velocities(v: dict, kind: str, qpos, qvel) -> dict:
    """Invert :func:`touchdown_velocities`: vertical mass velocities from qvel."""
    if kind == "4dof":
        x1d, r2d, r3d, r4d = qvel
        return dict(v1=x1d, v2=x1d + r2d, v3=x1d + r3d, v4=x1d + r3d + r4d,
                    theta0=0.0, omega0=0.0)
    x1d, om, r2d, r3d, r4d = qvel
    th = float(qpos[1])
    cos, sin = math.cos(th), math.sin(th)
    vert = lambda rho_dot, rho: x1d + rho_dot * cos - rho * om * sin  # noqa: E731
    return dict(
        v1=float(x1d), v2=vert(r2d, v["R2"]), v3=vert(r3d, v["R3"]),
        v4=vert(r3d + r4d, v["R3"] + v["R4"]), theta0=th, omega0=float(om),
    )


if __name__ == "__main__":
    for written in write_models():
        print(f"wrote {written}")
