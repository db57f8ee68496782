"""Any import order renders off-screen on a headless machine: the renderer creates
its GL context itself instead of relying on the MUJOCO_GL mujoco saw at its import."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from grf_mujoco.video import RenderError, gl

# every test here draws through OpenGL off-screen (tests/conftest.py: skipped without it)
pytestmark = pytest.mark.system("egl")

# the same frames rendered in a fresh process, in either import order
SCRIPT = """
import sys
FIRST = sys.argv[2]
if FIRST == "mujoco":
    import mujoco
    import grf_mujoco
else:
    import grf_mujoco
    import mujoco
import numpy as np
from grf_mujoco.video import FrameRenderer, plan_frames
from grf_mujoco.video.gl import gl_backend, mujoco_gl

res = grf_mujoco.simulate(grf_mujoco.make_params(), model="5dof", t_max=0.03)
with FrameRenderer(plan_frames(res, t_end=0.02), size=(320, 180)) as fr:
    np.save(sys.argv[1], np.stack([fr.frame(k) for k in (0, 4)]))
print(repr(mujoco_gl()), gl_backend())
"""


def headless_env(**extra: str) -> dict[str, str]:
    """This environment without a display and without any GL backend choice."""
    drop = ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")
    env = {k: v for k, v in os.environ.items() if k not in drop}
    return {**env, **extra}


def frames_of(tmp_path, first: str, **env: str) -> tuple[np.ndarray, str]:
    out = tmp_path / f"{first}.npy"
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(out), first],
        env=headless_env(**env),
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    return np.load(out), proc.stdout.strip()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="EGL/OSMesa are Linux backends")
def test_mujoco_imported_first_without_mujoco_gl_still_renders_off_screen(tmp_path):
    mujoco_first, said = frames_of(tmp_path, "mujoco")
    # mujoco saw no MUJOCO_GL (so chose GLFW, which needs a display): the renderer picked its own
    backend = said.split()[-1]
    assert said.startswith("'' ") and backend in gl.HEADLESS_BACKENDS, said
    # the pixels are those of the package-first order (MUJOCO_GL set at mujoco's import)
    package_first, said_too = frames_of(tmp_path, "grf_mujoco")
    assert said_too == f"'{backend}' {backend}"
    assert mujoco_first.shape == (2, 180, 320, 3)
    assert np.array_equal(mujoco_first, package_first)
    # a drawn scene, not a blank buffer: the checker floor, bodies, trace and text
    assert len(np.unique(mujoco_first[0].reshape(-1, 3), axis=0)) > 100


def test_without_egl_or_osmesa_the_headless_error_is_one_line(monkeypatch):
    monkeypatch.setattr(gl, "mujoco_gl", lambda: "")
    monkeypatch.setattr(gl, "HEADLESS_BACKENDS", ())
    monkeypatch.setattr(sys, "platform", "linux")
    for key in ("DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(key, raising=False)
    assert gl.gl_backend() == ""
    with pytest.raises(RenderError) as info:
        gl.check_gl()
    message = str(info.value)
    assert "\n" not in message and "neither EGL nor OSMesa" in message
    assert "MUJOCO_GL=egl" in message


def test_an_explicit_mujoco_gl_is_honoured(monkeypatch):
    """MUJOCO_GL=glfw asked for a window system: without a display that is refused,
    not silently replaced by EGL."""
    monkeypatch.setattr(gl, "mujoco_gl", lambda: "glfw")
    monkeypatch.setattr(sys, "platform", "linux")
    for key in ("DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(key, raising=False)
    assert gl.gl_backend() == "glfw"
    with pytest.raises(RenderError, match="MUJOCO_GL = glfw needs a display"):
        gl.check_gl()


@pytest.mark.parametrize("platform", ["darwin", "win32"])
def test_a_window_system_without_x11_needs_no_display_variable(monkeypatch, platform):
    """macOS (CGL, GLFW) and Windows render without DISPLAY: only Linux's X11 needs it."""
    monkeypatch.setattr(gl, "mujoco_gl", lambda: "")
    monkeypatch.setattr(sys, "platform", platform)
    for key in ("DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(key, raising=False)
    assert gl.gl_backend() == ""  # mujoco's own default there
    gl.check_gl()  # no RenderError
