"""Many stances at once: MuJoCo's ``rollout`` on a C thread pool.

:func:`simulate_many` runs every parameter set with the native ground-force
plugin (no Python inside a step, so the threads really run in parallel) and
returns, for each, exactly the :class:`~grf_mujoco.result.StanceResult` that
:func:`~grf_mujoco.engine.stance.simulate` gives with ``ground="plugin"``: the
same steps, the same liftoff cut, the same checks (a test compares them
bit for bit).  Failures are found after the rollout from the recorded
states; a case MuJoCo warned on (it resets the data: the recorded time
falls back) is rerun alone, so that it reports its own time, state and
MuJoCo's warning text, in its place.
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
    allow_unphysical: bool = False,
) -> list[StanceResult | ParameterError | SimulationError]:
    """Simulate one stance per parameter set, in parallel.

    Args:
      params: the parameter sets, length nbatch.
      model: ``"4dof"`` or ``"5dof"`` (one kind per batch: rollout needs
        models of one size).
      dt, t_max, integrator, clamp, stop_at_liftoff: as in
        :func:`~grf_mujoco.engine.stance.simulate`, shared by every case.
      nthread: rollout threads (default: the number of CPUs).
      allow_unphysical: as :func:`~grf_mujoco.engine.stance.simulate`.
      errors: ``"raise"`` the first failure, or ``"return"`` it in its place
        in the list: a case's ParameterError (parameters MuJoCo cannot take)
        or SimulationError (the run failed), at any position.

    Raises:
      ParameterError: a bad shared argument (model, t_max, nthread, errors).
      TypeError: an entry of ``params`` that is not a Params.

    Returns:
      A list of length nbatch of results (or errors, with ``errors="return"``).
    """
    check_choice("errors", errors, ("raise", "return"))
    if model not in KINDS:
        raise ParameterError(f"model = {model!r}: simulate_many takes {' or '.join(KINDS)}")
    t_max = check_number("t_max", t_max, "s")
    if nthread is not None and (isinstance(nthread, bool) or not isinstance(nthread, int)
                                or nthread < 1):
        raise ParameterError(f"nthread = {nthread!r}: must be a whole number >= 1 (or None)")
    params = list(params)
    for i, p in enumerate(params):
        if not isinstance(p, Params):
            raise TypeError(f"params[{i}] = {p!r}: must be a Params (grf_mujoco.make_params)")
    out: list = [None] * len(params)
    prepared: dict[int, PreparedModel] = {}
    for i, p in enumerate(params):
        try:
            prep = prepare_model(p, model, dt=dt, integrator=integrator, clamp=clamp,
                                 ground="plugin", allow_unphysical=allow_unphysical)
            check_time_step(prep.params, prep.dt, prep.kind)
            prepared[i] = prep
        except (ParameterError, SimulationError) as exc:
            out[i] = _fail(exc, errors)
    if prepared:
        _run_prepared(prepared, out, t_max, stop_at_liftoff, nthread, errors)
    return out


def _run_prepared(prepared: dict[int, PreparedModel], out: list, t_max: float,
                  stop_at_liftoff: bool, nthread: int | None, errors: str) -> None:
    """Roll out the prepared cases and put each one's result (or error) in its place in ``out``."""
    first = next(iter(prepared.values()))
    states = _rollout([prep.model for prep in prepared.values()], n_steps_of(t_max, first.dt),
                      nthread)
    for state, (i, prep) in zip(states, prepared.items()):
        if _was_reset(state):  # MuJoCo warned: let the case report for itself
            out[i] = _serial(prep, t_max, stop_at_liftoff, errors)
        else:
            out[i] = _finish(prep, state, stop_at_liftoff, errors)


def _was_reset(state: np.ndarray) -> bool:
    """Whether MuJoCo reset this rollout's data (what it does when it warns), (n, nstate).

    Rollout threads reuse one MjData for many cases, so a warning's counter
    may belong to another case, or be cleared by the next one; but a reset
    sends the time (the state's first entry) back to 0, so the recorded time
    not rising step by step gives it away, case by case.
    """
    return not np.all(np.diff(state[:, 0]) > 0.0)


def _fail(exc: Exception, errors: str) -> Exception:
    if errors == "raise":
        raise exc
    return exc


def _rollout(models: list[mujoco.MjModel], n_steps: int, nthread: int | None) -> np.ndarray:
    """States from the start and after each step, (nbatch, n_steps + 1, nstate)."""
    nthread = max(1, nthread or os.cpu_count() or 1)
    init = np.stack([_initial_state(m) for m in models])
    datas = [mujoco.MjData(models[0]) for _ in range(min(nthread, len(models)))]
    with exclusive(), rollout.Rollout(nthread=len(datas) if len(datas) > 1 else 0) as pool:
        states, _ = pool.rollout(models, datas, init, nstep=n_steps)
    return np.concatenate([init[:, None, :], states], axis=1)


def _serial(prep: PreparedModel, t_max: float, stop_at_liftoff: bool, errors: str):
    try:
        return simulate(prep.params, model=prep.kind, dt=prep.dt, t_max=t_max,
                        integrator=prep.integrator, clamp=prep.clamp, ground="plugin",
                        stop_at_liftoff=stop_at_liftoff, allow_unphysical=True)  # checked before
    except (ParameterError, SimulationError) as exc:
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
    try:
        if bad.size:
            j = int(bad[0]) + 1
            check_state(q[j], qd[j], j * step, prep.kind)
        return result_of(prep, q[:end + 1].copy(), qd[:end + 1].copy(), liftoff_t)
    except SimulationError as exc:  # result_of's checks too: each case's error in its place
        return _fail(exc, errors)
