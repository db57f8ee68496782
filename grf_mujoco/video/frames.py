"""Which state each frame of a stance video shows: the frame times and the
states and GRFs interpolated at them from the run's own result.

Nothing is simulated again: the state at a frame's time is interpolated
linearly between the result's samples (dt = 0.1 ms against ~1.7 ms between
frames at the defaults).  When compared runs end at different times (a
liftoff), the one that ended keeps its last state and has no GRF.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from grf_mujoco.checks import check_number
from grf_mujoco.errors import ParameterError
from grf_mujoco.result import StanceResult
from grf_mujoco.video.layout import short_label

DEFAULT_SLOWMO = 20.0  # a ~0.3 s stance becomes ~6 s
DEFAULT_FPS = {"mp4": 30.0, "gif": 10.0}
MAX_FPS = 240.0
MAX_FRAMES = 20_000  # bounds the time and disk a render can take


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


def interpolate(t: np.ndarray, ts: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Linear interpolation of values (n,) or (n, k) sampled at ts (n,) at times
    t (m,), held beyond the ends; shape (m,) or (m, k)."""
    if values.ndim == 1:
        return np.interp(t, ts, values)
    return np.stack([np.interp(t, ts, values[:, j]) for j in range(values.shape[1])], axis=1)


def check_t_end(t_end: float, last: float) -> float:
    """``t_end`` (s) if it is > 0 and not after ``last``, the last simulated time (s)."""
    t_end = check_number("t_end", t_end, "s")
    if t_end > last + 1e-12:
        raise ParameterError(
            f"t_end = {t_end:g} s: after the last simulated time ({last:g} s); "
            "raise --t-max or lower --t-end"
        )
    return t_end


def frame_times(*, fps: float, slowmo: float, t_end: float) -> np.ndarray:
    """t[k] = k / (fps · slowmo) up to ``t_end`` (s), shape (n_frames,)."""
    step = 1.0 / (fps * slowmo)
    n = int(math.floor(t_end / step + 1e-9)) + 1
    if n > MAX_FRAMES:
        raise ParameterError(
            f"slowmo = {slowmo:g}, fps = {fps:g}: {n} frames exceed {MAX_FRAMES}; "
            "lower --slowmo, --fps or --t-end"
        )
    return np.arange(n) * step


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
    results = as_runs(results)
    fps = check_number("fps", fps, "frames/s", upper=MAX_FPS)
    slowmo = check_number("slowmo", slowmo, "x")
    last = max(float(r.t[-1]) for r in results)
    if t_end is None:
        ends = [r.metrics.stance_end_t_s for r in results]
        t_end = last if None in ends else min(max(ends), last)  # no stance end: the whole run
    t_end = check_t_end(t_end, last)
    t = frame_times(fps=fps, slowmo=slowmo, t_end=t_end)
    ended = np.stack([t > r.t[-1] + 1e-12 for r in results])

    def sampled(i: int, values: np.ndarray) -> np.ndarray:
        return np.where(ended[i], np.nan, np.interp(t, results[i].t, values))

    labels = tuple(labels) if labels is not None else tuple(short_label(r) for r in results)
    if len(labels) != len(results):
        raise ParameterError(f"labels: {len(labels)} given for {len(results)} runs")
    return FramePlan(
        t=t,
        q=tuple(interpolate(t, r.t, np.asarray(r.q, float)) for r in results),
        grf_bw=np.stack([sampled(i, r.grf_bw) for i, r in enumerate(results)]),
        grf_x_bw=tuple(
            None if r.grf_x_bw is None else sampled(i, r.grf_x_bw) for i, r in enumerate(results)
        ),
        ended=ended,
        results=results,
        labels=labels,
        fps=fps,
        slowmo=slowmo,
        t_end=float(t_end),
    )


def as_runs(results: StanceResult | Sequence[StanceResult]) -> tuple[StanceResult, ...]:
    """One or two runs as a tuple; a ParameterError for anything else."""
    runs = (results,) if isinstance(results, StanceResult) else tuple(results)
    if not 1 <= len(runs) <= 2 or not all(isinstance(r, StanceResult) for r in runs):
        raise ParameterError(f"results: give one or two StanceResult objects, not {len(runs)}")
    return runs
