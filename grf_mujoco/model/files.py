"""The shipped MJCF files: where they are, and writing them.

``models/`` at the top of the repository holds :func:`write_models`' output
for the default parameters (``python -m grf_mujoco.model`` regenerates it;
a test checks that the files, the builder and the presets agree): per model
kind a plain file (:data:`MODEL_FILES`, the Cole force applied by
grf_mujoco) and a runnable one (:data:`PLUGIN_MODEL_FILES`, the force is
the native plugin on the foot, so any MuJoCo loop that registered it runs
the stance).  A wheel
carries a copy inside the package, ``grf_mujoco/models/`` (setup.py's
``build_py`` puts it there), so :func:`model_path` works in a checkout, an
editable install and a plain ``pip install`` alike.
"""

from __future__ import annotations

from pathlib import Path

from grf_mujoco.model.build import GROUNDS, KINDS, check_ground, check_kind, mjcf_string
from grf_mujoco.params import DEFAULT_PRESET, DEFAULT_SOLE, make_params

MODEL_FILES = {"4dof": "nigg_liu_4dof.xml", "5dof": "andrade2015_5dof.xml"}
#: the same models declaring the native plugin (``ground="plugin"``)
PLUGIN_MODEL_FILES = {"4dof": "nigg_liu_4dof_plugin.xml", "5dof": "andrade2015_5dof_plugin.xml"}
_FILES = {"callback": MODEL_FILES, "plugin": PLUGIN_MODEL_FILES}

_PACKAGED = Path(__file__).resolve().parents[1] / "models"  # grf_mujoco/models, in a wheel
_CHECKOUT = Path(__file__).resolve().parents[2] / "models"  # the repository's models/
#: the directory :func:`model_path` reads: the wheel's copy if there is one, else the checkout's
MODELS_DIR = _PACKAGED if _PACKAGED.is_dir() else _CHECKOUT


def model_path(kind: str, *, ground: str = "callback") -> Path:
    """Path of the shipped MJCF file of ``kind`` (``"4dof"`` or ``"5dof"``).

    ``ground="plugin"``: the file declaring the native plugin, which MuJoCo
    loads once the plugin is registered (``import grf_mujoco`` does it).

    Examples:
      >>> from grf_mujoco import model_path
      >>> model_path("4dof").name, model_path("4dof", ground="plugin").name
      ('nigg_liu_4dof.xml', 'nigg_liu_4dof_plugin.xml')
    """
    return MODELS_DIR / _FILES[check_ground(ground)][check_kind(kind)]


def write_models(directory: Path = MODELS_DIR) -> list[Path]:
    """Write the default-preset MJCF of each kind and ground into ``directory``; the paths."""
    params = make_params(DEFAULT_PRESET, DEFAULT_SOLE)
    paths = []
    for ground in GROUNDS:
        for kind in KINDS:
            path = Path(directory) / _FILES[ground][kind]
            path.write_text(mjcf_string(params, kind, ground=ground))
            paths.append(path)
    return paths
