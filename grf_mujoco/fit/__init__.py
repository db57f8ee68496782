"""Fitting the models to a runner's force-plate data.

:mod:`.space` (free parameters, bounds, scaling), :mod:`.objective` (the
residual: model minus measured mean, the batches), :mod:`.solve` (``fit``:
scipy's bounded least squares, Jacobians as batches, several starts),
:mod:`.report` (``fit.json``, the figure, the Markdown report).  Imports
``forceplate``, ``engine`` (batches), ``params``, ``result``, ``metrics``, ``io``.
"""

from grf_mujoco.fit.solve import DEFAULT_MAX_NFEV, FitResult, fit, start_params
from grf_mujoco.fit.space import BOUNDS, DEFAULT_FREE, MASS_SHARES, default_bounds

__all__ = ["BOUNDS", "DEFAULT_FREE", "DEFAULT_MAX_NFEV", "MASS_SHARES", "FitResult", "default_bounds",
           "fit", "start_params"]
