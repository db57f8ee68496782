"""The shipped MJCF files: plain MuJoCo loads and steps them; they match the presets."""

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from grf_mujoco import model as mjcf
from grf_mujoco.engine.callback import ground_force
from grf_mujoco.params import PARAMETERS, make_params

MODELS = [mjcf.MODELS_DIR / name for name in mjcf.MODEL_FILES.values()]  # the plain files
GROUNDS_KINDS = [(g, k) for g in mjcf.GROUNDS for k in mjcf.KINDS]


def test_every_kind_has_a_file_and_a_plugin_file():
    names = {p.name for p in Path(mjcf.MODELS_DIR).glob("*.xml")}
    assert names == set(mjcf.MODEL_FILES.values()) | set(mjcf.PLUGIN_MODEL_FILES.values())


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.name)
def test_plain_mujoco_loads_and_steps_without_warnings(path):
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("touchdown").id)
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    cole = tuple(float(m.numeric(f"cole_{n}").data[0]) for n in mjcf.COLE_NAMES)
    n = int(round(0.4 / m.opt.timestep))
    min_x1 = 0.0
    with ground_force(m, cole):
        for _ in range(n):
            mujoco.mj_step(m, d)
            min_x1 = min(min_x1, d.qpos[0])
    assert d.time == pytest.approx(0.4)
    assert int(np.sum(d.warning.number)) == 0
    assert np.all(np.isfinite(d.qpos))
    # the ground held the body: the foot went in by about a centimetre, not through
    assert -0.05 < min_x1 < -0.005


@pytest.mark.parametrize("ground, kind", GROUNDS_KINDS)
def test_checked_in_files_are_the_generators_output(ground, kind):
    want = mjcf.mjcf_string(make_params(), kind, ground=ground)
    assert mjcf.model_path(kind, ground=ground).read_text() == want, (
        "models/ is stale: run `python -m grf_mujoco.model`"
    )


def test_write_models_writes_the_checked_in_files(tmp_path):
    written = mjcf.write_models(tmp_path)
    assert [p.name for p in written] == [
        mjcf.model_path(k, ground=g).name for g, k in GROUNDS_KINDS
    ]
    for path in written:
        assert path.read_text() == (mjcf.MODELS_DIR / path.name).read_text(), path.name


@pytest.mark.parametrize("ground, kind", GROUNDS_KINDS)
def test_checked_in_files_compile_to_the_builders_model(ground, kind):
    """The file keeps every digit: loading it gives the model build_model compiles, byte-exact."""
    from_file = mujoco.MjModel.from_xml_path(str(mjcf.model_path(kind, ground=ground)))
    assert _mjb(from_file) == _mjb(mjcf.build_model(make_params(), kind, ground=ground))


SHARED = [
    n
    for n in PARAMETERS
    if n not in ("k4", "k5", "v0", "omega0", "theta0", "I_shank", "R2", "R3", "R4")
]


@pytest.mark.parametrize("kind", mjcf.KINDS)
def test_mjcf_defaults_agree_with_the_preset(kind):
    """Read the file with plain MuJoCo and compare every parameter it encodes."""
    m = mujoco.MjModel.from_xml_path(str(mjcf.model_path(kind)))
    got, got_kind = mjcf.params_from_model(m)
    want = make_params()
    assert got_kind == kind
    for name in SHARED:
        assert getattr(got, name) == pytest.approx(getattr(want, name), rel=1e-12, abs=1e-12), name
    assert got.k4 + got.k5 == pytest.approx(want.k4 + want.k5)
    if kind == "5dof":
        for name in ("I_shank", "R2", "R3", "R4", "theta0"):
            assert getattr(got, name) == pytest.approx(getattr(want, name), rel=1e-12, abs=1e-12), (
                name
            )
        assert got.omega0 == pytest.approx(math.radians(-150.0))
        assert m.joint("theta").stiffness[0] == pytest.approx((11.54 + 8.46) * 75.07)


@pytest.mark.parametrize("kind", mjcf.KINDS)
def test_touchdown_keyframe_gives_the_vertical_velocities(kind):
    """MuJoCo's own kinematics of the keyframe: each mass moves down at v_i."""
    p = make_params()
    m = mujoco.MjModel.from_xml_path(str(mjcf.model_path(kind)))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    vel = np.zeros(6)
    for body, v in (
        ("foot", p.v1),
        ("shank_wobble", p.v2),
        ("upper_rigid", p.v3),
        ("upper_wobble", p.v4),
    ):
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, m.body(body).id, vel, 0)
        assert vel[5] == pytest.approx(v, abs=1e-12), body
    if kind == "5dof":  # the hip moves forward at |omega0|*R3*cos(theta0)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, m.body("upper_rigid").id, vel, 0)
        rho3_dot = d.qvel[3]
        expected = -rho3_dot * math.sin(p.theta0) + 0.85 * math.radians(150) * math.cos(p.theta0)
        assert vel[3] == pytest.approx(expected, rel=1e-12)


def test_total_mass_is_the_body_mass():
    for kind in mjcf.KINDS:
        m = mujoco.MjModel.from_xml_path(str(mjcf.model_path(kind)))
        assert float(np.sum(m.body_mass)) == pytest.approx(75.07, rel=1e-12)


def test_models_readme_lists_every_parameter_with_the_preset_values():
    """models/README.md's table is checked against the presets, value by value."""
    text = (Path(mjcf.MODELS_DIR) / "README.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[0].startswith("`"):
            rows[cells[0].strip("`")] = cells
    assert list(rows) == list(PARAMETERS)
    for name, (_, unit, andrade, liu, _, _) in rows.items():
        assert unit == PARAMETERS[name].unit, name
        for preset, cell in (("andrade2015", andrade), ("liu_nigg2000", liu)):
            values = [None if v.strip() == "–" else float(v) for v in cell.split("/")]
            soles = ("soft", "hard") if len(values) == 2 else ("soft",)
            for sole, v in zip(soles, values):
                want = make_params(preset, sole).user_values()[name]
                assert v == (None if want is None else pytest.approx(want)), (preset, sole, name)


def _mjb(model: mujoco.MjModel) -> bytes:
    """The whole compiled model as MuJoCo saves it (every number, name and size)."""
    buffer = np.zeros(mujoco.mj_sizeModel(model), np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()
