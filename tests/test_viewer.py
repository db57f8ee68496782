"""``grf-mujoco view``: MuJoCo's viewer under a virtual X display (Debian's xvfb).

Xvfb (started here on a free display number) keeps its screen in a file
(``-fbdir``, XWD format): the screenshot is the X server's own pixels, the
viewer's window as shown.  Keys are pressed through the XTest extension
(libXtst), as a user's keyboard would.
"""

import ctypes
import os
import re
import select
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from grf_mujoco import simulate
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.params import make_params
from grf_mujoco.viewer import view

XK_BACKSPACE = 0xFF08
SCREEN = (1280, 800)


@pytest.fixture(scope="module")
def xvfb(tmp_path_factory):
    """(DISPLAY, path of the screen file) of an Xvfb on a free display number."""
    fbdir = tmp_path_factory.mktemp("xvfb")
    read, write = os.pipe()
    proc = subprocess.Popen(
        [
            "Xvfb",
            "-displayfd",
            str(write),
            "-screen",
            "0",
            f"{SCREEN[0]}x{SCREEN[1]}x24",
            "-fbdir",
            str(fbdir),
            "-nolisten",
            "tcp",
        ],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    try:
        ready, _, _ = select.select([read], [], [], 20.0)
        assert ready, "Xvfb did not start within 20 s"
        number = os.read(read, 64).decode().strip()
        yield f":{number}", fbdir / "Xvfb_screen0"
    finally:
        os.close(read)
        proc.terminate()
        proc.wait(10)


def _screen(path) -> np.ndarray:
    """The Xvfb screen file (XWD: big-endian header, colormap, 32-bit pixels) as RGB (h, w, 3)."""
    raw = path.read_bytes()
    header = np.frombuffer(raw, ">u4", count=25)
    size, width, height = int(header[0]), int(header[4]), int(header[5])
    bits, line, ncolors = int(header[11]), int(header[12]), int(header[19])
    assert bits == 32 and (width, height) == SCREEN
    pixels = np.frombuffer(raw, np.uint8, count=line * height, offset=size + 12 * ncolors)
    bgrx = pixels.reshape(height, line)[:, : 4 * width].reshape(height, width, 4)
    return bgrx[:, :, 2::-1].copy()  # little-endian 0x00RRGGBB: B, G, R, X in memory


def _press(display: str, keysym: int) -> None:
    """A key press and release on ``display``, the pointer in the middle of the screen."""
    x11, xtst = ctypes.CDLL("libX11.so.6"), ctypes.CDLL("libXtst.so.6")
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
    x11.XFlush.argtypes = x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    xtst.XTestFakeMotionEvent.argtypes = [
        ctypes.c_void_p,
        ctypes.c_int,
        ctypes.c_int,
        ctypes.c_int,
        ctypes.c_ulong,
    ]
    xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
    dpy = x11.XOpenDisplay(display.encode())
    assert dpy, display
    xtst.XTestFakeMotionEvent(dpy, -1, 400, 300, 0)  # X's focus follows the pointer
    code = x11.XKeysymToKeycode(dpy, keysym)
    xtst.XTestFakeKeyEvent(dpy, code, 1, 0)
    xtst.XTestFakeKeyEvent(dpy, code, 0, 0)
    x11.XFlush(dpy)
    x11.XCloseDisplay(dpy)


def _view(*args: str, display: str | None, **popen) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = "glfw"
    if display is not None:
        env["DISPLAY"] = display
    return subprocess.Popen(
        [sys.executable, "-m", "grf_mujoco.cli", "view", *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **popen,
    )


def _floor(image: np.ndarray) -> float:
    """The fraction of the screen in the checker floor's light greys (the root window is black)."""
    rgb = image.astype(int)
    return float(np.mean((np.ptp(rgb, axis=2) < 8) & (rgb.min(axis=2) > 150)))


def _wait_for_window(screen, proc, timeout: float = 30.0) -> np.ndarray:
    """The first screen that shows the viewer's scene."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        image = _screen(screen)
        if _floor(image) > 0.02:
            return image
        time.sleep(0.1)
    raise AssertionError(f"no viewer window appeared; {proc.communicate(timeout=30)}")


@pytest.mark.system("xvfb", "libxtst")  # skipped without them (tests/conftest.py)
def test_the_viewer_runs_shows_the_stance_restarts_on_backspace_and_closes(xvfb, tmp_path):
    display, screen = xvfb
    dt, steps = 1e-4, 2000
    proc = _view("--max-steps", str(steps), "--slowdown", "20", display=display)
    try:
        first = _wait_for_window(screen, proc)
        time.sleep(0.5)
        second = _screen(screen)
        _press(display, XK_BACKSPACE)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    Image.fromarray(second).save(tmp_path / "viewer.png")
    assert proc.returncode == 0, err
    # the window's pixels: the floor fills much of the scene, the bodies and text colour it,
    # and the stance moves between two screenshots half a second apart
    assert _floor(second) > 0.02
    red = (second[:, :, 0] > 150) & (second[:, :, 1] < 60) & (second[:, :, 2] < 60)
    assert red.sum() > 50  # the plugin's GRF arrow, drawn by MuJoCo's viewer
    assert len(np.unique(second.reshape(-1, 3), axis=0)) > 200
    assert np.mean(np.any(first != second, axis=2)) > 0.001
    match = re.fullmatch(
        r"viewer closed after (\d+) steps, (\d+) restart\(s\) at touchdown, "
        r"t = ([\d.]+) s, GRF = ([\d.]+) BW\n",
        out,
    )
    assert match, out
    assert (int(match[1]), int(match[2])) == (steps, 1)
    # restarted at touchdown: the GRF where the window closed is simulate()'s at that time
    t, grf = float(match[3]), float(match[4])
    assert 0.0 < t < steps * dt - 0.01
    ref = simulate(model="5dof", ground="plugin", t_max=steps * dt, dt=dt)
    i = int(round(t / dt))
    assert ref.t[i] == pytest.approx(t, abs=1e-9)
    assert grf == pytest.approx(ref.grf_bw[i], abs=2e-9) and grf > 0.5


@pytest.mark.system("xvfb")
def test_a_failing_stance_holds_and_exits_1_with_simulates_message(xvfb):
    """The viewer checks every step as simulate() does: the same failure, the same words."""
    proc = _view(
        "--set",
        "Ac=0.01",
        "--allow-unphysical",
        "--max-steps",
        "5000",
        "--slowdown",
        "1",
        display=xvfb[0],
    )
    out, err = proc.communicate(timeout=60)
    with pytest.raises(SimulationError) as failed:
        simulate(make_params(overrides={"Ac": 0.01}), model="5dof", allow_unphysical=True, dt=1e-4)
    assert proc.returncode == 1
    assert out.endswith("; held at failure\n")
    assert err == f"grf-mujoco: {failed.value}\n" and "the foot is 15.0 cm in the ground" in err


@pytest.mark.parametrize("display", [None, ":65000"], ids=["DISPLAY unset", "no X server"])
def test_without_a_display_the_error_is_one_line_pointing_to_render(display):
    proc = _view("--max-steps", "10", display=display)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("grf-mujoco: error: ")
    assert "grf-mujoco render" in err and "Traceback" not in err


def test_bad_viewer_arguments_are_named_before_any_window():
    with pytest.raises(ParameterError, match="slowdown = 0"):
        view(slowdown=0.0)
    with pytest.raises(ParameterError, match="max_steps = 0"):
        view(max_steps=0)
    with pytest.raises(SimulationError, match="dt = 0.01 s is too large for this contact"):
        view(dt=0.01)  # simulate()'s own check, before a window
