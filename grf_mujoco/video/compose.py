"""Whole frames of a stance video: :class:`FrameRenderer` puts together, for
each frame of a :class:`~grf_mujoco.video.frames.FramePlan`, the 3D panels
(:mod:`~grf_mujoco.video.scene`), the contact close-ups, the GRF trace with
its cursor (:mod:`~grf_mujoco.video.trace`) and the captions and legend
(:mod:`~grf_mujoco.video.layout`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator, Sequence

import numpy as np
from PIL import Image, ImageDraw

from grf_mujoco.result import StanceResult
from grf_mujoco.video.drawn import View, drawn_fx, drawn_points, mass_radius
from grf_mujoco.video.frames import FramePlan
from grf_mujoco.video.gl import RenderError, check_gl, gl_backend, gl_error
from grf_mujoco.video.layout import (
    DEFAULT_SIZE,
    Box,
    Layout,
    caption_lines,
    check_size,
    legend_lines,
    peaks_text,
)
from grf_mujoco.video.scene import (
    ARROW_M_PER_BW,
    ARROW_X,
    ARROW_Y,
    ELEVATION_DEG,
    FOOT_X,
    INSET_CENTER,
    INSET_HEIGHT,
    StanceScene,
)
from grf_mujoco.video.trace import CURSOR_RGB, RUN_COLORS, Cursor, TracePanel, font, hex_rgb, wrap

BACKGROUND = (250, 250, 252)


def frame_view(plan: FramePlan, layout: Layout) -> View:
    """One orthographic view for all runs, fitting every drawn thing of every frame.

    Compared runs share it, so their panels have the same scale and ground line.
    """
    el = math.radians(ELEVATION_DEG)
    up_y, up_z = -math.sin(el), math.cos(el)
    xs, ys = [], []  # image-plane coordinates (m) of everything drawn
    for res, q, fz, fx in zip(plan.results, plan.q, plan.grf_bw, plan.grf_x_bw):
        fz = np.nan_to_num(fz)  # NaN after a run's end: no arrow there
        shown_fx = None if fx is None else drawn_fx(fz, np.nan_to_num(fx))
        pts = drawn_points(res, q)
        radius = {name: mass_radius(getattr(res.params, name)) for name in ("m2", "m3", "m4")}
        for name, r in radius.items():
            xs += [pts[name][:, 0] - r - 0.02, pts[name][:, 0] + r + 0.02]
            ys += [pts[name][:, 1] * up_z - r, pts[name][:, 1] * up_z + r + 0.02]
        xs += [np.array([FOOT_X[0] - 0.05, FOOT_X[1] + 0.02])]
        if shown_fx is not None:
            xs += [ARROW_X + np.minimum(shown_fx, 0.0) * ARROW_M_PER_BW - 0.03]
        ys += [np.array([0.6 * -up_y])]  # a strip of floor in front of the foot
        ys += [ARROW_Y * up_y + fz * ARROW_M_PER_BW * up_z]
    xs_all, ys_all = (
        np.concatenate([np.ravel(x) for x in xs]),
        np.concatenate([np.ravel(y) for y in ys]),
    )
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


def make_scene(res: StanceResult, box: Box, inset: Box, view: View, shadows: bool) -> StanceScene:
    """The :class:`StanceScene` of one run; any GL failure becomes a one-line RenderError."""
    backend = gl_backend()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # glfw reports its failure as warnings, then we raise
            return StanceScene(
                res, size=(box.w, box.h), inset_size=inset.w, view=view, shadows=shadows
            )
    except RenderError:
        raise
    except Exception as exc:  # noqa: BLE001 - any GL failure becomes one line
        raise gl_error(backend, exc) from None


def frame_layout(plan: FramePlan, size: tuple[int, int]) -> tuple[Layout, list[str]]:
    """The frame's layout and the legend's wrapped lines; a legend box under the
    scenes (two runs) gets the rows its lines need."""
    n_runs = len(plan.results)
    layout = Layout.make(n_runs, size)
    lines = legend_lines(
        (layout.legend or layout.text).w,
        font(int(layout.font_px * 0.82)),
        two_columns=layout.legend is not None,
        horizontal=any(r.grf_x_bw is not None for r in plan.results),
    )
    if layout.legend is not None:  # rows of 0.98 font px each, as _draw_legend spaces them
        layout = Layout.make(n_runs, size, legend_rows=max(4.2, 0.98 * (len(lines) - 1) + 1.1))
    return layout, lines


class FrameRenderer:
    """Renders the frames of a plan; use as a context manager (it holds GL contexts).

    Args:
      plan: from :func:`~grf_mujoco.video.frames.plan_frames`.
      size: (width, height) of the frames in px.
      shadows: MuJoCo shadows and reflections (off by default: ~6x slower
        with software OpenGL).
      extras: per run, an extra caption item (e.g. the compared parameter).

    Raises:
      RenderError: no off-screen OpenGL context can be created.
    """

    def __init__(
        self,
        plan: FramePlan,
        *,
        size: tuple[int, int] = DEFAULT_SIZE["mp4"],
        shadows: bool = False,
        extras: Sequence[str] | None = None,
    ) -> None:
        self.plan = plan
        self.size = check_size(size)
        self.layout, self.legend = frame_layout(plan, self.size)
        self.view = frame_view(plan, self.layout)
        self.extras = tuple(extras) if extras is not None else ("",) * len(plan.results)
        check_gl()
        self.scenes: list[StanceScene] = []
        try:
            for res, box, inset in zip(plan.results, self.layout.scenes, self.layout.insets):
                self.scenes.append(make_scene(res, box, inset, self.view, shadows))
        except BaseException:
            self.close()
            raise
        self.trace = TracePanel(
            plan.results,
            plan.labels,
            t_end=plan.t_end,
            size=(self.layout.trace.w, self.layout.trace.h),
        )
        self._buffers = [np.empty((b.h, b.w, 3), np.uint8) for b in self.layout.scenes]
        self._inset_buffers = [np.empty((b.h, b.w, 3), np.uint8) for b in self.layout.insets]
        self.inset_zoom = (self.layout.insets[0].h / INSET_HEIGHT) / (
            self.layout.scenes[0].h / self.view.height
        )

    def __enter__(self) -> FrameRenderer:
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

    def render_main(self, i: int, k: int) -> np.ndarray:
        """Run i's main view of frame k, shape (height, width, 3) of its scene box:
        a buffer reused by the next call."""
        plan = self.plan
        fz = float(plan.grf_bw[i, k])
        run_x = plan.grf_x_bw[i]
        fx = None if run_x is None else float(run_x[k])
        if plan.ended[i, k]:  # no data after the run's end: no arrows
            fz, fx = 0.0, None
        self.scenes[i].render_main(plan.q[i][k], fz, fx, self._buffers[i])
        return self._buffers[i]

    def frame(self, k: int) -> np.ndarray:
        """Frame k as RGB, shape (height, width, 3), uint8."""
        plan, lay = self.plan, self.layout
        w, h = self.size
        img = np.empty((h, w, 3), np.uint8)
        img[:] = BACKGROUND
        for i, scene in enumerate(self.scenes):
            img[lay.scenes[i].slices] = self.render_main(i, k)
            scene.render_inset(plan.q[i][k], self._inset_buffers[i])
            img[lay.insets[i].slices] = self._inset_buffers[i]
        img[lay.trace.slices] = self.trace.image
        pil = Image.fromarray(img)
        draw = ImageDraw.Draw(pil)
        self._draw_cursor(draw, self.cursor(k))
        for i in range(len(self.scenes)):
            self._draw_caption(draw, i, k)
            self._draw_inset_text(draw, i, k)
        self._draw_text(draw, k)
        return np.asarray(pil)

    def frames(self) -> Iterator[np.ndarray]:
        """Every frame of the plan in order, each as :meth:`frame` gives it."""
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
            draw.ellipse(
                [cx - r, cy - r, cx + r, cy + r], fill=hex_rgb(RUN_COLORS[i]), outline=(0, 0, 0)
            )

    def _draw_caption(self, draw: ImageDraw.ImageDraw, i: int, k: int) -> None:
        """Run i's title, details, mass labels and end notice in its scene box."""
        lay, plan = self.layout, self.plan
        box, res = lay.scenes[i], plan.results[i]
        fp = lay.font_px
        title, details = caption_lines(res, self.extras[i])
        draw.rectangle(
            [box.x + 4, box.y + 6, box.x + 4 + fp // 2, box.y + 6 + int(fp * 1.3)],
            fill=hex_rgb(RUN_COLORS[i]),
        )
        draw.text(
            (box.x + 8 + fp // 2 + 2, box.y + 5),
            title,
            fill=(20, 20, 20),
            font=font(int(fp * 1.15), bold=True),
        )
        y = box.y + 6 + int(fp * 1.5)
        for line in wrap(details, font(int(fp * 0.9)), box.w - 12)[:2]:
            draw.text((box.x + 6, y), line, fill=(60, 60, 60), font=font(int(fp * 0.9)))
            y += int(fp * 1.05)
        # mass labels on the drawn masses (white, outlined: legible on any colour)
        pts = drawn_points(res, plan.q[i][k : k + 1])
        label_font = font(int(fp * 0.8), bold=True)
        for name, text in (("m4", "m4"), ("m3", "m3"), ("m2", "m2"), ("foot", "m1")):
            x, z = pts[name][0]
            if name == "foot":
                x, z = x + 0.7 * FOOT_X[1], z + 0.025  # on the toe: the hinge is at x = 0
            col, row = self.view.project(np.array([x, 0.0, z]), box.w, box.h)
            draw.text(
                (box.x + col, box.y + row),
                text,
                fill=(255, 255, 255),
                font=label_font,
                anchor="mm",
                stroke_width=max(1, fp // 10),
                stroke_fill=(40, 40, 40),
            )
        if plan.ended[i, k]:
            draw.text(
                (box.x + 6, box.y + lay.caption_h + fp // 2),
                f"run ended at {res.t[-1] * 1e3:.0f} ms "
                f"({'liftoff' if res.liftoff else 't_max'}): last state held",
                fill=(170, 0, 0),
                font=font(int(fp * 0.85)),
            )

    def _draw_inset_text(self, draw: ImageDraw.ImageDraw, i: int, k: int) -> None:
        """Run i's close-up: border, zoom, depth; and where it looks in the main view."""
        lay = self.layout
        box, ib = lay.scenes[i], lay.insets[i]
        color = hex_rgb(RUN_COLORS[i])
        small = font(int(lay.font_px * 0.85))
        draw.rectangle([ib.x, ib.y, ib.x + ib.w - 1, ib.y + ib.h - 1], outline=color, width=2)
        x1_mm = float(self.plan.q[i][k, 0]) * 1e3
        draw.text(
            (ib.x + 4, ib.y + 3), f"contact ×{self.inset_zoom:.0f}", fill=(20, 20, 20), font=small
        )
        draw.text(
            (ib.x + 4, ib.y + ib.h - 4),
            f"x1 = {x1_mm:+.1f} mm",
            fill=(20, 20, 20),
            font=small,
            anchor="ld",
        )
        half = INSET_HEIGHT / 2.0
        corners = self.view.project(
            np.array(
                [
                    [INSET_CENTER[0] - half, 0.0, INSET_CENTER[1] + half],
                    [INSET_CENTER[0] + half, 0.0, INSET_CENTER[1] - half],
                ]
            ),
            box.w,
            box.h,
        )
        (c0, r0), (c1, r1) = corners
        draw.rectangle([box.x + c0, box.y + r0, box.x + c1, box.y + r1], outline=color, width=1)

    def _draw_text(self, draw: ImageDraw.ImageDraw, k: int) -> None:
        """The time, slow-motion factor, each run's GRF now, and the legend."""
        lay, plan = self.layout, self.plan
        tb, fp = lay.text, lay.font_px
        y = tb.y
        draw.text(
            (tb.x, y),
            f"t = {plan.t[k] * 1e3:.1f} ms",
            fill=(10, 10, 10),
            font=font(int(fp * 1.4), bold=True),
        )
        draw.text(
            (tb.x + tb.w, y + int(fp * 0.3)),
            f"slow motion ×{plan.slowmo:g}",
            fill=(60, 60, 60),
            font=font(fp),
            anchor="ra",
        )
        y += int(fp * 1.9)
        for i in range(len(plan.results)):
            fz = plan.grf_bw[i, k]
            fx = plan.grf_x_bw[i]
            value = f"{plan.labels[i]}: Fz {fz:.2f} BW" + (
                "" if fx is None else f", Fx {fx[k]:+.2f} BW"
            )
            if plan.ended[i, k]:
                value = f"{plan.labels[i]}: ended at {plan.results[i].t[-1] * 1e3:.0f} ms"
            draw.text((tb.x, y), value, fill=hex_rgb(RUN_COLORS[i]), font=font(fp, bold=True))
            y += int(fp * 1.2)
            if len(plan.results) > 1:  # the trace has no room to label both runs' peaks
                draw.text(
                    (tb.x + fp, y),
                    peaks_text(plan.results[i]),
                    fill=hex_rgb(RUN_COLORS[i]),
                    font=font(int(fp * 0.85)),
                )
                y += int(fp * 1.15)
        self._draw_legend(draw, y + int(fp * 0.2))

    def _draw_legend(self, draw: ImageDraw.ImageDraw, y: int) -> None:
        """The drawing conventions: in the legend box, or in the text box from row y."""
        lay, fp = self.layout, self.layout.font_px
        tb = lay.text
        box = lay.legend or Box(tb.x, y, tb.w, tb.y + tb.h - y)
        if lay.legend is not None:
            draw.rectangle([box.x, box.y, box.x + box.w, box.y + box.h], fill=BACKGROUND)
        y = box.y
        for line in self.legend:
            if y + fp > box.y + box.h + 2:
                break
            draw.text((box.x, y), line, fill=(70, 70, 70), font=font(int(fp * 0.82)))
            y += int(fp * 0.98)
