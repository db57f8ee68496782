"""Measured data: the time-normalised view of forceplate's stances, the shipped trial's exact
values, and every command cutting the shipped trial into the same stances."""

from __future__ import annotations

import numpy as np
import pytest

from grf_mujoco.errors import ParameterError
from grf_mujoco.explore.payload import references
from grf_mujoco.fit.trials import load_trials
from grf_mujoco.forceplate import Recording, shipped_trial, stance_set
from grf_mujoco.params import G
from grf_mujoco.study.measured import (
    CAVANAGH_LAFORTUNE_1980,
    FUKUCHI_MASS_KG,
    load_stances,
    stance_ensemble,
)
from grf_mujoco.study.reproduce import reproduce

RATE = 300.0
STANCE_S, FLIGHT_S, LEAD_S, PEAK_N, MASS = 0.24, 0.12, 0.05, 1800.0, 70.0


def synthetic(n_steps: int) -> Recording:
    """A noise-free treadmill-like record: identical half-sine stances at PEAK_N."""
    n_st, n_fl, n_lead = (int(round(x * RATE)) for x in (STANCE_S, FLIGHT_S, LEAD_S))
    y = np.zeros(n_lead + n_steps * (n_st + n_fl) + n_lead)
    for k in range(n_steps):
        s = n_lead + k * (n_st + n_fl)
        y[s : s + n_st] = PEAK_N * np.sin(np.pi * (np.arange(n_st) + 0.5) / n_st)
    return Recording(force_n=y, rate_hz=RATE, source="synthetic", column="Fy")


def test_ensemble_of_identical_stances():
    stances = stance_set([synthetic(10)], mass_kg=MASS, cutoff_hz=None)
    ens = stance_ensemble(stances)
    assert ens.n_steps == 10 and ens.curves_bw.shape == (10, 101)
    assert ens.bw_n == MASS * G
    # identical stances: SD 0, every curve the same
    assert np.max(ens.sd_bw) < 1e-12
    # touchdown to liftoff at on_n = 50 N: 0 % sits on that level; 100 % too, up to the
    # resampling onto the common time base (0.006 BW on this edge, 0.2 BW per sample)
    on_bw = 50.0 / (MASS * G)
    assert ens.mean_bw[0] == pytest.approx(on_bw, rel=1e-12)
    assert ens.mean_bw[-1] == pytest.approx(on_bw, abs=0.01)
    # the half-sine's crossings of on_n, exactly: its duration is the stance's
    n_st = int(round(STANCE_S * RATE))
    theta = np.arcsin(50.0 / PEAK_N)
    duration = (np.pi - 2 * theta) / np.pi * n_st / RATE
    assert ens.mean_duration_s == pytest.approx(duration, rel=2e-3)  # linear interpolation
    assert ens.t_ms[-1] == ens.mean_duration_s * 1e3
    # the peak at 50 % of stance, between samples: at most the half-sine's PEAK_N
    assert ens.mean_bw[50] == pytest.approx(PEAK_N / (MASS * G), rel=1e-3)
    assert ens.csv_text().count("\n") == 102


def test_bad_points_refused():
    stances = stance_set([synthetic(3)], mass_kg=MASS, cutoff_hz=None)
    with pytest.raises(ParameterError, match="n_points = 1"):
        stance_ensemble(stances, n_points=1)


def test_shipped_trial_exact_values():
    ens = stance_ensemble()
    s = ens.stances
    assert s.bw_n == FUKUCHI_MASS_KG * G == 676.89
    assert s.n_steps == ens.n_steps == 81 and s.rejected == {} and s.per_source == (81,)
    bounds = s.steps[0].bounds
    assert bounds[0].tolist() == [34, 110] and bounds[-1].tolist() == [8913, 8989]
    assert s.mean_stance_s == pytest.approx(0.24581305339563597, rel=1e-12)
    expected = {  # (median, SD, count) over the stances: landmarks low-passed at 50 Hz
        "impact_peak_bw": (1.9970968415168455, 0.2241212146287757, 4),
        "impact_peak_t_s": (0.03742960455272204, 0.0064395993486097295, 4),
        "active_peak_bw": (2.581155945670037, 0.059258615432607055, 81),
        "active_peak_t_s": (0.10142129876280137, 0.004635665448097151, 81),
        "stance_s": (0.2433333333333323, 0.004746668747398808, 81),
    }
    for name, (median, sd, count) in expected.items():
        got = s.peak_summary(name)
        assert got[2] == count, name
        assert got[0] == pytest.approx(median, rel=1e-9), name
        assert got[1] == pytest.approx(sd, rel=1e-9), name
    assert ens.mean_bw.max() == pytest.approx(2.5885743670331225, rel=1e-9)
    assert ens.mean_bw[50] == pytest.approx(2.3990532169441656, rel=1e-9)
    assert ens.sd_bw[50] == pytest.approx(0.07515828998851282, rel=1e-9)
    assert ens.csv_text().splitlines()[2] == "1,2.45813,0.097944,0.0358595"


def test_reproduction_explorer_and_fit_cut_the_same_stances():
    fit = load_trials(shipped_trial(), mass_kg=FUKUCHI_MASS_KG)
    (fit_set,) = fit
    rep = reproduce(
        write=False,
        engines=["mujoco"],
        soles=["soft"],
        speeds=(8.0,),
        ka_values=(11.54,),
        kk_values=(8.46,),
        t_max=0.01,
        workers=1,
        progress=False,
    )
    repro_set = rep.ensemble.stances
    for other in (repro_set, load_stances()):
        assert other.n_steps == fit_set.n_steps == 81
        np.testing.assert_array_equal(other.steps[0].bounds, fit_set.steps[0].bounds)
        np.testing.assert_array_equal(other.steps[0].touchdown_s, fit_set.steps[0].touchdown_s)
        np.testing.assert_array_equal(other.steps[0].liftoff_s, fit_set.steps[0].liftoff_s)
    # the explorer's measured curve: the time-normalised fit stances, to the last bit
    shown = references()["fukuchi"]
    from_fit = stance_ensemble(fit_set)
    assert shown["n_steps"] == from_fit.n_steps == 81
    np.testing.assert_array_equal(shown["mean_bw"], from_fit.mean_bw)
    np.testing.assert_array_equal(shown["t_ms"], from_fit.t_ms)


def test_cavanagh_lafortune_values():
    cl = CAVANAGH_LAFORTUNE_1980
    assert (cl.impact_peak_bw.mean, cl.impact_peak_bw.sd) == (2.2, 0.4)
    assert (cl.active_peak_bw.mean, cl.active_peak_bw.sd) == (2.8, 0.3)
    assert (cl.active_peak_t_ms.mean, cl.contact_time_ms.mean) == (83.0, 188.0)
    assert cl.speed_kmh == pytest.approx(16.2)


def test_reproduction_reports_a_landmark_only_where_fit_would():
    """On the shipped trial only 4 of 81 filtered stances have an impact peak: the
    reproduction's table, like fit.json, gives none (with the count), not their median."""
    from grf_mujoco.forceplate import MIN_LANDMARK_SHARE
    from grf_mujoco.study.paper_report import measured_comparison

    ens = stance_ensemble()
    s = ens.stances
    assert s.landmark_summary("impact_peak_bw") == (None, None, 4)
    assert s.landmark_summary("active_peak_bw") == s.peak_summary("active_peak_bw")
    assert 4 < MIN_LANDMARK_SHARE * 81 <= 81
    (line,) = [x for x in measured_comparison([], ens, ["mujoco"]) if "Fukuchi" in x]
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[1] == "none (4 of 81 stances have one)" and cells[2] == "none"
    assert cells[3] == "2.58 ± 0.06" and cells[4] == "101" and cells[5] == "243 ± 5"
