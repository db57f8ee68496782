"""Importing mujoco whatever ``MUJOCO_GL`` says: the package root imports this first.

A leaf module (it imports only the standard library and mujoco), so that the
renderer (:mod:`grf_mujoco.video.gl`) reads :data:`GL_IMPORT_ERROR` without
importing the package root.
"""

from __future__ import annotations

import os
import sys

__all__ = ["GL_IMPORT_ERROR"]

# MuJoCo picks its OpenGL backend once, when it is first imported, and its
# default (GLFW) cannot render without a display: on a headless Linux machine
# EGL is the backend that can, for a user's own mujoco.Renderer too.  An
# explicit MUJOCO_GL always wins.  (Where mujoco was imported before this
# package, the video renderer picks its context itself: grf_mujoco.video.gl.)
if sys.platform.startswith("linux") and not (
    os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
):
    os.environ.setdefault("MUJOCO_GL", "egl")


def _import_mujoco() -> str | None:
    """Import mujoco; the one-line reason when ``MUJOCO_GL`` broke the first try, else None.

    A MUJOCO_GL this machine cannot honour (a typo, osmesa without libOSMesa)
    makes ``import mujoco`` itself raise, which would break every command, not
    only rendering.  mujoco is imported without a GL backend then; the
    renderer reports the reason in one line (grf_mujoco.video.check_gl).
    """
    try:
        import mujoco  # noqa: F401
    except Exception as exc:  # noqa: BLE001 - whatever the GL backend raised
        gl = os.environ.pop("MUJOCO_GL", None)
        if gl is None:
            raise
        for name in [n for n in sys.modules if n == "mujoco" or n.startswith("mujoco.")]:
            del sys.modules[name]
        import mujoco  # noqa: F401

        return f"MUJOCO_GL = {gl}: mujoco cannot use it ({str(exc).strip().splitlines()[-1]})"
    return None


#: why the ``MUJOCO_GL`` of this process is unusable (None when it is usable or unset)
GL_IMPORT_ERROR: str | None = _import_mujoco()
