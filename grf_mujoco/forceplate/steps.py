"""Finding the stance phases of a force record: a threshold with hysteresis.

A stance is a run of samples above ``off_n`` that reaches ``on_n`` somewhere
(hysteresis: noise around one level neither starts a stance nor splits
one).  Then, in this order:

1. runs separated by at most ``max_gap_s`` below ``off_n`` are one stance
   (records zeroed at low force have isolated 0 N samples on the edges);
2. a run touching the first or last sample is a **partial** step (the
   recording cut it) and is rejected;
3. a run shorter than ``min_stance_s`` (a blip) or longer than
   ``max_stance_s`` is rejected;
4. a run whose duration is off the median of the rest by more than
   ``duration_tolerance`` (relative) is rejected: two stances read as one
   (no flight between them: a **double-counted** step) lasts about twice the
   median, a stance split by a dropout about half.

Touchdown is where the force first rises through ``on_n``, interpolated
between samples: a level the noise of a plate at rest does not reach, and
the same level (in BW) the fit finds the model's touchdown at.  Liftoff is
where it last falls through ``on_n`` within the stance, interpolated the same
way, so that threshold noise in the middle of a stance does not move it.
Each kept stance keeps its number among all the runs, rejected ones
included, so that :mod:`.timing` can tell two consecutive stances from two
with a rejected run (a missing or wrong step) between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from grf_mujoco.checks import check_number
from grf_mujoco.errors import ParameterError

DEFAULT_ON_N = 50.0
DEFAULT_OFF_N = 20.0
DEFAULT_MAX_GAP_S = 0.010  # 3 samples at 300 Hz: far shorter than any flight phase
DEFAULT_MIN_STANCE_S = 0.10  # a running stance lasts ~0.15-0.35 s
DEFAULT_MAX_STANCE_S = 0.60
DEFAULT_DURATION_TOLERANCE = 0.25


@dataclass(frozen=True)
class Detection:
    """How :func:`detect_steps` should find stances (the defaults above)."""

    on_n: float = DEFAULT_ON_N
    off_n: float = DEFAULT_OFF_N
    max_gap_s: float = DEFAULT_MAX_GAP_S
    min_stance_s: float = DEFAULT_MIN_STANCE_S
    max_stance_s: float = DEFAULT_MAX_STANCE_S
    duration_tolerance: float = DEFAULT_DURATION_TOLERANCE

    def __post_init__(self) -> None:
        check_number("on_n", self.on_n, "N")
        check_number("off_n", self.off_n, "N")
        if self.off_n > self.on_n:
            raise ParameterError(
                f"off_n = {self.off_n:g} N: must be <= on_n = {self.on_n:g} N "
                "(the hysteresis' lower level)"
            )
        if isinstance(self.max_gap_s, bool) or not (
            isinstance(self.max_gap_s, (int, float)) and 0 <= self.max_gap_s < math.inf
        ):
            raise ParameterError(f"max_gap_s = {self.max_gap_s!r} s: must be >= 0")
        check_number("min_stance_s", self.min_stance_s, "s")
        check_number("max_stance_s", self.max_stance_s, "s")
        if self.max_stance_s <= self.min_stance_s:
            raise ParameterError(
                f"max_stance_s = {self.max_stance_s:g} s: must exceed "
                f"min_stance_s = {self.min_stance_s:g} s"
            )
        check_number("duration_tolerance", self.duration_tolerance)


@dataclass(frozen=True)
class Steps:
    """The stances of one record.

    Attributes:
      bounds: (start, stop) sample indices of each kept stance (stop
        exclusive; the samples above ``off_n``), int array of shape (k, 2).
      touchdown_s: each kept stance's touchdown time (s) in the record, shape (k,).
      rejected: reason ("partial", "too short", "too long", "off the
        median") -> how many runs it rejected.
      liftoff_s: each kept stance's liftoff time (s) in the record, shape (k,).
      run_index: each kept stance's number among all the runs (rejected
        ones included), int array of shape (k,).
    """

    bounds: np.ndarray
    touchdown_s: np.ndarray
    rejected: dict[str, int] = field(default_factory=dict)
    liftoff_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    run_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    def __len__(self) -> int:
        return int(self.bounds.shape[0])


def _runs(y: np.ndarray, det: Detection, rate_hz: float) -> list[list[int]]:
    """Runs above off_n, merged over short gaps, that reach on_n: [start, stop) each."""
    above = np.concatenate([[False], y > det.off_n, [False]])
    edges = np.diff(above.astype(np.int8))
    max_gap = int(math.floor(det.max_gap_s * rate_hz + 1e-9))
    runs: list[list[int]] = []
    for s, e in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
        if runs and s - runs[-1][1] <= max_gap:
            runs[-1][1] = int(e)
        else:
            runs.append([int(s), int(e)])
    return [r for r in runs if np.any(y[r[0] : r[1]] >= det.on_n)]


def _touchdown(y: np.ndarray, start: int, level: float, rate_hz: float) -> float:
    """The first rise through ``level`` at or after ``start``, interpolated (s)."""
    i = start + int(np.argmax(y[start:] >= level))
    if i == 0:
        return 0.0
    y0, y1 = y[i - 1], y[i]
    frac = 1.0 if y1 == y0 else float(np.clip((level - y0) / (y1 - y0), 0.0, 1.0))
    return (i - 1 + frac) / rate_hz


def _liftoff(y: np.ndarray, start: int, stop: int, level: float, rate_hz: float) -> float:
    """The last fall through ``level`` within [start, stop), interpolated (s)."""
    i = start + int(np.flatnonzero(y[start:stop] >= level)[-1])  # the last sample at or above level
    y0, y1 = y[i], (y[i + 1] if i + 1 < len(y) else 0.0)
    frac = 0.0 if y0 == y1 else float(np.clip((y0 - level) / (y0 - y1), 0.0, 1.0))
    return (i + frac) / rate_hz


def detect_steps(
    force_n: np.ndarray, *, rate_hz: float, detection: Detection | None = None
) -> Steps:
    """The stance phases of a vertical force record (module text: the rules).

    Args:
      force_n: vertical force (N), shape (n,).
      rate_hz: sampling rate (Hz).
      detection: the levels and limits (default :class:`Detection`).
    """
    det = Detection() if detection is None else detection
    rate_hz = check_number("rate", rate_hz, "Hz")
    y = np.asarray(force_n, dtype=float)
    if y.ndim != 1:
        raise ParameterError(f"force_n: shape {y.shape}; expected one dimension (n,)")
    if not np.all(np.isfinite(y)):
        raise ParameterError("force_n: contains non-finite values")
    rejected = {"partial": 0, "too short": 0, "too long": 0, "off the median": 0}
    kept = []  # (start, stop, run number)
    for n, (s, e) in enumerate(_runs(y, det, rate_hz)):
        duration = (e - s) / rate_hz
        reason = (
            "partial"
            if s == 0 or e == len(y)
            else "too short"
            if duration < det.min_stance_s
            else "too long"
            if duration > det.max_stance_s
            else None
        )
        if reason:
            rejected[reason] += 1
        else:
            kept.append((s, e, n))
    if kept:
        durations = np.array([e - s for s, e, _ in kept], dtype=float)
        ok = np.abs(durations / np.median(durations) - 1.0) <= det.duration_tolerance
        rejected["off the median"] = int(np.sum(~ok))
        kept = [k for k, good in zip(kept, ok) if good]
    table = np.array(kept, dtype=int).reshape(-1, 3)
    bounds = table[:, :2]
    touchdown = np.array([_touchdown(y, s, det.on_n, rate_hz) for s, _ in bounds])
    liftoff = np.array([_liftoff(y, s, e, det.on_n, rate_hz) for s, e in bounds])
    return Steps(
        bounds=bounds,
        touchdown_s=touchdown,
        rejected={k: v for k, v in rejected.items() if v},
        liftoff_s=liftoff,
        run_index=table[:, 2],
    )
