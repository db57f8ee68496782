"""Off-screen stance videos: :func:`render_video`, and the demo's video stage.

A frame shows, for each run (one, or two side by side):

* MuJoCo's model of the run posed at the frame's time, in an orthographic
  side view (one scale over the whole panel, shared by compared runs): the
  foot block (m1), the wobbling shank mass (m2), the hip (m3) and the
  wobbling trunk mass (m4) as spheres sized by mass; every spring as a coil
  and every damper as a dashpot between the masses they join; for the 5-DOF
  model the leg hinge, the leg body (faint) and its torsional spring (an arc
  from the rest angle, the vertical, to the leg); the GRF as arrows starting
  under the heel, 0.15 m per body weight (vertical red, horizontal green).
  The foot is a point mass, so where along it the arrows start is a drawing
  choice: under the heel they hide none of the 4-DOF leg's springs.
* A close-up of the contact at true scale (the main view's scale times the
  zoom written on it), the ground drawn translucent, so the sole's
  penetration x1 is visible; it is ~1.5 cm, a few pixels in the main view.
* The GRF-vs-time trace of the runs with their impact and active peaks
  marked and a cursor at the frame's time, and captions: model, sole, speed,
  time and slow-motion factor.

The stages, one module each: :mod:`~grf_mujoco.video.frames` (which state
each frame shows, from the run's own result: nothing is simulated again),
:mod:`~grf_mujoco.video.layout` (boxes, captions, legend),
:mod:`~grf_mujoco.video.scene` (the 3D panels), :mod:`~grf_mujoco.video.trace`
(the GRF trace), :mod:`~grf_mujoco.video.compose` (whole frames),
:mod:`~grf_mujoco.video.gl` (the off-screen context) and
:mod:`~grf_mujoco.video.encode` (MP4/GIF).  The command line is
``grf-mujoco render`` (:mod:`grf_mujoco.cli.render`).

Speed: shadows and reflections are off unless asked (``shadows=True``: with
software OpenGL they cost 5-10x); ``benchmarks/bench_render.py`` measures.

Rendering needs an off-screen OpenGL context: ``MUJOCO_GL=egl`` (the package
default on Linux without a display) or ``osmesa``.  Without one,
:class:`~grf_mujoco.video.gl.RenderError` says so in one line.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from grf_mujoco.engine.stance import simulate
from grf_mujoco.io.outputs import check_out_dir, write_files
from grf_mujoco.params import make_params
from grf_mujoco.result import StanceResult
from grf_mujoco.video.compose import FrameRenderer
from grf_mujoco.video.encode import encode, video_format
from grf_mujoco.video.frames import DEFAULT_FPS, DEFAULT_SLOWMO, FramePlan, plan_frames
from grf_mujoco.video.gl import check_gl
from grf_mujoco.video.layout import DEFAULT_SIZE, check_size


@dataclass(frozen=True)
class VideoInfo:
    """What :func:`render_video` wrote: paths, frames, size (px), fps, seconds spent."""

    paths: tuple[Path, ...]
    n_frames: tuple[int, ...]
    size: tuple[tuple[int, int], ...]
    fps: tuple[float, ...]
    render_s: float


def render_video(
    results: StanceResult | Sequence[StanceResult],
    out: str | Path,
    *,
    slowmo: float = DEFAULT_SLOWMO,
    fps: float | None = None,
    size: tuple[int, int] | None = None,
    t_end: float | None = None,
    gif: bool = False,
    gif_fps: float | None = None,
    gif_size: tuple[int, int] | None = None,
    shadows: bool = False,
    overwrite: bool = False,
    labels: Sequence[str] | None = None,
    extras: Sequence[str] | None = None,
) -> VideoInfo:
    """Render a stance video of one run, or two side by side, off-screen.

    Args:
      results: one :class:`StanceResult`, or two on one time base.
      out: the file; ``.mp4`` (H.264) or ``.gif``.
      slowmo: slow-motion factor (default 20).
      fps: frames per second (default 30 for MP4, 10 for GIF).
      size: (width, height) in px, even (default 960x540 MP4, 640x360 GIF).
      t_end: last simulated time shown (s); default the latest stance end.
      gif: also write a GIF beside an MP4 (same name, ``.gif``).
      gif_fps, gif_size: that GIF's frame rate and size (default 10 fps, 640x360).
      shadows: MuJoCo shadows and reflections (slower).
      overwrite: replace existing files.
      labels, extras: per run, the trace's legend label and an extra caption item.

    Returns:
      A :class:`VideoInfo`.  All files appear together, or none (a failed
      render leaves no partial file).

    Raises:
      ParameterError: a bad argument.
      RenderError: no off-screen OpenGL, or encoding failed.
    """
    out = Path(out)
    files = [(out, fps, size)] + (
        [(out.with_suffix(".gif"), gif_fps, gif_size)] if gif and video_format(out) == "mp4" else []
    )
    specs = _plan_files(results, files, slowmo=slowmo, t_end=t_end, labels=labels)
    check_out_dir(out.parent, [p.name for p, _, _ in specs], overwrite=overwrite)
    counts: dict[str, int] = {}
    t0 = time.perf_counter()
    check_gl()  # before the output folder is touched
    write_files(
        out.parent,
        {
            p.name: partial(
                _write_video, plan=plan, size=sz, shadows=shadows, extras=extras, counts=counts
            )
            for p, plan, sz in specs
        },
        overwrite=overwrite,
    )
    return VideoInfo(
        paths=tuple(p for p, _, _ in specs),
        n_frames=tuple(counts[p.name] for p, _, _ in specs),
        size=tuple(sz for _, _, sz in specs),
        fps=tuple(plan.fps for _, plan, _ in specs),
        render_s=time.perf_counter() - t0,
    )


def _write_video(
    path: Path,
    *,
    plan: FramePlan,
    size: tuple[int, int],
    shadows: bool,
    extras: Sequence[str] | None,
    counts: dict[str, int],
) -> None:
    """Render and encode one file at ``path`` (a staging path); its frame count goes
    into ``counts`` under the file's name."""
    with FrameRenderer(plan, size=size, shadows=shadows, extras=extras) as fr:
        counts[path.name] = encode(path, fr.frames(), size=size, fps=plan.fps)


def _plan_files(
    results: StanceResult | Sequence[StanceResult],
    files: Sequence[tuple[Path, float | None, tuple[int, int] | None]],
    *,
    slowmo: float,
    t_end: float | None,
    labels: Sequence[str] | None,
) -> list[tuple[Path, FramePlan, tuple[int, int]]]:
    """(path, plan, size) of each (path, fps, size) to write; None: the format's default."""
    specs = []
    for path, fps, size in files:
        kind = video_format(path)
        fps = DEFAULT_FPS[kind] if fps is None else fps
        size = check_size(DEFAULT_SIZE[kind] if size is None else size)
        specs.append(
            (path, plan_frames(results, fps=fps, slowmo=slowmo, t_end=t_end, labels=labels), size)
        )
    return specs


# ---- the demo's stage -----------------------------------------------------------------

DEMO_VIDEO = "demo_stance.mp4"  # and demo_stance.gif, for the README


def demo_stage(
    out: Path,
    *,
    size: tuple[int, int] = DEFAULT_SIZE["mp4"],
    gif_size: tuple[int, int] = DEFAULT_SIZE["gif"],
    slowmo: float = DEFAULT_SLOWMO,
) -> list[Path]:
    """``grf-mujoco demo``'s video: 4-DOF vs 5-DOF, default preset, soft sole,
    side by side, as MP4 and as GIF (a few hundred kB)."""
    runs = [simulate(make_params(), model=kind) for kind in ("4dof", "5dof")]
    info = render_video(
        runs,
        Path(out) / DEMO_VIDEO,
        slowmo=slowmo,
        size=size,
        gif=True,
        gif_size=gif_size,
        overwrite=True,
    )
    for path, n in zip(info.paths, info.n_frames):
        print(f"wrote {path} ({n} frames, {path.stat().st_size / 1024:.0f} kB)")
    return list(info.paths)
