"""The native ground-force plugin: the same force as the Python callback, to the bit."""

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from grf_mujoco import simulate
from grf_mujoco.engine import plugin
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.model import build_model, mjcf_string
from grf_mujoco.params import make_params


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
@pytest.mark.parametrize("sole, clamp", [("soft", True), ("hard", True), ("hard", False)])
def test_plugin_and_callback_give_the_same_stance(kind, sole, clamp):
    p = make_params(sole=sole, speed_kmh=20.0)
    cb = simulate(p, model=kind, clamp=clamp, dt=1e-4, ground="callback")
    pl = simulate(p, model=kind, clamp=clamp, dt=1e-4, ground="plugin")
    assert pl.ground == "plugin" and cb.ground == "callback"
    assert len(pl.t) == len(cb.t)
    np.testing.assert_array_equal(pl.q, cb.q)
    np.testing.assert_array_equal(pl.grf_n, cb.grf_n)
    if kind == "5dof":
        np.testing.assert_array_equal(pl.grf_x_n, cb.grf_x_n)
    assert pl.metrics == cb.metrics


def _initial_state(m):
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    return state


def test_plugin_rereads_its_config_when_one_mjdata_serves_several_models():
    """rollout reuses one mjData across models: each must still feel its own sole."""
    params = [make_params(sole=s) for s in ("soft", "hard", "soft")]
    models = [build_model(p, "4dof", ground="plugin") for p in params]
    n = 1500
    states, _ = rollout.rollout(
        models, mujoco.MjData(models[0]), np.stack([_initial_state(m) for m in models]), nstep=n
    )
    for p, st in zip(params, states):
        ref = simulate(p, model="4dof", t_max=n * 1e-4, dt=1e-4, stop_at_liftoff=False)
        np.testing.assert_array_equal(st[:, 1:5], ref.q[1:])
    assert not np.array_equal(states[0], states[1])


def test_the_plugin_reads_the_sole_from_the_models_numerics():
    """Writing a sole into a compiled model changes the force (the fast path relies on it)."""
    soft, hard = make_params(sole="soft"), make_params(sole="hard", speed_kmh=24.0)
    m = build_model(soft, "5dof", ground="plugin", clamp=True)
    for name, value in zip(("Ac", "a", "b", "c", "d", "e"), hard.cole):
        m.numeric(f"cole_{name}").data[0] = value
    m.numeric("cole_clamp").data[0] = 0.0
    m.key("touchdown").qvel[:] = build_model(hard, "5dof").key("touchdown").qvel
    n = 2500
    states, _ = rollout.rollout(m, mujoco.MjData(m), _initial_state(m), nstep=n)
    ref = simulate(hard, model="5dof", t_max=n * 1e-4, dt=1e-4, clamp=False, stop_at_liftoff=False)
    np.testing.assert_array_equal(states[0, :, 1:6], ref.q[1:])
    assert np.any(ref.grf_n < 0.0)  # the clamp was lifted too: the raw law pulls at rebound


def test_without_numerics_the_plugin_takes_the_config(tmp_path):
    path = tmp_path / "config_only.xml"
    text = mjcf_string(make_params(sole="hard"), "4dof", ground="plugin")
    start = text.index("<custom>", text.index("-->"))  # the element, not the header's words
    stop = text.index("</custom>") + len("</custom>")
    path.write_text(text[:start] + text[stop:])
    plugin.load()
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.nnumeric == 0
    n = 1500
    states, _ = rollout.rollout(m, mujoco.MjData(m), _initial_state(m), nstep=n)
    ref = simulate(
        make_params(sole="hard"), model="4dof", t_max=n * 1e-4, dt=1e-4, stop_at_liftoff=False
    )
    np.testing.assert_array_equal(states[0, :, 1:5], ref.q[1:])
    path.write_text((text[:start] + text[stop:]).replace('<config key="b" value="1.38"/>', ""))
    with pytest.raises(ValueError, match="config 'b' is missing \\(and no numeric 'cole_b'\\)"):
        mujoco.MjModel.from_xml_path(str(path))


def test_an_mjcf_file_declaring_the_plugin_uses_it(tmp_path):
    path = tmp_path / "with_plugin.xml"
    path.write_text(mjcf_string(make_params(sole="hard"), "5dof", ground="plugin"))
    r = simulate(model=path, t_max=0.1)
    assert r.ground == "plugin"
    ref = simulate(make_params(sole="hard"), model="5dof", t_max=0.1, dt=1e-4)
    np.testing.assert_array_equal(r.grf_n, ref.grf_n)
    with pytest.raises(ParameterError, match="this MJCF declares the grf_mujoco.cole plugin"):
        simulate(model=path, ground="callback")


def test_a_bad_plugin_config_is_a_clear_error(tmp_path):
    path = tmp_path / "bad.xml"
    text = mjcf_string(make_params(), "4dof", ground="plugin")
    path.write_text(text.replace('key="joint" value="x1"', 'key="joint" value="ankle"'))
    with pytest.raises(ParameterError, match="no slide joint named 'ankle'"):
        simulate(model=path)
    path.write_text(text.replace('key="b" value="1.56"', 'key="b" value="soft"'))
    with pytest.raises(ParameterError, match="config 'b' = 'soft' is not a number"):
        simulate(model=path)


def test_the_plugin_refuses_another_mujoco_version(monkeypatch):
    monkeypatch.setattr(mujoco, "__version__", "4.1.0")
    with pytest.raises(SimulationError, match="built for 4.0.1; install mujoco==4.0.1"):
        plugin.load()


def test_a_clamp_that_disagrees_with_the_plugin_file_is_refused():
    m = build_model(make_params(), "4dof", ground="plugin")  # configured with clamp = 1
    with pytest.raises(
        ParameterError,
        match=r"clamp = False: this MJCF's ground-force plugin is "
        r"configured with clamp = 1",
    ):
        simulate(model=m, clamp=False, t_max=0.01)
    assert simulate(model=m, clamp=True, t_max=0.01).clamp is True
