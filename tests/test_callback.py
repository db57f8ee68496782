"""The mjcb_passive context: restores what was there, acts only on its model."""

import mujoco
import numpy as np
import pytest

from grf_mujoco.engine import callback
from grf_mujoco.engine.callback import ground_force
from grf_mujoco.errors import SimulationError
from grf_mujoco.ground import cole_force
from grf_mujoco.model import build_model
from grf_mujoco.params import make_params

P = make_params()


def _model_in_ground():
    m = build_model(P, "4dof")
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qpos[0], d.qvel[0] = -0.01, -1.0  # 1 cm in the ground, moving down
    return m, d


def test_force_lands_in_qfrc_passive_on_x1():
    m, d = _model_in_ground()
    mujoco.mj_forward(m, d)
    base = d.qfrc_passive.copy()
    with ground_force(m, P.cole):
        mujoco.mj_forward(m, d)
    expected = cole_force(-0.01, -1.0, *P.cole)
    assert d.qfrc_passive[0] - base[0] == pytest.approx(expected, rel=1e-12)
    np.testing.assert_array_equal(d.qfrc_passive[1:], base[1:])


def test_previous_callback_restored_after_normal_exit_and_exception():
    m, d = _model_in_ground()
    calls = []

    def previous(mm, dd):
        calls.append(1)

    mujoco.set_mjcb_passive(previous)
    try:
        with ground_force(m, P.cole):
            assert mujoco.get_mjcb_passive() is not previous
        assert mujoco.get_mjcb_passive() is previous
        with pytest.raises(RuntimeError, match="boom"):
            with ground_force(m, P.cole):
                raise RuntimeError("boom")
        assert mujoco.get_mjcb_passive() is previous
        assert callback.installed_models() == 0
    finally:
        mujoco.set_mjcb_passive(None)
    assert mujoco.get_mjcb_passive() is None


def test_does_not_act_on_another_model_and_passes_it_on():
    m, d = _model_in_ground()
    other, od = _model_in_ground()
    mujoco.mj_forward(other, od)
    untouched = od.qfrc_passive[0]
    seen = []
    mujoco.set_mjcb_passive(lambda mm, dd: seen.append(mm is other))
    try:
        with ground_force(m, P.cole):
            mujoco.mj_forward(other, od)
            assert od.qfrc_passive[0] == untouched  # no ground force on the other model
            assert seen == [True]  # ... which still reaches the callback that was there
    finally:
        mujoco.set_mjcb_passive(None)


def test_two_models_each_get_their_own_force():
    hard = make_params(sole="hard")
    m1, d1 = _model_in_ground()
    m2 = build_model(hard, "4dof")
    d2 = mujoco.MjData(m2)
    mujoco.mj_resetDataKeyframe(m2, d2, 0)
    d2.qpos[0], d2.qvel[0] = -0.01, -1.0
    with ground_force(m1, P.cole), ground_force(m2, hard.cole):
        mujoco.mj_forward(m1, d1)
        mujoco.mj_forward(m2, d2)
    f_soft, f_hard = cole_force(-0.01, -1.0, *P.cole), cole_force(-0.01, -1.0, *hard.cole)
    assert f_soft != pytest.approx(f_hard)
    # x1 carries no spring or damper of its own: qfrc_passive[x1] is the ground force
    assert d1.qfrc_passive[0] == pytest.approx(f_soft, rel=1e-12)
    assert d2.qfrc_passive[0] == pytest.approx(f_hard, rel=1e-12)


def test_a_second_force_on_the_same_model_is_refused():
    m, _ = _model_in_ground()
    with ground_force(m, P.cole):
        with pytest.raises(SimulationError, match="already has a ground force"):
            with ground_force(m, P.cole):
                pass
    assert mujoco.get_mjcb_passive() is None


def test_models_compile_while_a_ground_force_is_installed():
    """MuJoCo 4.0.1 fails to compile under any Python mjcb_passive; build_model lifts ours."""
    m, d = _model_in_ground()
    with ground_force(m, P.cole):
        other = build_model(make_params(sole="hard"), "5dof")
        assert other.nq == 5
        mujoco.mj_forward(m, d)  # and the force is back afterwards
        assert d.qfrc_passive[0] == pytest.approx(cole_force(-0.01, -1.0, *P.cole), rel=1e-12)
