"""The MjSpec builder and the reader: the same compiled numbers as the old
text generator, every parameter read back, and one-line errors for missing names."""

import math
import re
import subprocess
import sys

import mujoco
import numpy as np
import pytest
from mjcf_text_reference import mjcf_text

from grf_mujoco import model as mjcf
from grf_mujoco.engine import plugin
from grf_mujoco.errors import ParameterError
from grf_mujoco.params import make_params

# awkward numbers on purpose: many digits, tiny and large, a negative omega0
PARAMETER_SETS = {
    "andrade2015 soft": (make_params(), {}),
    "liu_nigg2000 hard": (
        make_params("liu_nigg2000", "hard"),
        dict(dt=2e-4, integrator="Euler", clamp=False),
    ),
    "odd digits": (
        make_params(
            m1=6.123456789012345,
            m4=49.99999999999999,
            R2=0.2345678901234567,
            R4=0.1,
            k1=6543.210987654321,
            k3=1e-3,
            k5=1234.5,
            c4=0.0,
            ka=7.03,
            kk=13.86,
            a=987654.3210123,
            b=1.3333333333333333,
            theta0=12.345678,
            omega0=-123.456789,
            v3=-1.9999999999999998,
            g=9.80665,
        ),
        dict(dt=1e-5, integrator="implicitfast"),
    ),
    "speed": (make_params(speed_kmh=17.3, I_shank=0.3141592653589793), dict(integrator="implicit")),
}


def _mjb(model: mujoco.MjModel) -> bytes:
    buffer = np.zeros(mujoco.mj_sizeModel(model), np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


def _differing_fields(a: mujoco.MjModel, b: mujoco.MjModel) -> list[str]:
    """Names of the array fields of MjModel and opt that differ (for the failure message)."""
    out = []
    for owner, prefix in ((a, ""), (a.opt, "opt.")):
        other = b if owner is a else b.opt
        for name in dir(owner):
            value = getattr(owner, name, None)
            if name.startswith("_") or not isinstance(value, (np.ndarray, float, int)):
                continue
            if not np.array_equal(
                np.asarray(value), np.asarray(getattr(other, name)), equal_nan=True
            ):
                out.append(prefix + name)
    return out


@pytest.mark.parametrize("ground", mjcf.GROUNDS)
@pytest.mark.parametrize("kind", mjcf.KINDS)
@pytest.mark.parametrize("name", PARAMETER_SETS)
def test_spec_compiles_to_the_old_text_generators_model_bit_for_bit(name, kind, ground):
    """Masses (with the 1e-6 kg bookkeeping), inertias, springs, dampers, tendon,
    gravity, keyframe, numerics, time step: the whole binary model is identical,
    whether compiled from the spec or from its MJCF text."""
    params, settings = PARAMETER_SETS[name]
    if ground == "plugin":
        plugin.load()
    old_text = mjcf_text(params, kind, ground=ground, **settings)
    if ground == "plugin":  # what the old generator lacked: the instance on the foot, its sensor
        old_text = old_text.replace(
            '<site name="foot_site"/>', '<site name="foot_site"/><plugin instance="ground"/>'
        )
        old_text = old_text.replace(
            "  <custom>", '  <sensor><plugin name="grf" instance="ground"/></sensor>\n  <custom>'
        )
    old = mujoco.MjModel.from_xml_string(old_text)
    new = mjcf.build_model(params, kind, ground=ground, **settings)
    text = mjcf.mjcf_string(params, kind, ground=ground, **settings)
    reloaded = mujoco.MjModel.from_xml_string(text)
    assert _mjb(new) == _mjb(old), _differing_fields(old, new)
    assert _mjb(reloaded) == _mjb(old), _differing_fields(old, reloaded)
    assert (ground == "plugin") == mjcf.uses_plugin(new) == ("grf_mujoco.cole" in text)


@pytest.mark.parametrize("kind", mjcf.KINDS)
@pytest.mark.parametrize("name", PARAMETER_SETS)
def test_every_parameter_the_model_encodes_is_read_back(name, kind):
    """The builder takes each value from Params and the reader finds it again."""
    params, settings = PARAMETER_SETS[name]
    got, got_kind = mjcf.params_from_model(mjcf.build_model(params, kind, **settings))
    assert got_kind == kind
    assert mjcf.numeric(mjcf.build_model(params, kind, **settings), "cole_clamp") == (
        0.0 if settings.get("clamp") is False else 1.0
    )
    names = [
        "m1",
        "m2",
        "m3",
        "m4",
        "R2",
        "R3",
        "R4",
        "k1",
        "k2",
        "k3",
        "c1",
        "c2",
        "c4",
        "ka",
        "kk",
        "Ac",
        "a",
        "b",
        "c",
        "d",
        "e",
        "v1",
        "v2",
        "v3",
        "v4",
        "g",
    ]
    if kind == "5dof":
        names += ["I_shank", "theta0"]
        assert got.omega0 == pytest.approx(params.omega0_effective, rel=1e-15)
    for field in names:
        assert getattr(got, field) == pytest.approx(getattr(params, field), rel=1e-12, abs=1e-12), (
            field
        )
    assert got.k4 + got.k5 == params.k45


def test_the_header_names_the_model_and_how_to_regenerate():
    text = mjcf.mjcf_string(make_params(), "5dof")
    assert "Andrade et al. (2015) 5-DOF" in text and "python -m grf_mujoco.model" in text
    assert "Nigg & Liu (1999) 4-DOF" in mjcf.mjcf_string(make_params(), "4dof")


@pytest.mark.parametrize(
    "kind, old, new, missing",
    [
        ("4dof", 'name="k3"', 'name="k9"', "MJCF: no tendon named 'k3'; the runner needs it"),
        ("4dof", 'name="r4"', 'name="q4"', "MJCF: no joint named 'r4'; the runner needs it"),
        ("5dof", 'name="leg"', 'name="shin"', "MJCF: no body named 'leg'; the runner needs it"),
        ("5dof", 'name="upper_wobble"', 'name="m4"', "MJCF: no body named 'upper_wobble'"),
        ("5dof", 'name="touchdown"', 'name="td"', "MJCF: no keyframe named 'touchdown'; it holds"),
        ("4dof", 'name="cole_e"', 'name="cole_E"', "MJCF: no <custom> numeric 'cole_e'"),
    ],
)
def test_a_missing_name_is_one_line_naming_it(kind, old, new, missing):
    text = mjcf.mjcf_string(make_params(), kind)
    assert old in text
    model = mujoco.MjModel.from_xml_string(text.replace(old, new))
    with pytest.raises(ParameterError) as info:
        mjcf.params_from_model(model)
    assert str(info.value).startswith(missing) and "\n" not in str(info.value)


def test_without_the_kind_text_the_joints_tell_the_kind():
    for kind in mjcf.KINDS:
        text = mjcf.mjcf_string(make_params(), kind).replace('name="grf_model"', 'name="other"')
        assert mjcf.model_kind(mujoco.MjModel.from_xml_string(text)) == kind


def test_without_ka_kk_the_hinge_stiffness_is_read_as_ka():
    text = mjcf.mjcf_string(make_params(), "5dof")
    for name in ("ka", "kk"):
        text = text.replace(f'<numeric name="{name}"', f'<numeric name="x_{name}"')
    got, _ = mjcf.params_from_model(mujoco.MjModel.from_xml_string(text))
    assert got.kk == 0.0
    assert got.ka == pytest.approx((11.54 + 8.46), rel=1e-12)


@pytest.mark.parametrize(
    "argument, value, message",
    [
        ("kind", "6dof", "model = '6dof': unknown; valid: 4dof, 5dof"),
        ("ground", "soil", "ground = 'soil': unknown; valid: callback, plugin"),
        (
            "integrator",
            "RK45",
            "integrator = 'RK45': unknown; valid: Euler, RK4, implicitfast, implicit",
        ),
    ],
)
def test_bad_build_arguments_are_named(argument, value, message):
    kwargs = {"kind": "5dof", argument: value}
    with pytest.raises(ParameterError, match=f"^{re.escape(message)}$"):
        mjcf.build_spec(make_params(), **kwargs)


def test_model_path_names_the_shipped_file_or_refuses_the_kind():
    assert mjcf.model_path("4dof") == mjcf.MODELS_DIR / "nigg_liu_4dof.xml"
    assert mjcf.model_path("5dof").is_file()
    with pytest.raises(ParameterError, match="^model = '3dof': unknown; valid: 4dof, 5dof$"):
        mjcf.model_path("3dof")


def test_mass_radius_grows_as_the_cube_root():
    assert mjcf.mass_radius(8.0) == pytest.approx(0.06)
    assert mjcf.mass_radius(1.0) == 0.03
    assert math.isclose(mjcf.mass_radius(27.0) / mjcf.mass_radius(1.0), 3.0)


def test_python_m_grf_mujoco_model_writes_the_checked_in_files(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "grf_mujoco.model", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("wrote ") == len(mjcf.KINDS) * len(mjcf.GROUNDS)
    for ground in mjcf.GROUNDS:
        for kind in mjcf.KINDS:
            path = mjcf.model_path(kind, ground=ground)
            assert (tmp_path / path.name).read_text() == path.read_text()


def test_the_integrators_are_mujocos_by_their_mjcf_names():
    """Each name the engine and the builder take is what MuJoCo's own MJCF parser reads it as,
    and the names are four integrators (MuJoCo 4's "discrete" is not offered)."""
    from grf_mujoco.engine import stance

    for name, value in stance.INTEGRATORS.items():
        xml = f'<mujoco><option integrator="{name}"/><worldbody/></mujoco>'
        assert mujoco.MjModel.from_xml_string(xml).opt.integrator == value, name
        assert mjcf.build_model(make_params(), "4dof", integrator=name).opt.integrator == value
    assert len(set(stance.INTEGRATORS.values())) == len(stance.INTEGRATORS) == 4
