"""What a fit minimises: the model's GRF minus the measured mean, over the measured stance.

The model's curve is put on the measured time base by aligning touchdowns
the way the measurement defines them: the measured t = 0 is the rise
through the detection level ``on_bw`` (:mod:`grf_mujoco.forceplate.steps`),
so the model's curve is read at t + (its own rise through ``on_bw``), with
``np.interp`` on its own samples (which need not be uniformly spaced), and
zero after its liftoff.  The residual at each measured time is weighted by
``impact_weight`` up to the end of the impact window (50 ms), by 1 after.

Every batch of stances a fit runs goes through :func:`run_batch`, one
``simulate_many`` call, at the fit's ``tol_bw`` (default the engine's,
:data:`~grf_mujoco.engine.accuracy.DEFAULT_TOL_BW`, so that ``simulate``
with its defaults reruns a fit's stance exactly; the steps the engine picks
are not uniform, hence ``np.interp``).  A parameter set that fails (MuJoCo refused it, the
run failed, the GRF never reaches ``on_bw``) gets the residual of a zero
curve, which is worse than any stance's, so the solver steps back from it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW
from grf_mujoco.engine.batch import simulate_many
from grf_mujoco.errors import ParameterError
from grf_mujoco.fit.space import Space
from grf_mujoco.forceplate import StanceSet
from grf_mujoco.metrics import IMPACT_WINDOW_S
from grf_mujoco.params import Params
from grf_mujoco.result import StanceResult

#: the model runs this long past the measured curve's end (the touchdown alignment needs a little)
T_MARGIN_S = 0.01
DEFAULT_IMPACT_WEIGHT = 1.0


@dataclass(frozen=True)
class Target:
    """The measured curve a fit matches.

    Attributes:
      t_s: measured times from touchdown (s), shape (p,).
      mean_bw: the measured mean, shape (p,).
      weight: each residual's weight (sqrt of the least-squares weight), shape (p,).
      on_bw: the touchdown level (BW) both curves are aligned on.
    """

    t_s: np.ndarray
    mean_bw: np.ndarray
    weight: np.ndarray
    on_bw: float

    @property
    def t_max(self) -> float:
        return float(self.t_s[-1]) + T_MARGIN_S


def make_target(stances: StanceSet, *, impact_weight: float = DEFAULT_IMPACT_WEIGHT) -> Target:
    """The target of a fit to ``stances``' mean curve."""
    if isinstance(impact_weight, bool) or not (isinstance(impact_weight, (int, float))
                                               and 0 < impact_weight < np.inf):
        raise ParameterError(f"impact_weight = {impact_weight!r}: must be a finite number > 0")
    w = np.where(stances.t_s <= IMPACT_WINDOW_S, np.sqrt(float(impact_weight)), 1.0)
    return Target(t_s=stances.t_s, mean_bw=stances.mean_bw, weight=w, on_bw=stances.on_bw)


def touchdown_time(result: StanceResult, level_bw: float) -> float | None:
    """The model's first rise through ``level_bw`` (s, interpolated), None if it never gets there."""
    y, t = result.grf_bw, result.t
    above = np.flatnonzero(y >= level_bw)
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0:
        return float(t[0])
    frac = (level_bw - y[i - 1]) / (y[i] - y[i - 1])
    return float(t[i - 1] + frac * (t[i] - t[i - 1]))


def model_curve(result: StanceResult, target: Target) -> np.ndarray | None:
    """The model's GRF (BW) at the measured times, shape (p,); None when it never touches down."""
    t0 = touchdown_time(result, target.on_bw)
    if t0 is None:
        return None
    return np.interp(target.t_s + t0, result.t, result.grf_bw, right=0.0)


def run_batch(params: Sequence[Params], *, model: str, target: Target, allow_unphysical: bool,
              tol_bw: float) -> list[StanceResult | None]:
    """One simulate_many batch over ``params``: each a result, or None where it failed."""
    outcomes = simulate_many(params, model=model, t_max=target.t_max, errors="return",
                             allow_unphysical=allow_unphysical, tol_bw=tol_bw)
    return [r if isinstance(r, StanceResult) else None for r in outcomes]


def residuals(results: Sequence[StanceResult | None], target: Target) -> tuple[np.ndarray, int]:
    """Weighted residuals of each result, shape (len(results), p), and how many failed."""
    out, failed = [], 0
    for r in results:
        curve = None if r is None else model_curve(r, target)
        if curve is None:
            failed += 1
            curve = np.zeros_like(target.mean_bw)
        out.append((curve - target.mean_bw) * target.weight)
    return np.array(out), failed


class Evaluator:
    """Residuals at scaled points of a :class:`~grf_mujoco.fit.space.Space`, a batch a call.

    Counts the stances it ran (``n_sims``) and those that failed (``n_failed``).
    """

    def __init__(self, space: Space, target: Target, *, model: str, allow_unphysical: bool,
                 tol_bw: float = DEFAULT_TOL_BW) -> None:
        self.space, self.target, self.model = space, target, model
        self.allow_unphysical, self.tol_bw = allow_unphysical, tol_bw
        self.n_sims = 0
        self.n_failed = 0

    def __call__(self, zs: Sequence[np.ndarray]) -> tuple[np.ndarray, list[StanceResult | None]]:
        """Weighted residuals, shape (len(zs), p), and the results (None where failed)."""
        params: list[Params | None] = []
        for z in zs:
            try:
                params.append(self.space.params_at(z))
            except ParameterError:  # e.g. m4, the rest of the mass, would be <= 0
                params.append(None)
        return self.run_params(params)

    def run_params(self, params: Sequence[Params | None]
                   ) -> tuple[np.ndarray, list[StanceResult | None]]:
        """As calling it, for complete parameter sets (None: an invalid one)."""
        valid = [p for p in params if p is not None]
        ran = iter(run_batch(valid, model=self.model, target=self.target,
                             allow_unphysical=self.allow_unphysical, tol_bw=self.tol_bw)
                   if valid else [])
        results = [None if p is None else next(ran) for p in params]
        self.n_sims += len(valid)
        r, failed = residuals(results, self.target)
        self.n_failed += failed
        return r, results
