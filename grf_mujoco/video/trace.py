"""The 2D parts of a stance video: the GRF trace with its cursor, and text.

The trace is drawn once per video with matplotlib (curves, peaks, axes) into
an RGB background; each frame only adds the cursor and its dots, computed
from the axes' own data-to-pixel transform, so a frame costs a copy and a
few lines instead of a matplotlib draw.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import ImageFont

from grf_mujoco.result import StanceResult

RUN_COLORS = ("#1f77b4", "#d95f02")  # run A, run B (also their captions and insets)
CURSOR_RGB = (40, 40, 40)
#: what the 5-DOF model's horizontal GRF is, in a line (the video's legend says why)
HORIZONTAL_CAVEAT = (
    "horizontal GRF (5-DOF mechanism; not measured running's braking-then-propulsive pattern)"
)
#: the trace's legend entry of the dashed curves, short: the video's legend has the caveat
HORIZONTAL_LABEL = "horizontal GRF\n(5-DOF mechanism)"


def hex_rgb(color: str) -> tuple[int, int, int]:
    color = color.lstrip("#")
    return tuple(int(color[i : i + 2], 16) for i in (0, 2, 4))  # type: ignore[return-value]


@lru_cache(maxsize=32)
def font(size: int, *, bold: bool = False) -> ImageFont.FreeTypeFont:
    """DejaVu Sans from matplotlib's own data, so no system font is needed."""
    name = "DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf"
    path = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / name
    return ImageFont.truetype(str(path), max(6, int(size)))


@dataclass(frozen=True)
class Curve:
    """One curve drawn in the trace: label, t (s), values (BW), shapes (n,)."""

    label: str
    t: np.ndarray
    values: np.ndarray
    color: str
    dashed: bool


@dataclass(frozen=True)
class Cursor:
    """What a frame's cursor shows: x (px) of time t, and one dot per vertical curve.

    ``dots`` are (column, row) px in the trace panel, shape (n_runs, 2);
    ``values`` the vertical GRF (BW) they mark, shape (n_runs,).
    """

    t: float
    x: float
    dots: np.ndarray
    values: np.ndarray


class TracePanel:
    """GRF vs time of the runs, peaks marked, as a (height, width, 3) background.

    Args:
      results: the runs (one or two), drawn in :data:`RUN_COLORS`.
      labels: their legend labels.
      t_end: right end of the time axis (s).
      size: (width, height) in px.
    """

    def __init__(
        self,
        results: Sequence[StanceResult],
        labels: Sequence[str],
        *,
        t_end: float,
        size: tuple[int, int],
    ) -> None:
        width, height = size
        dpi = 100.0
        fs = max(6.0, height / 30.0)  # points
        # constrained layout fits the tick labels and titles whatever the panel's shape
        fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi, layout="constrained")
        layout = fig.get_layout_engine()  # constrained: its set() takes the pads
        layout.set(w_pad=2 / dpi, h_pad=2 / dpi)  # type: ignore[union-attr,call-arg]
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        annotate = len(results) == 1  # two runs' labels collide: their values go in the text
        self.curves: list[Curve] = []
        horizontal = any(r.grf_x_bw is not None for r in results)
        lo, hi = 0.0, 0.0
        for i, (res, label) in enumerate(zip(results, labels)):
            color = RUN_COLORS[i % len(RUN_COLORS)]
            keep = res.t <= t_end + 1e-12
            ax.plot(res.t[keep] * 1e3, res.grf_bw[keep], color=color, lw=1.8, label=label)
            self.curves.append(Curve(label, res.t, res.grf_bw, color, False))
            hi = max(hi, float(np.max(res.grf_bw[keep])))
            if res.grf_x_bw is not None:
                ax.plot(res.t[keep] * 1e3, res.grf_x_bw[keep], color=color, lw=1.0, ls="--")
                self.curves.append(Curve(label + " (horizontal)", res.t, res.grf_x_bw, color, True))
                lo = min(lo, float(np.min(res.grf_x_bw[keep])))
                hi = max(hi, float(np.max(res.grf_x_bw[keep])))
            self._mark_peaks(ax, res, color, fs, t_end, annotate=annotate)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_xlim(0.0, t_end * 1e3)
        ax.set_ylim(min(lo * 1.15, -0.1), hi * 1.22 + 0.05)
        ax.set_xlabel("time since touchdown (ms)", fontsize=fs)
        if horizontal:
            ax.plot([], [], color="0.4", lw=1.0, ls="--", label=HORIZONTAL_LABEL)
        if not annotate:
            ax.plot([], [], "v", color="0.5", mec="k", mew=0.6, ms=fs * 0.7, label="impact peak")
            ax.plot([], [], "D", color="0.5", mec="k", mew=0.6, ms=fs * 0.55, label="active peak")
        ax.set_ylabel("GRF (BW)" if horizontal else "vertical GRF (BW)", fontsize=fs)
        ax.tick_params(labelsize=fs * 0.9)
        ax.grid(alpha=0.3)
        legend = ax.legend(fontsize=fs * 0.8, loc="best", framealpha=0.8)
        self.legend_labels = [text.get_text() for text in legend.get_texts()]
        fig.canvas.draw()
        self.image = np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
        self.size = (width, height)
        # data -> px is affine on linear axes: keep it, and drop the figure
        (x0, y0), (x1, y1) = ax.transData.transform([(0.0, 0.0), (1.0, 1.0)])
        self._ax = (x0, x1 - x0, y0, y1 - y0)
        bbox = ax.get_window_extent()
        self.axes_rows = (height - bbox.y1, height - bbox.y0)  # top, bottom row of the axes
        self._n_vertical = len(results)

    @staticmethod
    def _mark_peaks(
        ax, res: StanceResult, color: str, fs: float, t_end: float, *, annotate: bool
    ) -> None:
        m = res.metrics
        for name, value, t, marker in (
            ("impact", m.impact_peak_bw, m.impact_peak_t_s, "v"),
            ("active", m.active_peak_bw, m.active_peak_t_s, "D"),
        ):
            if value is None or t is None or t > t_end:
                continue
            ax.plot(
                t * 1e3,
                value,
                marker,
                color=color,
                ms=fs * (0.7 if marker == "v" else 0.55),
                mec="k",
                mew=0.6,
            )
            if annotate:
                ax.annotate(
                    f"{name} {value:.2f}",
                    (t * 1e3, value),
                    xytext=(0, fs * 0.6),
                    textcoords="offset points",
                    ha="center",
                    fontsize=fs * 0.8,
                    color=color,
                )

    def to_px(self, t: float | np.ndarray, value: float | np.ndarray) -> np.ndarray:
        """(column, row) px in the panel of data (t in s, value in BW), shape (..., 2)."""
        x0, sx, y0, sy = self._ax
        col = x0 + np.asarray(t, float) * 1e3 * sx
        row = self.size[1] - (y0 + np.asarray(value, float) * sy)
        return np.stack(np.broadcast_arrays(col, row), axis=-1)

    def from_px(self, col: float) -> float:
        """Time (s) at a pixel column: the inverse of :meth:`to_px` along x."""
        x0, sx, _, _ = self._ax
        return (col - x0) / sx / 1e3

    def cursor(self, t: float, values: np.ndarray) -> Cursor:
        """The cursor at time t (s) marking the vertical GRF ``values`` (BW), shape (n_runs,)."""
        values = np.asarray(values, float)
        dots = self.to_px(np.full(len(values), t), values)
        return Cursor(t=t, x=float(self.to_px(t, 0.0)[0]), dots=dots, values=values)


def wrap(text: str, fnt: ImageFont.FreeTypeFont, width: float) -> list[str]:
    """Greedy word wrap of ``text`` to lines no wider than ``width`` px."""
    lines: list[str] = []
    for para in text.split("\n"):
        line = ""
        for word in para.split(" "):
            trial = word if not line else f"{line} {word}"
            if line and fnt.getlength(trial) > width:
                lines.append(line)
                line = word
            else:
                line = trial
        lines.append(line)
    return lines
