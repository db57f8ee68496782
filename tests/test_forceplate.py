"""Force-plate input: readers, stance detection with hysteresis, stances on an absolute
time base."""

from __future__ import annotations

import gzip

import numpy as np
import pytest

from grf_mujoco.errors import ParameterError
from grf_mujoco.forceplate import (
    Detection,
    Recording,
    detect_steps,
    load_stances,
    read_recording,
    shipped_trial,
    stance_set,
)
from grf_mujoco.params import G

RATE = 1000.0
MASS = 70.0
BW = MASS * G


def half_sine(duration_s: float, peak_n: float, rate: float = RATE, phase_s: float = 0.0):
    """A stance of known shape: samples of peak·sin(pi t / T) at t = phase + k/rate, t in [0, T]."""
    t = phase_s + np.arange(int(np.floor((duration_s - phase_s) * rate)) + 1) / rate
    return peak_n * np.sin(np.pi * t / duration_s)


def record(
    durations,
    *,
    flight_s=0.12,
    peak_n=1500.0,
    noise_n=0.0,
    lead_s=0.1,
    seed=0,
    cut_first=False,
    cut_last=False,
):
    """A force record of half-sine stances; (force, true touchdown times, durations)."""
    rng = np.random.default_rng(seed)
    parts, touchdowns, t = [np.zeros(int(lead_s * RATE))], [], lead_s
    for d in durations:
        phase = 0.37 / RATE  # touchdown between two samples
        y = half_sine(d, peak_n, phase_s=phase)
        parts.append(np.zeros(1))
        t += 1.0 / RATE
        touchdowns.append(t - phase)  # the sample after the zero is at touchdown + phase
        parts.append(y)
        t += len(y) / RATE
        gap = np.zeros(int(flight_s * RATE))
        parts.append(gap)
        t += len(gap) / RATE
    y = np.concatenate(parts)
    y = y + rng.normal(0.0, noise_n, y.size) if noise_n else y
    if cut_first:  # the record starts in the middle of a stance
        y = np.concatenate([half_sine(0.25, peak_n)[120:], np.zeros(50), y])
    if cut_last:
        y = np.concatenate([y, np.zeros(50), half_sine(0.25, peak_n)[:80]])
    return y, np.array(touchdowns), np.array(durations)


def test_steps_with_noise_and_partial_steps_at_both_ends():
    y, td, _ = record([0.25] * 8, noise_n=8.0, cut_first=True, cut_last=True)
    offset = len(half_sine(0.25, 1.0)[120:]) + 50  # samples the cut stance put in front
    steps = detect_steps(y, rate_hz=RATE)
    assert len(steps) == 8
    assert steps.rejected == {"partial": 2}
    # touchdown = the rise through 50 N: of A·sin(pi t/T), at t = T/pi·asin(50/A)
    expected = td + offset / RATE + 0.25 / np.pi * np.arcsin(50.0 / 1500.0)
    np.testing.assert_allclose(steps.touchdown_s, expected, atol=1.5 / RATE)


def test_hysteresis_dropouts_and_noise_around_the_levels():
    y, td, _ = record([0.25] * 5)
    for s in (td * RATE).astype(int):
        y[s + 3] = 0.0  # a dropout on the rising edge (the shipped trial has them)
        y[s + 120] = 0.0  # and one mid-stance
    flights = ((td[:-1] + 0.25 + 0.05) * RATE).astype(int)
    y[flights] = 35.0  # noise above the lower level, below the upper: no stance
    y[flights + 20] = 400.0  # a one-sample spike above the upper level: too short
    steps = detect_steps(y, rate_hz=RATE)
    assert len(steps) == 5
    assert steps.rejected == {"too short": 4}
    # one threshold at the lower level would see the noise as steps too
    single = Detection(on_n=20.0, off_n=20.0, min_stance_s=0.0005, duration_tolerance=1e9)
    assert len(detect_steps(y, rate_hz=RATE, detection=single)) > 5


def test_double_counted_and_split_steps_are_rejected():
    y, td, _ = record([0.25] * 6)
    # no flight between stances 2 and 3: one run of ~2 stances
    s2_end, s3 = int((td[2] + 0.25) * RATE), int(td[3] * RATE)
    y[s2_end - 5 : s3 + 5] = np.maximum(y[s2_end - 5 : s3 + 5], 300.0)
    steps = detect_steps(y, rate_hz=RATE, detection=Detection(max_stance_s=0.8))
    assert len(steps) == 4
    assert steps.rejected == {"off the median": 1}


def test_detection_arguments_are_checked():
    with pytest.raises(ParameterError, match="off_n = 60 N: must be <= on_n"):
        Detection(on_n=50.0, off_n=60.0)
    with pytest.raises(ParameterError, match="max_stance_s"):
        Detection(min_stance_s=0.3, max_stance_s=0.2)
    with pytest.raises(ParameterError, match="force_n: contains non-finite"):
        detect_steps(np.array([0.0, np.nan, 0.0]), rate_hz=RATE)


def test_stances_on_an_absolute_time_base():
    durations = [0.22, 0.25, 0.28, 0.25]
    y, td, _ = record(durations)
    rec = Recording(force_n=y, rate_hz=RATE, source="synthetic", column="Fz")
    s = stance_set([rec], mass_kg=MASS)
    assert s.n_steps == 4 and s.on_bw == pytest.approx(50.0 / BW)
    # each stance ends where it falls back through 50 N: T - T/pi*asin(50/A) after touchdown
    lag = np.array(durations) / np.pi * np.arcsin(50.0 / 1500.0)
    np.testing.assert_allclose(s.stance_s, np.array(durations) - 2 * lag, atol=1.5 / RATE)
    # the mean at time t: the mean of the half-sines (zero after their end), shifted by the lag
    t = s.t_s[s.t_s < 0.2]
    truth = np.mean(
        [
            1500.0 / BW * np.sin(np.pi * np.clip(t + lag_i, 0, d) / d)
            for d, lag_i in zip(durations, lag)
        ],
        axis=0,
    )
    np.testing.assert_allclose(s.mean_bw[: len(t)], truth, atol=2e-3)
    assert np.all(s.curves_bw[0][s.t_s > 0.23] == 0.0)  # the shortest stance: zero after its end
    table = np.loadtxt(s.csv_text().splitlines(), delimiter=",", skiprows=1)
    # written to tables.CSV_DIGITS = 10 significant digits
    np.testing.assert_allclose(table, np.column_stack([s.t_s, s.mean_bw, s.sd_bw]), rtol=5e-10)
    sd = np.std(
        [1500.0 / BW * np.sin(np.pi * np.clip(t + li, 0, d) / d) for d, li in zip(durations, lag)],
        axis=0,
        ddof=1,
    )
    np.testing.assert_allclose(s.sd_bw[: len(t)], sd, atol=2e-3)


def test_peaks_by_the_measured_definitions():
    t = np.arange(0, 0.25, 1.0 / RATE)
    shape = 2.5 * np.sin(np.pi * t / 0.25) + 0.6 * np.exp(-(((t - 0.025) / 0.008) ** 2))
    y = np.concatenate([np.zeros(100), shape * BW, np.zeros(100), shape * BW, np.zeros(100)])
    s = stance_set([Recording(y, RATE, "two", "Fz")], mass_kg=MASS)
    med, _, count = s.peak_summary("impact_peak_t_s")
    assert count == 2
    i_imp = int(np.flatnonzero((shape[1:-1] > shape[:-2]) & (shape[1:-1] > shape[2:]))[0]) + 1
    touchdown = np.interp(50.0 / BW, shape[:20], t[:20])  # the rise through 50 N
    assert med == pytest.approx(t[i_imp] - touchdown, abs=1.5 / RATE)
    assert s.peak_summary("active_peak_bw")[0] == pytest.approx(shape[t > 0.06].max(), abs=1e-3)


# ---- the shipped trial and the formats ------------------------------------------------------


@pytest.fixture(scope="module")
def shipped():
    return read_recording(shipped_trial(), mass_kg=69.0)


def test_shipped_trial_needs_only_the_mass(shipped):
    assert shipped.rate_hz == 300.0 and shipped.speed_ms == 3.5 and shipped.column == "Fy_N"
    assert shipped.force_n.shape == (9000,)
    assert shipped.force_n.mean() == pytest.approx(669.04, abs=0.01)  # README: mean Fy 669 N
    s = load_stances(shipped_trial(), mass_kg=69.0)
    assert s.n_steps == 81
    assert s.bw_n == pytest.approx(69.0 * 9.81)
    assert 0.23 < s.mean_stance_s < 0.26  # 73-74 samples at 300 Hz
    med, _, _ = s.peak_summary("active_peak_t_s")
    assert 0.09 < med < 0.11


def _write_formats(tmp_path, y, rate):
    t = np.arange(len(y)) / rate
    zeros = np.zeros_like(y)
    files = {}
    (tmp_path / "plain.csv").write_text(
        "time,Fx,Fz\n"
        + "".join(f"{float(a)!r},{float(b)!r},{float(c)!r}\n" for a, b, c in zip(t, zeros, y))
    )
    files["plain.csv"] = dict(column="Fz")
    cols = ["Time", "Fx", "Fy", "Fz", "COPx", "COPy", "COPz", "Ty"]
    # the dataset's own layout: Time is the sample number 1..n, not seconds
    rows = np.column_stack([np.arange(1, len(y) + 1), zeros, y, zeros, zeros, zeros, zeros, zeros])
    (tmp_path / "RBDS001runT35forces.txt").write_text(
        "\t".join(cols) + "\n" + "".join("\t".join(repr(float(v)) for v in r) + "\n" for r in rows)
    )
    files["RBDS001runT35forces.txt"] = {}
    (tmp_path / "one.tsv.gz").write_bytes(
        gzip.compress(("Fz_kN\n" + "".join(f"{float(v) / 1000!r}\n" for v in y)).encode())
    )
    files["one.tsv.gz"] = dict(rate_hz=rate, unit="kN")
    (tmp_path / "bw.csv").write_text("Fz\n" + "".join(f"{float(v) / (69.0 * G)!r}\n" for v in y))
    files["bw.csv"] = dict(rate_hz=rate, unit="BW")
    names = (
        ["time"]
        + [f"ground_force_{a}" for a in ("vx", "vy", "vz", "px", "py", "pz")]
        + [f"ground_torque_{a}" for a in "xyz"]
    )
    mot = np.column_stack([t, zeros, y] + [zeros] * 7)
    header = (
        f"external_loads\nversion=1\nnRows={len(t)}\nnColumns={len(names)}\n"
        "inDegrees=yes\nendheader\n" + "\t".join(names) + "\n"
    )
    body = "".join("\t".join(f"{float(v)!r}" for v in r) + "\n" for r in mot)
    (tmp_path / "loads.mot").write_text(header + body)
    files["loads.mot"] = {}
    (tmp_path / "loads.sto").write_text(header.replace("external_loads", "loads") + body)
    files["loads.sto"] = dict(column="ground_force_vy")
    return files


def test_each_format_gives_the_same_curve(tmp_path, shipped):
    y = shipped.force_n[:1200]
    files = _write_formats(tmp_path, y, 300.0)
    ref = load_stances(shipped_trial(), mass_kg=69.0)
    curves = {}
    for name, options in files.items():
        rec = read_recording(tmp_path / name, mass_kg=69.0, **options)
        assert rec.rate_hz == pytest.approx(300.0, rel=1e-9), name
        np.testing.assert_allclose(rec.force_n, y, rtol=1e-12, atol=1e-9, err_msg=name)
        curves[name] = stance_set([rec], mass_kg=69.0)
    first = curves["plain.csv"]
    assert first.n_steps >= 9
    for name, s in curves.items():
        np.testing.assert_allclose(s.mean_bw, first.mean_bw, atol=1e-12, err_msg=name)
    # the first stances of the whole trial are these
    np.testing.assert_allclose(first.stance_s, ref.stance_s[: first.n_steps], atol=1e-12)


def test_several_trials_pool_their_stances(tmp_path, shipped):
    y = shipped.force_n
    for i, part in enumerate((y[:3000], y[3000:6000])):
        (tmp_path / f"t{i}.csv").write_text("Fz\n" + "".join(f"{float(v)!r}\n" for v in part))
    s = load_stances([tmp_path / "t0.csv", tmp_path / "t1.csv"], mass_kg=69.0, rate_hz=300.0)
    singles = [load_stances(tmp_path / f"t{i}.csv", mass_kg=69.0, rate_hz=300.0) for i in (0, 1)]
    assert s.per_source == tuple(x.n_steps for x in singles)
    assert s.n_steps == sum(x.n_steps for x in singles)
    np.testing.assert_allclose(s.stance_s, np.concatenate([x.stance_s for x in singles]))


@pytest.mark.parametrize(
    "text, options, message",
    [
        (
            "time,Fx,Fz\n0,1,2\n0.001,1,2\n",
            dict(column="Fy"),
            "column = 'Fy': 'f.csv' has no column 'Fy'; columns: time, Fx, Fz",
        ),
        ("time,Fx,Fz\n0,1,2\n0.001,1,2\n", {}, "several columns"),
        ("Fz\n1\n2\n", {}, "no time column; give the sampling rate"),
        ("time,Fz\n0,1\n0.001,2\n0.003,2\n", {}, "is not uniform"),
        ("Fz\n1\nx\n", dict(rate_hz=100.0), "unreadable numbers"),
        ("Fz\n1\n2\n", dict(rate_hz=100.0, column=3), "column = 3: 'f.csv' has columns 1..1"),
        ("Fz\n1\n2\n", dict(rate_hz=100.0, unit="BW"), "give the mass"),
    ],
)
def test_bad_files_name_the_problem(tmp_path, text, options, message):
    (tmp_path / "f.csv").write_text(text)
    with pytest.raises(ParameterError, match=message.replace("(", r"\(").replace(".", r"\.")):
        read_recording(tmp_path / "f.csv", **options)


def test_bad_opensim_and_no_stance(tmp_path):
    (tmp_path / "a.mot").write_text("time\tground_force_vy\n0\t1\n")
    with pytest.raises(ParameterError, match="endheader"):
        read_recording(tmp_path / "a.mot")
    (tmp_path / "flat.csv").write_text("Fz\n" + "0\n" * 500)
    with pytest.raises(ParameterError, match="no stance phase found"):
        load_stances(tmp_path / "flat.csv", mass_kg=69.0, rate_hz=300.0)
    with pytest.raises(ParameterError, match="mass = 0 kg"):
        load_stances(shipped_trial(), mass_kg=0)
