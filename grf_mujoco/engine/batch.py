"""Many stances at once: one compiled model, MuJoCo's ``rollout`` on a C thread pool.

:func:`simulate_many` validates every parameter set, compiles one model for
the batch and runs each case through the fast path
(:mod:`grf_mujoco.engine.fast`): its parameters written into a copy of that
model, the native ground-force plugin (no Python inside a step, so the
threads really run in parallel), chunks of steps until the case's stance is
over.  Each result is exactly the :class:`~grf_mujoco.result.StanceResult`
that :func:`~grf_mujoco.engine.stance.simulate` gives with
``ground="plugin"``: the same steps, the same liftoff cut, the same checks
(a test compares them bit for bit); with ``stop="stance"`` it is a prefix of
it.  A case MuJoCo warned on (it resets the data) is rerun alone, so that it
reports its own time, state and MuJoCo's warning text, in its place.
"""

from __future__ import annotations

from typing import Any, Sequence

from grf_mujoco.checks import check_choice, check_number
from grf_mujoco.engine.fast import Template, run_cases
from grf_mujoco.engine.stance import DEFAULT_T_MAX, INTEGRATORS, n_steps_of, simulate
from grf_mujoco.engine.stop import STOPS
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.model import DEFAULT_DT, DEFAULT_INTEGRATOR, KINDS
from grf_mujoco.params import Params, check_plausible
from grf_mujoco.result import StanceResult

Settings = dict[str, Any]  # what a batch shares: dt, integrator, clamp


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
    stop: str | None = None,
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
      stop: when a case's run ends (replaces ``stop_at_liftoff`` when given):
        ``"liftoff"`` (else at t_max; ``stop_at_liftoff=True``), ``"t_max"``
        (``stop_at_liftoff=False``), or ``"stance"``: at liftoff or once the
        stance's end is certain (status ``stance_end``), whichever is first
        (:mod:`grf_mujoco.engine.stop`).  Its arrays are a prefix of the
        ``"liftoff"`` run's, its metrics that run's, but for a foot that lifts
        off only after its stance wave ended (the leg tipping over; a few
        in a hundred wide random 5-DOF sets, none near the presets): that
        stance ends at the wave's end, as in a run to t_max.  A failure
        after a stance's end is not reached.

    Raises:
      ParameterError: a bad shared argument (model, dt, t_max, integrator,
        nthread, errors, stop).
      TypeError: an entry of ``params`` that is not a Params.

    Returns:
      A list of length nbatch of results (or errors, with ``errors="return"``).
    """
    check_choice("errors", errors, ("raise", "return"))
    _check_shared(model, nthread)
    stop = _stop_of(stop, stop_at_liftoff)
    settings = _settings(dt, integrator, clamp)
    n_steps = n_steps_of(check_number("t_max", t_max, "s"), settings["dt"])
    params = list(params)
    out: list = [None] * len(params)
    accepted = _accepted(params, out, allow_unphysical, errors)
    outcomes = _run(accepted, model, settings, n_steps, stop, nthread)
    for i, outcome in sorted(outcomes.items()):
        if outcome is None:  # MuJoCo warned, or cannot hold it written: the case reports itself
            outcome = _serial(params[i], model, settings, t_max, stop)
        out[i] = outcome if isinstance(outcome, StanceResult) else _fail(outcome, errors)
    return out


def _accepted(params: list, out: list, allow_unphysical: bool,
              errors: str) -> list[tuple[int, Params]]:
    """The (index, params) that may run; each implausible case's error in its place in ``out``.

    (The time step is checked with the model, in simulate()'s order: run_cases.)
    """
    for i, p in enumerate(params):
        if not isinstance(p, Params):
            raise TypeError(f"params[{i}] = {p!r}: must be a Params (grf_mujoco.make_params)")
    accepted = []
    for i, p in enumerate(params):
        try:
            if not allow_unphysical:
                check_plausible(p)
            accepted.append((i, p))
        except ParameterError as exc:
            out[i] = _fail(exc, errors)
    return accepted


def _check_shared(model: str, nthread: int | None) -> None:
    if model not in KINDS:
        raise ParameterError(f"model = {model!r}: simulate_many takes {' or '.join(KINDS)}")
    if nthread is not None and (isinstance(nthread, bool) or not isinstance(nthread, int)
                                or nthread < 1):
        raise ParameterError(f"nthread = {nthread!r}: must be a whole number >= 1 (or None)")


def _stop_of(stop: str | None, stop_at_liftoff: bool) -> str:
    if stop is None:
        return "liftoff" if stop_at_liftoff else "t_max"
    check_choice("stop", stop, STOPS)
    if not stop_at_liftoff and stop != "t_max":
        raise ParameterError(f"stop = {stop!r} contradicts stop_at_liftoff = False: give one")
    return stop


def _settings(dt: float | None, integrator: str | None, clamp: bool | None) -> Settings:
    return dict(
        dt=DEFAULT_DT if dt is None else check_number("dt", dt, "s"),
        integrator=DEFAULT_INTEGRATOR if integrator is None
        else check_choice("integrator", integrator, INTEGRATORS),
        clamp=True if clamp is None else bool(clamp),
    )


def _run(cases: list[tuple[int, Params]], kind: str, settings: Settings, n_steps: int,
         stop: str, nthread: int | None) -> dict:
    """Outcomes by index (engine.fast.run_cases), on one model compiled for the batch."""
    if not cases:
        return {}
    return run_cases(Template(kind, **settings), cases, n_steps=n_steps, stop=stop,
                     nthread=nthread)


def _fail(exc: Exception, errors: str) -> Exception:
    if errors == "raise":
        raise exc
    return exc


def _serial(p: Params, kind: str, settings: Settings, t_max: float, stop: str):
    try:
        return simulate(p, model=kind, t_max=t_max, ground="plugin", stop_at_liftoff=stop != "t_max",
                        allow_unphysical=True, **settings)  # checked before
    except (ParameterError, SimulationError) as exc:
        return exc
    except ValueError as exc:  # MuJoCo's compiler refused it (a mass or inertia of ~0)
        detail = " ".join(str(exc).split())
        return ParameterError(f"MuJoCo cannot compile this case's model: {detail}")
