"""``fit``: bounded least squares of model parameters on a measured mean stance.

scipy's trust-region reflective ``least_squares`` moves the free parameters
(scaled to order one, :mod:`.space`) to minimise the residuals of
:mod:`.objective`.  Its Jacobian is a forward difference whose perturbed
points run as one ``simulate_many`` batch (the point itself is the
residual the solver just evaluated there).  With ``starts`` > 1 the fit is
repeated from Latin-hypercube points in the bounds (log-spaced where a bound
spans more than a decade) and the best kept.  Standard errors come from the
Jacobian at the solution, s²·(JᵀJ)⁻¹ with s² the residual variance; the
residuals of a curve are correlated, so they are lower bounds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from scipy.optimize import least_squares

from grf_mujoco.checks import check_choice, check_number
from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW
from grf_mujoco.errors import ParameterError
from grf_mujoco.fit.objective import (DEFAULT_IMPACT_WEIGHT, Evaluator, Target, make_target,
                                      model_curve)
from grf_mujoco.fit.space import MASSES, Space, make_space
from grf_mujoco.forceplate import Detection, StanceSet, load_stances
from grf_mujoco.model import KINDS
from grf_mujoco.params import DEFAULT_PRESET, DEFAULT_SOLE, KMH, Params, make_params
from grf_mujoco.progress import progress_bar
from grf_mujoco.result import StanceResult

DEFAULT_MAX_NFEV = 60  # residual evaluations a start (each Jacobian is one batch besides)
FD_STEP = 1e-3  # forward-difference step in the scaled parameters
TOLERANCE = 1e-6  # least_squares ftol = xtol = gtol


@dataclass(frozen=True)
class StartOutcome:
    """One start of a fit: where it began and ended (scaled), its weighted cost, its status."""

    z0: np.ndarray
    z: np.ndarray
    cost: float
    nfev: int
    message: str


@dataclass(frozen=True)
class FitResult:
    """A fit and what it was fitted to.

    Attributes:
      params, start: the fitted and the starting (preset) parameter sets.
      space: the free parameters, bounds and scaling.
      stderr: each free parameter's standard error (user units), shape (n,).
      condition: the condition number of the (scaled) Jacobian at the fit:
        large means the free parameters trade off against each other.
      result, start_result: the fitted and the preset stance (full runs).
      curve_bw, start_curve_bw: them on the measured times, shape (p,).
      stances, target: the measured data and the fitted curve.
      rmse_bw, rmse_bw_start: unweighted RMSE against the measured mean.
      starts: each start's outcome; n_sims: stances run; n_failed: of them
        failed; wall_s: the fit's duration.
    """

    params: Params
    start: Params
    space: Space
    stderr: np.ndarray
    condition: float
    result: StanceResult
    start_result: StanceResult
    curve_bw: np.ndarray
    start_curve_bw: np.ndarray
    stances: StanceSet
    target: Target
    model: str
    rmse_bw: float
    rmse_bw_start: float
    starts: tuple[StartOutcome, ...]
    n_sims: int
    n_failed: int
    wall_s: float

    @property
    def values(self) -> dict[str, float]:
        """The fitted free parameters, user units."""
        user = self.params.user_values()
        return {n: float(user[n]) for n in self.space.names}

    @property
    def at_bound(self) -> tuple[str, ...]:
        """Free parameters that ended on a bound (within 1e-4 of its size, or of the scale at 0)."""
        x = np.array(list(self.values.values()))
        lo, hi, ref = self.space.lo, self.space.hi, self.space.ref
        hit = ((x - lo <= 1e-4 * np.where(lo != 0, np.abs(lo), ref))
               | (hi - x <= 1e-4 * np.where(hi != 0, np.abs(hi), ref)))
        return tuple(n for n, h in zip(self.space.names, hit) if h)


def start_params(*, mass_kg: float, model: str, speed_kmh: float | None, preset: str, sole: str,
                 overrides: Mapping[str, float] | None) -> Params:
    """The preset with ``overrides``; the masses not overridden scaled to make up ``mass_kg``."""
    if model == "4dof" and speed_kmh is not None:
        raise ParameterError(f"speed = {speed_kmh:g} km/h: the 4-DOF model has no leg rotation, so "
                             "it would be ignored; use model 5dof, or drop it")
    overrides = dict(overrides or {})
    base = make_params(preset, sole, speed_kmh=speed_kmh, overrides=overrides)
    given = [m for m in MASSES if m in overrides]
    rest = mass_kg - sum(overrides[m] for m in given)
    scaled = [m for m in MASSES if m not in given]
    if scaled and rest <= 0 or not scaled and abs(rest) > 1e-9 * mass_kg:
        raise ParameterError(f"mass = {mass_kg:g} kg: the masses set ({', '.join(given)}) "
                             f"leave {rest:g} kg for the rest of the body")
    scale = rest / sum(getattr(base, m) for m in scaled) if scaled else 1.0
    user = {k: v for k, v in base.user_values().items() if v is not None}
    user.update({m: getattr(base, m) * scale for m in scaled})
    if base.omega0 is None:
        user.pop("omega0", None)
    return make_params(preset, sole, overrides=user)


def _multistarts(space: Space, z0: np.ndarray, starts: int, seed: int) -> list[np.ndarray]:
    if starts == 1:
        return [z0]
    from scipy.stats import qmc  # only here: scipy.stats is slow to import

    zlo, zhi = space.z_bounds
    u = qmc.LatinHypercube(d=len(z0), seed=seed).random(starts - 1)
    logged = (zlo > 0) & (zhi > 10 * zlo)
    lin = zlo + u * (zhi - zlo)
    log = np.exp(np.log(np.where(logged, zlo, 1.0)) + u * np.log(np.where(logged, zhi / zlo, 1.0)))
    return [z0] + list(np.where(logged, log, lin))


def _jacobian_points(z: np.ndarray, zlo: np.ndarray, zhi: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """Perturbed points (one a parameter, stepping away from the nearer bound) and their steps."""
    h = FD_STEP * np.maximum(np.abs(z), 1.0)
    h = np.where(z + h > zhi, -h, h)
    return [z + np.eye(len(z))[i] * h[i] for i in range(len(z))], h


class _Problem:
    """fun and jac for least_squares, a batch each, sharing the last evaluated point."""

    def __init__(self, evaluate: Evaluator, bar) -> None:
        self.evaluate, self.bar = evaluate, bar
        self.zlo, self.zhi = evaluate.space.z_bounds
        self.last: tuple[np.ndarray, np.ndarray] | None = None

    def fun(self, z: np.ndarray) -> np.ndarray:
        r = self.evaluate([z])[0][0]
        self.last = (np.array(z), r)
        self.bar.update(1)
        return r

    def jac(self, z: np.ndarray) -> np.ndarray:
        points, h = _jacobian_points(z, self.zlo, self.zhi)
        have = self.last is not None and np.array_equal(self.last[0], z)
        rows, _ = self.evaluate(points if have else [z] + points)
        r0 = self.last[1] if have else rows[0]
        return ((rows if have else rows[1:]) - r0).T / h


def _solve(problem: _Problem, z0s: Sequence[np.ndarray], max_nfev: int) -> list[StartOutcome]:
    zlo, zhi = problem.zlo, problem.zhi
    out = []
    for z0 in z0s:
        sol = least_squares(problem.fun, np.clip(z0, zlo, zhi), jac=problem.jac, bounds=(zlo, zhi),
                            method="trf", ftol=TOLERANCE, xtol=TOLERANCE, gtol=TOLERANCE,
                            max_nfev=max_nfev)
        out.append(StartOutcome(z0=np.array(z0), z=sol.x, cost=float(sol.cost), nfev=int(sol.nfev),
                                message=str(sol.message)))
    return out


def _stderr(jac: np.ndarray, r: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Standard errors (user units) from the weighted residuals' Jacobian (scaled units)."""
    m, n = jac.shape
    s2 = float(r @ r) / max(m - n, 1)
    cov = s2 * np.linalg.pinv(jac.T @ jac)
    return np.sqrt(np.clip(np.diag(cov), 0.0, None)) * ref


def _data(data, mass_kg: float, read: Mapping) -> StanceSet:
    if isinstance(data, StanceSet):
        if data.mass_kg != mass_kg:
            raise ParameterError(f"mass = {mass_kg:g} kg: the stances were normalised with "
                                 f"{data.mass_kg:g} kg")
        return data
    if isinstance(data, (str, Path)) or (isinstance(data, Sequence) and data):
        return load_stances(data, mass_kg=mass_kg, **read)
    raise ParameterError(f"data = {data!r}: give a file, several files, or a StanceSet")


def fit(data, *, mass_kg: float, speed_kmh: float | None = None, model: str = "5dof",
        free: Sequence[str] | None = None, bounds: Mapping[str, tuple[float, float]] | None = None,
        preset: str = DEFAULT_PRESET, sole: str = DEFAULT_SOLE,
        overrides: Mapping[str, float] | None = None, impact_weight: float = DEFAULT_IMPACT_WEIGHT,
        starts: int = 1, max_nfev: int = DEFAULT_MAX_NFEV, seed: int = 0,
        allow_unphysical: bool = False, column: str | int | None = None,
        rate_hz: float | None = None, unit: str = "N", detection: Detection | None = None,
        tol_bw: float = DEFAULT_TOL_BW, progress: bool | None = None) -> FitResult:
    """Fit model parameters to a runner's measured vertical GRF.

    Args:
      data: a force-plate file, several (trials of one runner), or a
        :class:`~grf_mujoco.forceplate.StanceSet`.
      mass_kg: the runner's mass (kg): BW, and the model's total mass.
      speed_kmh: running speed (5-DOF: sets ω0 = −v0/R3); default: the one the
        file name states (Fukuchi names), else the preset's ω0.
      model: "4dof" or "5dof".
      free, bounds: the fitted parameters and their (low, high) in user units
        (defaults: :mod:`grf_mujoco.fit.space`).
      preset, sole, overrides: the start (and every fixed value); the masses not in
        ``overrides`` scaled so that the four make up ``mass_kg``.
      impact_weight: residual weight up to 50 ms (1: none).
      starts: 1 (from the preset) or more (and Latin-hypercube points, ``seed``).
      max_nfev: residual evaluations a start.
      allow_unphysical: bounds and runs beyond the plausible ranges.
      column, rate_hz, unit, detection: how to read the files (:mod:`grf_mujoco.forceplate`).
      tol_bw: the engine's GRF tolerance (BW) for every stance of the fit.
      progress: a bar on stderr (None: on a terminal, past 2 s).

    Raises:
      ParameterError: bad input (one line), or no stance found.
    """
    t0 = time.perf_counter()
    check_choice("model", model, KINDS)
    for name, v, low in (("starts", starts, 1), ("max_nfev", max_nfev, 2), ("seed", seed, 0)):
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            raise ParameterError(f"{name} = {v!r}: must be a whole number >= {low}")
    stances = _data(data, mass_kg, dict(column=column, rate_hz=rate_hz, unit=unit,
                                        detection=detection))
    if speed_kmh is None and stances.speed_ms is not None and model == "5dof":
        speed_kmh = stances.speed_ms / KMH
    start = start_params(mass_kg=mass_kg, model=model, speed_kmh=speed_kmh, preset=preset,
                         sole=sole, overrides=overrides)
    space = make_space(start, model=model, mass_kg=mass_kg, free=free, bounds=bounds,
                       allow_unphysical=allow_unphysical)
    target = make_target(stances, impact_weight=impact_weight)
    tol_bw = check_number("tol_bw", tol_bw, "BW")
    evaluate = Evaluator(space, target, model=model, allow_unphysical=allow_unphysical,
                         tol_bw=tol_bw)
    with progress_bar(starts * max_nfev, enabled=progress, label="fit",
                      unit="evaluations") as bar:
        outcomes = _solve(_Problem(evaluate, bar), _multistarts(space, space.x0 / space.ref, starts,
                                                                seed), max_nfev)
    best = min(outcomes, key=lambda o: o.cost)
    return _finish(evaluate, best, tuple(outcomes), stances, model, t0)


def _finish(evaluate: Evaluator, best: StartOutcome, outcomes: tuple[StartOutcome, ...],
            stances: StanceSet, model: str, t0: float) -> FitResult:
    """The result at the best point: its stance, the preset's, the Jacobian's standard errors."""
    space, target = evaluate.space, evaluate.target
    points, h = _jacobian_points(best.z, *space.z_bounds)
    rows, results = evaluate([best.z] + points)
    if results[0] is None:
        raise ParameterError("fit: the best point found does not run; try other starts or bounds")
    start_rows, start_results = evaluate.run_params([space.start])
    if start_results[0] is None:
        raise ParameterError("fit: the start (preset) does not run on this data; set other "
                             "values (overrides) or allow_unphysical")
    jac = ((rows[1:] - rows[0]).T / h)
    fitted, at_start = model_curve(results[0], target), model_curve(start_results[0], target)
    return FitResult(
        params=results[0].params, start=space.start, space=space,
        stderr=_stderr(jac, rows[0], space.ref), condition=float(np.linalg.cond(jac)),
        result=results[0],
        start_result=start_results[0], curve_bw=fitted, start_curve_bw=at_start,
        stances=stances, target=target, model=model,
        rmse_bw=_rmse(fitted - target.mean_bw), rmse_bw_start=_rmse(at_start - target.mean_bw),
        starts=outcomes, n_sims=evaluate.n_sims, n_failed=evaluate.n_failed,
        wall_s=time.perf_counter() - t0,
    )


def _rmse(r: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(r))))
