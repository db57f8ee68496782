"""Reading a model back: its kind, its parameters and its ``<custom>`` values.

The inverse of :mod:`grf_mujoco.model.build`, through MuJoCo's named
accessors (``m.joint("r2").stiffness``, ``m.key("touchdown").qvel``), so an
MJCF written by hand, or edited, runs as long as it has the names the runner
needs; a missing one is a one-line ParameterError naming it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco

from grf_mujoco import mjstate as plugin
from grf_mujoco.checks import read_regular_file
from grf_mujoco.errors import ParameterError
from grf_mujoco.mjstate import compiling
from grf_mujoco.model.build import COLE_NAMES, FOOT_BODY, JOINTS, check_kind
from grf_mujoco.model.contract import check_mechanism, check_options
from grf_mujoco.params import Params, make_params

MAX_MJCF_BYTES = 64 << 20  # bytes: the shipped files are ~10 kB; bounds what a wrong path reads
_POINT_BODIES = ("shank_wobble", "upper_rigid", "upper_wobble")


def _named(view: Callable[[str], Any], name: str, what: str, why: str = "the runner needs it"):
    """``view(name)``, or a ParameterError naming what is missing (the views raise KeyError)."""
    try:
        return view(name)
    except KeyError:
        raise ParameterError(f"MJCF: no {what} named {name!r}; {why}") from None


def numeric(model: mujoco.MjModel, name: str) -> float | None:
    """The value of the ``<custom>`` numeric ``name``, or None if the model has none."""
    try:
        return float(model.numeric(name).data[0])
    except KeyError:
        return None


def uses_plugin(model: mujoco.MjModel) -> bool:
    """True when the model declares the native ground-force plugin."""
    return model.nplugin > 0


def _text(model: mujoco.MjModel, name: str) -> str | None:
    # MuJoCo 4.0.1 has no named view of <custom> texts: look the id up.
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, name)
    if i < 0:
        return None
    start, size = model.text_adr[i], model.text_size[i]
    return bytes(model.text_data[start : start + size]).rstrip(b"\0").decode()


def model_kind(model: mujoco.MjModel) -> str:
    """``"4dof"`` or ``"5dof"``, from the ``grf_model`` text or the joints present."""
    kind = _text(model, "grf_model")
    if kind is None:
        kind = "5dof" if _has(model.joint, "theta") else "4dof"
    check_kind(kind)
    for i, name in enumerate(JOINTS[kind]):
        joint = _named(model.joint, name, "joint")
        if model.nq != len(JOINTS[kind]) or joint.qposadr[0] != i:
            raise ParameterError(
                f"MJCF: joints must be exactly {', '.join(JOINTS[kind])} in this order"
            )
    _named(model.body, FOOT_BODY, "body")
    return kind


def _has(view: Callable[[str], Any], name: str) -> bool:
    try:
        view(name)
    except KeyError:
        return False
    return True


def params_from_model(model: mujoco.MjModel) -> tuple[Params, str]:
    """Recover (Params, kind) from an MJCF model built like :func:`~grf_mujoco.model.build_spec`.

    The masses, lever arms, stiffnesses, dampers and gravity are read from the
    compiled model's own fields; the Cole coefficients, ka and kk from its
    ``<custom>`` numerics; the touchdown state from keyframe ``touchdown``.
    A model that holds more than these say (extra masses, forces, joints,
    constraints, a plugin that disagrees with the numerics, wrong axes) is
    refused: :func:`grf_mujoco.model.contract.check_mechanism`.
    """
    kind = model_kind(model)
    check_options(model)  # before Params(): a gravity along +z is the file's fault, not g's
    values: dict[str, Any] = _cole(model)  # then v0, preset, sole: not numbers
    values.update(_chain(model))
    values["g"] = -float(model.opt.gravity[2])
    ka, kk = numeric(model, "ka"), numeric(model, "kk")
    if kind == "5dof":
        leg = _named(model.body, "leg", "body")
        values["m1"] += float(leg.mass[0])
        # the leg's inertia about the hinge: its own plus the point masses' tiny ones
        values["I_shank"] = float(leg.inertia[1]) + sum(
            float(model.body(n).inertia[1]) for n in _POINT_BODIES
        )
        if ka is None or kk is None:
            k_theta = float(_named(model.joint, "theta", "joint").stiffness[0])
            ka, kk = k_theta / sum(values[m] for m in ("m1", "m2", "m3", "m4")), 0.0
    else:
        values["I_shank"] = make_params().I_shank  # the 4-DOF model has no leg rotation
    values.update(ka=ka or 0.0, kk=kk or 0.0)
    key = _named(model.key, "touchdown", "keyframe", "it holds the touchdown state")
    values.update(_touchdown(values, kind, key.qpos, key.qvel))
    values.update(v0=None, preset="mjcf", sole="mjcf")
    params = Params(**values)
    check_mechanism(model, kind, params)
    return params, kind


def _cole(model: mujoco.MjModel) -> dict[str, float]:
    values = {}
    for name in COLE_NAMES:
        value = numeric(model, f"cole_{name}")
        if value is None:
            raise ParameterError(
                f"MJCF: no <custom> numeric 'cole_{name}' (the Cole coefficient {name})"
            )
        values[name] = value
    return values


def _chain(model: mujoco.MjModel) -> dict[str, float]:
    """Masses, springs, dampers and lever arms of the vertical chain."""
    body = lambda n: _named(model.body, n, "body")  # noqa: E731
    joint = lambda n: _named(model.joint, n, "joint")  # noqa: E731
    stiff = lambda n: float(joint(n).stiffness[0])  # noqa: E731
    damp = lambda n: float(joint(n).damping[0])  # noqa: E731
    k3 = _named(model.tendon, "k3", "tendon")
    return dict(
        m1=float(body(FOOT_BODY).mass[0]),
        m2=float(body("shank_wobble").mass[0]),
        m3=float(body("upper_rigid").mass[0]),
        m4=float(body("upper_wobble").mass[0]),
        # the tendon view names its stiffness "_stiffness": index the array by id instead
        k1=stiff("r3"),
        k2=stiff("r2"),
        k3=float(model.tendon_stiffness[k3.id]),
        # k4 and k5 are in parallel: the file holds their sum, we report it as k4.
        k4=stiff("r4"),
        k5=0.0,
        c1=damp("r3"),
        c2=damp("r2"),
        c4=damp("r4"),
        R2=float(body("shank_wobble").pos[2]),
        R3=float(body("upper_rigid").pos[2]),
        R4=float(body("upper_wobble").pos[2]),
    )


def _touchdown(v: dict, kind: str, qpos, qvel) -> dict[str, float]:
    """Invert :func:`~grf_mujoco.params.touchdown_velocities`: the mass velocities from qvel."""
    if kind == "4dof":
        x1d, r2d, r3d, r4d = (float(x) for x in qvel)
        return dict(v1=x1d, v2=x1d + r2d, v3=x1d + r3d, v4=x1d + r3d + r4d, theta0=0.0, omega0=0.0)
    x1d, om, r2d, r3d, r4d = (float(x) for x in qvel)
    th = float(qpos[1])
    cos, sin = math.cos(th), math.sin(th)
    vert = lambda rho_dot, rho: x1d + rho_dot * cos - rho * om * sin  # noqa: E731
    return dict(
        v1=x1d,
        v2=vert(r2d, v["R2"]),
        v3=vert(r3d, v["R3"]),
        v4=vert(r3d + r4d, v["R3"] + v["R4"]),
        theta0=th,
        omega0=om,
    )


def load_model(path: str | Path) -> mujoco.MjModel:
    """Compile an MJCF file, registering the native plugin first if it declares it.

    MuJoCo's error for a file whose plugin is not registered gets our line
    saying what to call (:func:`grf_mujoco.engine.plugin.not_registered_hint`).
    """
    path = Path(path)
    try:
        exists = path.exists()
    except (OSError, ValueError) as exc:  # a name too long, a loop of links, a NUL
        raise ParameterError(
            f"model = {str(path)[:80]!r}: cannot be read ({getattr(exc, 'strerror', None) or exc})"
        ) from None
    if not exists:
        raise ParameterError(f"model = {str(path)!r}: no such file (or use 4dof / 5dof)")
    # a regular file of bounded size, read by us first: MuJoCo's own reader would hang on a
    # FIFO, read /dev/zero forever, or raise a bare OSError on /proc/self/mem
    text = read_regular_file(path, "model", max_bytes=MAX_MJCF_BYTES).decode(errors="replace")
    _check_timestep_text(text, f"model = {str(path)!r}")
    if plugin.PLUGIN_NAME in text:
        plugin.load()  # the file declares the native ground force
    try:
        with compiling():
            m = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        detail = " ".join(str(exc).split()) or "cannot compile"
        hint = plugin.not_registered_hint(detail)
        if hint is not None:
            raise ParameterError(f"model = {str(path)!r}: MuJoCo: {detail}; {hint}") from None
        raise ParameterError(f"model = {str(path)!r}: malformed MJCF: {detail}") from None
    check_timestep(m, f"model = {str(path)!r}")
    return m


def check_timestep(model: mujoco.MjModel, where: str = "model") -> float:
    """The model's own step (s), finite and > 0, or a one-line ParameterError naming it.

    MuJoCo compiles ``<option timestep="0">``, ``"-0.001"`` and ``"nan"``
    without a word; a run at such a step divides by zero or never ends.
    """
    dt = float(model.opt.timestep)
    if not (math.isfinite(dt) and dt > 0):
        raise ParameterError(f"{where}: <option timestep> = {dt:g} s: must be finite and > 0")
    return dt


_TIMESTEP = re.compile(r"""<option\b[^>]*?\btimestep\s*=\s*["']([^"']*)["']""")


def _check_timestep_text(text: str, where: str) -> None:
    """The file's ``<option timestep>`` as written, refused before MuJoCo compiles it.

    Before: MuJoCo warns on stderr (and writes MUJOCO_LOG.TXT) for a "nan";
    :func:`check_timestep` on the compiled model stays the check that counts.
    """
    for written in _TIMESTEP.findall(text):
        try:
            dt = float(written)
        except ValueError:
            continue  # MuJoCo names what it cannot read
        if not (math.isfinite(dt) and dt > 0):
            raise ParameterError(
                f"{where}: <option timestep> = {written.strip()} s: must be finite and > 0"
            )
