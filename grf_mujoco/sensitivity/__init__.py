"""Global sensitivity of the GRF to the model's parameters (SALib: Sobol' and Morris).

Andrade et al. (2015) varied one parameter at a time; here every metric's
variance over the whole box of ranges is apportioned to the parameters,
interactions included.  The modules, in the order a run uses them:

* :mod:`~grf_mujoco.sensitivity.space`: which parameters vary, over which
  ranges (the paper's tested ranges, ±30 % around the preset elsewhere);
* :mod:`~grf_mujoco.sensitivity.analysis`: SALib's designs and estimators,
  and the policy for missing outputs (whole blocks, always reported);
* :mod:`~grf_mujoco.sensitivity.evaluate`: the model as a function of the
  samples, chunks of one ``simulate_many`` call each, here or on Dask;
* :mod:`~grf_mujoco.sensitivity.pipeline`: :func:`run_sensitivity`, for
  the model or any function;
* :mod:`~grf_mujoco.sensitivity.answer`: do ka and kk matter compared to
  speed and sole?
* :mod:`~grf_mujoco.sensitivity.report`, :mod:`~grf_mujoco.sensitivity.heatmap`:
  the files (``indices.csv``, the heat map, ``summary.md``, ...).

Needs SALib (``pip install grf_mujoco[sensitivity]``).
"""

from grf_mujoco.sensitivity.evaluate import METRICS, ModelSetup, Outputs
from grf_mujoco.sensitivity.pipeline import SensitivityResult, model_evaluator, run_sensitivity
from grf_mujoco.sensitivity.report import write_outputs
from grf_mujoco.sensitivity.space import Space, model_space

__all__ = [
    "METRICS",
    "ModelSetup",
    "Outputs",
    "SensitivityResult",
    "Space",
    "model_evaluator",
    "model_space",
    "run_sensitivity",
    "write_outputs",
]
