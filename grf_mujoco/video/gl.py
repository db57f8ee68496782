"""The off-screen OpenGL context a stance video needs, and :class:`RenderError`.

MuJoCo fixes its GL backend when it is first imported (``grf_mujoco``
picks EGL on Linux without a display; see ``grf_mujoco.GL_IMPORT_ERROR``).
:func:`check_gl` refuses a backend that cannot render off-screen, in one
line, before anything is simulated or written; :func:`probe_gl` also
creates (and frees) a tiny context to be sure.
"""

from __future__ import annotations

import os
import warnings

import mujoco

from grf_mujoco.errors import ParameterError

_NO_DISPLAY_BACKENDS = ("", "glfw", "glx", "enable", "enabled", "on", "true", "1")
_DISABLED_BACKENDS = ("disable", "disabled", "off", "false", "0")
_PROBE_XML = '<mujoco><worldbody><geom type="sphere" size="0.1"/></worldbody></mujoco>'
_FIX = "set MUJOCO_GL=egl (or osmesa) before starting Python"


class RenderError(ParameterError):
    """Rendering is impossible here (no off-screen OpenGL, no ffmpeg): one line
    saying why and what to set.  A :class:`ParameterError`, so the CLI exits 2."""


def gl_backend() -> str:
    """The OpenGL backend MuJoCo chose when it was imported ('' means its default, GLFW)."""
    try:
        from mujoco.rendering.classic import gl_context

        return (
            str(getattr(gl_context, "_MUJOCO_GL", os.environ.get("MUJOCO_GL", ""))).lower().strip()
        )
    except Exception:  # noqa: BLE001 - no classic renderer at all
        return os.environ.get("MUJOCO_GL", "").lower().strip()


def check_gl() -> None:
    """Refuse early, in one line, when MuJoCo's GL backend cannot render off-screen.

    The backend is fixed when mujoco is first imported; a GLFW backend without
    a display would otherwise fail inside MuJoCo's context creation.

    Raises:
      RenderError: saying why and what to set.
    """
    import grf_mujoco

    if grf_mujoco.GL_IMPORT_ERROR:
        raise RenderError(f"{grf_mujoco.GL_IMPORT_ERROR}; {_FIX}")
    backend = gl_backend()
    if backend in _DISABLED_BACKENDS:
        raise RenderError(f"MUJOCO_GL = {backend}: rendering is disabled; {_FIX}")
    if not hasattr(mujoco, "Renderer"):
        raise RenderError("this MuJoCo build has no renderer (mujoco.Renderer missing)")
    if backend in _NO_DISPLAY_BACKENDS and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        raise RenderError(
            f"MUJOCO_GL = {backend or 'glfw'} needs a display and DISPLAY is not set; "
            f"{_FIX} for off-screen rendering"
        )


def probe_gl() -> None:
    """Create and free a tiny off-screen context: RenderError now, not after a simulation."""
    check_gl()
    from grf_mujoco.engine.callback import compiling

    with compiling():
        model = mujoco.MjModel.from_xml_string(_PROBE_XML)
    backend = gl_backend()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mujoco.Renderer(model, 8, 8).close()
    except Exception as exc:  # noqa: BLE001 - any GL failure becomes one line
        raise gl_error(backend, exc) from None


def gl_error(backend: str, exc: BaseException) -> RenderError:
    """The one-line RenderError of a failed GL context creation (``exc``) on ``backend``."""
    first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
    return RenderError(
        f"MUJOCO_GL = {backend or 'glfw'}: cannot create an off-screen OpenGL context "
        f"({first}); {_FIX}"
    )
