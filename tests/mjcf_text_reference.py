"""The MJCF text generator that grf_mujoco.model used before it built models
through ``mujoco.MjSpec``, frozen here as an independent reference.

tests/test_model_spec.py compiles this text and the MjSpec model for several
parameter sets and requires every compiled number to be bit-identical, so a
change of the builder that moves the physics by one ulp fails.  Do not
"fix" this file to follow the builder: it is the old truth.
"""

from __future__ import annotations

from grf_mujoco.params import Params, touchdown_positions, touchdown_velocities

EPS_MASS = 1e-6  # kg
EPS_INERTIA = 1e-8  # kg·m²
COLE_NAMES = ("Ac", "a", "b", "c", "d", "e")


def _f(x: float) -> str:
    return repr(float(x))


def _radius(mass: float) -> float:
    return 0.03 * mass ** (1.0 / 3.0)


def _point_body(name, joint, pos_z, mass, stiffness, damping, rgba, inner=""):
    return f"""
<body name="{name}" pos="0 0 {_f(pos_z)}">
  <joint name="{joint}" type="slide" axis="0 0 1" stiffness="{_f(stiffness)}" damping="{_f(damping)}"/>
  <inertial pos="0 0 0" mass="{_f(mass)}" diaginertia="{EPS_INERTIA} {EPS_INERTIA} {EPS_INERTIA}"/>
  <geom name="{name}_geom" type="sphere" size="{_radius(mass):.4f}" rgba="{rgba}"/>
  <site name="{name}_site"/>{inner}
</body>"""


def _indent(text: str, n: int) -> str:
    pad = " " * n
    return "\n".join(pad + line if line.strip() else line for line in text.splitlines())


def _extension(cole, clamp: bool) -> str:
    config = "".join(
        f'\n        <config key="{k}" value="{float(v)!r}"/>' for k, v in zip(COLE_NAMES, cole)
    )
    return (
        f'  <extension>\n    <plugin plugin="grf_mujoco.cole">\n      <instance name="ground">'
        f'{config}\n        <config key="clamp" value="{1 if clamp else 0}"/>'
        f'\n        <config key="joint" value="x1"/>\n      </instance>\n    </plugin>\n  </extension>\n'
    )


def _chain(p: Params, kind: str) -> tuple[str, float]:
    m4 = _point_body("upper_wobble", "r4", p.R4, p.m4, p.k45, p.c4, "0.85 0.55 0.35 1")
    m3 = _point_body("upper_rigid", "r3", p.R3, p.m3, p.k1, p.c1, "0.75 0.3 0.3 1", _indent(m4, 2))
    m2 = _point_body("shank_wobble", "r2", p.R2, p.m2, p.k2, p.c2, "0.9 0.6 0.6 1")
    leg_geom = (
        f'<geom name="leg_geom" type="capsule" fromto="0 0 0 0 0 {_f(p.R3)}" '
        f'size="0.018" rgba="0.6 0.6 0.65 0.6"/>'
    )
    if kind == "4dof":
        return f"\n{leg_geom}{m2}{m3}", p.m1
    leg_inertia = p.I_shank - 3 * EPS_INERTIA
    chain = f"""
<body name="leg">
  <joint name="theta" type="hinge" axis="0 -1 0" stiffness="{_f(p.k_theta)}"/>
  <inertial pos="0 0 0" mass="{EPS_MASS}" diaginertia="{_f(leg_inertia)} {_f(leg_inertia)} {_f(leg_inertia)}"/>
  {leg_geom}{_indent(m2, 2)}{_indent(m3, 2)}
</body>"""
    return chain, p.m1 - EPS_MASS


def mjcf_text(
    p: Params,
    kind: str = "5dof",
    *,
    dt: float = 1e-4,
    integrator: str = "RK4",
    clamp: bool = True,
    ground: str = "callback",
) -> str:
    """The old generator's MJCF text (its header comment left out)."""
    chain, foot_mass = _chain(p, kind)
    qpos = " ".join(_f(v) for v in touchdown_positions(p, kind))
    qvel = " ".join(_f(v) for v in touchdown_velocities(p, kind))
    numerics = "\n".join(
        f'    <numeric name="cole_{n}" data="{_f(v)}"/>' for n, v in zip(COLE_NAMES, p.cole)
    )
    extension = _extension(p.cole, clamp) if ground == "plugin" else ""
    return f"""<mujoco model="grf_{kind}">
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
      <inertial pos="0 0 0" mass="{_f(foot_mass)}" diaginertia="{EPS_INERTIA} {EPS_INERTIA} {EPS_INERTIA}"/>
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
