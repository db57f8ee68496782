"""Off-screen stance videos: ``grf-mujoco render`` and :func:`render_video`.

A frame shows, for each run (one, or two side by side with ``--compare``):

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

Frames come from the run's own result: the state at a frame's time is
interpolated linearly between the result's samples (dt = 0.1 ms against
~1.7 ms between frames at the defaults) and put into ``qpos``; MuJoCo's
kinematics places the bodies.  Nothing is simulated again.  When compared
runs end at different times (a liftoff), the one that ended keeps its last
state, shows no GRF and says so.  Drawing offsets (m2 beside the leg, m4
above the hip) are described in :mod:`grf_mujoco.video.scene` and in every
video's legend.

Speed: shadows and reflections are off unless asked (``--shadows``: with
software OpenGL they cost 5-10x); ``benchmarks/bench_render.py`` measures.

Rendering needs an off-screen OpenGL context: ``MUJOCO_GL=egl`` (the package
default on Linux without a display) or ``osmesa``.  Without one,
:class:`RenderError` says so in one line.  Videos are encoded by the ffmpeg
binary that imageio-ffmpeg ships, so no system ffmpeg is needed.
"""

from __future__ import annotations

import argparse
import math
import os
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence

import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from grf_mujoco.errors import ParameterError
from grf_mujoco.io.outputs import check_out_dir, write_files
from grf_mujoco.video.scene import (
    ARROW_M_PER_BW,
    ARROW_X,
    ARROW_Y,
    ELEVATION_DEG,
    FOOT_X,
    INSET_CENTER,
    INSET_HEIGHT,
    M2_SIDE,
    M4_ABOVE,
    StanceScene,
    View,
    drawn_points,
    mass_radius,
)
from grf_mujoco.video.trace import CURSOR_RGB, RUN_COLORS, Cursor, TracePanel, font, hex_rgb, wrap
from grf_mujoco.result import StanceResult

DEFAULT_SLOWMO = 20.0  # a ~0.3 s stance becomes ~6 s
DEFAULT_FPS = {"mp4": 30.0, "gif": 10.0}
DEFAULT_SIZE = {"mp4": (960, 540), "gif": (640, 360)}
FORMATS = ("mp4", "gif")
MIN_SIZE = (320, 180)  # px: below this the captions no longer fit
MAX_SIZE = (3840, 2160)
MAX_FPS = 240.0
MAX_FRAMES = 20_000  # bounds the time and disk a render can take
MP4_CRF = 20  # visually lossless for flat-shaded graphics and text
BACKGROUND = (250, 250, 252)
MODEL_TITLES = {"4dof": "4-DOF  (Nigg & Liu 1999)", "5dof": "5-DOF  (Andrade et al. 2015)"}
_NO_DISPLAY_BACKENDS = ("", "glfw", "glx", "enable", "enabled", "on", "true", "1")
_DISABLED_BACKENDS = ("disable", "disabled", "off", "false", "0")


class RenderError(ParameterError):
    """Rendering is impossible here (no off-screen OpenGL, no ffmpeg): one line
    saying why and what to set.  A :class:`ParameterError`, so the CLI exits 2."""


# ---- which state each frame shows ------------------------------------------------


@dataclass(frozen=True)
class FramePlan:
    """The frames of a video and the data each one is drawn from.

    Attributes:
      t: simulation time of each frame (s), shape (n_frames,);
        t[k] = k / (fps · slowmo), from 0 (touchdown) to ``t_end``.
      q: per run, the generalized positions at ``t``, shape (n_frames, nq),
        interpolated linearly between the result's samples and held at the
        last sample after a run's end (liftoff, when another run goes on).
      grf_bw: vertical GRF at ``t`` (BW), shape (n_runs, n_frames),
        interpolated like ``q`` (the trace's cursor dots mark these values);
        NaN after a run's end, where the result has no data.
      grf_x_bw: per run, horizontal GRF at ``t`` (BW), shape (n_frames,), or
        None for a 4-DOF run; NaN after the run's end.
      ended: per run and frame, whether ``t`` is past the run's last sample,
        shape (n_runs, n_frames).
      results, labels: the runs and their short labels.
      fps, slowmo, t_end: video frame rate (1/s), slow-motion factor, last time (s).
    """

    t: np.ndarray
    q: tuple[np.ndarray, ...]
    grf_bw: np.ndarray
    grf_x_bw: tuple[np.ndarray | None, ...]
    ended: np.ndarray
    results: tuple[StanceResult, ...]
    labels: tuple[str, ...]
    fps: float
    slowmo: float
    t_end: float

    @property
    def n_frames(self) -> int:
        return len(self.t)

    @property
    def duration_s(self) -> float:
        """Length of the video (s)."""
        return self.n_frames / self.fps


def _interp(t: np.ndarray, ts: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Linear interpolation of values (n,) or (n, k) at t (m,), held beyond the ends."""
    if values.ndim == 1:
        return np.interp(t, ts, values)
    return np.stack([np.interp(t, ts, values[:, j]) for j in range(values.shape[1])], axis=1)


def _check_number(name: str, value: object, unit: str, *, upper: float | None = None) -> float:
    """``value`` as a float if it is a finite number > 0 (and <= upper), else a ParameterError."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value <= 0:
        shown = f"{value:g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else repr(value)
        raise ParameterError(f"{name} = {shown} {unit}: must be a finite number > 0")
    if upper is not None and value > upper:
        raise ParameterError(f"{name} = {value:g} {unit}: must be <= {upper:g}")
    return float(value)


def plan_frames(
    results: StanceResult | Sequence[StanceResult],
    *,
    fps: float = DEFAULT_FPS["mp4"],
    slowmo: float = DEFAULT_SLOWMO,
    t_end: float | None = None,
    labels: Sequence[str] | None = None,
) -> FramePlan:
    """Frame times and the states, GRFs shown at them (see :class:`FramePlan`).

    Args:
      results: one run, or two to show side by side on one time base.
      fps: video frames per second.
      slowmo: slow-motion factor (video seconds per simulated second).
      t_end: last simulated time shown (s); default the latest stance end of
        the runs (liftoff, or the end of the stance wave; see metrics).
      labels: short labels of the runs (default: model and sole).
    """
    results = _as_runs(results)
    fps = _check_number("fps", fps, "frames/s", upper=MAX_FPS)
    slowmo = _check_number("slowmo", slowmo, "x")
    last = max(float(r.t[-1]) for r in results)
    if t_end is None:
        t_end = min(max(r.metrics.stance_end_t_s for r in results), last)
    t_end = _check_number("t_end", t_end, "s")
    if t_end > last + 1e-12:
        raise ParameterError(
            f"t_end = {t_end:g} s: after the last simulated time ({last:g} s); "
            "raise --t-max or lower --t-end"
        )
    step = 1.0 / (fps * slowmo)
    n = int(math.floor(t_end / step + 1e-9)) + 1
    if n > MAX_FRAMES:
        raise ParameterError(
            f"slowmo = {slowmo:g}, fps = {fps:g}: {n} frames exceed {MAX_FRAMES}; "
            "lower --slowmo, --fps or --t-end"
        )
    t = np.arange(n) * step
    ended = np.stack([t > r.t[-1] + 1e-12 for r in results])

    def sampled(i: int, values: np.ndarray) -> np.ndarray:
        return np.where(ended[i], np.nan, np.interp(t, results[i].t, values))

    labels = tuple(labels) if labels is not None else tuple(short_label(r) for r in results)
    if len(labels) != len(results):
        raise ParameterError(f"labels: {len(labels)} given for {len(results)} runs")
    return FramePlan(
        t=t,
        q=tuple(_interp(t, r.t, np.asarray(r.q, float)) for r in results),
        grf_bw=np.stack([sampled(i, r.grf_bw) for i, r in enumerate(results)]),
        grf_x_bw=tuple(None if r.grf_x_bw is None else sampled(i, r.grf_x_bw)
                       for i, r in enumerate(results)),
        ended=ended,
        results=results, labels=labels, fps=fps, slowmo=slowmo, t_end=float(t_end),
    )


def _as_runs(results: StanceResult | Sequence[StanceResult]) -> tuple[StanceResult, ...]:
    runs = (results,) if isinstance(results, StanceResult) else tuple(results)
    if not 1 <= len(runs) <= 2 or not all(isinstance(r, StanceResult) for r in runs):
        raise ParameterError(f"results: give one or two StanceResult objects, not {len(runs)}")
    return runs


# ---- captions ---------------------------------------------------------------------


def short_label(result: StanceResult) -> str:
    """'5-DOF soft', '4-DOF hard', ...: the trace's legend entry."""
    return f"{result.kind.upper().replace('DOF', '-DOF')} {result.params.sole}"


def speed_text(result: StanceResult) -> str:
    """How fast the runner goes, as the run's parameters say it."""
    p = result.params
    if result.kind == "4dof":
        if p.v0 is not None:
            return f"{p.v0 * 3.6:g} km/h (not used: vertical model)"
        return "vertical model (no running speed)"
    omega = math.degrees(p.omega0_effective)
    if p.omega0 is None:
        return f"{p.v0 * 3.6:g} km/h (omega0 = {omega:.0f} deg/s)"
    return f"omega0 = {omega:.0f} deg/s (~{-p.omega0_effective * p.R3 * 3.6:.1f} km/h)"


def caption_lines(result: StanceResult, extra: str = "") -> tuple[str, str]:
    """(title, details) of a run's panel."""
    p = result.params
    details = f"{p.sole} sole, {speed_text(result)}, preset {p.preset}"
    if extra:
        details += f", {extra}"
    return MODEL_TITLES.get(result.kind, result.kind), details


# ---- layout -----------------------------------------------------------------------


@dataclass(frozen=True)
class Box:
    """A rectangle of the frame in px: left column, top row, width, height."""

    x: int
    y: int
    w: int
    h: int

    @property
    def slices(self) -> tuple[slice, slice]:
        return slice(self.y, self.y + self.h), slice(self.x, self.x + self.w)


@dataclass(frozen=True)
class Layout:
    """Where everything goes: one scene box per run on the left, the trace at
    the top right, the contact close-ups and the text below it.

    ``legend`` is the box of the drawing conventions: under the scenes when
    two runs leave no room in ``text``, else None (they follow the text).
    ``scene_bottom`` is how many rows at the bottom of a scene box it covers.
    """

    size: tuple[int, int]
    scenes: tuple[Box, ...]
    trace: Box
    insets: tuple[Box, ...]
    text: Box
    legend: Box | None
    font_px: int

    @classmethod
    def make(cls, n_runs: int, size: tuple[int, int]) -> "Layout":
        w, h = size
        scene_w = int(round(w * (0.44 if n_runs == 1 else 0.33)))
        col_x = n_runs * scene_w
        col_w = w - col_x
        trace_h = int(round(h * 0.56))
        pad = max(4, h // 90)
        font_px = max(8, int(round(h / 42)))
        below = h - trace_h - 2 * pad
        legend = None
        if n_runs == 1:
            # one close-up at the left of the space below the trace, the text beside it
            side = int(min(below, col_w * 0.42))
            text = Box(col_x + 2 * pad + side, trace_h + pad, col_w - 3 * pad - side, below)
        else:
            side = int(min((col_w - (n_runs + 1) * pad) / n_runs, below * 0.55))
            text_y = trace_h + 2 * pad + side
            text = Box(col_x + pad, text_y, col_w - 2 * pad, h - text_y - pad)
            legend_h = int(font_px * 4.2)
            legend = Box(pad, h - legend_h - pad, col_x - 2 * pad, legend_h)
        insets = tuple(Box(col_x + pad + i * (side + pad), trace_h + pad, side, side)
                       for i in range(n_runs))
        return cls(
            size=(w, h),
            scenes=tuple(Box(i * scene_w, 0, scene_w, h) for i in range(n_runs)),
            trace=Box(col_x, 0, col_w, trace_h),
            insets=insets,
            text=text,
            legend=legend,
            font_px=font_px,
        )

    @property
    def caption_h(self) -> int:
        """Rows at the top of a scene box taken by its caption."""
        return int(self.font_px * 3.6)

    @property
    def scene_bottom(self) -> int:
        """Rows at the bottom of a scene box taken by the legend (or a margin)."""
        if self.legend is None:
            return int(0.03 * self.size[1])
        return self.size[1] - self.legend.y + int(0.02 * self.size[1])


def _frame_view(plan: FramePlan, layout: Layout) -> View:
    """One orthographic view for all runs, fitting every drawn thing of every frame.

    Compared runs share it, so their panels have the same scale and ground line.
    """
    el = math.radians(ELEVATION_DEG)
    up_y, up_z = -math.sin(el), math.cos(el)
    xs, ys = [], []  # image-plane coordinates (m) of everything drawn
    for res, q, fz, fx in zip(plan.results, plan.q, plan.grf_bw, plan.grf_x_bw):
        fz = np.nan_to_num(fz)  # NaN after a run's end: no arrow there
        fx = None if fx is None else np.nan_to_num(fx)
        pts = drawn_points(res, q)
        radius = {name: mass_radius(getattr(res.params, name)) for name in ("m2", "m3", "m4")}
        for name, r in radius.items():
            xs += [pts[name][:, 0] - r - 0.02, pts[name][:, 0] + r + 0.02]
            ys += [pts[name][:, 1] * up_z - r, pts[name][:, 1] * up_z + r + 0.02]
        xs += [np.array([FOOT_X[0] - 0.05, FOOT_X[1] + 0.02])]
        xs += [ARROW_X + np.minimum(fx, 0.0) * ARROW_M_PER_BW - 0.03] if fx is not None else []
        ys += [np.array([0.6 * -up_y])]  # a strip of floor in front of the foot
        ys += [ARROW_Y * up_y + fz * ARROW_M_PER_BW * up_z]
    xs_all, ys_all = np.concatenate([np.ravel(x) for x in xs]), np.concatenate([np.ravel(y) for y in ys])
    x_lo, x_hi = float(xs_all.min()), float(xs_all.max())
    y_lo, y_hi = float(ys_all.min()), float(ys_all.max())
    box = layout.scenes[0]
    margin = 0.04 * box.w
    avail_w = box.w - 2 * margin
    avail_h = box.h - layout.caption_h - layout.scene_bottom
    scale = min(avail_w / (x_hi - x_lo), avail_h / (y_hi - y_lo))  # px per m
    # the content's centre goes to the centre of the space below the caption
    row_c = layout.caption_h + avail_h / 2.0
    cx = (x_lo + x_hi) / 2.0
    cy = (y_lo + y_hi) / 2.0 + (row_c - box.h / 2.0) / scale
    return View(center=(cx, cy), height=box.h / scale, elevation=ELEVATION_DEG)


# ---- frames -----------------------------------------------------------------------


class FrameRenderer:
    """Renders the frames of a plan; use as a context manager (it holds GL contexts).

    Args:
      plan: from :func:`plan_frames`.
      size: (width, height) of the frames in px.
      shadows: MuJoCo shadows and reflections (off by default: ~6x slower
        with software OpenGL).
      extras: per run, an extra caption item (e.g. the compared parameter).

    Raises:
      RenderError: no off-screen OpenGL context can be created.
    """

    def __init__(self, plan: FramePlan, *, size: tuple[int, int] = DEFAULT_SIZE["mp4"],
                 shadows: bool = False, extras: Sequence[str] | None = None) -> None:
        self.plan = plan
        self.size = check_size(size)
        self.layout = Layout.make(len(plan.results), self.size)
        self.view = _frame_view(plan, self.layout)
        self.extras = tuple(extras) if extras is not None else ("",) * len(plan.results)
        check_gl()
        self.scenes: list[StanceScene] = []
        try:
            for res, box, inset in zip(plan.results, self.layout.scenes, self.layout.insets):
                self.scenes.append(_make_scene(res, box, inset, self.view, shadows))
        except BaseException:
            self.close()
            raise
        self.trace = TracePanel(plan.results, plan.labels, t_end=plan.t_end,
                                size=(self.layout.trace.w, self.layout.trace.h))
        self._buffers = [np.empty((b.h, b.w, 3), np.uint8) for b in self.layout.scenes]
        self._inset_buffers = [np.empty((b.h, b.w, 3), np.uint8) for b in self.layout.insets]
        self.inset_zoom = (self.layout.insets[0].h / INSET_HEIGHT) / (self.layout.scenes[0].h / self.view.height)
        legend_w = (self.layout.legend or self.layout.text).w
        self._legend = legend_lines(legend_w, font(int(self.layout.font_px * 0.82)),
                                    two_columns=self.layout.legend is not None)

    def __enter__(self) -> "FrameRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        for s in self.scenes:
            s.close()
        self.scenes = []

    def cursor(self, k: int) -> Cursor:
        """The trace cursor of frame k (:class:`~grf_mujoco.video.trace.Cursor`), in
        trace-panel px; add ``layout.trace.x``/``.y`` for frame px."""
        return self.trace.cursor(float(self.plan.t[k]), self.plan.grf_bw[:, k])

    def frame(self, k: int) -> np.ndarray:
        """Frame k as RGB, shape (height, width, 3), uint8."""
        plan, lay = self.plan, self.layout
        w, h = self.size
        img = np.empty((h, w, 3), np.uint8)
        img[:] = BACKGROUND
        for i, scene in enumerate(self.scenes):
            fz = float(plan.grf_bw[i, k])
            fx = None if plan.grf_x_bw[i] is None else float(plan.grf_x_bw[i][k])
            if plan.ended[i, k]:  # no data after the run's end: no arrows
                fz, fx = 0.0, None
            scene.render_main(plan.q[i][k], fz, fx, self._buffers[i])
            img[lay.scenes[i].slices] = self._buffers[i]
            scene.render_inset(plan.q[i][k], self._inset_buffers[i])
            img[lay.insets[i].slices] = self._inset_buffers[i]
        img[lay.trace.slices] = self.trace.image
        cur = self.cursor(k)
        pil = Image.fromarray(img)
        draw = ImageDraw.Draw(pil)
        self._draw_cursor(draw, cur)
        for i in range(len(self.scenes)):
            self._draw_scene_text(draw, i, k)
        self._draw_text(draw, k)
        return np.asarray(pil)

    def frames(self) -> Iterator[np.ndarray]:
        for k in range(self.plan.n_frames):
            yield self.frame(k)

    # ---- 2D overlays ----------------------------------------------------------
    def _draw_cursor(self, draw: ImageDraw.ImageDraw, cur: Cursor) -> None:
        tb = self.layout.trace
        top, bottom = self.trace.axes_rows
        x = tb.x + cur.x
        draw.line([(x, tb.y + top), (x, tb.y + bottom)], fill=CURSOR_RGB, width=max(1, tb.h // 160))
        r = max(3, tb.h // 60)
        for i, (col, row) in enumerate(cur.dots):
            if not np.isfinite(row):
                continue  # this run has ended
            cx, cy = tb.x + col, tb.y + row
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=hex_rgb(RUN_COLORS[i]),
                         outline=(0, 0, 0))

    def _draw_scene_text(self, draw: ImageDraw.ImageDraw, i: int, k: int) -> None:
        lay, plan = self.layout, self.plan
        box, res = lay.scenes[i], plan.results[i]
        fp = lay.font_px
        color = hex_rgb(RUN_COLORS[i])
        title, details = caption_lines(res, self.extras[i])
        draw.rectangle([box.x + 4, box.y + 6, box.x + 4 + fp // 2, box.y + 6 + int(fp * 1.3)],
                       fill=color)
        draw.text((box.x + 8 + fp // 2 + 2, box.y + 5), title, fill=(20, 20, 20),
                  font=font(int(fp * 1.15), bold=True))
        y = box.y + 6 + int(fp * 1.5)
        for line in wrap(details, font(int(fp * 0.9)), box.w - 12)[:2]:
            draw.text((box.x + 6, y), line, fill=(60, 60, 60), font=font(int(fp * 0.9)))
            y += int(fp * 1.05)
        small = font(int(fp * 0.85))
        # mass labels on the drawn masses (white, outlined: legible on any colour)
        pts = drawn_points(res, plan.q[i][k:k + 1])
        label_font = font(int(fp * 0.8), bold=True)
        for name, text in (("m4", "m4"), ("m3", "m3"), ("m2", "m2"), ("foot", "m1")):
            x, z = pts[name][0]
            if name == "foot":
                x, z = x + 0.7 * FOOT_X[1], z + 0.025  # on the toe: the hinge is at x = 0
            col, row = self.view.project(np.array([x, 0.0, z]), box.w, box.h)
            draw.text((box.x + col, box.y + row), text, fill=(255, 255, 255), font=label_font,
                      anchor="mm", stroke_width=max(1, fp // 10), stroke_fill=(40, 40, 40))
        if plan.ended[i, k]:
            draw.text((box.x + 6, box.y + lay.caption_h + fp // 2), f"run ended at {res.t[-1] * 1e3:.0f} ms "
                      f"({'liftoff' if res.liftoff else 't_max'}): last state held",
                      fill=(170, 0, 0), font=small)
        # the close-up: border, zoom, depth; and where it looks in the main view
        ib = lay.insets[i]
        draw.rectangle([ib.x, ib.y, ib.x + ib.w - 1, ib.y + ib.h - 1], outline=color, width=2)
        x1_mm = float(plan.q[i][k, 0]) * 1e3
        draw.text((ib.x + 4, ib.y + 3), f"contact ×{self.inset_zoom:.0f}", fill=(20, 20, 20),
                  font=small)
        draw.text((ib.x + 4, ib.y + ib.h - 4), f"x1 = {x1_mm:+.1f} mm", fill=(20, 20, 20),
                  font=small, anchor="ld")
        half = INSET_HEIGHT / 2.0
        corners = self.view.project(np.array([
            [INSET_CENTER[0] - half, 0.0, INSET_CENTER[1] + half],
            [INSET_CENTER[0] + half, 0.0, INSET_CENTER[1] - half]]), box.w, box.h)
        (c0, r0), (c1, r1) = corners
        draw.rectangle([box.x + c0, box.y + r0, box.x + c1, box.y + r1], outline=color, width=1)

    def _draw_text(self, draw: ImageDraw.ImageDraw, k: int) -> None:
        lay, plan = self.layout, self.plan
        tb = lay.text
        fp = lay.font_px
        y = tb.y
        draw.text((tb.x, y), f"t = {plan.t[k] * 1e3:.1f} ms", fill=(10, 10, 10),
                  font=font(int(fp * 1.4), bold=True))
        draw.text((tb.x + tb.w, y + int(fp * 0.3)), f"slow motion ×{plan.slowmo:g}",
                  fill=(60, 60, 60), font=font(fp), anchor="ra")
        y += int(fp * 1.9)
        for i in range(len(plan.results)):
            fz = plan.grf_bw[i, k]
            fx = plan.grf_x_bw[i]
            value = f"{plan.labels[i]}: Fz {fz:.2f} BW" + ("" if fx is None else f", Fx {fx[k]:+.2f} BW")
            if plan.ended[i, k]:
                value = f"{plan.labels[i]}: ended at {plan.results[i].t[-1] * 1e3:.0f} ms"
            draw.text((tb.x, y), value, fill=hex_rgb(RUN_COLORS[i]), font=font(fp, bold=True))
            y += int(fp * 1.2)
            if len(plan.results) > 1:  # the trace has no room to label both runs' peaks
                draw.text((tb.x + fp, y), peaks_text(plan.results[i]), fill=hex_rgb(RUN_COLORS[i]),
                          font=font(int(fp * 0.85)))
                y += int(fp * 1.15)
        y += int(fp * 0.2)
        small = font(int(fp * 0.82))
        box = lay.legend or Box(tb.x, y, tb.w, tb.y + tb.h - y)
        if lay.legend is not None:
            draw.rectangle([box.x, box.y, box.x + box.w, box.y + box.h], fill=BACKGROUND)
        y = box.y
        for line in self._legend:
            if y + fp > box.y + box.h + 2:
                break
            draw.text((box.x, y), line, fill=(70, 70, 70), font=small)
            y += int(fp * 0.98)


def peaks_text(result: StanceResult) -> str:
    """'impact 2.16 BW at 12 ms, active 2.50 BW at 82 ms' (or 'none')."""
    m = result.metrics
    parts = []
    for name, value, t in (("impact", m.impact_peak_bw, m.impact_peak_t_s),
                           ("active", m.active_peak_bw, m.active_peak_t_s)):
        parts.append(f"{name} none" if value is None else f"{name} {value:.2f} BW at {t * 1e3:.0f} ms")
    return ", ".join(parts)


def legend_lines(width: int, fnt: ImageFont.FreeTypeFont, *, two_columns: bool = False) -> list[str]:
    """The drawing conventions, wrapped to ``width`` px."""
    items = [
        "m1 foot, m2 shank, m3 hip, m4 trunk (m2, m4: wobbling masses)",
        "Coils: springs; cylinders: dampers; purple arc: the leg angle (torsional spring)",
        f"GRF arrows at the heel: {ARROW_M_PER_BW:g} m per BW (red vertical, green horizontal)",
        f"Drawn apart for clarity: m2 {M2_SIDE:g} m beside the leg, m4 {M4_ABOVE:g} m above "
        "the hip (the model has both on the leg axis)",
        "Close-up: the contact zoomed, ground translucent",
    ]
    if two_columns:  # a wide, short box: run the items together
        return wrap(". ".join(items) + ".", fnt, width)
    return [line for item in items for line in wrap(item, fnt, width)]


def _make_scene(res: StanceResult, box: Box, inset: Box, view: View, shadows: bool) -> StanceScene:
    backend = gl_backend()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # glfw reports its failure as warnings, then we raise
            return StanceScene(res, size=(box.w, box.h), inset_size=inset.w, view=view,
                               shadows=shadows)
    except RenderError:
        raise
    except Exception as exc:  # noqa: BLE001 - any GL failure becomes one line
        raise _gl_error(backend, exc) from None


# ---- GL and sizes -----------------------------------------------------------------


def gl_backend() -> str:
    """The OpenGL backend MuJoCo chose when it was imported ('' means its default, GLFW)."""
    try:
        from mujoco.rendering.classic import gl_context
        return str(getattr(gl_context, "_MUJOCO_GL", os.environ.get("MUJOCO_GL", ""))).lower().strip()
    except Exception:  # noqa: BLE001 - no classic renderer at all
        return os.environ.get("MUJOCO_GL", "").lower().strip()


def check_gl() -> None:
    """Refuse early, in one line, when MuJoCo's GL backend cannot render off-screen.

    The backend is fixed when mujoco is first imported; a GLFW backend without
    a display would otherwise fail inside MuJoCo's context creation.
    """
    import grf_mujoco

    if grf_mujoco.GL_IMPORT_ERROR:
        raise RenderError(f"{grf_mujoco.GL_IMPORT_ERROR}; set MUJOCO_GL=egl (or osmesa) "
                          "before starting Python")
    backend = gl_backend()
    if backend in _DISABLED_BACKENDS:
        raise RenderError(f"MUJOCO_GL = {backend}: rendering is disabled; "
                          "set MUJOCO_GL=egl (or osmesa) before starting Python")
    if not hasattr(mujoco, "Renderer"):
        raise RenderError("this MuJoCo build has no renderer (mujoco.Renderer missing)")
    if backend in _NO_DISPLAY_BACKENDS and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise RenderError(
            f"MUJOCO_GL = {backend or 'glfw'} needs a display and DISPLAY is not set; "
            "set MUJOCO_GL=egl (or osmesa) before starting Python for off-screen rendering"
        )


_PROBE_XML = '<mujoco><worldbody><geom type="sphere" size="0.1"/></worldbody></mujoco>'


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
        raise _gl_error(backend, exc) from None


def _gl_error(backend: str, exc: BaseException) -> RenderError:
    first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
    return RenderError(
        f"MUJOCO_GL = {backend or 'glfw'}: cannot create an off-screen OpenGL context "
        f"({first}); set MUJOCO_GL=egl (or osmesa) before starting Python"
    )


def parse_size(text: str) -> tuple[int, int]:
    """'960x540' -> (960, 540); a one-line ParameterError for anything else."""
    parts = str(text).lower().replace("×", "x").split("x")
    try:
        if len(parts) != 2:
            raise ValueError
        w, h = int(parts[0]), int(parts[1])
    except ValueError:
        raise ParameterError(f"size = {text!r}: give WIDTHxHEIGHT in px, e.g. 960x540") from None
    return check_size((w, h))


def check_size(size: Sequence[int]) -> tuple[int, int]:
    """Validate (width, height) in px: within limits and even (H.264's chroma needs it)."""
    try:
        w, h = (int(v) for v in size)
        if (w, h) != tuple(size):
            raise ValueError
    except (TypeError, ValueError):
        raise ParameterError(f"size = {size!r}: give (width, height) as integers in px") from None
    text = f"{w}x{h}"
    if w < MIN_SIZE[0] or h < MIN_SIZE[1]:
        raise ParameterError(f"size = {text} px: must be at least {MIN_SIZE[0]}x{MIN_SIZE[1]}")
    if w > MAX_SIZE[0] or h > MAX_SIZE[1]:
        raise ParameterError(f"size = {text} px: must be at most {MAX_SIZE[0]}x{MAX_SIZE[1]}")
    if w % 2 or h % 2:
        raise ParameterError(f"size = {text} px: width and height must be even (H.264)")
    return w, h


# ---- writing ----------------------------------------------------------------------


def video_format(path: Path) -> str:
    """'mp4' or 'gif' from the file name; ParameterError otherwise."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ParameterError(f"out = {str(path)!r}: the file must end in .mp4 or .gif")
    return suffix


def _ffmpeg() -> None:
    import imageio_ffmpeg
    import mediapy

    try:
        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError as exc:
        raise RenderError(f"no ffmpeg: imageio-ffmpeg has no binary here ({exc})") from None
    mediapy.set_ffmpeg(exe)


def encode(path: Path, frames: Iterator[np.ndarray], *, size: tuple[int, int], fps: float) -> int:
    """Stream RGB frames (height, width, 3) into an MP4 (H.264) or GIF at ``path``.

    Returns the number of frames written.
    """
    import mediapy

    _ffmpeg()
    fmt = video_format(path)
    w, h = size
    if fmt == "gif":
        writer = mediapy.VideoWriter(path, shape=(h, w), fps=fps, codec="gif")
        # one palette for the whole clip, ordered dithering and only the changed
        # rectangle per frame: flat graphics then compress to a few hundred kB
        writer.ffmpeg_args = [
            "-vf", "split[s0][s1];[s0]palettegen=max_colors=128:stats_mode=full[p];"
                   "[s1][p]paletteuse=dither=bayer:bayer_scale=3:diff_mode=rectangle",
            "-f", "gif",
        ]
    else:
        writer = mediapy.VideoWriter(path, shape=(h, w), fps=fps, codec="h264", crf=MP4_CRF,
                                     ffmpeg_args=["-movflags", "+faststart"])
    try:
        writer.__enter__()
    except (RuntimeError, OSError) as exc:
        raise _encode_error(path, exc) from None
    n, done = 0, False
    try:
        for frame in frames:  # a failure making a frame propagates as it is
            try:
                writer.add_image(frame)
            except RuntimeError as exc:
                raise _encode_error(path, exc) from None
            n += 1
        done = True
    finally:
        try:
            writer.close()
        except RuntimeError as exc:
            if done:  # else the frame's own error is the one to report
                raise _encode_error(path, exc) from None
    return n


def _encode_error(path: Path, exc: BaseException) -> RenderError:
    first = (str(exc).strip().splitlines() or ["ffmpeg failed"])[0]
    return RenderError(f"out = {Path(path).name!r}: ffmpeg failed: {first}")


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
    fmt = video_format(out)
    jobs = [(out, fmt, fps, size)]
    if gif and fmt == "mp4":
        jobs.append((out.with_suffix(".gif"), "gif", gif_fps, gif_size))
    specs = []
    for path, kind, job_fps, job_size in jobs:
        job_fps = DEFAULT_FPS[kind] if job_fps is None else job_fps
        job_size = check_size(DEFAULT_SIZE[kind] if job_size is None else job_size)
        plan = plan_frames(results, fps=job_fps, slowmo=slowmo, t_end=t_end, labels=labels)
        specs.append((path, plan, job_size))
    if len({p.parent for p, _, _ in specs}) != 1:
        raise ParameterError("out: the MP4 and GIF must share a folder")
    check_out_dir(out.parent, [p.name for p, _, _ in specs], overwrite=overwrite)
    counts: dict[str, int] = {}
    t0 = time.perf_counter()

    def writer(plan: FramePlan, size_px: tuple[int, int], name: str) -> Callable[[Path], None]:
        def write(path: Path) -> None:
            with FrameRenderer(plan, size=size_px, shadows=shadows, extras=extras) as fr:
                counts[name] = encode(path, fr.frames(), size=size_px, fps=plan.fps)
        return write

    check_gl()  # before the output folder is touched
    write_files(out.parent, {p.name: writer(plan, sz, p.name) for p, plan, sz in specs},
                overwrite=overwrite)
    return VideoInfo(
        paths=tuple(p for p, _, _ in specs),
        n_frames=tuple(counts[p.name] for p, _, _ in specs),
        size=tuple(sz for _, _, sz in specs),
        fps=tuple(plan.fps for _, plan, _ in specs),
        render_s=time.perf_counter() - t0,
    )


# ---- the demo's stage -----------------------------------------------------------------

DEMO_VIDEO = "demo_stance.mp4"  # and demo_stance.gif, for the README


def demo_stage(out: Path, *, size: tuple[int, int] = DEFAULT_SIZE["mp4"],
               gif_size: tuple[int, int] = DEFAULT_SIZE["gif"],
               slowmo: float = DEFAULT_SLOWMO) -> list[Path]:
    """``grf-mujoco demo``'s video: 4-DOF vs 5-DOF, default preset, soft sole,
    side by side, as MP4 and as GIF (a few hundred kB)."""
    from grf_mujoco.params import make_params
    from grf_mujoco.engine.stance import simulate

    runs = [simulate(make_params(), model=kind) for kind in ("4dof", "5dof")]
    info = render_video(runs, Path(out) / DEMO_VIDEO, slowmo=slowmo, size=size, gif=True,
                        gif_size=gif_size, overwrite=True)
    for path, n in zip(info.paths, info.n_frames):
        print(f"wrote {path} ({n} frames, {path.stat().st_size / 1024:.0f} kB)")
    return list(info.paths)


# ---- command line -----------------------------------------------------------------


def compare_run(args: argparse.Namespace, what: str) -> tuple[dict, tuple[str, str]]:
    """simulate() keyword arguments of the second run, and the (A, B) caption extras.

    ``what`` is a model (4dof, 5dof), a sole, a preset, ``speed=KMH`` or a
    parameter ``NAME=VALUE`` (units as in ``--set``); all else as the first run.
    """
    from grf_mujoco.cli import simulate_kwargs
    from grf_mujoco.model import KINDS
    from grf_mujoco.params import PARAMETERS, PRESETS, SOLES, make_params, parse_assignment

    if args.model not in KINDS:
        raise ParameterError(f"--compare = {what!r}: needs --model 4dof or 5dof, not an MJCF file")
    base = simulate_kwargs(args)
    overrides = dict(parse_assignment(text) for text in args.set)
    preset, sole, speed = args.preset, args.sole, args.speed
    kwargs = dict(base)
    extras = ("", "")
    if what in KINDS:
        if what == args.model:
            raise ParameterError(f"--compare = {what!r}: the first run already uses this model")
        kwargs["model"] = what
        return kwargs, extras
    if what in PRESETS:
        preset = what
        if sole not in SOLES[preset]:
            raise ParameterError(f"--compare = {what!r}: preset has no sole {sole!r}")
        same = what == args.preset
    elif what in SOLES.get(args.preset, {}):
        sole = what
        same = what == args.sole
    elif "=" in what:
        name, _, value = what.partition("=")
        name = name.strip()
        if name == "speed":
            try:
                speed = float(value)
            except ValueError:
                raise ParameterError(f"--compare = {what!r}: speed must be a number (km/h)") from None
            same = speed == args.speed
            extras = ("" if args.speed is None else f"{args.speed:g} km/h", f"{speed:g} km/h")
        else:
            name, val = parse_assignment(what)
            unit = PARAMETERS[name].unit if name in PARAMETERS else ""
            a_val = base["params"].user_values().get(name) if name in PARAMETERS else None
            same = a_val is not None and math.isclose(a_val, val)
            overrides[name] = val
            extras = ("" if a_val is None else f"{name} = {a_val:g} {unit}", f"{name} = {val:g} {unit}")
    else:
        raise ParameterError(
            f"--compare = {what!r}: give a model (4dof, 5dof), a sole "
            f"({', '.join(SOLES.get(args.preset, {}))}), a preset ({', '.join(PRESETS)}), "
            "speed=KMH or NAME=VALUE"
        )
    if same:
        raise ParameterError(f"--compare = {what!r}: the same as the first run")
    kwargs["params"] = make_params(preset, sole, speed_kmh=speed, overrides=overrides)
    return kwargs, extras


def _cmd_render(args: argparse.Namespace) -> int:
    from grf_mujoco.cli import simulate_kwargs
    from grf_mujoco.engine.stance import simulate

    out = Path(args.out)
    fmt = video_format(out)
    size = parse_size(args.size) if args.size is not None else None
    # refuse bad options and missing GL before spending time simulating
    fps = DEFAULT_FPS[fmt] if args.fps is None else args.fps
    _check_number("fps", fps, "frames/s", upper=MAX_FPS)
    _check_number("slowmo", args.slowmo, "x")
    if args.t_end is not None:
        _check_number("t_end", args.t_end, "s")
        if args.t_end > args.t_max:
            raise ParameterError(f"t_end = {args.t_end:g} s: after t_max = {args.t_max:g} s; "
                                 "raise --t-max or lower --t-end")
    names = [out.name] + ([out.with_suffix(".gif").name] if args.gif and fmt == "mp4" else [])
    check_out_dir(out.parent, names, overwrite=args.overwrite)
    jobs = [simulate_kwargs(args)]
    extras = None
    if args.compare is not None:
        second, extras = compare_run(args, args.compare)
        jobs.append(second)
    probe_gl()
    runs = [simulate(**kwargs) for kwargs in jobs]
    for res in runs:
        print(res.summary())
    info = render_video(runs, out, slowmo=args.slowmo, fps=args.fps, size=size, t_end=args.t_end,
                        gif=args.gif, shadows=args.shadows, overwrite=args.overwrite, extras=extras)
    for path, n, sz, f in zip(info.paths, info.n_frames, info.size, info.fps):
        print(f"wrote {path} ({n} frames, {sz[0]}x{sz[1]}, {f:g} fps, {n / f:.1f} s, "
              f"{path.stat().st_size / 1024:.0f} kB)")
    total = sum(info.n_frames)
    print(f"rendered {total} frames in {info.render_s:.1f} s ({total / info.render_s:.0f} frames/s)")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``grf-mujoco render``."""
    from grf_mujoco.cli import add_simulate_options

    p = sub.add_parser("render", help="render a stance video (MP4 or GIF) off-screen",
                       description="Simulate one stance (or two, --compare) and render it as a "
                                   "slow-motion video: masses, springs, dampers, GRF arrows, "
                                   "contact close-up and the GRF trace with a moving cursor.")
    add_simulate_options(p)
    p.add_argument("--compare", default=None, metavar="WHAT",
                   help="a second run side by side, differing in one thing: a model (4dof, 5dof), "
                        "a sole (soft, hard), a preset, speed=KMH, or NAME=VALUE as in --set")
    p.add_argument("--slowmo", type=float, default=DEFAULT_SLOWMO, metavar="N",
                   help=f"slow-motion factor (default {DEFAULT_SLOWMO:g})")
    p.add_argument("--fps", type=float, default=None, metavar="N",
                   help="video frames per second (default 30; 10 for a .gif)")
    p.add_argument("--size", default=None, metavar="WxH",
                   help="frame size in px, even numbers (default 960x540; 640x360 for a .gif)")
    p.add_argument("--t-end", type=float, default=None, metavar="SECONDS",
                   help="last simulated time shown (default: the stance end)")
    p.add_argument("--gif", action="store_true",
                   help="also write a GIF beside the MP4 (same name, .gif; 10 fps, 640x360)")
    p.add_argument("--shadows", action="store_true",
                   help="MuJoCo shadows and reflections (several times slower)")
    p.add_argument("--out", type=Path, default=Path("grf_output") / "stance.mp4", metavar="FILE",
                   help="the video, .mp4 or .gif (default grf_output/stance.mp4)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing file")
    p.set_defaults(func=_cmd_render)
