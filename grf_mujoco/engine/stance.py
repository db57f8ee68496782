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

from pathlib import Path

import mujoco

from grf_mujoco import model as mjcf
from grf_mujoco.checks import check_choice, check_number, check_run_types
from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW, Numerics, estimate_loop
from grf_mujoco.engine.batch import run_batch
from grf_mujoco.engine.loop import (ENGINES, INTEGRATORS, MAX_STEPS, PreparedModel,
                                    horizontal_grf, integrator_name, liftoff_time, n_steps_of,
                                    prepare_model, result_of, run_from_state, run_stance,
                                    step_states, warning_names)
from grf_mujoco.params import DEFAULT_T_MAX, Params, check_plausible, make_params
from grf_mujoco.result import StanceResult

__all__ = ["DEFAULT_T_MAX", "DEFAULT_TOL_BW", "ENGINES", "INTEGRATORS", "MAX_STEPS",
           "PreparedModel", "horizontal_grf", "integrator_name", "liftoff_time", "n_steps_of",
           "prepare_model", "result_of", "run_from_state", "run_stance", "simulate",
           "step_states", "warning_names"]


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
      params: the parameters (:func:`~grf_mujoco.params.make_params`); the
        default preset when None.  Must be None when ``model`` is an MJCF.
      model: ``"4dof"``, ``"5dof"``, or an MJCF (path or ``MjModel``) built
        like ``models/*.xml``, whose own parameters, Cole numerics, time
        step and integrator are then used.
      dt: a uniform time step (s).  None (default): the engine picks its
        steps (RK4; fine at touchdown, coarser after) to meet ``tol_bw``;
        an MJCF steps at its own dt.
      t_max: end of the run without liftoff (s).
      integrator: ``"RK4"`` (default), ``"Euler"``, ``"implicitfast"``,
        ``"implicit"``; another than RK4 without ``dt`` steps at 1e-4 s.
      clamp: clip the ground force at F ≥ 0 (default True, or the MJCF's).
      engine: ``"mujoco"``; ``"reference"`` or ``"printed"`` run the scipy
        reference integrator (:mod:`grf_mujoco.reference`) instead.
      ground: how MuJoCo applies the Cole force: ``"plugin"`` (default, the
        native engine plugin, no Python inside a step) or ``"callback"`` (a
        Python ``mjcb_passive``, same force to round-off, stepped from
        Python at a uniform dt, 1e-4 s unless given).  An MJCF uses what it
        declares.
      stop_at_liftoff: stop at liftoff (default) or run on to ``t_max``.
      allow_unphysical: run parameters outside a running human's bounds
        (:func:`~grf_mujoco.params.check_plausible`; refused by default).
        The 4-DOF model ignores v0, omega0, theta0 (the CLI refuses them).
      progress: a progress bar on stderr for the stepping loop (None: only
        on a terminal, past 2 s); the fast path takes milliseconds.
      tol_bw: the largest vertical-GRF error (BW, over the stance, against
        the exact solution of the same equations) accepted; default
        :data:`~grf_mujoco.engine.accuracy.DEFAULT_TOL_BW`.  With steps the
        engine picks, a result meets it or a SimulationError says it cannot;
        with an explicit dt or integrator the estimate is reported and an
        :class:`~grf_mujoco.errors.AccuracyWarning` says when it exceeds it.

    Returns:
      A :class:`~grf_mujoco.result.StanceResult` with ``error_estimate_bw``
      (None for the reference engines, which meet their own tolerances).

    Raises:
      ParameterError: a bad argument (one line naming it, its value, unit).
      TypeError: an argument of the wrong type (named).
      SimulationError: the run failed (time, state and a suggestion).
    """
    check_choice("engine", engine, ENGINES)
    check_run_types(params, model, clamp=clamp, stop_at_liftoff=stop_at_liftoff,
                    allow_unphysical=allow_unphysical)
    if engine != "mujoco":
        from grf_mujoco import reference  # lazy: scipy's ODE solvers load only when used

        if tol_bw is not None:
            check_number("tol_bw", tol_bw, "BW")
        return reference.simulate_engine(
            engine, params, model=model, dt=dt, t_max=t_max, integrator=integrator, clamp=clamp,
            ground=ground, stop_at_liftoff=stop_at_liftoff, allow_unphysical=allow_unphysical)
    t_max = check_number("t_max", t_max, "s")
    if isinstance(model, (str, Path)) and str(model) in mjcf.KINDS and ground in (None, "plugin"):
        return _fast(params, str(model), Numerics.of(dt, integrator, clamp, tol_bw), t_max=t_max,
                     stop_at_liftoff=stop_at_liftoff, allow_unphysical=allow_unphysical)
    tol = Numerics.of(dt, integrator, clamp, tol_bw).tol_bw
    prep = prepare_model(params, model, dt=dt, integrator=integrator, clamp=clamp, ground=ground,
                         allow_unphysical=allow_unphysical)
    result = run_stance(prep, t_max=t_max, stop_at_liftoff=stop_at_liftoff, progress=progress)
    return estimate_loop(prep, result, tol, t_max=t_max, stop_at_liftoff=stop_at_liftoff)


def _fast(params: Params | None, kind: str, numerics: Numerics, *, t_max: float,
          stop_at_liftoff: bool, allow_unphysical: bool) -> StanceResult:
    p = make_params() if params is None else params
    if not allow_unphysical:
        check_plausible(p)
    outcome = run_batch([(0, p)], kind, numerics, t_max=t_max,
                        stop="liftoff" if stop_at_liftoff else "t_max", nthread=1)[0]
    if not isinstance(outcome, StanceResult):
        raise outcome
    return outcome
