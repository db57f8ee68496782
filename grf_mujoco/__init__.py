"""grf_mujoco: vertical ground reaction force of running from lumped
mass-spring-damper models (Nigg & Liu 4-DOF, Andrade et al. 5-DOF) in MuJoCo.

The pipeline, a package or module per stage (docs/architecture.md):
:mod:`.params` → :mod:`.model` (MJCF through MjSpec) → :mod:`.ground` (the
Cole law) → :mod:`.engine` (callback or native plugin; one stance, many
stances) or :mod:`.reference` (scipy) → :mod:`.result` and :mod:`.metrics`
→ :mod:`.study`, :mod:`.plots`, :mod:`.video`, :mod:`.io`; :mod:`.cli` on
top.  This module re-exports the public API.

Examples:
  One stance of the 5-DOF model at the ``andrade2015`` defaults (soft sole),
  from touchdown to ``t_max`` (these passive models have no push-off, so the
  stance ends at the lowest GRF after the active wave):

  >>> import grf_mujoco
  >>> result = grf_mujoco.simulate(model="5dof")
  >>> result.status.value
  't_max'
  >>> m = result.metrics
  >>> print(f"impact {m.impact_peak_bw:.2f} BW at {1e3 * m.impact_peak_t_s:.0f} ms")
  impact 2.16 BW at 12 ms
  >>> print(f"active {m.active_peak_bw:.2f} BW at {1e3 * m.active_peak_t_s:.0f} ms")
  active 2.50 BW at 82 ms

  A hard sole at 12 km/h, then three speeds in one batch:

  >>> hard = grf_mujoco.simulate(grf_mujoco.make_params(sole="hard", speed_kmh=12))
  >>> print(f"{hard.metrics.impact_peak_bw:.2f} BW")
  2.77 BW
  >>> runs = grf_mujoco.simulate_many([grf_mujoco.make_params(speed_kmh=v) for v in (8, 12, 16)])
  >>> [round(r.metrics.impact_peak_bw, 2) for r in runs]
  [2.16, 2.3, 2.42]

  The shipped MJCF file, which plain MuJoCo loads:

  >>> grf_mujoco.model_path("5dof").name
  'andrade2015_5dof.xml'
"""

# MuJoCo fixes its OpenGL backend when it is first imported: grf_mujoco.glsetup
# imports it first, choosing EGL on a headless Linux machine and surviving a
# MUJOCO_GL it cannot honour (GL_IMPORT_ERROR says why).
from grf_mujoco.glsetup import GL_IMPORT_ERROR as GL_IMPORT_ERROR

# isort: split
# The native ground-force plugin registers with MuJoCo on import, so that plain
# mujoco.MjModel.from_xml_path loads models/*_plugin.xml; grf_mujoco.plugin.load()
# is the explicit call.  One that cannot load fails where it is used (PLUGIN_ERROR).
from grf_mujoco.engine import plugin

PLUGIN_ERROR: str | None = plugin.register()

from grf_mujoco.engine.batch import simulate_many
from grf_mujoco.engine.stance import simulate
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.ground import cole_force
from grf_mujoco.metrics import Metrics, compute_metrics
from grf_mujoco.model import build_model, build_spec, mjcf_string, model_path, params_from_model
from grf_mujoco.params import PARAMETERS, PRESETS, SOLES, Params, make_params
from grf_mujoco.result import StanceResult, Status
from grf_mujoco.version import __version__ as __version__

_LAZY = ("fit", "predict")


def __getattr__(name: str) -> object:
    # grf_mujoco.fit(...) and .predict(...) (callable packages, whose __signature__ is their
    # function's) are imported on first use: they pull in scipy.optimize
    if name in _LAZY:
        import importlib

        return importlib.import_module(f"grf_mujoco.{name}")
    raise AttributeError(f"module 'grf_mujoco' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "PARAMETERS",
    "PRESETS",
    "SOLES",
    "Metrics",
    "ParameterError",
    "Params",
    "SimulationError",
    "StanceResult",
    "Status",
    "build_model",
    "build_spec",
    "cole_force",
    "compute_metrics",
    "make_params",
    "mjcf_string",
    "model_path",
    "params_from_model",
    "plugin",
    "simulate",
    "simulate_many",
    "fit",
    "predict",
]
