"""Measured data: step detection on synthetic signals, the shipped trial, file formats."""

from __future__ import annotations

import gzip

import numpy as np
import pytest

from grf_mujoco.errors import ParameterError
from grf_mujoco.study.measured import (
    CAVANAGH_LAFORTUNE_1980,
    FUKUCHI_MASS_KG,
    G,
    Trial,
    detect_steps,
    load_trial,
    stance_ensemble,
    step_peaks,
)

RATE = 300.0


def synthetic(
    n_steps: int, *, stance_s=0.24, flight_s=0.12, lead_s=0.05, peak_n=1800.0, noise_n=5.0, seed=0
):
    """A treadmill-like record: half-sine stances with known starts and ends.

    Returns (force, true (start, stop) pairs).  Flight phases carry noise well
    below the threshold.
    """
    rng = np.random.default_rng(seed)
    n_st, n_fl, n_lead = (int(round(x * RATE)) for x in (stance_s, flight_s, lead_s))
    total = n_lead + n_steps * (n_st + n_fl)
    y = rng.normal(0.0, noise_n, total)
    truth = []
    for k in range(n_steps):
        s = n_lead + k * (n_st + n_fl)
        shape = np.sin(np.pi * (np.arange(n_st) + 0.5) / n_st)
        y[s : s + n_st] = peak_n * shape + rng.normal(0.0, noise_n, n_st)
        above = np.flatnonzero(y[s : s + n_st] > 50.0)
        truth.append((s + above[0], s + above[-1] + 1))
    return y, truth


def test_synthetic_steps_found_exactly():
    y, truth = synthetic(12)
    steps = detect_steps(y, rate_hz=RATE)
    assert steps.shape == (12, 2)
    np.testing.assert_array_equal(steps, np.array(truth))


def test_isolated_zero_samples_do_not_split_a_step_and_spikes_are_not_steps():
    # the shipped trial has single 0 N samples on the rising edge and 1-sample
    # blips in flight: neither may change the count
    y, truth = synthetic(6, noise_n=0.0)
    for s, e in truth:
        y[s + 2] = 0.0  # a dropout on the rising edge
        y[s + 40] = 0.0  # and one mid-stance
    flight_mid = [(truth[k][1] + truth[k + 1][0]) // 2 for k in range(5)]
    y[flight_mid] = 120.0  # single-sample spikes above threshold
    steps = detect_steps(y, rate_hz=RATE)
    assert len(steps) == 6
    np.testing.assert_array_equal(steps, np.array(truth))


def test_gap_longer_than_max_gap_splits_and_short_runs_are_dropped():
    y = np.zeros(600)
    y[100:140] = 500.0  # 40 samples = 133 ms
    y[145:185] = 500.0  # 5 samples later (17 ms > 10 ms): separate step
    y[300:310] = 500.0  # 33 ms: too short for a stance
    steps = detect_steps(y, rate_hz=RATE)
    np.testing.assert_array_equal(steps, [[100, 140], [145, 185]])
    merged = detect_steps(y, rate_hz=RATE, max_gap_s=0.02)
    np.testing.assert_array_equal(merged, [[100, 185]])


def test_steps_cut_off_by_the_record_ends_are_dropped():
    y, truth = synthetic(5, lead_s=0.0, noise_n=0.0)
    y = y[truth[0][0] + 10 : truth[-1][1] - 10]  # cut into the first and the last stance
    steps = detect_steps(y, rate_hz=RATE)
    assert len(steps) == 3


def test_threshold_changes_boundaries_not_count():
    y, truth = synthetic(8, noise_n=0.0)
    low = detect_steps(y, rate_hz=RATE, threshold_n=20.0)
    high = detect_steps(y, rate_hz=RATE, threshold_n=200.0)
    assert len(low) == len(high) == 8
    assert np.all(low[:, 0] < high[:, 0]) and np.all(low[:, 1] > high[:, 1])


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(rate_hz=0.0), "rate_hz"),
        (dict(rate_hz=RATE, threshold_n=-1.0), "threshold_n"),
        (dict(rate_hz=RATE, min_stance_s=0.0), "min_stance_s"),
        (dict(rate_hz=RATE, max_gap_s=-0.1), "max_gap_s"),
    ],
)
def test_bad_detection_arguments_name_themselves(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        detect_steps(np.zeros(10), **kwargs)


def test_non_finite_or_2d_force_refused():
    with pytest.raises(ParameterError, match="non-finite"):
        detect_steps(np.array([0.0, np.nan]), rate_hz=RATE)
    with pytest.raises(ParameterError, match="shape"):
        detect_steps(np.zeros((3, 2)), rate_hz=RATE)


def test_ensemble_of_synthetic_steps_mean_and_sd():
    y, truth = synthetic(10, noise_n=0.0)
    trial = Trial(force_n=y, rate_hz=RATE, mass_kg=70.0, source="synthetic")
    ens = stance_ensemble(trial)
    assert ens.n_steps == 10
    assert ens.curves_bw.shape == (10, 101)
    # identical steps: SD ~ 0 and the mean is the half-sine peak in BW
    assert np.max(ens.sd_bw) < 1e-9
    assert ens.mean_bw.max() == pytest.approx(1800.0 / (70.0 * G), rel=1e-3)
    assert ens.mean_duration_s == pytest.approx((truth[0][1] - truth[0][0] - 1) / RATE)
    assert ens.t_ms[-1] == pytest.approx(ens.mean_duration_s * 1e3)
    assert ens.csv_text().count("\n") == 102


def test_bw_choice_scales_the_curves():
    y, _ = synthetic(4, noise_n=0.0)
    trial = Trial(force_n=y, rate_hz=RATE, mass_kg=70.0, source="synthetic")
    a = stance_ensemble(trial)
    b = stance_ensemble(trial, bw_n=700.0)
    np.testing.assert_allclose(b.curves_bw * 700.0, a.curves_bw * 70.0 * G)
    with pytest.raises(ParameterError, match="bw_n"):
        stance_ensemble(Trial(force_n=y, rate_hz=RATE, mass_kg=None, source="x"))


def test_step_peaks_impact_and_active():
    t = np.arange(0, 0.24, 1 / RATE)
    y = 2.6 * np.sin(np.pi * t / 0.24) + 0.8 * np.exp(-(((t - 0.025) / 0.008) ** 2))
    pk = step_peaks(t, y)
    assert pk.impact_peak_t_s == pytest.approx(0.025, abs=0.005)
    assert pk.active_peak_t_s == pytest.approx(0.12, abs=0.01)
    assert pk.active_peak_bw == pytest.approx(2.6, abs=0.02)
    smooth = step_peaks(t, 2.6 * np.sin(np.pi * t / 0.24))
    assert smooth.impact_peak_bw is None and smooth.active_peak_bw == pytest.approx(2.6, abs=1e-3)


def test_shipped_trial_matches_its_readme():
    trial = load_trial()
    assert trial.force_n.shape == (9000,)
    assert trial.force_n.mean() == pytest.approx(669.04, abs=0.01)  # README: mean Fy 669 N
    ens = stance_ensemble(trial)
    assert ens.bw_n == pytest.approx(FUKUCHI_MASS_KG * G)
    assert 75 <= ens.n_steps <= 85  # "about 80 steps"
    assert ens.metric_summary("stance_s")[0] == pytest.approx(0.24, abs=0.01)
    assert ens.metric_summary("impact_peak_bw")[0] == pytest.approx(1.7, abs=0.1)
    assert ens.metric_summary("active_peak_bw")[0] == pytest.approx(2.6, abs=0.1)


def test_reads_the_dataset_format_and_a_one_column_gz(tmp_path):
    fy = np.array([0.0, 10.5, 700.25, -0.0])
    rows = ["Time\tFx\tFy\tFz\tCOPx\tCOPy\tCOPz\tTy"]
    rows += [f"{i + 1}\t1\t{v}\t2\t0\t0\t0\t0" for i, v in enumerate(fy)]
    raw = tmp_path / "RBDS999runT25forces.txt"
    raw.write_text("\n".join(rows) + "\n")
    np.testing.assert_array_equal(load_trial(raw).force_n, fy)
    gz = tmp_path / "fy.csv.gz"
    gz.write_bytes(gzip.compress(("Fy_N\n" + "\n".join(map(str, fy)) + "\n").encode()))
    np.testing.assert_array_equal(load_trial(gz).force_n, fy)
    with pytest.raises(ParameterError, match="no column 'Fv'"):
        load_trial(raw, column="Fv")
    with pytest.raises(ParameterError, match="no such file"):
        load_trial(tmp_path / "missing.txt")


def test_cavanagh_lafortune_values():
    cl = CAVANAGH_LAFORTUNE_1980
    assert (cl.impact_peak_bw.mean, cl.impact_peak_bw.sd) == (2.2, 0.4)
    assert (cl.active_peak_bw.mean, cl.active_peak_bw.sd) == (2.8, 0.3)
    assert (cl.active_peak_t_ms.mean, cl.contact_time_ms.mean) == (83.0, 188.0)
    assert cl.speed_kmh == pytest.approx(16.2)
