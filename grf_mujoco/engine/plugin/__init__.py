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

Registration is per process (:mod:`grf_mujoco.mjstate` holds it, below the
model builders and the engine): ``import grf_mujoco`` calls :func:`register`,
and :func:`load` (public as ``grf_mujoco.plugin.load()``) is the explicit
call; after either, plain ``mujoco.MjModel.from_xml_path`` loads a file that
declares the plugin (``models/*_plugin.xml``).  MuJoCo's own error for an
unregistered plugin gets our line saying so: :func:`not_registered_hint`.
"""

from __future__ import annotations

from grf_mujoco.mjstate import (
    BUILT_FOR,
    PLUGIN_NAME,
    library_path,
    load,
    not_registered_hint,
    register,
)

__all__ = ["BUILT_FOR", "PLUGIN_NAME", "library_path", "load", "not_registered_hint", "register"]
