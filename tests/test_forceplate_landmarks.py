"""Landmarks read on low-passed force: the filter, the impact-peak rule, the shipped trial."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, find_peaks, sosfilt

from grf_mujoco.errors import ParameterError
from grf_mujoco.forceplate import (
    DEFAULT_CUTOFF_HZ,
    Recording,
    StepPeaks,
    load_stances,
    lowpass,
    shipped_trial,
    stance_set,
    step_peaks,
)
from grf_mujoco.forceplate.peaks import MEASURED_PROMINENCE_BW
from grf_mujoco.metrics import IMPACT_WINDOW_S, LOADING_RANGE

RATE = 300.0
MASS = 70.0
BW = MASS * 9.81
ON_N = 50.0  # the default touchdown level
# a stance: an active hump, 2.6 BW over 0.25 s, and an impact bump on its rise
HUMP_BW, STANCE_S = 2.6, 0.25
BUMP_BW, BUMP_AT_S, BUMP_WIDTH_S = 0.975, 0.031, 0.015


def stance_bw(t: np.ndarray) -> np.ndarray:
    """The noise-free stance (BW) at t (s) from its start; zero outside [0, STANCE_S]."""
    inside = (t >= 0) & (t <= STANCE_S)
    bump = BUMP_BW * np.exp(-(((t - BUMP_AT_S) / BUMP_WIDTH_S) ** 2))
    y = HUMP_BW * np.sin(np.pi * t / STANCE_S) + bump
    return np.where(inside, y, 0.0)


@pytest.fixture(scope="module")
def truth():
    """The noise-free stance's impact peak (BW, s from the rise through ON_N) and loading rate."""
    t = np.linspace(0.0, 0.06, 600_001)
    y = stance_bw(t)
    touchdown = t[np.argmax(y * BW >= ON_N)]
    i = int(np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]))[0]) + 1
    lo, hi = (f * y[i] for f in LOADING_RANGE)
    rate = (hi - lo) / (t[np.argmax(y >= hi)] - t[np.argmax(y >= lo)])
    return float(y[i]), float(t[i] - touchdown), float(rate)


def noisy_record(*, seed: int, n: int = 12, noise_bw: float = 0.03, ripple_bw: float = 0.06):
    """n stances with flights, touchdowns between samples, plate-like noise on the loaded plate
    (white, and a 60-100 Hz ripple); in the air the plate reads zero, as the shipped trial's
    does."""
    rng = np.random.default_rng(seed)
    starts = 0.1 + np.arange(n) * (STANCE_S + 0.12) + rng.uniform(0.0, 1.0 / RATE, n)
    t = np.arange(int((starts[-1] + STANCE_S + 0.1) * RATE)) / RATE
    y = sum(stance_bw(t - s) for s in starts)
    ripple = ripple_bw * np.sin(
        2 * np.pi * rng.uniform(60.0, 100.0) * t + rng.uniform(0, 2 * np.pi)
    )
    y = y + (y > 0) * (rng.normal(0.0, noise_bw, t.size) + ripple)
    return Recording(force_n=y * BW, rate_hz=RATE, source=f"noisy{seed}", column="Fz")


def mean_peaks(s):
    """Landmarks of the filtered curves' mean, up to the mean stance's end (as a user reads it)."""
    end = int(np.searchsorted(s.t_s, s.mean_stance_s, side="right"))
    return step_peaks(s.t_s[:end], s.filtered_bw.mean(axis=0)[:end])


def impact_errors(s, truth):
    """RMS over the stances of the impact peak's value (BW) and time (s) errors."""
    value, at, _ = truth
    imp = np.array([p.impact_peak_bw for p in s.peaks], dtype=float)
    t = np.array([p.impact_peak_t_s for p in s.peaks], dtype=float)
    return float(np.sqrt(np.mean((imp - value) ** 2))), float(np.sqrt(np.mean((t - at) ** 2)))


@pytest.fixture(scope="module")
def noisy_sets():
    """Three noisy records (36 stances), their landmarks read filtered and raw."""
    recs = [noisy_record(seed=seed) for seed in (0, 1, 2)]
    return {c: stance_set(recs, mass_kg=MASS, cutoff_hz=c) for c in (DEFAULT_CUTOFF_HZ, None)}


def test_filtered_landmarks_recover_the_impact_peak(noisy_sets, truth):
    value, at, rate = truth
    assert value == pytest.approx(2.0, abs=0.02) and at == pytest.approx(0.033, abs=1e-3)
    s = noisy_sets[DEFAULT_CUTOFF_HZ]
    assert s.cutoff_hz == 50.0 and noisy_sets[None].cutoff_hz is None
    med, _, count = s.peak_summary("impact_peak_bw")
    assert count == s.n_steps == 36
    assert med == pytest.approx(value, abs=0.05)
    assert s.peak_summary("impact_peak_t_s")[0] == pytest.approx(at, abs=2e-3)
    mean = mean_peaks(s)
    assert mean.impact_peak_bw == pytest.approx(value, abs=0.05)
    assert mean.impact_peak_t_s == pytest.approx(at, abs=2e-3)
    assert s.peak_summary("loading_rate_bw_s")[0] == pytest.approx(rate, rel=0.05)
    assert mean.loading_rate_bw_s == pytest.approx(rate, rel=0.05)


def test_raw_landmarks_do_worse(noisy_sets, truth):
    filtered, raw = noisy_sets[DEFAULT_CUTOFF_HZ], noisy_sets[None]
    # stance by stance (measured: RMS 0.017 BW and 1.5 ms filtered, 0.051 BW and 2.9 ms raw)
    (f_value, f_time), (r_value, r_time) = impact_errors(filtered, truth), impact_errors(raw, truth)
    assert f_value < 0.025 and f_time < 2e-3
    assert r_value > 2.0 * f_value and r_time > 1.5 * f_time
    # the fit's target stays raw; the filter changes only what the landmarks are read on
    np.testing.assert_array_equal(filtered.curves_bw, raw.curves_bw)
    np.testing.assert_array_equal(filtered.stance_s, raw.stance_s)
    assert np.max(np.abs(filtered.filtered_bw - filtered.curves_bw)) > 0.05


def first_prominent_maximum(t, y):
    """The rule before: the first maximum with the prominence within the impact window."""
    maxima, _ = find_peaks(y, prominence=MEASURED_PROMINENCE_BW)
    early = maxima[t[maxima] <= IMPACT_WINDOW_S]
    return int(early[0]) if early.size else None


def test_a_wiggle_on_the_rise_is_not_the_impact_peak():
    """The case seen on a raw 4.5 m/s trial: a maximum of 1.67 BW at 20 ms on the rise."""
    t = np.arange(0.0, STANCE_S, 1.0 / RATE)
    y = stance_bw(t)
    y[6:8] = 1.67, 1.55  # at 20 and 23 ms; the rise there is 1.22, 1.50
    first = first_prominent_maximum(t, y)
    assert (t[first], y[first]) == (pytest.approx(0.020), 1.67)  # the rule before took it
    peaks = step_peaks(t, y)
    assert peaks.impact_peak_bw == pytest.approx(y[10]) and peaks.impact_peak_t_s == pytest.approx(
        t[10]
    )
    assert peaks.active_peak_t_s > 0.1
    # read filtered, the wiggle is gone even for the rule before
    record = np.concatenate([np.zeros(30), y, np.zeros(30)])
    smooth = lowpass(record, rate_hz=RATE)[30:-30]
    assert t[first_prominent_maximum(t, smooth)] == pytest.approx(0.033, abs=1.2 / RATE)
    assert step_peaks(t, smooth).impact_peak_bw == pytest.approx(2.0, abs=0.03)


def test_the_filter_has_zero_lag():
    t = np.arange(0.0, 1.0, 1.0 / RATE)
    centre = 0.5 + 0.37 / RATE  # between two samples
    y = np.exp(-(((t - centre) / 0.02) ** 2))
    smooth = lowpass(y, rate_hz=RATE)
    assert abs(t[np.argmax(smooth)] - centre) <= 1.0 / RATE
    # parabola through the top three samples: the filtered peak's time to a fraction of a sample
    i = int(np.argmax(smooth))
    a, b, c = smooth[i - 1 : i + 2]
    vertex = t[i] + 0.5 * (a - c) / (a - 2 * b + c) / RATE
    assert vertex == pytest.approx(centre, abs=0.1 / RATE)
    # one pass of the same filter lags by several samples: the test would see a lag
    one_pass = sosfilt(butter(2, DEFAULT_CUTOFF_HZ, fs=RATE, output="sos"), y)
    assert t[np.argmax(one_pass)] - centre > 1.0 / RATE


@pytest.mark.parametrize(
    "cutoff, message",
    [
        (
            150.0,
            "cutoff = 150.0 Hz: must be > 0 and below the Nyquist frequency 150 Hz (rate 300 Hz)",
        ),
        (0.0, "cutoff = 0.0 Hz: must be > 0"),
        (-5, "cutoff = -5 Hz: must be > 0"),
        (float("nan"), "cutoff = nan Hz"),
        (True, "cutoff = True Hz"),
    ],
)
def test_cutoff_is_checked(cutoff, message):
    with pytest.raises(ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
        lowpass(np.zeros(100), rate_hz=RATE, cutoff_hz=cutoff)
    with pytest.raises(ParameterError, match="^cutoff = "):
        stance_set([noisy_record(seed=0, n=3)], mass_kg=MASS, cutoff_hz=cutoff)


def test_filter_arguments_are_checked():
    with pytest.raises(ParameterError, match="force: 5 samples; the filter needs more than 9"):
        lowpass(np.zeros(5), rate_hz=RATE)
    with pytest.raises(ParameterError, match="rate = 0 Hz"):
        lowpass(np.zeros(100), rate_hz=0)
    with pytest.raises(
        ParameterError, match="cutoff = None Hz: filter_target = True needs a cut-off"
    ):
        stance_set([noisy_record(seed=0, n=3)], mass_kg=MASS, cutoff_hz=None, filter_target=True)


def test_filter_target_filters_the_curves_too():
    rec = noisy_record(seed=3, n=4)
    s = stance_set([rec], mass_kg=MASS, filter_target=True)
    np.testing.assert_array_equal(s.curves_bw, s.filtered_bw)
    raw = stance_set([rec], mass_kg=MASS, cutoff_hz=None)
    np.testing.assert_array_equal(raw.filtered_bw, raw.curves_bw)
    assert [p.impact_peak_bw for p in s.peaks] == [
        p.impact_peak_bw for p in stance_set([rec], mass_kg=MASS).peaks
    ]


def test_step_peaks_keeps_its_positional_form():
    p = StepPeaks(2.0, 0.03, 2.6, 0.1, 0.25)
    assert p.loading_rate_bw_s is None


# ---- the shipped trial (Fukuchi et al. 2017, RBDS008, 3.5 m/s) ---------------------------


@pytest.fixture(scope="module")
def shipped_sets():
    return {c: load_stances(shipped_trial(), mass_kg=69.0, cutoff_hz=c) for c in (None, 50.0)}


def test_shipped_trial_landmarks_raw_and_filtered(shipped_sets):
    raw, filtered = shipped_sets[None], shipped_sets[50.0]
    assert raw.n_steps == filtered.n_steps == 81
    # raw: noise makes a "peak" in most stances (measured 72 of 81: 1.75 BW at 36 ms)
    med, _, n = raw.peak_summary("impact_peak_bw")
    assert n == 72 and med == pytest.approx(1.749, abs=0.01)
    assert raw.peak_summary("impact_peak_t_s")[0] == pytest.approx(0.0360, abs=1e-3)
    # filtered, this runner's impact at 3.5 m/s is a shoulder, not a peak: 4 of 81 stances
    # have one (measured 2.00 BW at 37 ms), the filtered mean has none
    med, _, n = filtered.peak_summary("impact_peak_bw")
    assert n == 4 and med == pytest.approx(1.997, abs=0.01)
    assert filtered.peak_summary("impact_peak_t_s")[0] == pytest.approx(0.0374, abs=1e-3)
    assert filtered.peak_summary("loading_rate_bw_s")[0] == pytest.approx(75.7, abs=1.0)
    mean = mean_peaks(filtered)
    assert mean.impact_peak_bw is None and mean.loading_rate_bw_s is None
    assert mean.active_peak_bw == pytest.approx(2.586, abs=0.005)
    assert mean.active_peak_t_s == pytest.approx(0.100, abs=1e-3)
    med, sd, n = filtered.peak_summary("active_peak_bw")
    assert (
        n == 81 and med == pytest.approx(2.581, abs=0.005) and sd == pytest.approx(0.059, abs=0.005)
    )
    assert filtered.peak_summary("active_peak_t_s")[0] == pytest.approx(0.1014, abs=1e-3)
    assert raw.peak_summary("active_peak_bw")[0] == pytest.approx(2.634, abs=0.005)
