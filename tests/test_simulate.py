"""The MuJoCo stance runner: convergence of the default integrator, liftoff, MJCF input."""

import mujoco
import numpy as np
import pytest

from grf_mujoco import model_path, simulate
from grf_mujoco.engine.batch import simulate_many
from grf_mujoco.model import GRF_SENSOR, build_model
from grf_mujoco.params import make_params
from grf_mujoco.result import Status

T_MAX = 0.3


def _on_common_grid(coarse, fine):
    """Max |ΔGRF| (BW) between two runs on the coarse run's sample times."""
    if coarse.dt is None:  # the engine's own steps: the fine run interpolated (1e-5 s samples)
        keep = coarse.t <= fine.t[-1]
        return float(
            np.max(np.abs(coarse.grf_bw[keep] - np.interp(coarse.t[keep], fine.t, fine.grf_bw)))
        )
    k = int(round(coarse.dt / fine.dt))
    n = min(len(coarse.t), (len(fine.t) - 1) // k + 1)
    np.testing.assert_allclose(coarse.t[:n], fine.t[::k][:n], atol=1e-12)
    return float(np.max(np.abs(coarse.grf_bw[:n] - fine.grf_bw[::k][:n])))


@pytest.fixture(scope="module")
def converged():
    """RK4 at dt = 1e-5 s: 10x finer than the default.

    Through simulate_many (rollout threads, the native plugin), which gives
    simulate()'s stances bit for bit (tests/test_batch.py, tests/test_plugin.py)
    at a fraction of the cost of a Python callback per force evaluation.
    """
    soles = ("soft", "hard")
    out = {}
    for kind in ("4dof", "5dof"):
        runs = simulate_many([make_params(sole=s) for s in soles], model=kind, dt=1e-5, t_max=T_MAX)
        out.update({(kind, s): r for s, r in zip(soles, runs)})
    return out


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
@pytest.mark.parametrize("sole", ["soft", "hard"])
# an expected AccuracyWarning: the converged fixture steps at an explicit dt = 1e-5 s
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_defaults_are_within_1e_3_bw_of_a_converged_run(converged, kind, sole):
    default = simulate(make_params(sole=sole), model=kind, t_max=T_MAX)
    assert default.dt is None and default.integrator == "RK4"
    err = _on_common_grid(default, converged[kind, sole])
    # the converged run's own error (~1e-7 BW) and its interpolation (~1e-6) aside
    assert err <= default.error_estimate_bw + 2e-6 and default.error_estimate_bw <= 1e-4


# an expected AccuracyWarning: Euler and coarse RK4 steps miss 1e-4 BW: the order is tested
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_error_shrinks_at_the_expected_order_when_dt_halves(converged):
    """Euler: order 1.  RK4: order 1 + d over the whole stance, not 4.

    The Cole damping term grows like (−x1)^d ∝ t^d after touchdown (d = 0.73),
    a singular derivative that limits every fixed-step method's global order to
    1 + d; on smooth parts RK4 is fourth order (tests/test_reference*.py).
    """
    p = make_params()
    fine = converged["5dof", "soft"]
    for integrator, lo, hi in (("Euler", 0.9, 1.1), ("RK4", 1 + p.d - 0.15, 1 + p.d + 0.25)):
        errs = [
            _on_common_grid(simulate(p, dt=dt, t_max=T_MAX, integrator=integrator), fine)
            for dt in (4e-4, 2e-4, 1e-4)
        ]
        orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        assert np.all(orders > lo) and np.all(orders < hi), (integrator, errs, orders)


def test_liftoff_stops_the_run_between_samples():
    r = simulate(make_params(speed_kmh=24.0), model="5dof")
    assert r.status is Status.LIFTOFF and r.liftoff
    lo = r.metrics.liftoff_t_s
    assert r.t[-2] < lo <= r.t[-1]
    x1 = r.coord("x1")
    assert x1[-2] < 0.0 <= x1[-1]
    assert r.grf_n[-1] == 0.0
    assert np.min(x1) < -0.005
    assert r.metrics.stance_end_t_s == lo
    assert 0.10 < lo < 0.20
    on = simulate(make_params(speed_kmh=24.0), model="5dof", stop_at_liftoff=False, t_max=0.2)
    assert on.status is Status.T_MAX and on.t[-1] == pytest.approx(0.2, abs=1e-12)
    # each at steps of its own (landing on its t_max): the same stance within their estimates
    assert abs(on.metrics.impact_peak_bw - r.metrics.impact_peak_bw) < 1e-2
    at_uniform = [
        simulate(
            make_params(speed_kmh=24.0), model="5dof", dt=1e-4, t_max=0.2, stop_at_liftoff=stop
        )
        for stop in (True, False)
    ]
    n = len(at_uniform[0].t) - 1
    np.testing.assert_array_equal(at_uniform[1].grf_bw[:n], at_uniform[0].grf_bw[:-1])


def test_without_liftoff_the_run_reaches_t_max():
    r = simulate(make_params(), model="4dof", t_max=0.25)
    assert r.status is Status.T_MAX and r.metrics.liftoff_t_s is None
    assert r.t[-1] == pytest.approx(0.25, abs=1e-12)  # the last steps land on t_max
    uniform = simulate(make_params(), model="4dof", t_max=0.25, dt=1e-4)
    assert uniform.t[-1] == pytest.approx(0.25) and len(uniform.t) == 2501


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
def test_the_shipped_mjcf_runs_like_the_preset(kind):
    from_file = simulate(model=model_path(kind), t_max=0.1)
    from_params = simulate(make_params(), model=kind, t_max=0.1, dt=1e-4)  # the file's dt
    np.testing.assert_allclose(from_file.grf_n, from_params.grf_n, rtol=1e-12, atol=1e-9)


# an expected AccuracyWarning: Euler at 2e-4 s misses 1e-4 BW; the model's options are tested
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_a_user_mjmodel_is_not_modified():
    m = mujoco.MjModel.from_xml_path(str(model_path("4dof")))
    r = simulate(model=m, dt=2e-4, integrator="Euler", t_max=0.05)
    assert r.dt == 2e-4 and r.integrator == "Euler"
    assert m.opt.timestep == 1e-4 and m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4


def test_grf_is_the_plugins_grf_sensor_at_the_logged_state_and_body_weight_scaled():
    """The result's GRF (Python's Cole law of the states) against the native plugin's own
    'grf' sensor (C) evaluated by MuJoCo at each logged state: two implementations."""
    p = make_params(sole="hard")
    r = simulate(p, model="5dof", t_max=0.1)
    m = build_model(p, "5dof", ground="plugin")
    d = mujoco.MjData(m)
    sensor = m.sensor(GRF_SENSOR).adr[0]
    grf = []
    for q, qd in zip(r.q, r.qd):
        d.qpos[:], d.qvel[:] = q, qd
        mujoco.mj_forward(m, d)
        grf.append(d.sensordata[sensor])
    np.testing.assert_allclose(r.grf_n, grf, rtol=1e-12, atol=1e-9)
    assert max(grf) > 2.0 * p.body_weight  # a stance, not a curve of zeros
    np.testing.assert_allclose(r.grf_bw * 75.07 * 9.81, r.grf_n, rtol=1e-12)


def test_horizontal_grf_is_the_rate_of_horizontal_momentum():
    p = make_params()
    r = simulate(p, model="5dof", dt=2e-5, t_max=0.1)
    masses = np.array([p.m1, p.m2, p.m3, p.m4])
    px = (np.gradient(r.mass_positions()[:, :, 0], r.t, axis=0) * masses).sum(axis=1)
    fx = np.gradient(px, r.t)
    inner = slice(20, -20)
    assert np.max(np.abs(fx[inner] - r.grf_x_n[inner])) / p.body_weight < 1e-4
    assert np.max(np.abs(r.grf_x_bw)) > 0.1  # not trivially zero
