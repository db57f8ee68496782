"""One stance: touchdown → liftoff or t_max, at the accuracy the caller asks for.

:func:`simulate` runs a built model ("4dof"/"5dof") with the native
ground-force plugin through the fast path that :func:`~grf_mujoco.engine.
batch.simulate_many` uses (no Python inside a step; steps picked to meet
``tol_bw``, the error estimated by step doubling), and the Python callback
ground or a user's MJCF through the stepping loop
(:mod:`grf_mujoco.engine.loop`), its error estimated from a run at dt/2.
The engines "reference" and "printed" are the scipy integrator
(:mod:`grf_mujoco.reference`).  Every result carries ``error_estimate_bw``
(MuJoCo) and meets ``tol_bw`` or says it does not.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco

from grf_mujoco import model as mjcf
from grf_mujoco.checks import check_choice, check_flag, check_number, check_t_max, fmt
from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW, Numerics, estimate_loop
from grf_mujoco.engine.batch import run_batch
from grf_mujoco.engine.loop import (
    ENGINES,
    INTEGRATORS,
    MAX_STEPS,
    PreparedModel,
    horizontal_grf,
    integrator_name,
    liftoff_time,
    n_steps_of,
    prepare_model,
    result_of,
    run_from_state,
    run_stance,
    step_states,
    warning_names,
)
from grf_mujoco.engine.stop import Stop
from grf_mujoco.params import DEFAULT_T_MAX, Params, check_plausible, make_params
from grf_mujoco.result import StanceResult

__all__ = [
    "DEFAULT_T_MAX",
    "DEFAULT_TOL_BW",
    "ENGINES",
    "INTEGRATORS",
    "MAX_STEPS",
    "PreparedModel",
    "horizontal_grf",
    "integrator_name",
    "liftoff_time",
    "n_steps_of",
    "prepare_model",
    "register_engine",
    "result_of",
    "run_from_state",
    "run_stance",
    "simulate",
    "step_states",
    "warning_names",
]


#: the engines other than MuJoCo: name -> "module:function", a ``simulate_engine(engine,
#: params, *, model, dt, t_max, integrator, clamp, ground, stop_at_liftoff,
#: allow_unphysical)`` imported on first use.  By name, not by import: the engine stays
#: below them (they import the model and results, never the engine), and scipy's ODE
#: solvers or OpenSim load only when asked for
OTHER_ENGINES: dict[str, str] = {
    "reference": "grf_mujoco.reference:simulate_engine",
    "printed": "grf_mujoco.reference:simulate_engine",
    "opensim": "grf_mujoco.opensim.engine:simulate_engine",
}
if ENGINES != ("mujoco", *OTHER_ENGINES):  # pragma: no cover - the two lists are one list
    raise AssertionError("loop.ENGINES and stance.OTHER_ENGINES disagree")


def register_engine(name: str, target: str) -> None:
    """Add (or replace) an engine ``name`` run by ``target``, "module:function"."""
    module, _, function = target.partition(":")
    if not (name and module and function) or name == "mujoco":
        raise ValueError(f"engine {name!r} -> {target!r}: give a name and 'module:function'")
    OTHER_ENGINES[name] = target


def _engine_function(engine: str) -> Callable[..., StanceResult]:
    module, _, function = OTHER_ENGINES[engine].partition(":")
    return getattr(importlib.import_module(module), function)


def _check_run_types(
    params: Any, model: Any, *, clamp: Any, stop_at_liftoff: Any, allow_unphysical: Any
) -> None:
    """The types of simulate()'s arguments, each named when wrong (values are checked later)."""
    if params is not None and not isinstance(params, Params):
        raise TypeError(
            f"params = {fmt(params)[:80]}: must be a Params (grf_mujoco.make_params) or None"
        )
    if not isinstance(model, (str, Path, mujoco.MjModel)):
        raise TypeError(
            f"model = {fmt(model)[:80]}: must be '4dof', '5dof', an MJCF path or an MjModel"
        )
    check_flag("clamp", clamp, optional=True)
    check_flag("stop_at_liftoff", stop_at_liftoff)
    check_flag("allow_unphysical", allow_unphysical)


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
    allow_unphysical: bool = False,
    progress: bool | None = False,
    tol_bw: float | None = None,
) -> StanceResult:
    """Simulate one stance from touchdown to liftoff or ``t_max``.

    Args:
      params: the parameters (:func:`~grf_mujoco.params.make_params`; None: the
        default preset).  None when ``model`` is an MJCF.
      model: ``"4dof"``, ``"5dof"``, or an MJCF (path or ``MjModel``) built like
        ``models/*.xml``: its own parameters, Cole numerics, dt and integrator.
      dt: a uniform time step (s).  None: the engine picks its steps (RK4, fine
        at touchdown, coarser after) to meet ``tol_bw``; an MJCF steps at its dt.
      t_max: end of the run without liftoff (s).
      integrator: ``"RK4"`` (default), ``"Euler"``, ``"implicitfast"``,
        ``"implicit"``; another than RK4 without ``dt`` steps at 1e-4 s.
      clamp: clip the ground force at F ≥ 0 (default True, or the MJCF's).
      engine: ``"mujoco"``; ``"reference"``, ``"printed"`` (the scipy reference,
        :mod:`grf_mujoco.reference`) or ``"opensim"`` (an optional extra).
      ground: ``"plugin"`` (default: the native plugin, no Python in a step) or
        ``"callback"`` (a Python ``mjcb_passive``, the same force to round-off,
        stepped at a uniform dt, 1e-4 s unless given); an MJCF's own.
      stop_at_liftoff: stop at liftoff (default) or run on to ``t_max``.
      allow_unphysical: run parameters outside a runner's bounds
        (:func:`~grf_mujoco.params.check_plausible`; refused by default).
      progress: a bar on stderr for the stepping loop (None: on a terminal, past 2 s).
      tol_bw: the largest vertical-GRF error (BW, over the stance, against the
        exact solution of the same equations) accepted; default
        :data:`~grf_mujoco.engine.accuracy.DEFAULT_TOL_BW`.  At the engine's
        steps a result meets it or a SimulationError says it cannot; at an
        explicit dt or integrator an AccuracyWarning says when it does not.

    Returns a :class:`~grf_mujoco.result.StanceResult` with ``error_estimate_bw``
    (None for the other engines: they meet their own tolerances).  Raises
    ParameterError (a bad argument, one line naming it, its value and unit),
    TypeError (a wrong type, named) or SimulationError (a failed run: time,
    state and a suggestion).

    Examples:
      The 4-DOF model at the ``andrade2015`` defaults for 0.25 s:

      >>> from grf_mujoco import make_params, simulate
      >>> r = simulate(make_params(), model="4dof", t_max=0.25)
      >>> r.status.value, round(r.metrics.impact_peak_bw, 2), r.error_estimate_bw < 1e-4
      ('t_max', 1.7, True)
    """
    check_choice("engine", engine, ("mujoco", *OTHER_ENGINES))
    _check_run_types(
        params,
        model,
        clamp=clamp,
        stop_at_liftoff=stop_at_liftoff,
        allow_unphysical=allow_unphysical,
    )
    run = dict(
        dt=dt,
        t_max=t_max,
        integrator=integrator,
        clamp=clamp,
        ground=ground,
        stop_at_liftoff=stop_at_liftoff,
        allow_unphysical=allow_unphysical,
    )
    if engine != "mujoco":
        if tol_bw is not None:
            check_number("tol_bw", tol_bw, "BW")
        return _other_engine(engine, params, model, run)
    t_max = check_t_max(t_max, dt)
    numerics = Numerics.of(dt, integrator, clamp, tol_bw)
    if isinstance(model, (str, Path)) and str(model) in mjcf.KINDS and ground in (None, "plugin"):
        return _fast(
            params,
            str(model),
            numerics,
            t_max=t_max,
            stop_at_liftoff=stop_at_liftoff,
            allow_unphysical=allow_unphysical,
        )
    prep = prepare_model(
        params,
        model,
        dt=dt,
        integrator=integrator,
        clamp=clamp,
        ground=ground,
        allow_unphysical=allow_unphysical,
    )
    result = run_stance(prep, t_max=t_max, stop_at_liftoff=stop_at_liftoff, progress=progress)
    return estimate_loop(prep, result, numerics.tol_bw, t_max=t_max)


def _other_engine(engine: str, params: Params | None, model, run: dict) -> StanceResult:
    return _engine_function(engine)(engine, params, model=model, **run)


def _fast(
    params: Params | None,
    kind: str,
    numerics: Numerics,
    *,
    t_max: float,
    stop_at_liftoff: bool,
    allow_unphysical: bool,
) -> StanceResult:
    p = make_params() if params is None else params
    if not allow_unphysical:
        check_plausible(p)
    outcome = run_batch(
        [(0, p)],
        kind,
        numerics,
        t_max=t_max,
        stop=Stop.LIFTOFF if stop_at_liftoff else Stop.T_MAX,
        nthread=1,
    )[0]
    if not isinstance(outcome, StanceResult):
        raise outcome
    return outcome
