"""A user's MJCF is checked for what the runner assumes (issue 15, item 3).

Each variant below edits a generated model in one way that the parameter
reader would otherwise ignore; each must be refused in one ParameterError
line naming the element and what was expected, whether it comes as a file,
as an MjModel, or to the reference engine.  The shipped and generated models,
and harmless additions (a sensor, a massless static body), still run.
"""

import math
import re

import mujoco
import numpy as np
import pytest

from grf_mujoco import model as mjcf
from grf_mujoco import simulate
from grf_mujoco.engine import plugin
from grf_mujoco.errors import ParameterError
from grf_mujoco.model import contract
from grf_mujoco.params import make_params

PI_2 = repr(math.pi / 2)
CUSTOM = "\n  <custom>"  # the element (the header comment names it too)
INSTANCE = re.compile(r'      <instance name="ground">.*?</instance>\n', re.S)


def _attr(start: str, attributes: str) -> tuple[str, str]:
    """The edit that adds ``attributes`` to the one element whose text begins ``start``."""
    return start, f"{start} {attributes}"


def _text(kind: str, ground: str) -> str:
    return mjcf.mjcf_string(make_params(), kind, ground=ground)


def _second_instance(text: str) -> str:
    block = INSTANCE.search(text).group(0)
    return text.replace(block, block + block.replace('name="ground"', 'name="ground2"'))


def _move_upper_wobble_to_leg(text: str) -> str:
    """upper_wobble as a sibling of upper_rigid (the joints keep their order)."""
    block = re.search(r'\n {10}<body name="upper_wobble">.*?\n {10}</body>', text, re.S).group(0)
    closing = "\n        </body>"  # upper_rigid's
    return text.replace(block + closing, closing + block.replace("\n  ", "\n"))


# (id, kind, ground, edit: (old, new) or a function of the text, expected message fragment)
CASES = [
    (
        "two plugin instances",
        "5dof",
        "plugin",
        _second_instance,
        "MJCF: the model has 2 plugin instances; expected at most one",
    ),
    (
        "plugin on joint r2",
        "4dof",
        "plugin",
        ('key="joint" value="x1"', 'key="joint" value="r2"'),
        "MJCF: plugin instance 'ground' acts on joint 'r2'; expected joint 'x1'",
    ),
    (
        "plugin Ac 20, numeric 2",
        "5dof",
        "plugin",
        ('key="Ac" value="2.0"', 'key="Ac" value="20.0"'),
        "MJCF: plugin instance 'ground' config Ac = 20.0 but <custom> numeric cole_Ac = 2; "
        "they must be equal",
    ),
    (
        "numeric b differs",
        "4dof",
        "plugin",
        ('<numeric name="cole_b" data="1.56"/>', '<numeric name="cole_b" data="1.5600001"/>'),
        "config b = 1.56 but <custom> numeric cole_b = 1.5600001; they must be equal",
    ),
    (
        "plugin clamp 0, numeric 1",
        "4dof",
        "plugin",
        ('key="clamp" value="1"', 'key="clamp" value="0"'),
        "MJCF: plugin instance 'ground' config clamp = '0' but <custom> numeric cole_clamp says 1",
    ),
    (
        "a foreign plugin",
        "4dof",
        "callback",
        lambda t: t.replace(
            "<asset>", '<extension><plugin plugin="mujoco.sensor.touch_grid"/></extension>\n<asset>'
        ).replace(
            CUSTOM,
            '<sensor><plugin name="tg" plugin="mujoco.sensor.touch_grid" '
            'objtype="site" objname="foot_site"><config key="size" value="7 7"/>'
            '<config key="fov" value="45 45"/><config key="gamma" value="0"/>'
            '<config key="nchannel" value="3"/></plugin></sensor>' + CUSTOM,
        ),
        "MJCF: plugin instance '#0' is not grf_mujoco.cole",
    ),
    (
        "a welded backpack",
        "5dof",
        "callback",
        (
            '<site name="upper_rigid_site"/>',
            '<site name="upper_rigid_site"/><body name="backpack">'
            '<inertial pos="0 0 0" mass="5" diaginertia=".1 .1 .1"/></body>',
        ),
        "MJCF: body 'backpack' has mass 5 kg; only foot, leg, shank_wobble, upper_rigid, "
        "upper_wobble may carry mass (extra bodies are refused, not counted",
    ),
    (
        "a static mass",
        "4dof",
        "callback",
        (
            '<body name="foot">',
            '<body name="rock" pos="1 0 0"><geom size=".1"/></body><body name="foot">',
        ),
        "MJCF: body 'rock' has mass 4.18879",
    ),
    (
        "gravcomp",
        "4dof",
        "callback",
        _attr('<body name="foot"', 'gravcomp="1"'),
        "MJCF: body 'foot' has gravcomp = 1; expected 0",
    ),
    (
        "upper_wobble on the leg",
        "5dof",
        "callback",
        _move_upper_wobble_to_leg,
        "MJCF: body 'upper_wobble' hangs from 'leg'; expected 'upper_rigid'",
    ),
    (
        "an extra joint",
        "4dof",
        "callback",
        (
            '<site name="upper_rigid_site"/>',
            '<site name="upper_rigid_site"/><body name="arm">'
            '<joint name="swing"/><inertial pos="0 0 0" mass="1" diaginertia=".1 .1 .1"/></body>',
        ),
        "MJCF: joints must be exactly x1, r2, r3, r4 in this order",
    ),
    (
        "an actuator",
        "5dof",
        "callback",
        (CUSTOM, '<actuator><motor joint="r2"/></actuator>' + CUSTOM),
        "MJCF: the model has actuators (1, from <actuator>); the mechanism has none",
    ),
    (
        "an equality",
        "4dof",
        "callback",
        (CUSTOM, '<equality><joint joint1="r2" joint2="r3"/></equality>' + CUSTOM),
        "MJCF: the model has equality constraints (1, from <equality>); the mechanism has none",
    ),
    (
        "plastic spring",
        "4dof",
        "callback",
        _attr('<joint name="r2"', 'springyield="0.1"'),
        "MJCF: the model has plastic spring states (1, from springyield)",
    ),
    (
        "native contact on",
        "5dof",
        "callback",
        ('<flag contact="disable"/>', "<flag/>"),
        'MJCF: <flag contact="disable"/> missing: native contact must stay off',
    ),
    (
        "gravity off",
        "4dof",
        "callback",
        _attr('<flag contact="disable"', 'gravity="disable"'),
        'MJCF: <flag gravity="disable"/>: expected enabled',
    ),
    (
        "springs off",
        "4dof",
        "plugin",
        _attr('<flag contact="disable"', 'spring="disable"'),
        'MJCF: <flag spring="disable"/>: expected enabled',
    ),
    (
        "sleep on",
        "5dof",
        "callback",
        _attr('<flag contact="disable"', 'sleep="enable"'),
        'MJCF: <flag sleep="enable"/>: expected disabled',
    ),
    (
        "gravity tilted",
        "5dof",
        "callback",
        _attr("<option", 'gravity="1 0 -9.81"'),
        'MJCF: <option gravity="1 0 -9.81">: expected along -z',
    ),
    (
        "gravity up",
        "4dof",
        "callback",
        _attr("<option", 'gravity="0 0 9.81"'),
        'MJCF: <option gravity="0 0 9.81">: expected along -z',
    ),
    (
        "air",
        "4dof",
        "callback",
        _attr("<option", 'density="1.2"'),
        'MJCF: <option density="1.2" viscosity="0">: expected 0 and 0',
    ),
    (
        "a second tendon",
        "4dof",
        "callback",
        (
            "</tendon>",
            '<fixed name="extra" stiffness="5"><joint joint="r4" coef="1"/></fixed>\n</tendon>',
        ),
        "MJCF: the model has 2 tendons; expected exactly one, the fixed tendon 'k3'",
    ),
    (
        "k3 damped",
        "5dof",
        "callback",
        ('springlength="0">', 'springlength="0" damping="3">'),
        "MJCF: tendon 'k3' has damping = 3; expected 0",
    ),
    (
        "k3 rest length",
        "4dof",
        "callback",
        ('springlength="0">', 'springlength="0.1">'),
        "MJCF: tendon 'k3' has springlength = 0.1 0.1; expected 0",
    ),
    (
        "k3 over r4",
        "4dof",
        "callback",
        ('<joint joint="r2" coef="-1"/>', '<joint joint="r4" coef="-1"/>'),
        "MJCF: tendon 'k3' is over r3 coef 1, r4 coef -1; expected a fixed tendon over r3 (coef 1) "
        "and r2 (coef -1)",
    ),
    (
        "k3 coef 2",
        "4dof",
        "callback",
        ('<joint joint="r3" coef="1"/>', '<joint joint="r3" coef="2"/>'),
        "MJCF: tendon 'k3' is over r3 coef 2, r2 coef -1",
    ),
    (
        "r2 limited",
        "5dof",
        "callback",
        _attr('<joint name="r2"', 'range="-0.1 0.1"'),
        "MJCF: joint 'r2' is limited (range -0.1 0.1); expected unlimited",
    ),
    (
        "r3 armature",
        "4dof",
        "callback",
        _attr('<joint name="r3"', 'armature="0.5"'),
        "MJCF: joint 'r3' has armature = 0.5; expected 0",
    ),
    (
        "r4 friction",
        "5dof",
        "callback",
        _attr('<joint name="r4"', 'frictionloss="2"'),
        "MJCF: joint 'r4' has frictionloss = 2; expected 0",
    ),
    (
        "r2 springref",
        "4dof",
        "callback",
        _attr('<joint name="r2"', 'springref="0.01"'),
        "MJCF: joint 'r2' has springref = 0.01; expected 0",
    ),
    (
        "r3 ref",
        "5dof",
        "callback",
        _attr('<joint name="r3"', 'ref="0.01"'),
        "MJCF: joint 'r3' has ref = 0.01; expected 0",
    ),
    (
        "r2 nonlinear spring",
        "5dof",
        "callback",
        ('stiffness="10000" damping="650"', 'stiffness="10000 5" damping="650"'),
        "MJCF: joint 'r2' has nonlinear stiffness = 5 0; expected 0",
    ),
    (
        "x1 spring",
        "4dof",
        "callback",
        _attr('<joint name="x1"', 'stiffness="100"'),
        "MJCF: joint 'x1' has stiffness = 100; expected 0",
    ),
    (
        "x1 damper",
        "5dof",
        "plugin",
        _attr('<joint name="x1"', 'damping="10"'),
        "MJCF: joint 'x1' has damping = 10; expected 0",
    ),
    (
        "theta damper",
        "5dof",
        "callback",
        _attr('<joint name="theta"', 'damping="1"'),
        "MJCF: joint 'theta' has damping = 1; expected 0",
    ),
    (
        "x1 a hinge",
        "4dof",
        "callback",
        ('name="x1" type="slide"', 'name="x1" type="hinge"'),
        "MJCF: joint 'x1' is a hinge; expected a slide",
    ),
    (
        "theta a slide",
        "5dof",
        "callback",
        _attr('<joint name="theta"', 'type="slide"'),
        "MJCF: joint 'theta' is a slide; expected a hinge",
    ),
    (
        "x1 horizontal",
        "5dof",
        "callback",
        _attr('<joint name="x1"', 'axis="1 0 0"'),
        "MJCF: joint 'x1' axis is (1, 0, 0) in the world at qpos0; expected (0, 0, 1), the foot's "
        "vertical slide",
    ),
    (
        "x1 downwards",
        "4dof",
        "callback",
        _attr('<joint name="x1"', 'axis="0 0 -1"'),
        "MJCF: joint 'x1' axis is (0, 0, -1) in the world",
    ),
    (
        "the foot tipped over",
        "4dof",
        "callback",
        _attr('<body name="foot"', f'euler="{PI_2} 0 0"'),
        "MJCF: joint 'x1' axis is (0, -1, 0) in the world at qpos0; expected (0, 0, 1)",
    ),
    (
        "theta mirrored",
        "5dof",
        "callback",
        ('axis="0 -1 0"', 'axis="0 1 0"'),
        "MJCF: joint 'theta' axis is (0, 1, 0) in the world at qpos0; expected (0, -1, 0), the "
        "pitch hinge, the builder's sign",
    ),
    (
        "theta about x",
        "5dof",
        "callback",
        ('axis="0 -1 0"', 'axis="1 0 0"'),
        "MJCF: joint 'theta' axis is (1, 0, 0)",
    ),
    (
        "the foot turned",
        "5dof",
        "callback",
        _attr('<body name="foot"', f'euler="0 0 {PI_2}"'),
        "MJCF: joint 'theta' axis is (1, 0, 0) in the world at qpos0; expected (0, -1, 0)",
    ),
    (
        "r2 sideways",
        "5dof",
        "callback",
        _attr('<joint name="r2"', 'axis="1 0 0"'),
        "MJCF: joint 'r2' axis is (1, 0, 0) in the world at qpos0; "
        "expected (0, 0, 1), along the leg",
    ),
    (
        "the leg tilted",
        "5dof",
        "callback",
        _attr('<body name="leg"', 'euler="0 0.3 0"'),
        "MJCF: joint 'r2' axis is (0.29552020666",
    ),
    (
        "shank mass off the axis",
        "5dof",
        "callback",
        ('name="shank_wobble" pos="0 0 0.25"', 'name="shank_wobble" pos="0.1 0 0.25"'),
        "MJCF: body 'shank_wobble' has its mass at (0.1, 0, 0.25) m from the hinge; expected "
        "(0, 0, 0.25) on the leg axis",
    ),
    (
        "upper mass off its body",
        "5dof",
        "callback",
        ('pos="0 0 0" mass="12.58"', 'pos="0 0 0.05" mass="12.58"'),
        "MJCF: body 'upper_rigid' has its mass at (0, 0, 0.9) m from the hinge; "
        "expected (0, 0, 0.85)",
    ),
    (
        "leg mass off the hinge",
        "5dof",
        "callback",
        ('pos="0 0 0" mass="1e-06"', 'pos="0 0 0.3" mass="1e-06"'),
        "MJCF: body 'leg' has its mass at (0, 0, 0.3) m from the hinge; expected (0, 0, 0)",
    ),
    (
        "leg inertia rotated",
        "5dof",
        "callback",
        (
            'diaginertia="0.24879996999999998 0.24879996999999998 0.24879996999999998"',
            'fullinertia="0.2 0.3 0.25 0.05 0 0"',
        ),
        "MJCF: body 'leg' inertia about the hinge axis is",
    ),
    (
        "theta spring disagrees with ka + kk",
        "5dof",
        "plugin",
        ('stiffness="1501.4"', 'stiffness="1600"'),
        "MJCF: joint 'theta' stiffness = 1600 N·m/rad but <custom> ka + kk = 20 N·m/(rad·kg) times "
        "the mass 75.07 kg is 1501.4; they must agree",
    ),
    (
        "keyframe pre-stretched",
        "4dof",
        "callback",
        ('qpos="0 0 0 0"', 'qpos="0 0.01 0 0"'),
        "MJCF: keyframe 'touchdown' qpos of joint 'r2' = 0.01; expected 0",
    ),
    (
        "keyframe foot in the ground",
        "5dof",
        "callback",
        ('qpos="0 0.26', 'qpos="-0.01 0.26'),
        "MJCF: keyframe 'touchdown' qpos of joint 'x1' = -0.01; expected 0",
    ),
    (
        "keyframe late",
        "4dof",
        "callback",
        _attr('<key name="touchdown"', 'time="0.1"'),
        "MJCF: keyframe 'touchdown' time = 0.1 s; expected 0",
    ),
]


def _variant(kind: str, ground: str, edit) -> str:
    text = _text(kind, ground)
    if callable(edit):
        new = edit(text)
    else:
        old, replacement = edit
        assert text.count(old) == 1, old
        new = text.replace(old, replacement)
    assert new != text
    return new


def _refused(call, fragment: str) -> str:
    with pytest.raises(ParameterError) as info:
        call()
    message = str(info.value)
    assert fragment in message, message
    assert "\n" not in message and message.startswith("MJCF: ")
    return message


@pytest.mark.parametrize("how", ["path", "MjModel", "reference"])
@pytest.mark.parametrize("name, kind, ground, edit, fragment", CASES, ids=[c[0] for c in CASES])
def test_each_departure_from_the_mechanism_is_refused_in_one_line(
    name, kind, ground, edit, fragment, how, tmp_path
):
    text = _variant(kind, ground, edit)
    plugin.load()  # the variants that declare the plugin compile only with it registered
    if how == "path":
        path = tmp_path / "variant.xml"
        path.write_text(text)
        _refused(lambda: simulate(model=path, t_max=0.01), fragment)
    else:
        model = mujoco.MjModel.from_xml_string(text)
        engine = "reference" if how == "reference" else "mujoco"
        _refused(lambda: simulate(model=model, t_max=0.01, engine=engine), fragment)


def test_the_cases_cover_every_kind_and_ground():
    assert {(c[1], c[2]) for c in CASES} == {(k, g) for k in mjcf.KINDS for g in mjcf.GROUNDS}


@pytest.mark.parametrize("ground", mjcf.GROUNDS)
@pytest.mark.parametrize("kind", mjcf.KINDS)
def test_generated_models_pass_and_weigh_what_the_parameters_say(kind, ground):
    for params in (make_params(), make_params("liu_nigg2000", "hard", m4=61.3, R4=0.2)):
        model = mjcf.build_model(params, kind, ground=ground)
        got, got_kind = mjcf.params_from_model(model)
        assert got_kind == kind
        assert mujoco.mj_getTotalmass(model) == pytest.approx(got.body_mass, rel=1e-12)
        assert got.body_mass == pytest.approx(params.body_mass, rel=1e-12)


@pytest.mark.parametrize("kind", mjcf.KINDS)
def test_the_shipped_models_pass(kind):
    model = mujoco.MjModel.from_xml_path(str(mjcf.model_path(kind)))
    assert mjcf.params_from_model(model)[1] == kind
    assert contract.plugin_config(model) is None


def test_harmless_additions_run_exactly_as_the_original(tmp_path):
    """A sensor, a site and a massless static body change nothing, so they are accepted."""
    text = _text("5dof", "callback")
    extra = text.replace(
        '<body name="foot">',
        '<body name="marker" pos="1 0 0"><site name="m"/></body><body name="foot">',
    ).replace(
        CUSTOM,
        '<sensor><jointpos joint="r2"/><framepos objtype="site" objname="m"/></sensor>' + CUSTOM,
    )
    path = tmp_path / "extra.xml"
    path.write_text(extra)
    plain, added = simulate(model=mujoco.MjModel.from_xml_string(text)), simulate(model=path)
    np.testing.assert_array_equal(added.grf_n, plain.grf_n)
    np.testing.assert_array_equal(added.q, plain.q)


def test_a_plugin_file_refuses_the_callback_too(tmp_path):
    """One ground force: the file's plugin, not the plugin plus a callback."""
    path = tmp_path / "plugin.xml"
    path.write_text(_text("4dof", "plugin"))
    with pytest.raises(
        ParameterError, match="^ground = 'callback': this MJCF declares the grf_mujoco.cole plugin$"
    ):
        simulate(model=path, ground="callback")
    assert simulate(model=path, t_max=0.05).ground == "plugin"


def test_the_plugin_config_is_read_in_the_plugins_attribute_order():
    """PLUGIN_KEYS must be cole_plugin.c's kAttributes: MuJoCo stores the values in that order."""
    source = plugin.library_path().rsplit("/", 1)[0] + "/cole_plugin.c"
    declared = re.search(r"kAttributes\[\] = \{([^}]*)\}", open(source).read()).group(1)
    assert tuple(re.findall(r'"([^"]+)"', declared)) == contract.PLUGIN_KEYS
    params = make_params(a=654321.5, e=1.25)
    model = mjcf.build_model(params, "4dof", ground="plugin", clamp=False)
    config = contract.plugin_config(model)
    assert [float(config[k]) for k in mjcf.COLE_NAMES] == list(params.cole)
    assert (config["clamp"], config["joint"]) == ("0", "x1")


def test_a_config_that_is_not_a_number_is_named():
    """Reached for an MjModel whose config MuJoCo accepted but the agreement check cannot read."""
    plugin.load()
    spec = mujoco.MjSpec.from_string(_text("4dof", "plugin"))
    spec.plugins[0].config = {**spec.plugins[0].config, "clamp": "yes"}
    model = spec.compile()
    _refused(
        lambda: mjcf.params_from_model(model),
        "MJCF: plugin instance 'ground' config 'clamp' = 'yes' is not a number",
    )
