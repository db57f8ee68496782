"""One stance in MuJoCo: touchdown keyframe → steps with the Cole force → result.

The run stops at liftoff (the foot back at x1 ≥ 0 after penetrating) or at
t_max.  Every step is checked; a run that goes wrong raises
:class:`~grf_mujoco.errors.SimulationError` with the time, the state and a
suggestion, and never returns NaN curves.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import mujoco
import numpy as np

from grf_mujoco import model as mjcf
from grf_mujoco.engine import plugin
from grf_mujoco.engine.callback import compiling, exclusive, ground_force
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.ground import cole_force
from grf_mujoco.metrics import compute_metrics
from grf_mujoco.params import Params, make_params, touchdown_positions, touchdown_velocities
from grf_mujoco.result import STATUS_MESSAGES, StanceResult, Status

DEFAULT_T_MAX = 0.4  # s
MAX_STEPS = 5_000_000  # bounds every run
MAX_PENETRATION = 0.15  # m: a sole compressed this far is not physical
MAX_STRETCH = 1.0  # m: a spring stretched this far is not physical
MAX_LEG_ANGLE = math.radians(89.0)  # the leg lies flat on the ground
STIFFNESS_LOAD_BW = 5.0  # linearise the contact where it carries this load
MAX_LAMBDA_DT = 1.0  # |λ|·dt above this: the step is too large for the contact
INTEGRATORS = {
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
}
ENGINES = ("mujoco", "reference", "printed")  # the last two: grf_mujoco.reference


def _check_positive(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
        math.isfinite(value) and value > 0
    ):
        raise ParameterError(f"{name} = {value} {unit}: must be finite and > 0")
    return float(value)


def _check_integrator(name: str) -> None:
    if name not in INTEGRATORS:
        raise ParameterError(f"integrator = {name!r}: unknown; valid: {', '.join(INTEGRATORS)}")


def fastest_rate(params: Params) -> float:
    """Largest |eigenvalue| (1/s) of the vertical chain linearised at a 5 BW contact.

    The contact's tangent stiffness and damping at the penetration where the
    spring part carries STIFFNESS_LOAD_BW body weights, added to the 4-DOF
    chain's own springs and dampers; an explicit step needs |λ|·dt ≲ 1.
    """
    p = params
    pen = (STIFFNESS_LOAD_BW * p.body_weight / (p.Ac * p.a)) ** (1.0 / p.b) if p.a > 0 else 0.02
    k_c = p.Ac * p.a * p.b * pen ** (p.b - 1.0)
    c_c = p.Ac * p.c * pen**p.d
    # absolute coordinates x1..x4; springs (i, j, k) and dampers (i, j, c)
    K = np.zeros((4, 4))
    C = np.zeros((4, 4))
    for (i, j, k, c) in ((0, 2, p.k1, p.c1), (0, 1, p.k2, p.c2), (1, 2, p.k3, 0.0),
                         (2, 3, p.k45, p.c4)):
        for mat, v in ((K, k), (C, c)):
            mat[i, i] += v
            mat[j, j] += v
            mat[i, j] -= v
            mat[j, i] -= v
    K[0, 0] += k_c
    C[0, 0] += c_c
    minv = np.diag(1.0 / np.array([p.m1, p.m2, p.m3, p.m4]))
    A = np.block([[np.zeros((4, 4)), np.eye(4)], [-minv @ K, -minv @ C]])
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def check_time_step(params: Params, dt: float, kind: str) -> None:
    """Refuse, before running, a time step too large for the ground's stiffness."""
    rate = fastest_rate(params)
    if rate * dt > MAX_LAMBDA_DT:
        state = np.concatenate([touchdown_positions(params, kind), touchdown_velocities(params, kind)])
        raise SimulationError(
            f"dt = {dt:g} s is too large for this contact (fastest rate {rate:.0f} 1/s "
            f"at a {STIFFNESS_LOAD_BW:g} BW load): use dt <= {MAX_LAMBDA_DT / rate:.2g} s",
            time=0.0, state=state,
        )


def simulate(
    params: Params | None = None,
    *,
    model: str | Path | mujoco.MjModel = "5dof",
    dt: float | None = None,
    t_max: float = DEFAULT_T_MAX,
    integrator: str | None = None,
    clamp: bool | None = None,
    engine: str = "mujoco",
    ground: str | None = None,
    stop_at_liftoff: bool = True,
) -> StanceResult:
    """Simulate one stance from touchdown to liftoff or ``t_max``.

    Args:
      params: the parameters (:func:`~grf_mujoco.params.make_params`); the
        default preset when None.  Must be None when ``model`` is an MJCF.
      model: ``"4dof"``, ``"5dof"``, or an MJCF (path or ``MjModel``) built
        like ``models/*.xml``, whose own parameters, Cole numerics, time
        step and integrator are then used.
      dt: time step (s); default 1e-4 s (or the MJCF's).
      t_max: end of the run without liftoff (s).
      integrator: ``"RK4"`` (default), ``"Euler"``, ``"implicitfast"``, ``"implicit"``.
      clamp: clip the ground force at F ≥ 0 (default True, or the MJCF's).
      engine: ``"mujoco"``; ``"reference"`` or ``"printed"`` run the scipy
        reference integrator (:mod:`grf_mujoco.reference`) instead.
      ground: how MuJoCo applies the Cole force: ``"callback"`` (default, a
        Python ``mjcb_passive``) or ``"plugin"`` (the native engine plugin,
        same force to round-off, no Python inside a step).  An MJCF that
        declares the plugin uses it.
      stop_at_liftoff: stop at liftoff (default) or run on to ``t_max``.

    Returns:
      A :class:`~grf_mujoco.result.StanceResult`.

    Raises:
      ParameterError: a bad argument (one line naming it, its value, unit).
      SimulationError: the run failed (time, state and a suggestion).
    """
    if engine not in ENGINES:
        raise ParameterError(f"engine = {engine!r}: unknown; valid: {', '.join(ENGINES)}")
    if engine != "mujoco":
        from grf_mujoco import reference  # lazy: scipy's ODE solvers load only when used

        return reference.simulate_engine(
            engine, params, model=model, dt=dt, t_max=t_max, integrator=integrator,
            clamp=clamp, ground=ground, stop_at_liftoff=stop_at_liftoff,
        )
    t_max = _check_positive("t_max", t_max, "s")
    m, params, kind, clamp, ground = _prepare_model(params, model, dt, integrator, clamp, ground)
    dt = float(m.opt.timestep)
    name = next(k for k, v in INTEGRATORS.items() if v == m.opt.integrator)
    check_time_step(params, dt, kind)
    n_steps = int(math.ceil(t_max / dt - 1e-9))
    if n_steps > MAX_STEPS:
        raise ParameterError(
            f"t_max = {t_max:g} s: {n_steps} steps of dt = {dt:g} s exceed {MAX_STEPS}; "
            "use a larger dt or a shorter t_max"
        )
    force = _ground_context(m, params, clamp, ground)
    q, qd, liftoff_t = _run(m, force, kind, n_steps, dt, stop_at_liftoff)
    return assemble_result(
        params, kind, q, qd, dt * np.arange(len(q)), liftoff_t,
        engine="mujoco", integrator=name, dt=dt, clamp=clamp,
        grf_x_n=_horizontal_grf(m, force, q, qd) if kind == "5dof" else None,
        extra={"ground": ground},
    )


def _ground_context(m, params, clamp, ground):
    """A factory of the context under which ``m`` feels the ground force."""
    if ground == "plugin":
        return exclusive
    return lambda: ground_force(m, params.cole, clamp=clamp)


def _prepare_model(params, model, dt, integrator, clamp, ground):
    """(MjModel, Params, kind, clamp, ground) for the run, with dt and integrator set."""
    if isinstance(model, (str, Path)) and str(model) in mjcf.KINDS:
        kind = str(model)
        params = make_params() if params is None else params
        clamp = True if clamp is None else bool(clamp)
        ground = ground or "callback"
        m = mjcf.build_model(params, kind, clamp=clamp, ground=ground)
    else:
        if params is not None:
            raise ParameterError("params given with an MJCF model: the MJCF holds its own")
        # a copy: setting dt or the integrator must not change the caller's model
        m = copy.copy(model) if isinstance(model, mujoco.MjModel) else mjcf.load_model(model)
        params, kind = mjcf.params_from_model(m)
        if clamp is None:
            clamp = mjcf.numeric(m, "cole_clamp") != 0.0
        declared = "plugin" if mjcf.uses_plugin(m) else "callback"
        if ground not in (None, declared):
            raise ParameterError(
                f"ground = {ground!r}: this MJCF {'declares' if declared == 'plugin' else 'lacks'} "
                "the grf_mujoco.cole plugin"
            )
        ground = declared
    if dt is not None:
        m.opt.timestep = _check_positive("dt", dt, "s")
    if integrator is not None:
        _check_integrator(integrator)
        m.opt.integrator = INTEGRATORS[integrator]
    return m, params, kind, clamp, ground


def _warning_names(d: mujoco.MjData) -> list[str]:
    if not np.any(d.warning.number):
        return []
    return [w.name for w in mujoco.mjtWarning if w.value < len(d.warning) and d.warning[w.value].number]


def liftoff_time(i: int, x_before: float, x_at: float, dt: float) -> float:
    """Liftoff between samples i − 1 (x1 < 0) and i (x1 ≥ 0), linearly interpolated."""
    return (i - 1 + (-x_before) / (x_at - x_before)) * dt


def _run(m, force, kind, n_steps, dt, stop_at_liftoff):
    """Step from the touchdown keyframe; returns (q, qd, liftoff time or None)."""
    d = mujoco.MjData(m)
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "touchdown")
    mujoco.mj_resetDataKeyframe(m, d, key)
    q = np.empty((n_steps + 1, m.nq))
    qd = np.empty((n_steps + 1, m.nv))
    q[0], qd[0] = d.qpos, d.qvel
    liftoff_t = None
    n = n_steps
    with force():
        for i in range(1, n_steps + 1):
            mujoco.mj_step(m, d)
            q[i], qd[i] = d.qpos, d.qvel
            check_state(q[i], qd[i], i * dt, kind, _warning_names(d))
            if stop_at_liftoff and q[i, 0] >= 0.0 and q[i - 1, 0] < 0.0:
                liftoff_t = liftoff_time(i, q[i - 1, 0], q[i, 0], dt)
                n = i
                break
    return q[: n + 1], qd[: n + 1], liftoff_t


_SOFTER_DT = "try a smaller dt"
_CHECK_PARAMS = "check the parameters (a ground or a spring too soft for these masses?)"


def unphysical_rows(q: np.ndarray, qd: np.ndarray, kind: str) -> np.ndarray:
    """Which samples :func:`check_state` rejects (warnings aside); q, qd (n, nq) -> (n,) bool."""
    springs = q[:, 1:] if kind == "4dof" else q[:, 2:]
    bad = ~(np.isfinite(q).all(axis=1) & np.isfinite(qd).all(axis=1))
    with np.errstate(invalid="ignore"):
        bad |= q[:, 0] < -MAX_PENETRATION
        bad |= np.abs(springs).max(axis=1) > MAX_STRETCH
        if kind == "5dof":
            bad |= np.abs(q[:, 1]) > MAX_LEG_ANGLE
    return bad


def check_state(q, qd, t: float, kind: str, warnings: list[str] = ()) -> None:
    """Raise SimulationError (time, state, suggestion) if this state is not trustworthy."""
    problem = None
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        problem, fix = "the state is not finite", _SOFTER_DT
    elif warnings:
        problem, fix = f"MuJoCo warned: {', '.join(warnings)}", _SOFTER_DT
    elif q[0] < -MAX_PENETRATION:
        problem = f"the foot is {-q[0] * 100:.1f} cm in the ground (limit {MAX_PENETRATION * 100:g} cm)"
        fix = "check the Cole coefficients Ac, a, b (the sole is too soft to hold the body)"
    elif np.max(np.abs(q[1:] if kind == "4dof" else q[2:])) > MAX_STRETCH:
        problem, fix = f"a spring is stretched beyond {MAX_STRETCH:g} m", _CHECK_PARAMS
    elif kind == "5dof" and abs(q[1]) > MAX_LEG_ANGLE:
        problem = f"the leg angle is {math.degrees(q[1]):.1f} deg (the leg fell over)"
        fix = "check ka, kk, theta0 and omega0 (the hinge is too soft or spun too fast)"
    if problem:
        state = ", ".join(f"{v:.4g}" for v in np.concatenate([q, qd]))
        raise SimulationError(
            f"simulation failed at t = {t:.5f} s: {problem}; state (q, qd) = [{state}]; {fix}",
            time=t, state=np.concatenate([q, qd]),
        )


def _horizontal_grf(m, force, q, qd) -> np.ndarray:
    """Horizontal force of the world on the foot (N, +x forward), per sample.

    The foot's slide transmits it; MuJoCo reports it as the translational part
    of the foot's interaction force with the world, ``cfrc_int``.
    """
    d = mujoco.MjData(m)
    foot = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, mjcf.FOOT_BODY)
    out = np.empty(len(q))
    with force():
        for i in range(len(q)):
            d.qpos[:], d.qvel[:] = q[i], qd[i]
            mujoco.mj_forward(m, d)
            mujoco.mj_rnePostConstraint(m, d)
            out[i] = d.cfrc_int[foot][3]
    return out


def assemble_result(params, kind, q, qd, t, liftoff_t, *, engine, integrator, dt, clamp,
                    grf_x_n=None, extra: dict | None = None) -> StanceResult:
    """Build the :class:`StanceResult` of a run (shared by every engine)."""
    grf_n = cole_force(q[:, 0], qd[:, 0], *params.cole, clamp=clamp)
    bw = params.body_weight
    grf_bw = grf_n / bw
    grf_x_bw = None if grf_x_n is None else grf_x_n / bw
    for name, arr in (("grf", grf_n), ("horizontal grf", grf_x_n)):
        if arr is not None and not np.all(np.isfinite(arr)):
            raise SimulationError(f"the {name} is not finite; the run cannot be trusted")
    status = Status.LIFTOFF if liftoff_t is not None else Status.T_MAX
    metrics = compute_metrics(t, grf_bw, body_mass_kg=params.body_mass,
                              liftoff_t_s=liftoff_t, grf_x_bw=grf_x_bw)
    return StanceResult(
        t=t, q=q, qd=qd, coords=mjcf.JOINTS[kind], grf_n=grf_n, grf_bw=grf_bw,
        grf_x_n=grf_x_n, grf_x_bw=grf_x_bw, metrics=metrics, status=status,
        message=STATUS_MESSAGES[status], params=params, kind=kind, engine=engine,
        integrator=integrator, dt=dt, clamp=clamp, extra=dict(extra or {}),
    )
