"""grf_mujoco: vertical ground reaction force of running from lumped
mass-spring-damper models (Nigg & Liu 4-DOF, Andrade et al. 5-DOF) in MuJoCo.

The pipeline, a package or module per stage (docs/architecture.md):
:mod:`.params` → :mod:`.model` (MJCF through MjSpec) → :mod:`.ground` (the
Cole law) → :mod:`.engine` (callback or native plugin; one stance, many
stances) or :mod:`.reference` (scipy) → :mod:`.result` and :mod:`.metrics`
→ :mod:`.study`, :mod:`.plots`, :mod:`.video`, :mod:`.io`; :mod:`.cli` on
top.  This module re-exports the public API.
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

__version__ = "0.1.0"


def __getattr__(name: str):
    # grf_mujoco.fit(...) and .predict(...) (callable packages) are imported on first use: they
    # pull in scipy.optimize
    if name in ("fit", "predict"):
        import importlib

        return importlib.import_module(f"grf_mujoco.{name}")
    raise AttributeError(f"module 'grf_mujoco' has no attribute {name!r}")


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
