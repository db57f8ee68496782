"""Off-screen stance videos: decoding, content, the trace cursor, GL failures, CLI.

Rendering runs headless with EGL (conftest sets MUJOCO_GL=egl); the tests
that need another GL setup run in a subprocess, since MuJoCo fixes its GL
backend when it is first imported.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import mujoco
import numpy as np
import pytest

import grf_mujoco.video as rd
from grf_mujoco import cli, demo, make_params, simulate
from grf_mujoco.cli.render import compare_run
from grf_mujoco.errors import ParameterError
from grf_mujoco.metrics import FRICTION_MIN_LOAD_BW
from grf_mujoco.video.compose import frame_layout
from grf_mujoco.video.scene import (
    ARROW_M_PER_BW,
    ARROW_X,
    ARROW_Y,
    INSET_CENTER,
    INSET_HEIGHT,
)
from grf_mujoco.video.trace import RUN_COLORS, hex_rgb

# every test here draws through OpenGL off-screen (tests/conftest.py: skipped without it)
pytestmark = pytest.mark.system("egl")

SMALL = (320, 180)
MEDIUM = (480, 270)
# 25 fps at 40x slow motion: one frame per simulated millisecond, i.e. every
# 10th sample at dt = 0.1 ms, so frames land exactly on the result's samples
EXACT = dict(fps=25.0, slowmo=40.0)


@pytest.fixture(scope="module")
def run5():  # at a uniform step, so that frames fall on samples (the tests index them)
    return simulate(make_params(), model="5dof", t_max=0.05, dt=1e-4)


@pytest.fixture(scope="module")
def run4():
    return simulate(make_params(), model="4dof", t_max=0.05, dt=1e-4)


@pytest.fixture(scope="module")
def renderer5(run5):
    plan = rd.plan_frames(run5, t_end=0.03, **EXACT)
    with rd.FrameRenderer(plan, size=MEDIUM) as fr:
        yield fr


def _env(**changes: str | None) -> dict[str, str]:
    env = dict(os.environ)
    for key in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL"):
        env.pop(key, None)
    for key, value in changes.items():
        if value is not None:
            env[key] = value
    return env


def _cli(args: list[str], cwd: Path, **env: str | None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "grf_mujoco.cli", *args],
        cwd=cwd,
        env=_env(**env),
        capture_output=True,
        text=True,
        timeout=120,
    )


TINY_CLIP = ["render", "--t-max", "0.05", "--t-end", "0.02", "--slowmo", "5", "--size", "320x180"]


# ---- headless clips that decode ---------------------------------------------------


def test_cli_renders_headless_with_the_package_default_backend(tmp_path):
    # no DISPLAY and no MUJOCO_GL: the package must pick EGL by itself
    proc = _cli([*TINY_CLIP, "--out", "clip.mp4"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    frames = iio.imread(tmp_path / "clip.mp4")
    # 0.02 s x 5 x 30 fps = 3 frame steps: frames at 0, 1/150, 2/150, 3/150 s
    assert frames.shape == (4, 180, 320, 3)
    assert "wrote" in proc.stdout and "frames/s" in proc.stdout


def test_mp4_decodes_with_expected_frame_count_and_size(tmp_path, run5):
    info = rd.render_video(run5, tmp_path / "a.mp4", t_end=0.015, size=SMALL, **EXACT)
    plan = rd.plan_frames(run5, t_end=0.015, **EXACT)
    frames = iio.imread(tmp_path / "a.mp4")
    assert plan.n_frames == 16 and info.n_frames == (16,)
    assert frames.shape == (16, SMALL[1], SMALL[0], 3)
    meta = iio.immeta(tmp_path / "a.mp4")
    assert meta["fps"] == pytest.approx(25.0) and meta["codec"] == "h264"
    assert [p.name for p in tmp_path.iterdir()] == ["a.mp4"]  # no staging left over


def test_gif_beside_the_mp4_decodes(tmp_path, run5):
    info = rd.render_video(
        run5,
        tmp_path / "b.mp4",
        t_end=0.02,
        slowmo=25.0,
        size=SMALL,
        gif=True,
        gif_fps=10.0,
        gif_size=SMALL,
    )
    assert [p.name for p in info.paths] == ["b.mp4", "b.gif"]
    gif = iio.imread(tmp_path / "b.gif")
    # 0.02 s x 25 = 0.5 s of video: 6 frames at 10 fps, 16 at the MP4's default 30 fps
    assert gif.shape[:3] == (6, SMALL[1], SMALL[0])
    assert iio.imread(tmp_path / "b.mp4").shape[0] == 16


def test_decoded_frames_match_the_rendered_ones(tmp_path, run5):
    plan = rd.plan_frames(run5, t_end=0.012, **EXACT)
    with rd.FrameRenderer(plan, size=SMALL) as fr:
        raw = np.stack(list(fr.frames()))
    rd.render_video(run5, tmp_path / "c.mp4", t_end=0.012, size=SMALL, **EXACT)
    decoded = iio.imread(tmp_path / "c.mp4").astype(float)
    # H.264 at CRF 20 is lossy but close: mean error of a few grey levels
    assert np.mean(np.abs(decoded - raw)) < 4.0


# ---- what a frame shows -----------------------------------------------------------


def test_frames_are_not_blank_and_change_as_the_grf_rises(renderer5):
    fr = renderer5
    first, impact = fr.frame(0), fr.frame(12)  # t = 0 and 12 ms (the impact peak)
    for img in (first, impact):
        assert img.shape == (MEDIUM[1], MEDIUM[0], 3) and img.dtype == np.uint8
        assert img.std() > 30
        assert len(np.unique(img.reshape(-1, 3), axis=0)) > 500
    for box in fr.layout.scenes + fr.layout.insets:
        assert np.abs(impact[box.slices].astype(int) - first[box.slices]).max() > 100


def _sunken_rows(fr: rd.FrameRenderer, img: np.ndarray) -> int:
    """Rows of foot seen through the translucent ground, in one close-up column."""
    ib = fr.layout.insets[0]
    inset = img[ib.slices].astype(int)
    scale = ib.h / INSET_HEIGHT  # px per m in the close-up
    col = int(round(ib.w / 2 + (0.13 - INSET_CENTER[0]) * scale))  # under the foot block
    surface = int(round(ib.h / 2 + INSET_CENTER[1] * scale))  # row of z = 0
    soil = inset[surface + int(0.035 * scale), col]  # deep below any sole
    rows = inset[surface + 2 : surface + int(0.03 * scale), col]
    return int(np.sum(np.abs(rows - soil).sum(axis=1) > 30)) + 1


def test_close_up_shows_the_foot_sinking_by_x1(renderer5, run5):
    fr = renderer5
    scale = fr.layout.insets[0].h / INSET_HEIGHT
    assert _sunken_rows(fr, fr.frame(0)) <= 1  # touchdown: x1 = 0
    for k in (6, 12, 25):
        x1 = float(fr.plan.q[0][k, 0])
        assert x1 == pytest.approx(run5.q[10 * k, 0])
        assert _sunken_rows(fr, fr.frame(k)) == pytest.approx(-x1 * scale, abs=2.0)


def test_grf_arrow_is_drawn_to_scale(run4):
    # 4-DOF: the leg is vertical, nothing else red near the arrow
    plan = rd.plan_frames(run4, t_end=0.02, **EXACT)
    with rd.FrameRenderer(plan, size=MEDIUM) as fr:
        k = 13  # the impact peak (13 ms)
        img = fr.frame(k)
        box = fr.layout.scenes[0]
        fz = float(plan.grf_bw[0, k])
        assert fz > 1.5
        tip = fr.view.project(np.array([ARROW_X, ARROW_Y, fz * ARROW_M_PER_BW]), box.w, box.h)
        base = fr.view.project(np.array([ARROW_X, ARROW_Y, 0.0]), box.w, box.h)
        col = int(round(tip[0]))
        scene = img[box.slices].astype(int)
        strip = scene[:, col - 2 : col + 3]
        red = (strip[..., 0] > 140) & (strip[..., 1] < 70) & (strip[..., 2] < 70)
        rows = np.where(red.any(axis=1))[0]
        assert rows.min() == pytest.approx(tip[1], abs=3.0)
        assert rows.max() == pytest.approx(base[1], abs=4.0)


def test_cursor_marks_the_grf_at_the_frame_time(renderer5, run5):
    fr = renderer5
    tb = fr.layout.trace
    for k in (0, 5, 12, 30):
        t = float(fr.plan.t[k])
        assert t == pytest.approx(k * 1e-3)
        # the data the cursor is drawn from is the result's own sample at t
        assert fr.plan.grf_bw[0, k] == pytest.approx(run5.grf_bw[10 * k], rel=1e-9, abs=1e-12)
        assert fr.plan.grf_x_bw[0][k] == pytest.approx(run5.grf_x_bw[10 * k], rel=1e-9, abs=1e-12)
        cur = fr.cursor(k)
        assert fr.trace.from_px(cur.x) == pytest.approx(t, abs=1e-12)
        col, row = cur.dots[0]
        assert col == pytest.approx(cur.x)
        if k == 0:
            continue  # at t = 0 the curve starts under the axes' own spine
        # the dot sits on the drawn curve: the background has curve pixels there
        patch = fr.trace.image[int(row) - 2 : int(row) + 3, int(col) - 2 : int(col) + 3].astype(int)
        assert np.min(np.abs(patch - hex_rgb(RUN_COLORS[0])).sum(axis=2)) < 60
        # and the frame shows the dot in the run's colour at that place
        img = fr.frame(k)
        assert tuple(img[tb.y + int(round(row)), tb.x + int(round(col))]) == hex_rgb(RUN_COLORS[0])
        assert tuple(img[tb.y + int(round(row)) - 30, tb.x + int(round(col))]) != hex_rgb(
            RUN_COLORS[0]
        )
    # the curve drawn is the result's curve
    curve = fr.trace.curves[0]
    assert curve.values is run5.grf_bw and curve.t is run5.t


def test_frames_come_from_the_result_not_a_new_simulation(renderer5, run5, monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("rendering must not step or re-simulate")

    monkeypatch.setattr(mujoco, "mj_step", forbidden)
    monkeypatch.setattr("grf_mujoco.engine.stance.simulate", forbidden)
    fr = renderer5
    fr.frame(20)
    scene = fr.scenes[0]
    # the bodies MuJoCo placed are the result's masses at that sample
    positions = scene.pose(fr.plan.q[0][20])
    expected = run5.mass_positions()[200]  # (4, 2): m1..m4 (x, z)
    for i, name in enumerate(("foot", "m2", "m3", "m4")):
        assert positions[name] == pytest.approx(expected[i], abs=1e-9)


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
def test_drawn_positions_agree_with_mujoco_kinematics(kind):
    # R4 > 0 and a leaning leg: the NumPy drawing positions (labels, framing)
    # and the ones MuJoCo's kinematics gives the scene must be the same
    res = simulate(make_params(R4=0.1, theta0=25.0), model=kind, t_max=0.03, dt=1e-4)
    plan = rd.plan_frames(res, t_end=0.03, **EXACT)
    with rd.FrameRenderer(plan, size=SMALL) as fr:
        scene = fr.scenes[0]
        for k in (0, 15, 30):
            q = plan.q[0][k]
            drawn = rd.drawn_points(res, q[None, :])
            elements = scene.elements(q)
            for name in ("foot", "m2", "m4"):
                assert elements[name][0] == pytest.approx(drawn[name][0], abs=1e-9)
            true = scene.pose(q)
            assert true["m4"] == pytest.approx(res.mass_positions()[10 * k][3], abs=1e-9)
            assert true["m3"] == pytest.approx(drawn["m3"][0], abs=1e-9)


def test_compare_puts_two_runs_side_by_side_on_one_time_base(run4, run5):
    plan = rd.plan_frames([run4, run5], t_end=0.02, **EXACT)
    assert plan.grf_bw.shape == (2, plan.n_frames) and plan.grf_x_bw[0] is None
    with rd.FrameRenderer(plan, size=MEDIUM) as fr:
        a, b = fr.layout.scenes
        assert a.x + a.w == b.x and a.w == b.w and fr.view is not None
        img = fr.frame(12)
        for box in fr.layout.scenes:
            assert img[box.slices].std() > 20
        cur = fr.cursor(12)
        assert cur.dots.shape == (2, 2) and cur.dots[0, 0] == cur.dots[1, 0]
        assert cur.values == pytest.approx([run4.grf_bw[120], run5.grf_bw[120]])


def test_a_run_that_ended_holds_its_last_state_without_grf(run4):
    lifted = simulate(make_params(k1=20000.0), model="5dof", t_max=0.3)
    assert lifted.liftoff and lifted.t[-1] < 0.25
    plan = rd.plan_frames([lifted, run4], t_end=0.05, **EXACT)
    assert not plan.ended.any()
    longer = simulate(make_params(), model="4dof", t_max=0.3)
    plan = rd.plan_frames([lifted, longer], t_end=0.26, fps=10.0, slowmo=10.0)
    after = plan.t > lifted.t[-1]
    assert after.any() and (plan.ended[0] == after).all() and not plan.ended[1].any()
    assert np.isnan(plan.grf_bw[0, after]).all() and np.isnan(plan.grf_x_bw[0][after]).all()
    assert plan.q[0][-1] == pytest.approx(lifted.q[-1])  # the last state, held
    with rd.FrameRenderer(plan, size=SMALL) as fr:
        img = fr.frame(plan.n_frames - 1)
        cur = fr.cursor(plan.n_frames - 1)
        assert np.isnan(cur.dots[0, 1]) and np.isfinite(cur.dots[1, 1])
        assert img.std() > 20


def test_shadows_are_off_unless_asked(run5):
    plan = rd.plan_frames(run5, t_end=0.002, **EXACT)
    for shadows in (False, True):
        with rd.FrameRenderer(plan, size=SMALL, shadows=shadows) as fr:
            flags = fr.scenes[0].renderer.scene.flags
            assert bool(flags[mujoco.mjtRndFlag.mjRND_SHADOW]) is shadows
            assert bool(flags[mujoco.mjtRndFlag.mjRND_REFLECTION]) is shadows
            assert fr.frame(1).std() > 20


def _green_pixels(fr: rd.FrameRenderer, img: np.ndarray) -> int:
    """Pixels of the horizontal GRF arrow's green in run A's scene."""
    scene = img[fr.layout.scenes[0].slices].astype(int)
    r, g, b = scene[..., 0], scene[..., 1], scene[..., 2]
    return int(np.sum((g > 110) & (r < 90) & (b < 110) & (g - r > 50)))


def test_no_horizontal_arrow_without_vertical_load(renderer5, run5):
    fr = renderer5
    # touchdown: the 5-DOF hinge spring already pushes horizontally, with no vertical load
    assert run5.grf_bw[0] == pytest.approx(0.0, abs=1e-9) and abs(run5.grf_x_bw[0]) > 0.1
    assert rd.drawn_fx(float(fr.plan.grf_bw[0, 0]), float(fr.plan.grf_x_bw[0][0])) == 0.0
    # loaded (frame 5: Fz ~ 1.6 BW): the arrow shows the model's force
    fz5, fx5 = float(fr.plan.grf_bw[0, 5]), float(fr.plan.grf_x_bw[0][5])
    assert fz5 > 1.0 and abs(fx5) > 0.3 and rd.drawn_fx(fz5, fx5) == fx5
    # the threshold is metrics' (required friction counts loaded samples only), vectorised
    fz = FRICTION_MIN_LOAD_BW + np.array([-0.01, 0.0, 0.01])
    assert list(rd.drawn_fx(fz, np.full(3, 0.5))) == [0.0, 0.0, 0.5]
    # and the frames agree: no green at touchdown, an arrow's worth of it when loaded
    assert _green_pixels(fr, fr.frame(0)) == 0
    assert _green_pixels(fr, fr.frame(5)) > 20


def test_legend_names_the_horizontal_grf_caveat(renderer5, run4, run5):
    caveat = rd.HORIZONTAL_CAVEAT
    assert "5-DOF mechanism" in caveat and "braking-then-propulsive" in caveat
    drawn = " ".join(renderer5.legend)
    assert caveat in drawn and "hinge spring rests vertical" in drawn
    assert f"no arrow below {FRICTION_MIN_LOAD_BW:g} BW" in drawn
    assert "horizontal GRF\n(5-DOF mechanism)" in renderer5.trace.legend_labels
    # a 4-DOF run has no horizontal GRF: no caveat in its legend, nor in its trace's
    assert "horizontal" not in " ".join(rd.legend_items(horizontal=False))
    assert not any(
        "horizontal" in t
        for t in rd.TracePanel([run4], ["4-DOF"], t_end=0.01, size=(300, 200)).legend_labels
    )
    # the demo's layout (two runs) gives the legend box the rows all its lines need
    plan = rd.plan_frames([run4, run5], t_end=0.002, **EXACT)
    for size in (rd.DEFAULT_SIZE["mp4"], rd.DEFAULT_SIZE["gif"]):
        lay, lines = frame_layout(plan, size)
        assert lay.legend is not None and caveat in " ".join(lines)
        last_row = (len(lines) - 1) * int(lay.font_px * 0.98) + lay.font_px
        assert last_row <= lay.legend.h + 2


# ---- failures -----------------------------------------------------------------------

_API_SCRIPT = """
import sys
from grf_mujoco import simulate, make_params
from grf_mujoco.video import RenderError, render_video
res = simulate(make_params(), model="4dof", t_max=0.02)
try:
    render_video(res, sys.argv[1], t_end=0.01, size=(320, 180))
except RenderError as exc:
    print("RenderError:", exc)
"""


@pytest.mark.parametrize("display", [None, ":987"])  # no display; a display that is not there
def test_no_offscreen_gl_is_a_one_line_error(tmp_path, display):
    out = tmp_path / "x.mp4"
    api = subprocess.run(
        [sys.executable, "-c", _API_SCRIPT, str(out)],
        cwd=tmp_path,
        env=_env(MUJOCO_GL="glfw", DISPLAY=display),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert api.returncode == 0, api.stderr
    lines = api.stdout.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("RenderError: MUJOCO_GL = glfw")
    assert "MUJOCO_GL=egl" in lines[0]
    proc = _cli([*TINY_CLIP, "--out", "x.mp4"], tmp_path, MUJOCO_GL="glfw", DISPLAY=display)
    assert proc.returncode == 2
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("grf-mujoco: error: MUJOCO_GL = glfw"), proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""  # refused before simulating
    assert list(tmp_path.iterdir()) == []  # nothing written


@pytest.mark.parametrize(
    "args, message",
    [
        (["--size", "0x10"], "size = 0x10 px"),
        (["--size", "321x180"], "must be even"),
        (["--size", "big"], "size = 'big'"),
        (["--fps", "-1"], "fps = -1.0 frames/s"),
        (["--fps", "1000"], "fps = 1000.0 frames/s"),
        (["--slowmo", "0"], "slowmo = 0"),
        (["--t-end", "1.0"], "t_end = 1 s"),
        (["--out", "clip.avi"], "must end in .mp4 or .gif"),
        (["--compare", "bogus"], "--compare = 'bogus'"),
        (["--compare", "5dof"], "already uses this model"),
        (["--compare", "soft"], "the same as the first run"),
        (["--compare", "k9=1"], "unknown parameter"),
    ],
)
def test_bad_options_exit_2_with_one_line(tmp_path, capsys, args, message):
    argv = ["render", "--out", str(tmp_path / "v.mp4"), *args]
    if "--out" in args:
        argv = ["render", *args]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / "v.mp4").exists()


def test_failed_render_leaves_no_partial_file(tmp_path, run5, monkeypatch):
    calls = []
    real = rd.FrameRenderer.frame

    def failing(self, k):
        calls.append(k)
        if k == 3:
            raise RuntimeError("boom")
        return real(self, k)

    monkeypatch.setattr(rd.FrameRenderer, "frame", failing)
    with pytest.raises(RuntimeError, match="boom"):
        rd.render_video(run5, tmp_path / "d.mp4", t_end=0.01, size=SMALL, gif=True, gif_size=SMALL)
    assert calls and list(tmp_path.iterdir()) == []


def test_ffmpeg_failure_is_one_line_and_leaves_no_file(tmp_path, run5, monkeypatch):
    import imageio_ffmpeg

    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text("#!/bin/sh\necho 'Unknown encoder h264' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", lambda: str(fake))
    out = tmp_path / "out"
    with pytest.raises(rd.RenderError) as info:
        rd.render_video(run5, out / "f.mp4", t_end=0.01, size=SMALL, gif=True, gif_size=SMALL)
    message = str(info.value)
    assert message.startswith("out = 'f.mp4': ffmpeg failed") and "\n" not in message
    assert not out.exists() or list(out.iterdir()) == []


def test_existing_file_is_kept_without_overwrite(tmp_path, run5):
    target = tmp_path / "e.mp4"
    target.write_bytes(b"old")
    with pytest.raises(ParameterError, match="--overwrite"):
        rd.render_video(run5, target, t_end=0.002, size=SMALL)
    assert target.read_bytes() == b"old"
    rd.render_video(run5, target, t_end=0.002, size=SMALL, overwrite=True)
    assert iio.imread(target).shape[1:] == (SMALL[1], SMALL[0], 3)


def test_plan_and_size_validation(run5):
    with pytest.raises(ParameterError, match="t_end = 1 s"):
        rd.plan_frames(run5, t_end=1.0)
    with pytest.raises(ParameterError, match="frames exceed"):
        rd.plan_frames(run5, fps=240, slowmo=1e4, t_end=0.05)
    with pytest.raises(ParameterError, match="one or two"):
        rd.plan_frames([run5, run5, run5])
    assert rd.parse_size("960x540") == (960, 540)
    with pytest.raises(ParameterError, match="at most"):
        rd.check_size((8000, 4000))
    # the default end is the stance end (clipped to what was simulated)
    assert rd.plan_frames(run5).t_end == pytest.approx(min(run5.metrics.stance_end_t_s, run5.t[-1]))


# ---- --compare and the demo -----------------------------------------------------------


def _args(*argv: str):
    return cli.build_parser().parse_args(["render", *argv])


def test_compare_changes_exactly_one_thing():
    kwargs, _ = compare_run(_args(), "4dof")
    assert kwargs["model"] == "4dof"
    kwargs, _ = compare_run(_args(), "hard")
    assert kwargs["params"] == make_params(sole="hard") and kwargs["model"] == "5dof"
    kwargs, extras = compare_run(_args("--set", "k2=7000"), "k1=8000")
    assert kwargs["params"] == make_params(overrides={"k1": 8000.0, "k2": 7000.0})
    assert extras == ("k1 = 6000 N/m", "k1 = 8000 N/m")
    kwargs, extras = compare_run(_args("--speed", "8"), "speed=16")
    assert kwargs["params"] == make_params(speed_kmh=16.0) and extras == ("8 km/h", "16 km/h")
    kwargs, _ = compare_run(_args(), "liu_nigg2000")
    assert kwargs["params"].preset == "liu_nigg2000"


def test_demo_has_a_render_stage_writing_mp4_and_gif(tmp_path):
    assert rd.demo_stage in demo.DEMO_STAGES
    paths = rd.demo_stage(tmp_path, size=SMALL, gif_size=SMALL, slowmo=2.0)
    assert [p.name for p in paths] == ["demo_stance.mp4", "demo_stance.gif"]
    for p in paths:
        frames = iio.imread(p)
        assert frames.shape[1:3] == (SMALL[1], SMALL[0]) and len(frames) > 5
