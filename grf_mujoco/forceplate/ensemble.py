"""The stances of one or more records in body weights, on an absolute time base.

Unlike :func:`grf_mujoco.study.measured.stance_ensemble` (time-normalised,
for figures), the curves here keep their own duration, because stance time
is an outcome the model must reproduce: each stance is put on a common time
base from its touchdown (``Steps.touchdown_s``, t = 0), its samples from the
last one below ``off_n`` before it to the first one below ``off_n`` after it,
and zero after that (the foot is in the air).  The mean ± SD are taken over
the stances at each time.  Several records (trials) pool their stances;
records at different rates are put on the finest one's time base.

Body weight is ``mass_kg`` × g with the models' g (BW = m·g, as the models
define it).  A stance's duration runs from the rise through ``on_n`` to the
last fall through it (interpolated), so that threshold noise does not move it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from grf_mujoco.checks import check_positive
from grf_mujoco.errors import ParameterError
from grf_mujoco.forceplate.peaks import StepPeaks, step_peaks
from grf_mujoco.forceplate.readers import G, Recording
from grf_mujoco.io import tables
from grf_mujoco.forceplate.steps import Detection, Steps, detect_steps


@dataclass(frozen=True)
class StanceSet:
    """Measured stances, in BW, from touchdown.

    Attributes:
      t_s: the common time base (s), t_s[0] = 0 at touchdown, shape (p,).
      curves_bw: each stance on ``t_s`` (zero after its end), shape (k, p).
      stance_s: each stance's duration (s), shape (k,).
      peaks: each stance's impact and active peak (measured definitions).
      bw_n: the body weight divided by (N).
      mass_kg: the runner's mass.
      sources: the records' names; per_source: stances kept from each.
      rejected: reason -> runs rejected, over all records.
      on_bw: the touchdown level ``on_n`` in BW (the model is aligned on it).
      speed_ms: the running speed the records' names state (all the same), else None.
    """

    t_s: np.ndarray
    curves_bw: np.ndarray
    stance_s: np.ndarray
    peaks: tuple[StepPeaks, ...]
    bw_n: float
    mass_kg: float
    sources: tuple[str, ...]
    per_source: tuple[int, ...]
    rejected: dict[str, int]
    on_bw: float
    speed_ms: float | None = None

    @property
    def n_steps(self) -> int:
        return int(self.curves_bw.shape[0])

    @property
    def mean_bw(self) -> np.ndarray:
        """Mean curve, shape (p,)."""
        return self.curves_bw.mean(axis=0)

    @property
    def sd_bw(self) -> np.ndarray:
        """SD over the stances (ddof = 1; zeros for one stance), shape (p,)."""
        return self.curves_bw.std(axis=0, ddof=1) if self.n_steps > 1 else np.zeros_like(self.t_s)

    @property
    def mean_stance_s(self) -> float:
        return float(self.stance_s.mean())

    def mean_peaks(self) -> StepPeaks:
        """Impact and active peak of the mean curve (up to the mean stance's end)."""
        end = int(np.searchsorted(self.t_s, self.mean_stance_s, side="right"))
        return step_peaks(self.t_s[:end], self.mean_bw[:end])

    def peak_summary(self, name: str) -> tuple[float | None, float | None, int]:
        """(median, SD, count) of one :class:`StepPeaks` field over the stances that have it."""
        values = np.array([getattr(m, name) for m in self.peaks if getattr(m, name) is not None])
        if values.size == 0:
            return None, None, 0
        sd = float(values.std(ddof=1)) if values.size > 1 else None
        return float(np.median(values)), sd, int(values.size)

    def csv_text(self) -> str:
        """t_s, mean_bw, sd_bw, one row per time (exact floats)."""
        columns = ("t_s", "mean_bw", "sd_bw")
        rows = [dict(zip(columns, map(float, r))) for r in zip(self.t_s, self.mean_bw, self.sd_bw)]
        return tables.csv_text(columns, rows)


def _stance_duration(y: np.ndarray, s: int, e: int, level: float, touchdown_s: float,
                     rate_hz: float) -> float:
    """From touchdown to the last fall through ``level`` within [s, e) (s)."""
    i = s + int(np.flatnonzero(y[s:e] >= level)[-1])  # the last sample at or above level
    y0, y1 = y[i], (y[i + 1] if i + 1 < len(y) else 0.0)
    frac = 0.0 if y0 == y1 else float(np.clip((y0 - level) / (y0 - y1), 0.0, 1.0))
    return (i + frac) / rate_hz - touchdown_s


def _cut(rec: Recording, steps: Steps, det: Detection, bw_n: float):
    """Per stance: (times from touchdown (s), force (BW), duration (s), peaks)."""
    y = rec.force_n
    out = []
    for (s, e), td in zip(steps.bounds, steps.touchdown_s):
        lo, hi = s - 1, min(e + 1, len(y))  # the samples below off_n on both sides
        t = np.arange(lo, hi) / rec.rate_hz - td
        f = y[lo:hi] / bw_n
        stance = _stance_duration(y, s, e, det.on_n, td, rec.rate_hz)
        inside = (t >= 0) & (t <= stance)
        out.append((t, f, stance, step_peaks(t[inside], f[inside])))
    return out


def stance_set(recordings: Sequence[Recording], *, mass_kg: float, detection: Detection | None = None,
               g: float = G) -> StanceSet:
    """Detect, normalise and pool the stances of ``recordings`` (module text: the rules).

    Raises:
      ParameterError: a mass <= 0, no recordings, or no stance found in one of them.
    """
    mass_kg = check_positive("mass", mass_kg, "kg")
    det = Detection() if detection is None else detection
    recordings = list(recordings)
    if not recordings:
        raise ParameterError("data: no recordings given")
    bw_n = mass_kg * g
    cuts, per_source, rejected = [], [], {}
    for rec in recordings:
        steps = detect_steps(rec.force_n, rate_hz=rec.rate_hz, detection=det)
        if len(steps) == 0:
            raise ParameterError(f"data = {rec.source!r}: no stance phase found (force above "
                                 f"{det.on_n:g} N for {det.min_stance_s:g}-{det.max_stance_s:g} s, "
                                 f"column {rec.column!r})")
        cuts += _cut(rec, steps, det, bw_n)
        per_source.append(len(steps))
        for k, v in steps.rejected.items():
            rejected[k] = rejected.get(k, 0) + v
    dt = 1.0 / max(rec.rate_hz for rec in recordings)
    t_end = max(t[-1] for t, *_ in cuts)
    grid = np.arange(0.0, t_end + 0.5 * dt, dt)
    curves = np.array([np.interp(grid, t, f, left=0.0, right=0.0) for t, f, *_ in cuts])
    return StanceSet(
        t_s=grid, curves_bw=curves, stance_s=np.array([c[2] for c in cuts]),
        peaks=tuple(c[3] for c in cuts), bw_n=bw_n, mass_kg=mass_kg,
        sources=tuple(r.source for r in recordings), per_source=tuple(per_source),
        rejected=rejected, on_bw=det.on_n / bw_n,
        speed_ms=speeds.pop() if len(speeds := {r.speed_ms for r in recordings}) == 1 else None,
    )
