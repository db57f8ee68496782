"""Measured running GRF to compare the models with.

Two sources (cite the papers, not this module):

* **Cavanagh & Lafortune (1980)**, J Biomech 13:397-406: 17 runners at
  4.5 m/s; the rearfoot strikers' mean ± SD impact peak, active peak and
  contact time (:data:`CAVANAGH_LAFORTUNE_1980`), drawn as markers with error
  bars.
* **Fukuchi, Fukuchi & Duarte (2017)**, PeerJ 5:e3298 (CC BY 4.0): one
  treadmill trial at 3.5 m/s (subject RBDS008, 69 kg), shipped in
  ``grf_mujoco/data/fukuchi2017/`` (vertical force only; see its README for
  the attribution).  :func:`stance_ensemble` cuts it into stance phases and
  gives their mean ± SD curve.

Choices, fixed here:

* A stance phase is a contiguous run of vertical force above
  ``threshold_n`` (50 N).  At low force this trial has isolated samples at
  exactly 0 N next to non-zero ones (the recording's own zeroing), which split
  a rising edge into a one-sample "step" and the real one; runs separated by
  gaps of at most ``max_gap_s`` are therefore merged, runs shorter than
  ``min_stance_s`` dropped, and runs touching either end of the record
  (cut-off steps) dropped.
* Force is normalised to body weight from the **subject's mass** (69 kg ×
  9.81 m/s², 676.9 N), the same definition the models use (BW = m·g).  The
  trial's mean force (669.0 N) is 1.2 % lower; ``bw_n`` takes either.
* Curves are **time-normalised**: each stance is resampled onto 0-100 % of
  its own duration, the mean and SD are taken per percent, and for plotting
  next to the models the percent axis is scaled by the mean stance duration
  (ms).  Averaging in absolute ms would mix loading in one step with push-off
  in a shorter one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from grf_mujoco.checks import check_number
from grf_mujoco.errors import ParameterError
from grf_mujoco.forceplate import shipped_trial
from grf_mujoco.forceplate.ensemble import G
from grf_mujoco.forceplate.peaks import MEASURED_PROMINENCE_BW, StepPeaks, step_peaks
from grf_mujoco.forceplate.readers import FUKUCHI_RATE_HZ, TRIAL_RESOURCE, read_recording

__all__ = [
    "CAVANAGH_LAFORTUNE_1980",
    "FUKUCHI_RATE_HZ",
    "G",
    "MEASURED_PROMINENCE_BW",
    "StepPeaks",
    "TRIAL_RESOURCE",
    "detect_steps",
    "load_trial",
    "stance_ensemble",
    "step_peaks",
]

FUKUCHI_MASS_KG = 69.0
FUKUCHI_SPEED_MS = 3.5
FUKUCHI_CITATION = (
    "Fukuchi, Fukuchi & Duarte (2017), PeerJ 5:e3298, CC BY 4.0 "
    "(subject RBDS008, treadmill, 3.5 m/s)"
)

DEFAULT_THRESHOLD_N = 50.0
DEFAULT_MIN_STANCE_S = 0.10  # a running stance lasts ~0.15-0.3 s; flight ~0.1 s
DEFAULT_MAX_GAP_S = 0.010  # 3 samples at 300 Hz: far shorter than any flight phase
DEFAULT_POINTS = 101  # 0, 1, ..., 100 % of stance


@dataclass(frozen=True)
class PeakValue:
    """A measured mean ± SD (SD None where the paper gives none)."""

    mean: float
    sd: float | None


@dataclass(frozen=True)
class MeasuredPeaks:
    """Group means ± SD of the GRF landmarks of a published study."""

    citation: str
    speed_ms: float
    impact_peak_bw: PeakValue
    impact_peak_t_ms: PeakValue
    active_peak_bw: PeakValue
    active_peak_t_ms: PeakValue
    contact_time_ms: PeakValue

    @property
    def speed_kmh(self) -> float:
        return self.speed_ms * 3.6


#: Cavanagh & Lafortune (1980): rearfoot strikers (n = 10 of 17) at 4.5 m/s
CAVANAGH_LAFORTUNE_1980 = MeasuredPeaks(
    citation="Cavanagh & Lafortune (1980), J Biomech 13:397, rearfoot strikers at 4.5 m/s",
    speed_ms=4.5,
    impact_peak_bw=PeakValue(2.2, 0.4),
    impact_peak_t_ms=PeakValue(23.0, None),  # the paper gives no SD for this time
    active_peak_bw=PeakValue(2.8, 0.3),
    active_peak_t_ms=PeakValue(83.0, 8.0),
    contact_time_ms=PeakValue(188.0, 16.0),
)


@dataclass(frozen=True)
class Trial:
    """One force-plate record.

    Attributes:
      force_n: vertical force (N), shape (n,).
      rate_hz: sampling rate.
      mass_kg: the subject's mass (None when unknown).
      source: where it came from, for captions.
    """

    force_n: np.ndarray
    rate_hz: float
    mass_kg: float | None
    source: str

    @property
    def t_s(self) -> np.ndarray:
        """Sample times (s), shape (n,)."""
        return np.arange(len(self.force_n)) / self.rate_hz


@dataclass(frozen=True)
class StanceEnsemble:
    """The stance phases of a trial, time-normalised and in BW.

    Attributes:
      steps: (start, stop) sample indices of each stance (stop exclusive), shape (k, 2).
      fraction: 0..1 of stance, shape (p,).
      curves_bw: each stance resampled onto ``fraction``, shape (k, p).
      durations_s: each stance's duration, shape (k,).
      bw_n: the body weight used (N).
      peaks: :class:`StepPeaks` of each stance.
      source: caption text.
    """

    steps: np.ndarray
    fraction: np.ndarray
    curves_bw: np.ndarray
    durations_s: np.ndarray
    bw_n: float
    peaks: tuple[StepPeaks, ...]
    source: str

    @property
    def n_steps(self) -> int:
        return int(self.curves_bw.shape[0])

    @property
    def mean_bw(self) -> np.ndarray:
        """Mean curve over the stances, shape (p,)."""
        return self.curves_bw.mean(axis=0)

    @property
    def sd_bw(self) -> np.ndarray:
        """SD over the stances (ddof = 1), shape (p,)."""
        return (
            self.curves_bw.std(axis=0, ddof=1) if self.n_steps > 1 else np.zeros_like(self.fraction)
        )

    @property
    def mean_duration_s(self) -> float:
        return float(self.durations_s.mean())

    @property
    def t_ms(self) -> np.ndarray:
        """The percent axis scaled by the mean stance duration (ms), shape (p,)."""
        return self.fraction * self.mean_duration_s * 1e3

    def metric_summary(self, name: str) -> tuple[float | None, float | None, int]:
        """(median, SD, count) of one :class:`StepPeaks` field over the stances that have it."""
        values = [getattr(m, name) for m in self.peaks if getattr(m, name) is not None]
        if not values:
            return None, None, 0
        arr = np.asarray(values, dtype=float)
        sd = float(arr.std(ddof=1)) if arr.size > 1 else None
        return float(np.median(arr)), sd, int(arr.size)

    def csv_text(self) -> str:
        """The mean ± SD curve: percent, t_ms, mean_bw, sd_bw (one row per point)."""
        lines = ["stance_percent,t_ms,mean_bw,sd_bw"]
        for f, t, m, s in zip(self.fraction, self.t_ms, self.mean_bw, self.sd_bw):
            lines.append(f"{f * 100:.6g},{t:.6g},{m:.6g},{s:.6g}")
        return "\n".join(lines) + "\n"


def detect_steps(
    force_n: np.ndarray,
    *,
    rate_hz: float,
    threshold_n: float = DEFAULT_THRESHOLD_N,
    min_stance_s: float = DEFAULT_MIN_STANCE_S,
    max_gap_s: float = DEFAULT_MAX_GAP_S,
) -> np.ndarray:
    """Stance phases: contiguous runs of force above ``threshold_n``.

    Runs separated by at most ``max_gap_s`` below the threshold are merged,
    runs shorter than ``min_stance_s`` dropped, and runs touching the first
    or last sample dropped (their stance was cut off by the recording).

    Args:
      force_n: vertical force (N), shape (n,).
      rate_hz: sampling rate (Hz).

    Returns:
      (start, stop) sample indices (stop exclusive), int array of shape (k, 2).
    """
    rate_hz = check_number("rate_hz", rate_hz, "Hz")
    threshold_n = check_number("threshold_n", threshold_n, "N")
    min_stance_s = check_number("min_stance_s", min_stance_s, "s")
    if isinstance(max_gap_s, bool) or not (isinstance(max_gap_s, (int, float)) and max_gap_s >= 0):
        raise ParameterError(f"max_gap_s = {max_gap_s!r} s: must be >= 0")
    y = np.asarray(force_n, dtype=float)
    if y.ndim != 1:
        raise ParameterError(f"force_n: shape {y.shape}; expected one dimension (n,)")
    if not np.all(np.isfinite(y)):
        raise ParameterError("force_n: contains non-finite values")
    above = np.concatenate([[False], y > threshold_n, [False]])
    edges = np.diff(above.astype(np.int8))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1)
    runs: list[list[int]] = []
    max_gap = int(math.floor(max_gap_s * rate_hz + 1e-9))
    for s, e in zip(starts, stops):
        if runs and s - runs[-1][1] <= max_gap:
            runs[-1][1] = int(e)
        else:
            runs.append([int(s), int(e)])
    min_len = min_stance_s * rate_hz
    kept = [(s, e) for s, e in runs if e - s >= min_len and s > 0 and e < len(y)]
    return np.array(kept, dtype=int).reshape(-1, 2)


def load_trial(
    path: str | Path | None = None,
    *,
    rate_hz: float = FUKUCHI_RATE_HZ,
    mass_kg: float | None = FUKUCHI_MASS_KG,
    column: str | int | None = None,
) -> Trial:
    """Read a force record; by default the shipped Fukuchi et al. (2017) trial.

    ``path`` is read by :func:`grf_mujoco.forceplate.read_recording`: a file
    of the Fukuchi dataset (tab-separated, header ``Time Fx Fy Fz ...``, Fy
    vertical), a one-column CSV like the shipped ``RBDS008runT35_Fy.csv.gz``
    (``.gz`` files are decompressed), any CSV/TSV or OpenSim file.
    ``column`` names the vertical force column where the file has several
    (default: the one the reader picks).  ``rate_hz`` and ``mass_kg``
    describe the record (defaults: the shipped trial's).
    """
    rate_hz = check_number("rate_hz", rate_hz, "Hz")
    if mass_kg is not None:
        mass_kg = check_number("mass_kg", mass_kg, "kg")
    rec = read_recording(shipped_trial() if path is None else path, column=column, rate_hz=rate_hz)
    source = FUKUCHI_CITATION if path is None else rec.source
    return Trial(force_n=rec.force_n, rate_hz=rate_hz, mass_kg=mass_kg, source=source)


def stance_ensemble(
    trial: Trial | None = None,
    *,
    bw_n: float | None = None,
    threshold_n: float = DEFAULT_THRESHOLD_N,
    min_stance_s: float = DEFAULT_MIN_STANCE_S,
    max_gap_s: float = DEFAULT_MAX_GAP_S,
    n_points: int = DEFAULT_POINTS,
) -> StanceEnsemble:
    """Detect the stances of ``trial`` (default: the shipped one), normalise, resample.

    ``bw_n`` is the body weight (N) to divide by; by default the subject's
    mass × 9.81 (a trial without a mass needs ``bw_n``, e.g. its mean force).
    """
    trial = load_trial() if trial is None else trial
    if bw_n is None:
        if trial.mass_kg is None:
            raise ParameterError("bw_n = None N: the trial has no subject mass; give bw_n")
        bw_n = trial.mass_kg * G
    bw_n = check_number("bw_n", bw_n, "N")
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 2:
        raise ParameterError(f"n_points = {n_points!r}: must be an integer >= 2")
    steps = detect_steps(
        trial.force_n,
        rate_hz=trial.rate_hz,
        threshold_n=threshold_n,
        min_stance_s=min_stance_s,
        max_gap_s=max_gap_s,
    )
    if len(steps) == 0:
        raise ParameterError(
            f"threshold_n = {threshold_n:g} N: no stance phase found in {trial.source}"
        )
    fraction = np.linspace(0.0, 1.0, n_points)
    curves, durations, peaks = [], [], []
    for s, e in steps:
        y = trial.force_n[s:e] / bw_n
        n = e - s
        # the stance runs from the first to the last sample above threshold
        duration = (n - 1) / trial.rate_hz
        local = np.linspace(0.0, 1.0, n)
        curves.append(np.interp(fraction, local, y))
        durations.append(duration)
        peaks.append(step_peaks(np.arange(n) / trial.rate_hz, y))
    return StanceEnsemble(
        steps=steps,
        fraction=fraction,
        curves_bw=np.array(curves),
        durations_s=np.array(durations),
        bw_n=bw_n,
        peaks=tuple(peaks),
        source=trial.source,
    )
