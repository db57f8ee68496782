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

import os
from typing import Sequence

import mujoco
import numpy as np
from mujoco import rollout

from grf_mujoco.checks import check_choice, check_number
from grf_mujoco.engine.callback import exclusive
from grf_mujoco.engine.stance import (
    DEFAULT_T_MAX,
    PreparedModel,
    liftoff_time,
    n_steps_of,
    prepare_model,
    result_of,
    simulate,
    warning_names,
)
from grf_mujoco.engine.timestep import check_time_step
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.limits import check_state, unphysical_rows
from grf_mujoco.model import KINDS
from grf_mujoco.params import Params
from grf_mujoco.result import StanceResult

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


def _initial_state(m: mujoco.MjModel) -> np.ndarray:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("touchdown").id)
    state = np.empty(mujoco.mj_stateSize(m, _FULL))
    mujoco.mj_getState(m, d, state, _FULL)
    return state


def simulate_many(
    params: Sequence[Params],
    *,
    model: str = "5dof",
    dt: float | None = None,
    t_max: float = DEFAULT_T_MAX,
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
    check_choice("errors", errors, ("raise", "return"))
    if model not in KINDS:
        raise ParameterError(f"model = {model!r}: simulate_many takes {' or '.join(KINDS)}")
    t_max = check_number("t_max", t_max, "s")
    prepared = [prepare_model(p, model, dt=dt, integrator=integrator, clamp=clamp, ground="plugin")
                for p in params]
    if not prepared:
        return []
    n_steps = n_steps_of(t_max, prepared[0].dt)
    out: list = [None] * len(prepared)
    runnable = []
    for i, prep in enumerate(prepared):
        try:
            check_time_step(prep.params, prep.dt, prep.kind)
            runnable.append(i)
        except SimulationError as exc:
            out[i] = _fail(exc, errors)
    if runnable:
        states = _rollout([prepared[i].model for i in runnable], n_steps, nthread)
        for k, i in enumerate(runnable):  # None: MuJoCo warned, let each case report for itself
            out[i] = (_serial(prepared[i], t_max, stop_at_liftoff, errors) if states is None
                      else _finish(prepared[i], states[k], stop_at_liftoff, errors))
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
    if any(warning_names(d) for d in datas):
        return None
    return np.concatenate([init[:, None, :], states], axis=1)


def _serial(prep: PreparedModel, t_max: float, stop_at_liftoff: bool, errors: str):
    try:
        return simulate(prep.params, model=prep.kind, dt=prep.dt, t_max=t_max,
                        integrator=prep.integrator, clamp=prep.clamp, ground="plugin",
                        stop_at_liftoff=stop_at_liftoff)
    except SimulationError as exc:
        return _fail(exc, errors)


def _finish(prep: PreparedModel, state: np.ndarray, stop_at_liftoff: bool, errors: str):
    """One case's result from its recorded states, (n_steps + 1, nstate)."""
    m, step = prep.model, prep.dt
    q = state[:, 1:1 + m.nq]
    qd = state[:, 1 + m.nq:1 + m.nq + m.nv]
    end = len(q) - 1
    liftoff_t = None
    if stop_at_liftoff:
        x1 = q[:, 0]
        up = np.nonzero((x1[1:] >= 0.0) & (x1[:-1] < 0.0))[0]
        if up.size:
            end = int(up[0]) + 1
            liftoff_t = liftoff_time(end, x1[end - 1], x1[end], step)
    bad = np.nonzero(unphysical_rows(q[1:end + 1], qd[1:end + 1], prep.kind))[0]
    if bad.size:
        j = int(bad[0]) + 1
        try:
            check_state(q[j], qd[j], j * step, prep.kind)
        except SimulationError as exc:
            return _fail(exc, errors)
    return result_of(prep, q[:end + 1].copy(), qd[:end + 1].copy(), liftoff_t)
