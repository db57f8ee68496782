"""The native Cole ground-force plugin (``grf_mujoco.cole``).

``cole_plugin.c`` is the Cole law of :mod:`grf_mujoco.ground` as a MuJoCo
passive-force engine plugin, compiled at install time against the pinned
MuJoCo.  With it no Python runs inside a step: threads and
``mujoco.rollout`` run stances in parallel, and models compile freely.  It
reads the Cole coefficients and the clamp from the model's ``<custom>``
numerics (``cole_Ac`` .. ``cole_e``, ``cole_clamp``) at every force
evaluation, so that they can be written into a compiled model
(:mod:`grf_mujoco.engine.fast` does, case by case); its config's copies
(``Ac`` .. ``e``, ``clamp``) stand in only where a numeric is missing.
A ``<sensor><plugin instance=.../></sensor>`` of an instance reads the
same force (the vertical GRF, N), and MuJoCo's viewers draw it as an arrow
(the plugin's ``visualize``).

Registration is per process: ``import grf_mujoco`` calls :func:`register`,
and :func:`load` (public as ``grf_mujoco.plugin.load()``) is the explicit
call; after either, plain ``mujoco.MjModel.from_xml_path`` loads a file that
declares the plugin (``models/*_plugin.xml``).  MuJoCo's own error for an
unregistered plugin gets our line saying so: :func:`not_registered_hint`.
"""

from __future__ import annotations

import glob
import os
import threading

import mujoco

from grf_mujoco.errors import SimulationError

PLUGIN_NAME = "grf_mujoco.cole"
BUILT_FOR = "4.0.1"  # the plugin ABI belongs to one MuJoCo version
_loaded = threading.Lock()
_state: dict[str, str | None] = {"path": None, "error": None}


def library_path() -> str:
    """Path of the compiled plugin library inside the package."""
    here = os.path.dirname(os.path.abspath(__file__))
    found = sorted(glob.glob(os.path.join(here, "_cole*.so")))
    if not found:
        raise SimulationError(
            "the native ground-force plugin is not built: reinstall grf_mujoco "
            "(pip install -e .), which compiles grf_mujoco/engine/plugin/cole_plugin.c"
        )
    return found[0]


def load() -> str:
    """Register the plugin with MuJoCo once per process; returns the library path.

    Raises:
      SimulationError: the library is not built, or built for another MuJoCo.
    """
    if mujoco.__version__ != BUILT_FOR:
        raise SimulationError(
            f"mujoco {mujoco.__version__} is installed but the ground-force plugin is built "
            f"for {BUILT_FOR}; install mujoco=={BUILT_FOR}"
        )
    with _loaded:
        if _state["path"] is None:
            path = library_path()
            mujoco.mj_loadPluginLibrary(path)
            _state["path"] = path
    return _state["path"]


def register() -> str | None:
    """:func:`load`, a failure returned as its one-line reason instead of raised.

    What ``import grf_mujoco`` calls: a plugin that cannot load (not built,
    another MuJoCo) must not break the rest of the package; it fails where
    it is used, and :func:`not_registered_hint` gives the reason.
    """
    try:
        load()
    except SimulationError as exc:
        _state["error"] = str(exc)
        return _state["error"]
    return None


def not_registered_hint(mujoco_error: str) -> str | None:
    """Our line for MuJoCo's error text when it says this plugin is unknown, else None."""
    if f"plugin {PLUGIN_NAME} not found" not in mujoco_error:
        return None
    why = f" (it could not be: {_state['error']})" if _state["error"] else ""
    return (
        f"the file declares the native ground-force plugin {PLUGIN_NAME}, not registered "
        f"with MuJoCo{why}: call grf_mujoco.plugin.load() (import grf_mujoco does) "
        "before loading it"
    )
