"""Many stances at once: MuJoCo's ``rollout`` on a C thread pool.

:func:`simulate_many` runs every parameter set with the native ground-force
plugin (no Python inside a step, so the threads really run in parallel) and
returns, for each, exactly the :class:`~grf_mujoco.result.StanceResult` that
:func:`~grf_mujoco.engine.stance.simulate` gives with ``ground="plugin"``: the
same steps, the same liftoff cut, the same checks (a test compares them
bit for bit).  Failures are found after the rollout from the recorded
states; if MuJoCo warned during the batch, the cases are rerun one by one so
that the failing one reports its own time and state.
"""

from __future__ import annotations

import math
import os
from typing import Sequence

import mujoco
import numpy as np
from mujoco import rollout

from grf_mujoco.engine import stance
from grf_mujoco.engine.callback import exclusive
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.model import KINDS
from grf_mujoco.params import Params
from grf_mujoco.result import StanceResult

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


def _initial_state(m: mujoco.MjModel) -> np.ndarray:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "touchdown"))
    state = np.empty(mujoco.mj_stateSize(m, _FULL))
    mujoco.mj_getState(m, d, state, _FULL)
    return state


def _check_errors_mode(errors: str) -> None:
    if errors not in ("raise", "return"):
        raise ParameterError(f"errors = {errors!r}: unknown; valid: raise, return")


def simulate_many(
    params: Sequence[Params],
    *,
    model: str = "5dof",
    dt: float | None = None,
    t_max: float = stance.DEFAULT_T_MAX,
    integrator: str | None = None,
    clamp: bool | None = None,
    stop_at_liftoff: bool = True,
    nthread: int | None = None,
    errors: str = "raise",
) -> list[StanceResult | SimulationError]:
    """Simulate one stance per parameter set, in parallel.

    Args:
      params: the parameter sets, length nbatch.
      model: ``"4dof"`` or ``"5dof"`` (one kind per batch: rollout needs
        models of one size).
      dt, t_max, integrator, clamp, stop_at_liftoff: as in
        :func:`~grf_mujoco.engine.stance.simulate`, shared by every case.
      nthread: rollout threads (default: the number of CPUs).
      errors: ``"raise"`` the first failure, or ``"return"`` it in its place
        in the list.

    Returns:
      A list of length nbatch of results (or errors, with ``errors="return"``).
    """
    _check_errors_mode(errors)
    if model not in KINDS:
        raise ParameterError(f"model = {model!r}: simulate_many takes {' or '.join(KINDS)}")
    t_max = stance._check_positive("t_max", t_max, "s")
    prepared = [stance._prepare_model(p, model, dt, integrator, clamp, "plugin") for p in params]
    if not prepared:
        return []
    m0 = prepared[0][0]
    step = float(m0.opt.timestep)
    n_steps = int(math.ceil(t_max / step - 1e-9))
    if n_steps > stance.MAX_STEPS:
        raise ParameterError(
            f"t_max = {t_max:g} s: {n_steps} steps of dt = {step:g} s exceed {stance.MAX_STEPS}"
        )
    out: list = [None] * len(prepared)
    runnable = []
    for i, (m, p, kind, _, _) in enumerate(prepared):
        try:
            stance.check_time_step(p, step, kind)
            runnable.append(i)
        except SimulationError as exc:
            out[i] = _fail(exc, errors)
    if runnable:
        states = _rollout([prepared[i][0] for i in runnable], n_steps, nthread)
        if states is None:  # MuJoCo warned: let each case report for itself
            for i in runnable:
                out[i] = _serial(prepared[i], step, t_max, stop_at_liftoff, errors)
        else:
            for i, st in zip(runnable, states):
                out[i] = _finish(prepared[i], st, step, stop_at_liftoff, errors)
    return out


def _fail(exc: SimulationError, errors: str) -> SimulationError:
    if errors == "raise":
        raise exc
    return exc


def _rollout(models: list[mujoco.MjModel], n_steps: int, nthread: int | None) -> np.ndarray | None:
    """States after each step, (nbatch, n_steps + 1, nstate), or None if MuJoCo warned."""
    nthread = max(1, nthread or os.cpu_count() or 1)
    init = np.stack([_initial_state(m) for m in models])
    datas = [mujoco.MjData(models[0]) for _ in range(min(nthread, len(models)))]
    with exclusive(), rollout.Rollout(nthread=len(datas) if len(datas) > 1 else 0) as pool:
        states, _ = pool.rollout(models, datas, init, nstep=n_steps)
    if any(stance._warning_names(d) for d in datas):
        return None
    return np.concatenate([init[:, None, :], states], axis=1)


def _serial(prep, step, t_max, stop_at_liftoff, errors):
    m, p, kind, clamp, _ = prep
    try:
        return stance.simulate(p, model=kind, dt=step, t_max=t_max, integrator=_name(m),
                               clamp=clamp, ground="plugin", stop_at_liftoff=stop_at_liftoff)
    except SimulationError as exc:
        return _fail(exc, errors)


def _name(m: mujoco.MjModel) -> str:
    return next(k for k, v in stance.INTEGRATORS.items() if v == m.opt.integrator)


def _finish(prep, state: np.ndarray, step: float, stop_at_liftoff: bool, errors: str):
    """One case's result from its recorded states, (n_steps + 1, nstate)."""
    m, p, kind, clamp, _ = prep
    q = state[:, 1:1 + m.nq]
    qd = state[:, 1 + m.nq:1 + m.nq + m.nv]
    end = len(q) - 1
    liftoff_t = None
    if stop_at_liftoff:
        x1 = q[:, 0]
        up = np.nonzero((x1[1:] >= 0.0) & (x1[:-1] < 0.0))[0]
        if up.size:
            end = int(up[0]) + 1
            liftoff_t = stance.liftoff_time(end, x1[end - 1], x1[end], step)
    bad = np.nonzero(stance.unphysical_rows(q[1:end + 1], qd[1:end + 1], kind))[0]
    if bad.size:
        j = int(bad[0]) + 1
        try:
            stance.check_state(q[j], qd[j], j * step, kind)
        except SimulationError as exc:
            return _fail(exc, errors)
    q, qd = q[:end + 1].copy(), qd[:end + 1].copy()
    return stance.assemble_result(
        p, kind, q, qd, step * np.arange(len(q)), liftoff_t,
        engine="mujoco", integrator=_name(m), dt=step, clamp=clamp,
        grf_x_n=stance._horizontal_grf(m, exclusive, q, qd) if kind == "5dof" else None,
        extra={"ground": "plugin"},
    )
