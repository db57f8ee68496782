"""The reference integrator: the same stance, without MuJoCo.

The mechanics come from Lagrange's equations of model-spec.md's mechanisms,
derived once with sympy (:mod:`grf_mujoco.reference.derive_eom`) into plain NumPy
(:mod:`grf_mujoco.reference._eom_generated`); only the Cole law is shared with the
engine (:func:`grf_mujoco.ground.cole_force`).  The equations are integrated
with ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10) and sampled on the
engine's time grid from the dense output, so the result is a
:class:`~grf_mujoco.result.StanceResult` built by the same
:func:`~grf_mujoco.engine.stance.assemble_result` as the engine's.

``equations="printed"`` integrates instead the seed paper's equations exactly
as model-spec.md quotes them (docs/printed-equations.md lists how they differ
from Lagrange's).  They define no single mechanism, so they have no
horizontal GRF (``grf_x_n`` is None).

Why the solver is set up as it is: the Cole law is not smooth at x1 = 0
(F ∝ (−x1)^d with d < 1 just after touchdown, a kink where the clamp sets
in), so the run starts with a tiny first step and lets the error control
shrink the steps there; liftoff (x1 back to 0 from below) is a terminal event
located by root finding on the dense output, not a sample test.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np
from scipy.integrate import solve_ivp

from grf_mujoco.reference import _eom_generated as eom
from grf_mujoco import model as mjcf
from grf_mujoco.engine import stance
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.ground import cole_force
from grf_mujoco.params import Params, make_params, touchdown_positions, touchdown_velocities
from grf_mujoco.result import StanceResult
from grf_mujoco.engine.stance import assemble_result

EQUATIONS = ("lagrange", "printed")
#: the engine names simulate() accepts for this module, and their equations
ENGINE_EQUATIONS = {"reference": "lagrange", "printed": "printed"}
METHOD = "DOP853"
DEFAULT_RTOL = 1e-10
DEFAULT_ATOL = 1e-12  # m, m/s, rad, rad/s: states are O(1e-2..1)
FIRST_STEP = 1e-8  # s: F grows like t^d (d < 1) from touchdown
MAX_STEP = 1e-3  # s: no contact transient is skipped between two steps
MAX_NFEV = 20_000_000  # right-hand side calls: bounds every run
DEFAULT_T_MAX = 0.4  # s, as the engine
MAX_SAMPLES = 10_000_000  # output samples: bounds the memory of a run
# The engine's sanity limits (grf_mujoco.engine.stance), so both fail alike.
MAX_PENETRATION = 0.15  # m
MAX_STRETCH = 1.0  # m
MAX_LEG_ANGLE = math.radians(89.0)

_MASS = {"4dof": eom.mass_matrix_4dof, "5dof": eom.mass_matrix_5dof}
_FORCES = {"4dof": eom.forces_4dof, "5dof": eom.forces_5dof}
_KINETIC = {"4dof": eom.kinetic_energy_4dof, "5dof": eom.kinetic_energy_5dof}
_POTENTIAL = {"4dof": eom.potential_energy_4dof, "5dof": eom.potential_energy_5dof}
_DISSIPATED = {"4dof": eom.dissipated_power_4dof, "5dof": eom.dissipated_power_5dof}


def param_vector(params: Params) -> tuple[float, ...]:
    """The generated functions' ``p``: floats in the order of ``eom.PARAM_NAMES``."""
    derived = {"k45": params.k45, "k_theta": params.k_theta}
    return tuple(float(derived[n]) if n in derived else float(getattr(params, n))
                 for n in eom.PARAM_NAMES)


# ---- the consistent (Lagrange) equations ---------------------------------------


def accelerations(params: Params, kind: str, q: np.ndarray, qd: np.ndarray,
                  force: np.ndarray | float) -> np.ndarray:
    """q̈ from Lagrange's equations, M(q)·q̈ = f(q, q̇, F).

    Args:
      params: the parameters.
      kind: ``"4dof"`` or ``"5dof"``.
      q, qd: generalized positions and velocities, shape (..., n), columns in
        ``model.JOINTS[kind]`` order.
      force: the ground force on x1 (N), shape (...) or a float.

    Returns:
      q̈, shape (..., n).
    """
    p = param_vector(params)
    M = _MASS[kind](q, p)
    f = _FORCES[kind](q, qd, force, p)
    return np.linalg.solve(M, f[..., None])[..., 0]


def horizontal_grf(params: Params, q: np.ndarray, qd: np.ndarray,
                   force: np.ndarray | float) -> np.ndarray:
    """Horizontal force of the world on the foot (N, +x forward), 5-DOF.

    The rate of the point masses' total horizontal momentum (the foot's x is
    held, and nothing else pushes horizontally).  q, qd: shape (..., 5);
    returns shape (...).
    """
    qdd = accelerations(params, "5dof", q, qd, force)
    return eom.horizontal_grf_5dof(q, qd, qdd, param_vector(params))


def energies(result: StanceResult) -> dict[str, np.ndarray]:
    """Energies along a result of either engine, from the generated formulas.

    Returns ``kinetic``, ``potential`` (gravity from the touchdown foot point
    plus springs) and ``dissipated_power`` (W, the dampers'), each shape (n,),
    and ``ground_power`` (W, F·ẋ1, the power the ground puts in).
    Only for the consistent mechanics (the printed system has no energy).
    """
    if result.engine == "printed":
        raise ParameterError("engine = 'printed': the printed equations conserve no energy")
    p = param_vector(result.params)
    kind = result.kind
    return {
        "kinetic": _KINETIC[kind](result.q, result.qd, p),
        "potential": _POTENTIAL[kind](result.q, p),
        "dissipated_power": _DISSIPATED[kind](result.q, result.qd, p),
        "ground_power": result.grf_n * result.qd[:, 0],
    }


# ---- the seed's equations as printed ------------------------------------------
#
# State (x1, r2, x3, x4, θ) and rates, with r3 = x3 − x1: the variables the
# paper writes its equations in.  Transcribed from model-spec.md, term by
# term, so that a reader can check them against the paper; only k4 + k5 is
# folded into k45 and ka + kk into the absolute k_theta.


def printed_accelerations(params: Params, y: np.ndarray, yd: np.ndarray,
                          force: np.ndarray | float) -> np.ndarray:
    """(ẍ1, r̈2, ẍ3, ẍ4, θ̈) of the seed's printed equations.

    Args:
      y, yd: (x1, r2, x3, x4, θ) and their rates, shape (..., 5).
      force: the ground force (N), shape (...) or a float.

    Returns:
      shape (..., 5).
    """
    p = params
    x1, r2, x3, x4, th = np.moveaxis(np.asarray(y, dtype=float), -1, 0)
    x1d, r2d, x3d, x4d, thd = np.moveaxis(np.asarray(yd, dtype=float), -1, 0)
    r3, r3d = x3 - x1, x3d - x1d
    cos, sin = np.cos(th), np.sin(th)
    m1, m2, m3, m4, g = p.m1, p.m2, p.m3, p.m4, p.g
    k1, k2, k3, k45, c1, c2, c4 = p.k1, p.k2, p.k3, p.k45, p.c1, p.c2, p.c4
    R2, R3 = p.R2, p.R3
    I_G = p.I_shank + m2 * R2**2 + m3 * R3**2
    a1 = force / m1 + (c1 / m1) * r3d * cos + (k1 * r3 + c2 * r2d + k2 * r2) / m1 * cos - g
    a_r2 = (-a1 * cos - (c2 / m2) * r2d + (thd**2 - (k2 + k3) / m2) * r2
            + (k3 / m2) * r3 - g)
    a3 = ((c4 / m3) * (x4d - x3d) + k45 / m3 * (x4 - x3)
          - (k1 * r3 + k3 * (r3 - r2)) / m3 * cos - (c1 / m3) * r3d * cos - g)
    a4 = -(c4 / m4) * (x4d - x3d) - k45 / m4 * (x4 - x3) - g
    a_th = ((m2 * R2 + m3 * R3) / I_G * a1 * sin
            - 2 * (m2 * R2 * r2d + m3 * R3 * r3d) / I_G * thd
            - p.k_theta / I_G * th + m2 * R2 * g / I_G * sin)
    return np.stack(np.broadcast_arrays(a1, a_r2, a3, a4, a_th), axis=-1)


def printed_touchdown(params: Params, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """The printed system's touchdown state (y, ẏ), each shape (5,).

    x1 = r2 = x3 = x4 = 0, θ = θ0; ẋ1 = v1, ṙ2 = v2 − v1, ẋ3 = v3, ẋ4 = v4,
    θ̇ = ω0 (model-spec.md).  For ``"4dof"`` the hinge is locked at θ ≡ 0,
    where the printed equations are the 4-DOF model's.
    """
    p = params
    th, om = (p.theta0, p.omega0_effective) if kind == "5dof" else (0.0, 0.0)
    y = np.array([0.0, 0.0, 0.0, 0.0, th])
    yd = np.array([p.v1, p.v2 - p.v1, p.v3, p.v4, om])
    return y, yd


def _printed_to_result_coords(kind: str, y: np.ndarray, yd: np.ndarray):
    """(x1, r2, x3, x4, θ) → the result's (x1, [θ,] r2, r3, r4); shapes (..., 5) → (..., n)."""
    def convert(a):
        x1, r2, x3, x4, th = np.moveaxis(a, -1, 0)
        cols = [x1, th, r2, x3 - x1, x4 - x3] if kind == "5dof" else [x1, r2, x3 - x1, x4 - x3]
        return np.stack(cols, axis=-1)

    return convert(y), convert(yd)


# ---- the run ------------------------------------------------------------------------


class DenseState:
    """The continuous solution of a reference run, in the result's coordinates.

    ``state(t)`` with t of shape (m,) returns (q, qd), each shape (m, n).
    Picklable (it holds scipy's OdeSolution), so results can cross processes.
    """

    def __init__(self, solution, kind: str, equations: str, t_start: float, t_end: float):
        self.solution = solution
        self.kind = kind
        self.equations = equations
        self.t_start = float(t_start)
        self.t_end = float(t_end)

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        slack = 1e-12 * max(1.0, abs(self.t_end))  # grid times k·dt carry round-off
        if t.size and (t.min() < self.t_start - slack or t.max() > self.t_end + slack):
            raise ParameterError(
                f"t = {t.min():g}..{t.max():g} s: outside the solution's "
                f"{self.t_start:g}..{self.t_end:g} s"
            )
        Y = self.solution(np.clip(t, self.t_start, self.t_end)).T  # (m, 2·ndof)
        ndof = Y.shape[1] // 2
        y, yd = Y[:, :ndof], Y[:, ndof:]
        if self.equations == "printed":
            return _printed_to_result_coords(self.kind, y, yd)
        return y, yd


def _resolve_model(params, model, clamp) -> tuple[Params, str, float | None, bool]:
    """(params, kind, dt from an MJCF or None, clamp) for the run."""
    if isinstance(model, (str, Path)) and str(model) in mjcf.KINDS:
        return (make_params() if params is None else params), str(model), None, (
            True if clamp is None else bool(clamp))
    if params is not None:
        raise ParameterError("params given with an MJCF model: the MJCF holds its own")
    # the engine's loader: its errors, and the native plugin a file may declare
    m = model if isinstance(model, mujoco.MjModel) else mjcf.load_model(model)
    params, kind = mjcf.params_from_model(m)
    if clamp is None:
        clamp = mjcf.numeric(m, "cole_clamp") != 0.0
    return params, kind, float(m.opt.timestep), bool(clamp)


def _positive(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
        math.isfinite(value) and value > 0
    ):
        raise ParameterError(f"{name} = {value} {unit}: must be finite and > 0")
    return float(value)


def _right_hand_side(params: Params, kind: str, equations: str, clamp: bool
                     ) -> tuple[Callable[[float, np.ndarray], np.ndarray], list[int]]:
    """f(t, y) for solve_ivp and a one-element call counter."""
    cole = tuple(float(v) for v in params.cole)
    calls = [0]
    if equations == "printed":
        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            calls[0] += 1
            if calls[0] > MAX_NFEV:
                raise _TooManyCalls(t, y)
            F = cole_force(float(y[0]), float(y[5]), *cole, clamp=clamp)
            acc = printed_accelerations(params, y[:5], y[5:], F)
            if kind == "4dof":
                acc[4] = 0.0  # hinge locked (it stays at 0 anyway)
            return np.concatenate((y[5:], acc))
        return rhs, calls

    p = param_vector(params)
    mass, forces = _MASS[kind], _FORCES[kind]
    n = len(mjcf.JOINTS[kind])
    M4 = mass(np.zeros(n), p) if kind == "4dof" else None  # constant in these coordinates

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        calls[0] += 1
        if calls[0] > MAX_NFEV:
            raise _TooManyCalls(t, y)
        q, qd = y[:n], y[n:]
        F = cole_force(float(y[0]), float(y[n]), *cole, clamp=clamp)
        M = M4 if M4 is not None else mass(q, p)
        return np.concatenate((qd, np.linalg.solve(M, forces(q, qd, F, p))))
    return rhs, calls


class _TooManyCalls(Exception):
    def __init__(self, t, y):
        super().__init__()
        self.t, self.y = t, np.array(y)


def _failure_event(kind: str, equations: str):
    """A terminal event at the engine's sanity limits (≤ 0 means failed)."""
    def failed(t: float, y: np.ndarray) -> float:
        if equations == "printed":
            # r2, r3 = x3 − x1, r4 = x4 − x3; θ is y[4]
            stretch = max(abs(y[1]), abs(y[2] - y[0]), abs(y[3] - y[2]))
            angle = abs(y[4])
        elif kind == "5dof":
            stretch, angle = float(np.max(np.abs(y[2:5]))), abs(y[1])
        else:
            stretch, angle = float(np.max(np.abs(y[1:4]))), 0.0
        return min(MAX_PENETRATION + y[0], MAX_STRETCH - stretch, MAX_LEG_ANGLE - angle)

    failed.terminal = True
    failed.direction = -1
    return failed


def initial_state(params: Params, kind: str, equations: str = "lagrange") -> np.ndarray:
    """The touchdown state y0 = (positions, velocities) the solver starts from, shape (2n,).

    In the result's coordinates for ``"lagrange"``; in the printed system's
    (x1, r2, x3, x4, θ) and rates for ``"printed"`` (shape (10,) for both kinds).
    """
    if equations == "printed":
        return np.concatenate(printed_touchdown(params, kind))
    return np.concatenate((touchdown_positions(params, kind), touchdown_velocities(params, kind)))


def integrate(
    params: Params,
    kind: str,
    y0: np.ndarray,
    t_span: tuple[float, float],
    *,
    equations: str = "lagrange",
    clamp: bool = True,
    stop_at_liftoff: bool = True,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
) -> tuple[DenseState, float | None, int]:
    """Integrate from any state; the low-level half of :func:`simulate_reference`.

    Args:
      params, kind: the mechanism.
      y0: the state at ``t_span[0]``, shape (2n,) (see :func:`initial_state`
        for its coordinates).
      t_span: (t0, t1) in s.
      equations, clamp: as :func:`simulate_reference`.
      stop_at_liftoff: end at the first upward crossing of x1 = 0.
      rtol, atol: solve_ivp tolerances.

    Returns:
      (dense solution on [t0, t_stop], liftoff time or None, number of
      right-hand-side calls).

    Raises:
      ParameterError: a bad argument.  SimulationError: the solver failed or
      the state left the sane range.
    """
    if equations not in EQUATIONS:
        raise ParameterError(f"equations = {equations!r}: unknown; valid: {', '.join(EQUATIONS)}")
    if kind not in mjcf.KINDS:
        raise ParameterError(f"model = {kind!r}: unknown; valid: {', '.join(mjcf.KINDS)}")
    rtol = _positive("rtol", rtol, "")
    atol = _positive("atol", atol, "")
    t0, t1 = (float(v) for v in t_span)
    if not t1 > t0:
        raise ParameterError(f"t_span = ({t0:g}, {t1:g}) s: the end must be after the start")
    y0 = np.asarray(y0, dtype=float)
    ndof = 5 if equations == "printed" else len(mjcf.JOINTS[kind])
    if y0.shape != (2 * ndof,):
        raise ParameterError(f"y0: shape {y0.shape}, expected ({2 * ndof},) for {kind}, {equations}")
    rhs, calls = _right_hand_side(params, kind, equations, clamp)

    def liftoff(t: float, y: np.ndarray) -> float:
        return y[0]

    # Upward crossings only: at touchdown x1 = 0 and heads down.
    liftoff.terminal = bool(stop_at_liftoff)
    liftoff.direction = 1
    failure = _failure_event(kind, equations)
    try:
        sol = solve_ivp(rhs, (t0, t1), y0, method=METHOD, rtol=rtol, atol=atol,
                        first_step=min(FIRST_STEP, t1 - t0), max_step=MAX_STEP,
                        dense_output=True, events=(liftoff, failure))
    except _TooManyCalls as exc:
        raise SimulationError(
            f"reference integration stopped at t = {exc.t:.5f} s after {MAX_NFEV} "
            "right-hand-side calls; loosen rtol/atol or check the parameters",
            time=float(exc.t), state=exc.y,
        ) from None
    if sol.status < 0:
        raise SimulationError(f"reference integration failed: {sol.message}; "
                              "check the parameters or loosen rtol", time=float(sol.t[-1]),
                              state=sol.y[:, -1])
    if sol.t_events[1].size:
        tf, yf = float(sol.t_events[1][0]), sol.y_events[1][0]
        state = ", ".join(f"{v:.4g}" for v in yf)
        raise SimulationError(
            f"reference run failed at t = {tf:.5f} s: the state left the sane range "
            f"(penetration {MAX_PENETRATION * 100:g} cm, stretch {MAX_STRETCH:g} m or leg angle "
            f"{math.degrees(MAX_LEG_ANGLE):g} deg); state = [{state}]; check the parameters",
            time=tf, state=yf,
        )
    liftoff_t = None
    t_stop = t1
    if stop_at_liftoff and sol.t_events[0].size:
        liftoff_t = t_stop = float(sol.t_events[0][0])
    return DenseState(sol.sol, kind, equations, t0, t_stop), liftoff_t, int(calls[0])


def simulate_reference(
    params: Params | None = None,
    *,
    model: str | Path | mujoco.MjModel = "5dof",
    equations: str = "lagrange",
    dt: float | None = None,
    t_max: float = DEFAULT_T_MAX,
    clamp: bool | None = None,
    stop_at_liftoff: bool = True,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
) -> StanceResult:
    """One stance from touchdown with the reference integrator.

    Args:
      params: the parameters; the default preset when None (None with an MJCF).
      model: ``"4dof"``, ``"5dof"`` or an MJCF (path or MjModel) whose
        parameters, Cole numerics and time step are used; its mechanics are not.
      equations: ``"lagrange"`` (the consistent mechanism) or ``"printed"``
        (the seed's equations as printed; for ``"4dof"`` with the hinge
        locked at θ ≡ 0, where they are the 4-DOF model's).
      dt: spacing of the output samples (s), default 1e-4 s or the MJCF's;
        the solver picks its own steps.  Samples are k·dt, as the engine's.
      t_max: end of the run without liftoff (s); the last sample is at the
        first k·dt ≥ t_max, as the engine's.
      clamp: clip the ground force at F ≥ 0 (default True, or the MJCF's).
      stop_at_liftoff: stop at liftoff (a terminal event; the last sample is
        at the liftoff time itself) or run on to t_max.
      rtol, atol: solve_ivp tolerances.

    Returns:
      A StanceResult with ``engine`` "reference" or "printed", ``integrator``
      "DOP853", and in ``extra``: ``dense`` (a :class:`DenseState`), ``nfev``,
      ``rtol``, ``atol``, ``equations``.

    Raises:
      ParameterError: a bad argument.
      SimulationError: the solver failed or the state left the sane range.
    """
    if equations not in EQUATIONS:
        raise ParameterError(f"equations = {equations!r}: unknown; valid: {', '.join(EQUATIONS)}")
    t_max = _positive("t_max", t_max, "s")
    params, kind, mjcf_dt, clamp = _resolve_model(params, model, clamp)
    if dt is None:
        dt = mjcf_dt if mjcf_dt is not None else mjcf.DEFAULT_DT
    dt = _positive("dt", dt, "s")
    n_samples = int(math.ceil(t_max / dt - 1e-9))
    if n_samples > MAX_SAMPLES:
        raise ParameterError(f"t_max = {t_max:g} s with dt = {dt:g} s: {n_samples} samples "
                             f"exceed {MAX_SAMPLES}; use a larger dt or a shorter t_max")
    dense, liftoff_t, nfev = integrate(
        params, kind, initial_state(params, kind, equations), (0.0, n_samples * dt),
        equations=equations, clamp=clamp, stop_at_liftoff=stop_at_liftoff, rtol=rtol, atol=atol)
    t = dt * np.arange(n_samples + 1)
    if liftoff_t is not None:
        t = np.append(t[t < liftoff_t], liftoff_t)
    q, qd = dense(t)
    if liftoff_t is not None:
        q[-1, 0] = 0.0  # the event's root up to its tolerance: the foot is at the ground
    grf_x_n = None
    if kind == "5dof" and equations == "lagrange":
        force = cole_force(q[:, 0], qd[:, 0], *params.cole, clamp=clamp)
        grf_x_n = horizontal_grf(params, q, qd, force)
    engine = next(e for e, eq in ENGINE_EQUATIONS.items() if eq == equations)
    return assemble_result(params, kind, q, qd, t, liftoff_t, engine=engine,
                           integrator=METHOD, dt=dt, clamp=clamp, grf_x_n=grf_x_n,
                           extra=dict(dense=dense, nfev=nfev, rtol=rtol, atol=atol,
                                      equations=equations))


def simulate_engine(
    engine: str,
    params: Params | None = None,
    *,
    model: str | Path | mujoco.MjModel = "5dof",
    dt: float | None = None,
    t_max: float = DEFAULT_T_MAX,
    integrator: str | None = None,
    clamp: bool | None = None,
    ground: str | None = None,
    stop_at_liftoff: bool = True,
) -> StanceResult:
    """:func:`grf_mujoco.engine.stance.simulate`'s arguments, for ``engine`` "reference" or "printed".

    ``integrator`` names a MuJoCo integrator and must be None (or "DOP853"):
    the reference picks its own steps and ``dt`` only spaces the samples.
    ``ground`` picks how MuJoCo applies the Cole force and must be None: the
    reference evaluates :func:`~grf_mujoco.ground.cole_force` itself.
    """
    if ground is not None:
        raise ParameterError(
            f"ground = {ground!r}: engine {engine!r} evaluates the Cole force itself; "
            "drop --ground (it selects how MuJoCo applies it)"
        )
    if engine not in ENGINE_EQUATIONS:
        raise ParameterError(f"engine = {engine!r}: not a reference engine; valid: "
                             f"{', '.join(ENGINE_EQUATIONS)}")
    if integrator not in (None, METHOD):
        raise ParameterError(
            f"integrator = {integrator!r}: engine {engine!r} integrates with {METHOD} at "
            f"rtol {DEFAULT_RTOL:g}; drop --integrator (it selects MuJoCo's integrator)"
        )
    return simulate_reference(params, model=model, equations=ENGINE_EQUATIONS[engine], dt=dt,
                              t_max=t_max, clamp=clamp, stop_at_liftoff=stop_at_liftoff)


def grf_at(reference: StanceResult, t: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Vertical and horizontal GRF (N) of a reference result at any times.

    From the dense solution, so a reference run can be compared with engine
    runs on any grid.  t: shape (m,), within the run.  Returns shape (m,)
    arrays (the horizontal one None where the result has none).
    """
    dense = reference.extra.get("dense")
    if dense is None:
        raise ParameterError(f"engine = {reference.engine!r}: the result has no dense solution")
    q, qd = dense(t)
    p = reference.params
    force = cole_force(q[:, 0], qd[:, 0], *p.cole, clamp=reference.clamp)
    fx = None
    if reference.grf_x_n is not None:
        fx = horizontal_grf(p, q, qd, force)
    return force, fx
