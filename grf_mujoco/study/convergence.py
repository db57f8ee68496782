"""Convergence of the engine with the time step: the smooth window and the observed order.

The whole-stance error converges at only about order 1 + d ≈ 1.7 for RK4:
the Cole damping term grows like t^d (d ≈ 0.73) from touchdown, which no
fixed-step method resolves to higher order.  The *smooth window* isolates the
integrator: the engine is started mid-stance (t = 20 ms) from the reference's
state and run for 40 ms while the foot stays in the ground and the force is
smooth, against a reference integrated at rtol 1e-13 from the same state.
There Euler shows order 1 and RK4 order 4.  :func:`observed_order` fits the
slope of log(error) against log(dt); :func:`compare` gives one engine run's
differences from the reference over the whole run.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from grf_mujoco import reference
from grf_mujoco.engine.stance import run_from_state
from grf_mujoco.ground import cole_force
from grf_mujoco.metrics import compute_metrics
from grf_mujoco.params import Params
from grf_mujoco.result import StanceResult

SMOOTH_WINDOW = (0.020, 0.040)  # (start, length) in s: after the impact transient
SMOOTH_RTOL = 1e-13  # the window's reference; DOP853 still converges there
SMOOTH_ATOL = 1e-15
# Below this the engine's error is round-off and the reference's own error:
# such points are shown but not used for the slopes.
SLOPE_FLOOR_BW = 1e-10


def smooth_window_reference(
    params: Params, kind: str, ref: StanceResult, window: tuple[float, float] = SMOOTH_WINDOW
):
    """(q0, qd0, dense) for the smooth window, or None where it is not smooth.

    q0, qd0: the reference state at the window's start, shape (n,); dense: a
    :class:`~grf_mujoco.reference.DenseState` from there at rtol 1e-13.
    Smooth means the foot stays in the ground and the unclamped Cole force
    stays positive, so the right-hand side is analytic over the window.
    """
    t0, length = window
    assert ref.reference is not None  # a reference engine's result
    q0, qd0 = (a[0] for a in ref.reference.dense(np.array([t0])))
    dense, liftoff_t, _ = reference.integrate(
        params,
        kind,
        np.concatenate((q0, qd0)),
        (t0, t0 + length),
        clamp=ref.clamp,
        stop_at_liftoff=True,
        rtol=SMOOTH_RTOL,
        atol=SMOOTH_ATOL,
    )
    if liftoff_t is not None:
        return None
    q, qd = dense(np.linspace(t0, t0 + length, 401))
    raw = cole_force(q[:, 0], qd[:, 0], *params.cole, clamp=False)
    if q[:, 0].max() >= -1e-4 or raw.min() <= 0.0:  # 0.1 mm: clear of the x1 = 0 kink
        return None
    return q0, qd0, dense


def smooth_window_error(
    params: Params,
    kind: str,
    smooth,
    *,
    dt: float,
    integrator: str,
    ground: str = "callback",
    window: tuple[float, float] = SMOOTH_WINDOW,
) -> float:
    """Largest |ΔGRF| (BW) of the engine over the smooth window, from the same state.

    The engine runs through :func:`~grf_mujoco.engine.stance.run_from_state`:
    the stance's own stepping loop, every state checked, under the engine lock.
    """
    q0, qd0, dense = smooth
    t0, length = window
    n = int(round(length / dt))
    q, qd = run_from_state(
        params, kind, q0, qd0, dt=dt, n_steps=n, integrator=integrator, ground=ground, t0=t0
    )
    qr, qdr = dense(t0 + dt * np.arange(n + 1))
    force = cole_force(q[:, 0], qd[:, 0], *params.cole)
    force_ref = cole_force(qr[:, 0], qdr[:, 0], *params.cole)
    return float(np.max(np.abs(force - force_ref))) / params.body_weight


def observed_order(
    dts: Sequence[float], errors: Sequence[float | None], floor: float = SLOPE_FLOOR_BW
) -> float | None:
    """Least-squares slope of log(error) against log(dt), above ``floor``.

    None with fewer than two usable points.
    """
    pts = [(d, e) for d, e in zip(dts, errors) if e is not None and e > floor]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def worst_curve(rows: Sequence[Any], integrator: str, attr: str) -> tuple[list[float], list]:
    """(dts, largest ``attr`` over the rows at each dt) for one integrator.

    ``rows``: objects with ``integrator``, ``dt_s`` and ``attr`` (validate's rows).
    """
    dts = sorted({r.dt_s for r in rows if r.integrator == integrator})
    worst = []
    for dt in dts:
        vals = [getattr(r, attr) for r in rows if r.integrator == integrator and r.dt_s == dt]
        vals = [v for v in vals if v is not None]
        worst.append(max(vals) if vals else None)
    return dts, worst


def compare(
    engine: StanceResult, ref: StanceResult, *, stance_only: bool = False
) -> dict[str, float | None]:
    """Differences (engine − reference) of one engine run, on the engine's grid.

    ``ref`` must be a reference result covering the engine's times (run it
    with ``stop_at_liftoff=False``).  Returns ``max_dgrf_bw``,
    ``max_dgrf_x_bw`` (None for 4-DOF; both over the whole run, or with
    ``stance_only`` to the engine's stance end) and the peak differences
    ``d_impact_bw``, ``d_impact_t_ms``, ``d_active_bw``, ``d_active_t_ms``
    (None where either curve has no such peak).
    """
    bw = engine.params.body_weight
    force, force_x = reference.grf_at(ref, engine.t)
    keep = (
        engine.t <= engine.metrics.stance_end_t_s
        if stance_only
        else np.ones(len(engine.t), dtype=bool)
    )
    out: dict[str, float | None] = {
        "max_dgrf_bw": float(np.max(np.abs(engine.grf_n - force)[keep])) / bw,
        "max_dgrf_x_bw": None,
    }
    if engine.grf_x_n is not None and force_x is not None:
        out["max_dgrf_x_bw"] = float(np.max(np.abs(engine.grf_x_n - force_x)[keep])) / bw
    m_ref = compute_metrics(
        engine.t,
        force / bw,
        body_mass_kg=engine.params.body_mass,
        liftoff_t_s=engine.metrics.liftoff_t_s,
    )
    m_eng = engine.metrics
    for name, value, when in (
        ("impact", "impact_peak_bw", "impact_peak_t_s"),
        ("active", "active_peak_bw", "active_peak_t_s"),
    ):
        a, b = getattr(m_eng, value), getattr(m_ref, value)
        ta, tb = getattr(m_eng, when), getattr(m_ref, when)
        both = a is not None and b is not None
        out[f"d_{name}_bw"] = a - b if both else None
        out[f"d_{name}_t_ms"] = (ta - tb) * 1e3 if both else None
    return out
