"""Studies: many stances run and tabulated (sweeps), the paper's study reproduced, validation.

The entry points most scripts need are re-exported here; the modules:

* :mod:`~grf_mujoco.study.cases` (one case, grids), :mod:`~grf_mujoco.study.pool`
  (running cases serially, on a process pool or any Executor, Dask included),
  :mod:`~grf_mujoco.study.sweep` (the sweep table);
* :mod:`~grf_mujoco.study.reproduce` (Andrade et al. 2015's figures and claims,
  with :mod:`~grf_mujoco.study.paper_cases`, :mod:`~grf_mujoco.study.figures`,
  :mod:`~grf_mujoco.study.paper_report`, :mod:`~grf_mujoco.study.claims`,
  :mod:`~grf_mujoco.study.measured`);
* :mod:`~grf_mujoco.study.validate` (the engine against the reference
  integrator, with :mod:`~grf_mujoco.study.convergence` and
  :mod:`~grf_mujoco.study.validate_report`).
"""

from grf_mujoco.study.cases import CaseOutcome, CaseSpec, grid_cases
from grf_mujoco.study.pool import dask_executor, map_cases
from grf_mujoco.study.sweep import SweepTable, run_cases, run_sweep

__all__ = [
    "CaseOutcome",
    "CaseSpec",
    "SweepTable",
    "dask_executor",
    "grid_cases",
    "map_cases",
    "run_cases",
    "run_sweep",
]
