"""The reference integrator, and the MuJoCo engine checked against it.

Every assertion compares with something computed independently: the
reference's Lagrange equations (sympy, no MuJoCo), hand-written equations of
model-spec.md, closed-form free-fall values, or an exact symmetry.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from grf_mujoco import reference
from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW
from grf_mujoco.engine.stance import simulate
from grf_mujoco.errors import ParameterError
from grf_mujoco.params import PAPER_SPEEDS_KMH, PRESETS, make_params
from grf_mujoco.reference import _eom_generated as eom
from grf_mujoco.study.validate import observed_order, smooth_window_error, smooth_window_reference

T_MAX = 0.25  # s: the impact, the trough and the active peak all lie before it
RNG = np.random.default_rng(20150601)


def _max_dgrf_bw(engine, ref):
    """Largest |engine − reference| vertical GRF (BW) at the engine's samples."""
    force, _ = reference.grf_at(ref, engine.t)
    return float(np.max(np.abs(engine.grf_n - force))) / engine.params.body_weight


# ---- the derivation ------------------------------------------------------------


def test_generated_module_is_what_the_derivation_produces():
    from pathlib import Path

    from grf_mujoco.reference import derive_eom  # needs sympy (a test extra)

    current = Path(eom.__file__).read_text()
    assert derive_eom.generate_source() == current, (
        "grf_mujoco/reference/_eom_generated.py is stale: "
        "run python -m grf_mujoco.reference.derive_eom"
    )


def _random_state(n, size=7):
    q = RNG.normal(scale=0.05, size=(size, n))
    qd = RNG.normal(scale=1.0, size=(size, n))
    return q, qd


def test_4dof_equations_are_model_spec_equations_in_absolute_coordinates():
    # model-spec.md writes the 4-DOF model for x1..x4; the generated code
    # uses r2 = x2 − x1, r3 = x3 − x1, r4 = x4 − x3.  Same system, other
    # coordinates: compare the accelerations at random states.
    p = make_params("liu_nigg2000", "hard")
    q, qd = _random_state(4)
    F = RNG.uniform(0, 2000, size=len(q))
    qdd = reference.accelerations(p, "4dof", q, qd, F)
    x = np.stack([q[:, 0], q[:, 0] + q[:, 1], q[:, 0] + q[:, 2], q[:, 0] + q[:, 2] + q[:, 3]], 1)
    v = np.stack(
        [qd[:, 0], qd[:, 0] + qd[:, 1], qd[:, 0] + qd[:, 2], qd[:, 0] + qd[:, 2] + qd[:, 3]], 1
    )
    g, k45 = p.g, p.k4 + p.k5
    a1 = (
        F
        - p.m1 * g
        + p.k1 * (x[:, 2] - x[:, 0])
        + p.c1 * (v[:, 2] - v[:, 0])
        + p.k2 * (x[:, 1] - x[:, 0])
        + p.c2 * (v[:, 1] - v[:, 0])
    ) / p.m1
    a2 = (
        -p.m2 * g
        - p.k2 * (x[:, 1] - x[:, 0])
        - p.c2 * (v[:, 1] - v[:, 0])
        + p.k3 * (x[:, 2] - x[:, 1])
    ) / p.m2
    a3 = (
        -p.m3 * g
        - p.k1 * (x[:, 2] - x[:, 0])
        - p.c1 * (v[:, 2] - v[:, 0])
        - p.k3 * (x[:, 2] - x[:, 1])
        + k45 * (x[:, 3] - x[:, 2])
        + p.c4 * (v[:, 3] - v[:, 2])
    ) / p.m3
    a4 = (-p.m4 * g - k45 * (x[:, 3] - x[:, 2]) - p.c4 * (v[:, 3] - v[:, 2])) / p.m4
    expected = np.stack([a1, a2 - a1, a3 - a1, a4 - a3], 1)
    np.testing.assert_allclose(qdd, expected, rtol=1e-12, atol=1e-9)


def test_5dof_equations_are_newton_euler_by_hand():
    # Newton-Euler, written independently of the sympy derivation: masses on
    # the leg axis e = (−sinθ, cosθ), t = de/dθ; ρ2 = R2 + r2, ρ3 = R3 + r3,
    # ρ4 = R3 + R4 + r3 + r4.  Along e each mass feels its springs and
    # gravity; across, the leg (a rod with inertia I_shank about the hinge)
    # pushes it with N_i and takes −N_i; the foot gets the axial spring
    # forces and the rod's reaction.  docs/printed-equations.md uses these.
    p = make_params("liu_nigg2000", "soft", speed_kmh=16)
    q, qd = _random_state(5)
    q[:, 1] = RNG.uniform(-0.6, 0.6, size=len(q))
    F = RNG.uniform(0, 2000, size=len(q))
    x1dd, thdd, r2dd, r3dd, r4dd = reference.accelerations(p, "5dof", q, qd, F).T
    _, th, r2, r3, r4 = q.T
    _, thd, r2d, r3d, r4d = qd.T
    g, k45, sin, cos = p.g, p.k4 + p.k5, np.sin(th), np.cos(th)
    rho = [p.R2 + r2, p.R3 + r3, p.R3 + p.R4 + r3 + r4]
    rho_d = [r2d, r3d, r3d + r4d]
    rho_dd = [r2dd, r3dd, r3dd + r4dd]
    m = [p.m2, p.m3, p.m4]
    axial_force = [  # spring and damper forces on m2, m3, m4 along e
        -p.k2 * r2 - p.c2 * r2d - p.k3 * (r2 - r3),
        -p.k1 * r3 - p.c1 * r3d + p.k3 * (r2 - r3) + k45 * r4 + p.c4 * r4d,
        -k45 * r4 - p.c4 * r4d,
    ]
    for mi, r, rdd, fa in zip(m, rho, rho_dd, axial_force):
        axial_acc = x1dd * cos + rdd - r * thd**2
        np.testing.assert_allclose(mi * axial_acc, fa - mi * g * cos, rtol=1e-9, atol=1e-7)
    N = [
        mi * (-x1dd * sin + r * thdd + 2 * rd * thd) - mi * g * sin
        for mi, r, rd in zip(m, rho, rho_d)
    ]
    np.testing.assert_allclose(
        p.I_shank * thdd, -p.k_theta * th - sum(r * n for r, n in zip(rho, N)), rtol=1e-9, atol=1e-7
    )
    on_foot = cos * (p.k2 * r2 + p.c2 * r2d + p.k1 * r3 + p.c1 * r3d) + sin * sum(N)
    np.testing.assert_allclose(p.m1 * x1dd, F - p.m1 * g + on_foot, rtol=1e-9, atol=1e-7)


def test_5dof_equations_conserve_their_energy_balance():
    # dE/dt = F·ẋ1 − (dissipated power) along the equations of motion, at
    # random states: checks M and f against T and V, each derived from the
    # mass positions alone (E's gradient by central differences).
    p = make_params(speed_kmh=20)
    q, qd = _random_state(5)
    q[:, 1] = RNG.uniform(-0.6, 0.6, size=len(q))
    F = RNG.uniform(0, 2000, size=len(q))
    pv = reference.param_vector(p)
    qdd = reference.accelerations(p, "5dof", q, qd, F)

    def energy(qq, vv):
        return eom.kinetic_energy_5dof(qq, vv, pv) + eom.potential_energy_5dof(qq, pv)

    h = 1e-6
    dE = np.zeros(len(q))
    for j in range(5):
        e = np.zeros(5)
        e[j] = h
        dE += (energy(q + e, qd) - energy(q - e, qd)) / (2 * h) * qd[:, j]
        dE += (energy(q, qd + e) - energy(q, qd - e)) / (2 * h) * qdd[:, j]
    expected = F * qd[:, 0] - eom.dissipated_power_5dof(q, qd, pv)
    np.testing.assert_allclose(dE, expected, rtol=1e-7, atol=1e-5)


def test_horizontal_grf_is_the_rate_of_horizontal_momentum():
    # Along a reference trajectory, Fx(t) must equal d/dt Σ m_i ẋ_i, with the
    # masses' x velocities written out by hand from model-spec.md and the
    # rate taken by central differences on the dense solution.
    p = make_params(speed_kmh=12)
    ref = simulate(p, model="5dof", t_max=0.06, engine="reference")

    def px(t):
        q, qd = ref.reference.dense(t)
        th, thd = q[:, 1], qd[:, 1]
        rho = [
            (p.R2 + q[:, 2], qd[:, 2]),
            (p.R3 + q[:, 3], qd[:, 3]),
            (p.R3 + p.R4 + q[:, 3] + q[:, 4], qd[:, 3] + qd[:, 4]),
        ]
        return sum(
            m * (-rd * np.sin(th) - r * thd * np.cos(th))
            for m, (r, rd) in zip((p.m2, p.m3, p.m4), rho)
        )

    t, h = ref.t[10:-10], 1e-6  # away from touchdown's non-smooth start
    rate = (px(t + h) - px(t - h)) / (2 * h)
    scale = np.max(np.abs(ref.grf_x_n))
    assert scale > 0.1 * p.body_weight  # a real force, so the comparison means something
    np.testing.assert_allclose(rate, ref.grf_x_n[10:-10], rtol=0, atol=1e-6 * scale)


# ---- engine vs reference -------------------------------------------------------

CASES = [
    (preset, kind, sole, speed)
    for preset in PRESETS
    for sole in ("soft", "hard")
    for kind, speeds in (("4dof", (None,)), ("5dof", PAPER_SPEEDS_KMH))
    for speed in speeds
]


@pytest.mark.parametrize("preset,kind,sole,speed", CASES)
def test_engine_defaults_match_reference_within_their_estimate(preset, kind, sole, speed):
    """The default: the engine's steps for DEFAULT_TOL_BW; the true error within its estimate."""
    p = make_params(preset, sole, speed_kmh=speed)
    eng = simulate(p, model=kind, t_max=T_MAX)
    ref = simulate(p, model=kind, t_max=T_MAX, engine="reference", stop_at_liftoff=False)
    assert eng.dt is None and eng.integrator == "RK4" and eng.tol_bw == DEFAULT_TOL_BW
    exact, exact_x = reference.grf_at(ref, eng.t)
    dgrf = np.abs(eng.grf_n - exact) / p.body_weight
    assert np.max(dgrf) <= eng.error_estimate_bw <= DEFAULT_TOL_BW
    # measured: the true error 1e-6..3e-5 BW, a third or less of the estimate
    assert np.max(dgrf) >= eng.error_estimate_bw / 100  # the estimate is not vacuous
    assert eng.grf_bw.max() > 1.0  # a real stance, not two zero curves
    if kind == "5dof":
        fx_ref = exact_x / p.body_weight
        assert np.max(np.abs(eng.grf_x_bw - fx_ref)) <= 1e-3
        # the engine's cfrc_int and the momentum rate agree in sign, not just size
        big = np.abs(fx_ref) > 0.05
        assert big.any() and np.all(np.sign(eng.grf_x_bw[big]) == np.sign(fx_ref[big]))


@pytest.mark.parametrize(
    "preset,kind,sole,speed",
    [
        ("andrade2015", "4dof", "soft", None),
        ("andrade2015", "5dof", "hard", 8.0),
        ("liu_nigg2000", "5dof", "soft", 24.0),
    ],
)
def test_engine_at_small_dt_matches_reference_within_1e5_bw(preset, kind, sole, speed):
    p = make_params(preset, sole, speed_kmh=speed)
    # the largest difference sits at the impact (4 ms), well inside 60 ms
    ref = simulate(p, model=kind, t_max=0.06, engine="reference", stop_at_liftoff=False)
    eng = simulate(p, model=kind, t_max=0.06, dt=1e-5)
    assert _max_dgrf_bw(eng, ref) <= 1e-5


def test_liftoff_time_agrees():
    # stiff, lightly damped springs make the model bounce off the ground
    p = make_params(k1=20000, k2=20000, k3=20000, k4=40000, c4=500)
    for kind in ("4dof", "5dof"):
        eng = simulate(p, model=kind, t_max=0.3, dt=1e-4)
        ref = simulate(p, model=kind, t_max=0.3, engine="reference")
        assert eng.liftoff and ref.liftoff
        # at the steps the engine picks, within the step's share of its own estimate
        adaptive = simulate(p, model=kind, t_max=0.3)
        assert abs(adaptive.metrics.liftoff_t_s - ref.metrics.liftoff_t_s) < 1e-4
        # the engine interpolates x1 linearly between its samples
        assert abs(eng.metrics.liftoff_t_s - ref.metrics.liftoff_t_s) < 1e-6
        assert ref.t[-1] == ref.metrics.liftoff_t_s and ref.grf_n[-1] == 0.0
        assert np.all(ref.q[1:-1, 0] < 0.0)  # in the ground from touchdown to liftoff


# ---- 5-DOF without rotation is the 4-DOF model ----------------------------------

NO_ROTATION = [
    dict(preset="andrade2015", sole="soft"),
    dict(preset="andrade2015", sole="hard", k1=9000.0, c4=1200.0),
    dict(preset="liu_nigg2000", sole="soft", v2=-0.3, v4=-1.5),
    dict(preset="liu_nigg2000", sole="hard", m4=40.0, R2=0.3, R3=0.9),
]


@pytest.mark.parametrize("setup", NO_ROTATION)
def test_5dof_without_rotation_equals_4dof(setup):
    setup = dict(setup)
    p = make_params(setup.pop("preset"), setup.pop("sole"), theta0=0.0, omega0=0.0, **setup)
    cols = [0, 2, 3, 4]  # x1, r2, r3, r4 among the 5-DOF coordinates
    for engine, tol_bw in (("mujoco", 1e-12), ("reference", 1e-9)):
        a = simulate(p, model="5dof", t_max=T_MAX, engine=engine)
        b = simulate(p, model="4dof", t_max=T_MAX, engine=engine)
        assert len(a.t) == len(b.t)
        assert np.all(a.q[:, 1] == 0.0) and np.all(a.qd[:, 1] == 0.0)
        # engine: the same arithmetic up to round-off; reference: adaptive
        # steps chosen from slightly different round-off, so its tolerance
        assert np.max(np.abs(a.grf_bw - b.grf_bw)) <= tol_bw
        assert np.max(np.abs(a.q[:, cols] - b.q)) <= tol_bw * 1e-1
        assert np.max(np.abs(a.grf_x_bw)) <= 1e-12  # no rotation, no horizontal momentum


def test_5dof_right_hand_side_without_rotation_is_the_4dof_one():
    p = make_params("liu_nigg2000", "hard")
    q4, qd4 = _random_state(4)
    F = RNG.uniform(0, 3000, size=len(q4))
    ins = lambda a: np.insert(a, 1, 0.0, axis=1)  # noqa: E731  θ = θ̇ = 0
    a5 = reference.accelerations(p, "5dof", ins(q4), ins(qd4), F)
    a4 = reference.accelerations(p, "4dof", q4, qd4, F)
    assert np.all(a5[:, 1] == 0.0)
    np.testing.assert_allclose(a5[:, [0, 2, 3, 4]], a4, rtol=1e-13, atol=1e-11)


# ---- convergence order ------------------------------------------------------------


def test_observed_order_euler_1_rk4_4_on_a_smooth_window():
    p = make_params("andrade2015", "hard", speed_kmh=16)
    ref = simulate(p, model="5dof", t_max=0.08, engine="reference", stop_at_liftoff=False)
    smooth = smooth_window_reference(p, "5dof", ref)
    assert smooth is not None
    orders = {}
    for integrator, dts in (("Euler", (2e-4, 1e-4, 5e-5)), ("RK4", (4e-4, 2e-4, 1e-4))):
        errors = [
            smooth_window_error(p, "5dof", smooth, dt=dt, integrator=integrator) for dt in dts
        ]
        orders[integrator] = observed_order(dts, errors)
    # MuJoCo's Euler integrates joint damping implicitly; still first order
    assert 0.9 <= orders["Euler"] <= 1.1
    assert orders["RK4"] >= 3.5


def test_rk4_over_the_whole_stance_is_order_one_plus_d():
    # The Cole damping term grows like t^d from touchdown (d = 0.73 for the
    # soft sole): over the whole stance RK4 is limited to order ~1 + d.
    p = make_params("andrade2015", "soft")
    ref = simulate(p, model="4dof", t_max=0.03, engine="reference", stop_at_liftoff=False)
    dts = (2e-4, 1e-4, 5e-5)
    errors = [_max_dgrf_bw(simulate(p, model="4dof", t_max=0.03, dt=dt), ref) for dt in dts]
    assert observed_order(dts, errors) == pytest.approx(1 + p.d, abs=0.1)


# ---- energy -------------------------------------------------------------------------

# Ground off (a = c = 0: F ≡ 0, the body falls freely for 0.12 s, 8 cm at
# most) with relative velocities so that the inner springs and dampers work.
# No runner stands on such a ground: the runs say allow_unphysical.
FREE = dict(a=0.0, c=0.0, v1=-0.1, v2=0.5, v3=0.3, v4=-0.3)


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
# an expected AccuracyWarning: no ground, no stance: no error estimate
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_engine_conserves_energy_without_damping_and_ground(kind):
    p = make_params(**FREE, c1=0.0, c2=0.0, c4=0.0)
    for engine in ("mujoco", "reference"):
        r = simulate(p, model=kind, t_max=0.12, dt=1e-4, engine=engine, allow_unphysical=True)
        e = reference.energies(r)
        total = e["kinetic"] + e["potential"]
        assert np.all(r.grf_n == 0.0)
        # the springs exchange energy with the masses (so E's parts move) ...
        assert np.ptp(e["kinetic"]) > 1.0
        # ... while their sum stays (measured: 1e-11 J, RK4 at dt = 1e-4 s)
        assert np.max(np.abs(total - total[0])) <= 1e-9 * np.max(e["kinetic"])


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
# an expected AccuracyWarning: no ground, no stance: no error estimate
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_energy_lost_equals_dissipated_power_integrated(kind):
    p = make_params(**FREE)
    r = simulate(p, model=kind, t_max=0.12, dt=1e-4, allow_unphysical=True)
    e = reference.energies(r)
    total = e["kinetic"] + e["potential"]
    dissipated = cumulative_simpson(e["dissipated_power"], x=r.t, initial=0.0)
    assert dissipated[-1] > 1.0  # joules: the dampers do work
    np.testing.assert_allclose(total[0] - total, dissipated, atol=1e-6 * dissipated[-1])


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
def test_energy_balance_with_the_ground(kind):
    # dE/dt = F·ẋ1 − P_diss over a real stance; Simpson's rule on the 1e-4 s
    # samples is the limit (F ∝ t^d at touchdown is not smooth).
    p = make_params()
    r = simulate(p, model=kind, t_max=T_MAX, dt=1e-4)
    e = reference.energies(r)
    total = e["kinetic"] + e["potential"]
    net = cumulative_simpson(e["ground_power"] - e["dissipated_power"], x=r.t, initial=0.0)
    assert np.ptp(total) > 50.0
    np.testing.assert_allclose(total - total[0], net, atol=1e-5 * np.ptp(total))


# ---- mirror symmetry --------------------------------------------------------------


@pytest.mark.parametrize("engine", ["mujoco", "reference"])
def test_mirror_symmetry(engine):
    a = simulate(make_params(theta0=12.0, omega0=-180.0), model="5dof", t_max=T_MAX, engine=engine)
    b = simulate(make_params(theta0=-12.0, omega0=180.0), model="5dof", t_max=T_MAX, engine=engine)
    assert np.max(np.abs(a.grf_x_bw)) > 0.1  # there is a horizontal force to flip
    np.testing.assert_allclose(b.grf_bw, a.grf_bw, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.grf_x_bw, -a.grf_x_bw, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.coord("theta"), -a.coord("theta"), rtol=0, atol=1e-14)


# ---- the printed equations --------------------------------------------------------


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
def test_printed_equals_consistent_at_theta_zero(kind):
    p = make_params("liu_nigg2000", "soft", theta0=0.0, omega0=0.0)
    a = simulate(p, model=kind, t_max=T_MAX, engine="printed")
    b = simulate(p, model=kind, t_max=T_MAX, engine="reference")
    assert a.engine == "printed" and a.grf_x_n is None
    assert np.max(np.abs(a.grf_bw - b.grf_bw)) <= 1e-9


def test_printed_free_fall_accelerations_by_hand():
    # At rest, springs relaxed, no ground, kθ = 0: the consistent model falls
    # as a rigid body (q̈ = (−g, 0, 0, 0, 0)).  The printed θ̈ lacks m3's
    # gravity torque but keeps its d'Alembert term (m2R2 + m3R3)·ẍ1·sinθ:
    # θ̈ = −m3·R3·g·sinθ / I_G; r̈2 = −ẍ1·cosθ − g = −g·(1 − cosθ).
    p = make_params(ka=0.0, kk=0.0)
    th = math.radians(15.0)
    q = np.array([0.0, th, 0.0, 0.0, 0.0])
    qdd = reference.accelerations(p, "5dof", q, np.zeros(5), 0.0)
    np.testing.assert_allclose(qdd, [-p.g, 0, 0, 0, 0], atol=1e-12)
    y = np.array([0.0, 0.0, 0.0, 0.0, th])
    a1, ar2, a3, a4, ath = reference.printed_accelerations(p, y, np.zeros(5), 0.0)
    I_G = p.I_shank + p.m2 * p.R2**2 + p.m3 * p.R3**2
    assert (a1, a3, a4) == pytest.approx((-p.g, -p.g, -p.g), abs=1e-12)
    assert ar2 == pytest.approx(-p.g * (1 - math.cos(th)), rel=1e-12)
    assert ath == pytest.approx(-p.m3 * p.R3 * p.g * math.sin(th) / I_G, rel=1e-12)
    assert ath < -2.5  # rad/s²: the printed leg swings forward, the real one does not


def test_printed_differs_away_from_theta_zero():
    # Free fall as above, integrated: the consistent leg keeps its angle, the
    # printed one turns by −½·α·T² with α = m3·R3·g·sinθ0 / I_G.
    p = make_params(
        a=0.0, c=0.0, ka=0.0, kk=0.0, v1=-0.5, v2=-0.5, v3=-0.5, v4=-0.5, theta0=15.0, omega0=0.0
    )
    T = 0.03
    cons = simulate(p, model="5dof", t_max=T, engine="reference", allow_unphysical=True)
    prnt = simulate(p, model="5dof", t_max=T, engine="printed", allow_unphysical=True)
    th0 = p.theta0
    I_G = p.I_shank + p.m2 * p.R2**2 + p.m3 * p.R3**2
    alpha = p.m3 * p.R3 * p.g * math.sin(th0) / I_G
    assert np.max(np.abs(cons.coord("theta") - th0)) <= 1e-9
    turn = prnt.coord("theta")[-1] - th0
    assert turn < 0
    assert turn == pytest.approx(-0.5 * alpha * prnt.t[-1] ** 2, rel=0.02)
    # and over a real stance the printed GRF is visibly another curve
    full_c = simulate(make_params(), model="5dof", t_max=T_MAX, engine="reference")
    full_p = simulate(make_params(), model="5dof", t_max=T_MAX, engine="printed")
    assert np.max(np.abs(full_c.grf_bw - full_p.grf_bw)) > 0.1


# ---- API -------------------------------------------------------------------------------


def test_engine_selection_and_bad_arguments():
    r = simulate(make_params(), model="4dof", t_max=0.01, engine="reference")
    assert (r.engine, r.integrator, r.kind) == ("reference", "DOP853", "4dof")
    assert r.reference.nfev > 0 and r.reference.rtol == reference.DEFAULT_RTOL
    with pytest.raises(ParameterError, match="integrator = 'Euler'"):
        simulate(make_params(), engine="reference", integrator="Euler")
    with pytest.raises(ParameterError, match="ground = 'plugin'"):
        simulate(make_params(), engine="printed", ground="plugin")
    with pytest.raises(ParameterError, match="engine = 'scipy'"):
        simulate(make_params(), engine="scipy")
    with pytest.raises(ParameterError, match="equations = 'paper'"):
        reference.simulate_reference(make_params(), equations="paper")
    with pytest.raises(ParameterError, match="rtol = -1"):
        reference.simulate_reference(make_params(), rtol=-1)
    with pytest.raises(ParameterError, match="t = .* outside"):
        reference.grf_at(r, np.array([1.0]))


@pytest.mark.parametrize("ground", ["callback", "plugin"])
def test_mjcf_model_gives_the_same_reference_run(tmp_path, ground):
    from grf_mujoco.model import mjcf_string

    p = make_params("liu_nigg2000", "hard", speed_kmh=12)
    path = tmp_path / "m.xml"
    path.write_text(mjcf_string(p, "5dof", dt=2e-4, ground=ground))
    a = simulate(model=path, t_max=0.05, engine="reference")
    b = simulate(p, model="5dof", t_max=0.05, dt=2e-4, engine="reference")
    assert a.dt == 2e-4
    np.testing.assert_allclose(a.grf_bw, b.grf_bw, rtol=0, atol=1e-9)
    # the same file in the engine: the reference judges it
    e = simulate(model=path, t_max=0.05)
    assert e.ground == ground
    assert np.max(np.abs(e.grf_bw - a.grf_bw)) <= 1e-4  # RK4 at 2e-4 s: measured 3e-6 BW


def test_cli_simulate_with_reference_engine(tmp_path, capsys):
    from grf_mujoco.cli import main

    assert (
        main(
            [
                "simulate",
                "--engine",
                "reference",
                "--model",
                "4dof",
                "--t-max",
                "0.05",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    assert "reference, DOP853" in capsys.readouterr().out
    assert (tmp_path / "grf.csv").read_text().count("\n") == 502
    assert (
        main(
            [
                "simulate",
                "--engine",
                "printed",
                "--integrator",
                "Euler",
                "--out",
                str(tmp_path / "x"),
            ]
        )
        == 2
    )
    assert "integrator = 'Euler'" in capsys.readouterr().err


# ---- t_max, output sampling and overflow (issue 15, item 7) ------------------------------


# the module (the package re-exports its function integrate() under the same name)
INTEGRATE = importlib.import_module("grf_mujoco.reference.integrate")


def _first_k_dt_at_or_after(t_max: float, dt: float) -> float:
    """The first k·dt ≥ t_max, by counting (the engine allows 1e-9 dt of round-off)."""
    k = 0
    while k * dt < t_max - 1e-9 * dt:
        k += 1
    return k * dt


@pytest.mark.parametrize(
    "t_max, dt", [(0.0123, 1e-4), (0.05, 3e-4), (0.01, 1e-3), (5e-5, 1e-4), (0.0301, 7e-4)]
)
@pytest.mark.parametrize("engine", ["reference", "printed"])
# an expected AccuracyWarning: coarse dt, short t_max: sample times tested
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_reference_samples_end_at_the_first_k_dt_at_or_after_t_max_like_the_engine(
    engine, t_max, dt
):
    ref = simulate(
        make_params(), model="5dof", t_max=t_max, dt=dt, engine=engine, stop_at_liftoff=False
    )
    eng = simulate(make_params(), model="5dof", t_max=t_max, dt=dt, stop_at_liftoff=False)
    np.testing.assert_array_equal(ref.t, eng.t)
    np.testing.assert_allclose(np.diff(ref.t), dt, rtol=1e-9)  # dt spaces the samples
    assert ref.t[-1] == pytest.approx(_first_k_dt_at_or_after(t_max, dt), rel=1e-12)
    assert t_max - 1e-9 * dt <= ref.t[-1] < t_max + dt
    assert ref.reference.dense.t_end == ref.t[-1]


def _record_rhs_times(monkeypatch) -> list[float]:
    times: list[float] = []
    real = INTEGRATE.right_hand_side

    def recording(*args):
        rhs, calls = real(*args)

        def wrapped(t, y):
            times.append(float(t))
            return rhs(t, y)

        return wrapped, calls

    monkeypatch.setattr(INTEGRATE, "right_hand_side", recording)
    return times


@pytest.mark.parametrize("engine", ["reference", "printed"])
def test_without_liftoff_stop_the_solver_never_runs_past_the_last_sample(engine, monkeypatch):
    # stiff, lightly damped springs: liftoff at ~0.2 s, well before t_max, and the run goes on
    p = make_params(k1=20000, k2=20000, k3=20000, k4=40000, c4=500)
    times = _record_rhs_times(monkeypatch)
    r = simulate(p, model="4dof", t_max=0.2733, dt=2e-4, engine=engine, stop_at_liftoff=False)
    assert not r.liftoff and r.t[-1] == pytest.approx(0.2734, rel=1e-12)
    assert np.any(r.q[:, 0] >= 0.0)  # it did leave the ground and ran on
    assert len(times) == r.reference.nfev and max(times) <= r.t[-1]
    assert max(times) > r.t[-1] - 1e-3  # and it integrated up to the end
    with pytest.raises(ParameterError, match="outside the solution's"):
        r.reference.dense(np.array([r.t[-1] + 2e-4]))
    times.clear()
    stopped = simulate(p, model="4dof", t_max=0.2733, dt=2e-4, engine=engine)
    assert stopped.liftoff and max(times) <= stopped.t[-1] + INTEGRATE.MAX_STEP


OVERFLOWING = [
    dict(v1=-1e8),
    dict(omega0=-1e12),
    dict(omega0=-1e150),
    dict(v1=-1e300),
    dict(v1=-1e155),
    dict(omega0=-1e200),
]


@pytest.mark.parametrize(
    "setting", OVERFLOWING, ids=lambda s: ",".join(f"{k}={v:g}" for k, v in s.items())
)
@pytest.mark.parametrize("engine", ["reference", "printed"])
def test_an_overflowing_run_is_one_simulation_error_without_warnings(engine, setting):
    import warnings

    from grf_mujoco.errors import SimulationError

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning would fail the test
        with pytest.raises(SimulationError) as info:
            simulate(make_params(**setting), model="5dof", engine=engine, allow_unphysical=True)
    message = str(info.value)
    assert "\n" not in message and message.startswith("reference run failed at t = ")
    assert "state = [" in message and "check the parameters" in message
    err = info.value
    assert err.time is not None and 0.0 <= err.time < 1e-3  # it fails at once, not at t_max
    assert err.state is not None and len(err.state) == 10


def test_the_guarded_right_hand_side_stops_on_overflow_and_non_finite_states():
    from grf_mujoco.reference import rhs as guarded

    f, calls = guarded.right_hand_side(make_params(), "5dof", "lagrange", True)
    y = reference.initial_state(make_params(), "5dof")
    assert np.all(np.isfinite(f(0.0, y))) and calls == [1]
    with pytest.raises(guarded.NonFiniteState) as info:
        f(1e-3, np.where(np.arange(10) == 6, np.nan, y))
    assert info.value.what == "the solver reached a non-finite state" and info.value.t == 1e-3
    huge = y.copy()
    huge[6] = 1e200  # θ̇²·R overflows
    with pytest.raises(guarded.NonFiniteState) as info:
        f(2e-3, huge)
    assert info.value.what.startswith("the equations of motion failed (overflow")
    err = guarded.run_failure(info.value)
    assert str(err).startswith("reference run failed at t = 0.002 s: the equations of motion")
    assert err.time == 2e-3 and err.state[6] == 1e200


def test_integrate_refuses_a_non_finite_start():
    y0 = reference.initial_state(make_params(), "4dof")
    y0[5] = np.inf
    with pytest.raises(ParameterError, match=r"^y0 = \[.*inf.*\]: not finite$"):
        reference.integrate(make_params(), "4dof", y0, (0.0, 0.01))


def test_cli_dt_help_says_it_spaces_the_reference_samples(capsys):
    from grf_mujoco.cli import main

    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "with --engine reference or printed, the spacing of the output samples" in text


@pytest.mark.parametrize(
    ("dt", "match"),
    [
        (1000.0, r"^dt = 1000 s: the reference's sample spacing may not exceed the larger of "),
        (1e-320, r"^t_max = 0\.4 s with dt = .*: inf samples exceed"),
    ],
)
def test_a_sample_spacing_past_t_max_or_subnormal_is_refused(dt, match):
    """dt = 1000 s once integrated 1000 s of bouncing (hours); a subnormal dt overflowed."""
    with pytest.raises(ParameterError, match=match):
        reference.simulate_reference(make_params(), model="5dof", dt=dt, t_max=0.4)
