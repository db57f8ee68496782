"""One sensitivity analysis from start to end: design, evaluation, estimates.

:func:`run_sensitivity` takes any evaluator (design rows -> :class:`Outputs`),
so the same pipeline runs an analytic test function (the tests' Ishigami
function) and the GRF model (:func:`model_evaluator`, which runs the samples
through the batch path, here or on a Dask cluster).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from grf_mujoco.sensitivity.analysis import (
    DEFAULT_MAX_MISSING,
    DEFAULT_METHOD,
    DEFAULT_N,
    DEFAULT_SEED,
    Design,
    MetricIndices,
    analyze,
    check_design_args,
    check_max_missing,
    sample,
)
from grf_mujoco.sensitivity.evaluate import (
    DEFAULT_CHUNK,
    METRICS,
    ModelSetup,
    Outputs,
    evaluate_model,
)
from grf_mujoco.sensitivity.space import Space

Evaluator = Callable[[np.ndarray], Outputs]


@dataclass
class SensitivityResult:
    """A finished analysis: the space, the design, every output and the indices."""

    space: Space
    design: Design
    outputs: Outputs
    indices: list[MetricIndices]
    max_missing: float
    seconds: float
    setup: ModelSetup | None = None  # None for a function that is not the GRF model

    def metric(self, name: str) -> MetricIndices:
        """The indices of one metric."""
        return next(m for m in self.indices if m.metric == name)


def model_evaluator(
    setup: ModelSetup,
    *,
    metrics: Sequence[str] = tuple(METRICS),
    executor: Executor | None = None,
    chunk_size: int = DEFAULT_CHUNK,
    progress: bool | None = None,
    space: Space,
) -> Evaluator:
    """The GRF model of ``setup`` as an evaluator over ``space``."""
    return functools.partial(
        _evaluate,
        space=space,
        setup=setup,
        metrics=tuple(metrics),
        executor=executor,
        chunk_size=chunk_size,
        progress=progress,
    )


def _evaluate(X: np.ndarray, **kwargs) -> Outputs:
    return evaluate_model(kwargs.pop("space"), X, kwargs.pop("setup"), **kwargs)


def run_sensitivity(
    space: Space,
    evaluate: Evaluator,
    *,
    method: str = DEFAULT_METHOD,
    n: int = DEFAULT_N,
    seed: int = DEFAULT_SEED,
    second_order: bool = True,
    max_missing: float = DEFAULT_MAX_MISSING,
    setup: ModelSetup | None = None,
) -> SensitivityResult:
    """Sample ``space`` (SALib), evaluate every row, estimate each metric's indices.

    Args:
      space: the inputs and their ranges.
      evaluate: design rows (shape (n_rows, d)) -> :class:`Outputs` of n_rows.
      method: ``"sobol"`` (S1, ST, and S2 with ``second_order``) or
        ``"morris"`` (mu*, the cheap screen).
      n: Sobol' base points (a power of 2) or Morris trajectories.
      seed: the design's and the bootstrap's seed: the same seed, the same
        numbers.
      max_missing: see :mod:`grf_mujoco.sensitivity.analysis`.
      setup: recorded with the result (reports name the model and base case).
    """
    check_design_args(method, n, seed, d=len(space.names), second_order=second_order)
    check_max_missing(max_missing)
    start = time.perf_counter()
    design = sample(space, method=method, n=n, seed=seed, second_order=second_order)
    outputs = evaluate(design.X)
    indices = analyze(space, design, outputs, max_missing=max_missing)
    return SensitivityResult(
        space, design, outputs, indices, max_missing, time.perf_counter() - start, setup
    )
