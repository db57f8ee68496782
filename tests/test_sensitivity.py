"""Global sensitivity (grf_mujoco.sensitivity): known indices, the model's zeros, seeds,
convergence, missing values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from grf_mujoco.errors import ParameterError
from grf_mujoco.sensitivity import (
    ModelSetup,
    Outputs,
    Space,
    model_evaluator,
    model_space,
    run_sensitivity,
)
from grf_mujoco.sensitivity.analysis import complete_blocks
from grf_mujoco.sensitivity.answer import MATTERS, NEGLIGIBLE, influence
from grf_mujoco.sensitivity.evaluate import evaluate_model
from grf_mujoco.sensitivity.heatmap import heatmap_figure
from grf_mujoco.sensitivity.report import summary_markdown
from grf_mujoco.sensitivity.space import default_range

PI = math.pi
A, B = 7.0, 0.1  # the Ishigami function's usual constants


def ishigami_indices() -> tuple[list[float], list[float], float]:
    """(S1, ST, S13) of the Ishigami function on [-pi, pi]^3, analytically (Sobol' & Levitan
    1999)."""
    v = A**2 / 8 + B * PI**4 / 5 + B**2 * PI**8 / 18 + 0.5
    v1 = 0.5 * (1 + B * PI**4 / 5) ** 2
    v2 = A**2 / 8
    v13 = B**2 * PI**8 * (1 / 18 - 1 / 50)
    return [v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v], v13 / v


ISHIGAMI = Space(("x1", "x2", "x3"), ((-PI, PI),) * 3, ("1", "1", "1"))


def ishigami(X: np.ndarray, *, drop: float = 0.0, rng_seed: int = 7) -> Outputs:
    """The Ishigami function as an evaluator; ``drop``: a share of values missing at random."""
    y = np.sin(X[:, 0]) + A * np.sin(X[:, 1]) ** 2 + B * X[:, 2] ** 4 * np.sin(X[:, 0])
    y = y.copy()
    y[np.random.default_rng(rng_seed).random(y.size) < drop] = np.nan
    status = tuple("failed" if math.isnan(v) else "ok" for v in y)
    return Outputs(("f",), y[:, None], status, tuple(None for _ in y))


def within(value: float, conf: float, truth: float) -> bool:
    return abs(value - truth) <= conf


def test_ishigami_recovers_the_analytic_indices_within_their_intervals():
    s1, st, s13 = ishigami_indices()
    res = run_sensitivity(ISHIGAMI, ishigami, n=1024, seed=3)
    m = res.metric("f")
    assert m.n_used == m.n_blocks == 1024 and res.design.X.shape == (1024 * 8, 3)
    for i, p in enumerate(ISHIGAMI.names):
        v = m.values[p]
        assert within(v["S1"], v["S1_conf"], s1[i]), (p, v, s1[i])
        assert within(v["ST"], v["ST_conf"], st[i]), (p, v, st[i])
        assert v["ST_conf"] < 0.1  # the intervals are informative, not just wide
    s2, conf = m.s2[("x1", "x3")]
    assert within(s2, conf, s13)
    assert within(*m.s2[("x1", "x2")], 0.0) and within(*m.s2[("x2", "x3")], 0.0)


def test_values_missing_at_random_drop_whole_blocks_and_keep_the_indices():
    s1, st, _ = ishigami_indices()
    res = run_sensitivity(
        ISHIGAMI, lambda X: ishigami(X, drop=0.01), n=1024, seed=3, second_order=False
    )
    m = res.metric("f")
    y = res.outputs.Y[:, 0].reshape(-1, 5)  # blocks of d + 2 = 5 rows
    assert m.n_used == int(np.isfinite(y).all(axis=1).sum()) < m.n_blocks == 1024
    assert 0.02 < m.missing_share < 0.08  # 1 - 0.99^5
    for i, p in enumerate(ISHIGAMI.names):
        v = m.values[p]
        assert within(v["S1"], v["S1_conf"], s1[i]) and within(v["ST"], v["ST_conf"], st[i])
    text = summary_markdown(res)
    assert f"| f | {m.n_used} of 1024 | conditional on the metric being defined |" in text


def test_values_missing_where_an_input_is_high_are_reported_as_not_at_random():
    def fn(X):
        out = ishigami(X)
        y = np.where(X[:, 1] > 2.5, np.nan, out.Y[:, 0])  # x2 beyond 2.5: the top 10 %
        return Outputs(("f",), y[:, None], out.status, out.error)

    res = run_sensitivity(ISHIGAMI, fn, n=256, seed=1, second_order=False)
    text = summary_markdown(res)
    line = next(s for s in text.splitlines() if s.startswith("| f |"))
    assert "conditional on the metric being defined" in line
    assert "mostly at high x2" in line and "not at random" in line
    full = run_sensitivity(ISHIGAMI, ishigami, n=256, seed=1, second_order=False)
    assert "| f | 256 of 256 |  |  |" in summary_markdown(full)


def test_a_metric_missing_too_often_or_constant_is_not_estimated():
    def fn(X):
        out = ishigami(X, drop=0.2)
        const = np.ones((X.shape[0], 1))
        return Outputs(("f", "c"), np.hstack([out.Y, const]), out.status, out.error)

    res = run_sensitivity(ISHIGAMI, fn, n=64, seed=1, second_order=False)
    f, c = res.metric("f"), res.metric("c")
    assert not f.estimated and "missing in" in f.reason and f.values == {}
    assert not c.estimated and "constant" in c.reason
    with pytest.raises(ParameterError, match="max-missing"):
        run_sensitivity(ISHIGAMI, fn, n=64, max_missing=1.0)


def test_morris_gives_the_slopes_of_a_linear_function():
    coef = np.array([3.0, -1.0, 0.0])
    space = Space(("x1", "x2", "x3"), ((0.0, 2.0), (1.0, 5.0), (-1.0, 1.0)), ("1",) * 3)

    def linear(X):
        y = X @ coef
        return Outputs(("y",), y[:, None], ("ok",) * len(y), (None,) * len(y))

    res = run_sensitivity(space, linear, method="morris", n=20, seed=2)
    m = res.metric("y")
    widths = np.array([2.0, 4.0, 2.0])  # an elementary effect is per unit of the range
    for i, p in enumerate(space.names):
        assert m.values[p]["mu_star"] == pytest.approx(abs(coef[i]) * widths[i], abs=1e-9)
        assert m.values[p]["mu"] == pytest.approx(coef[i] * widths[i], abs=1e-9)
        assert m.values[p]["sigma"] == pytest.approx(0.0, abs=1e-9)
    assert influence(m, "x3").verdict == NEGLIGIBLE and influence(m, "x1").verdict == MATTERS


# ---- the GRF model --------------------------------------------------------------------

IMPACT = ("impact_peak_bw", "impact_peak_t_s", "loading_rate_bw_s")


def model_run(
    names,
    *,
    model="5dof",
    n=16,
    seed=1,
    t_max=0.05,
    second_order=False,
    fixed=None,
    ranges=None,
    allow_unphysical=False,
    max_missing=0.25,
    **kw,
):
    setup = ModelSetup(
        model=model, t_max=t_max, fixed=fixed or {}, allow_unphysical=allow_unphysical
    )
    space = model_space(
        names,
        model=model,
        preset=setup.preset,
        sole=setup.sole,
        fixed=setup.fixed,
        ranges=ranges,
        allow_unphysical=allow_unphysical,
    )
    return run_sensitivity(
        space,
        model_evaluator(setup, space=space, **kw),
        n=n,
        seed=seed,
        second_order=second_order,
        setup=setup,
        max_missing=max_missing,
    )


def test_a_parameter_that_does_not_enter_the_model_gets_zero():
    # ka acts only through the 5-DOF hinge: the 4-DOF space refuses it (tests/
    # test_params_unused.py); evaluated on the 4-DOF model anyway, each of its
    # cross-samples repeats its base run, and the estimator must say so
    with pytest.raises(ParameterError, match="the 4-DOF model has no ankle spring"):
        model_space(["k1", "ka"], model="4dof", preset="andrade2015", sole="soft")
    setup = ModelSetup(model="4dof", t_max=0.05)
    space = model_space(["k1", "ka"], model="5dof", preset="andrade2015", sole="soft")
    evaluate = model_evaluator(setup, space=space)
    res = run_sensitivity(space, evaluate, n=16, seed=1, second_order=True, setup=setup)
    for name in IMPACT:
        m = res.metric(name)
        assert m.estimated
        assert abs(m.values["ka"]["S1"]) < 1e-12 and abs(m.values["ka"]["ST"]) < 1e-12
        assert m.values["k1"]["ST"] > 0.5  # k1 carries the variance
        assert influence(m, "ka").verdict == NEGLIGIBLE
    assert within(*res.metric("impact_peak_bw").s2[("k1", "ka")], 0.0)  # S2: noise around 0


def test_short_runs_cut_the_stance_metrics_and_say_so():
    res = model_run(["speed", "ka"], n=8, t_max=0.05)
    assert set(res.outputs.status) == {"cut"}
    for name in ("active_peak_bw", "stance_end_t_s", "impulse_bw_s"):
        m = res.metric(name)
        assert not m.estimated and m.n_used == 0
        assert np.isnan(res.outputs.Y[:, res.outputs.metrics.index(name)]).all()
    assert res.metric("impact_peak_bw").estimated
    # the 4-DOF stance outlasts 0.4 s a little, but its wave has ended by then: not cut
    space = model_space(["k1"], model="4dof", preset="andrade2015", sole="soft")
    out = evaluate_model(space, np.array([[6000.0]]), ModelSetup(model="4dof", t_max=0.4))
    assert out.status == ("t_max",) and np.isfinite(out.Y).all()
    assert 0.3 < out.Y[0, out.metrics.index("stance_end_t_s")] < 0.4


def test_the_same_seed_gives_the_same_numbers_and_another_seed_others():
    a = model_run(["speed", "ka"], n=8, seed=5)
    b = model_run(["speed", "ka"], n=8, seed=5, chunk_size=5)  # other chunks: the same runs
    c = model_run(["speed", "ka"], n=8, seed=6)
    assert np.array_equal(a.design.X, b.design.X)
    assert np.array_equal(a.outputs.Y, b.outputs.Y, equal_nan=True)
    assert a.metric("impact_peak_bw").values == b.metric("impact_peak_bw").values
    assert not np.array_equal(a.design.X, c.design.X)


def test_indices_at_n_and_4n_agree_within_their_intervals():
    coarse = model_run(["speed", "a", "ka"], n=32, seed=2)
    fine = model_run(["speed", "a", "ka"], n=128, seed=2)
    for name in ("impact_peak_bw", "loading_rate_bw_s"):
        c, f = coarse.metric(name), fine.metric(name)
        for p in ("speed", "a", "ka"):
            for k in ("S1", "ST"):
                assert within(c.values[p][k], c.values[p][f"{k}_conf"], f.values[p][k]), (
                    name,
                    p,
                    k,
                )
        # the interval narrows about as 1/sqrt(N): half as wide at 4N (speed dominates)
        assert f.values["speed"]["ST_conf"] < 0.75 * c.values["speed"]["ST_conf"]


def test_failed_runs_are_counted_and_leave_out_their_blocks():
    # a sole this soft and undamped lets a foot landing at 6 m/s sink past the 15 cm limit
    res = model_run(
        ["a", "k1"],
        model="4dof",
        n=16,
        t_max=0.06,
        fixed={"v1": -6.0, "v2": -6.0, "v3": -6.0, "v4": -6.0, "c": 100.0},
        ranges={"a": (1e3, 1e5)},
        max_missing=0.9,
    )
    out = res.outputs
    failed = np.array([s == "failed" for s in out.status])
    assert 0 < failed.sum() < failed.size
    assert np.isnan(out.Y[failed]).all() and all(
        "15 cm" in out.error[i] for i in np.where(failed)[0]
    )
    m = res.metric("impact_peak_bw")
    assert m.n_used == int(complete_blocks(np.where(failed, np.nan, 0.0), 4).sum())
    assert f"{failed.sum()} of {failed.size} runs failed" in summary_markdown(res)


def test_default_ranges():
    def rng(name, preset="andrade2015", sole="soft"):
        return default_range(name, preset=preset, sole=sole)

    # the paper's tested ranges, and the sole's between the sources' two soles
    assert rng("speed") == (8.0, 24.0) and rng("v0") == pytest.approx((8 / 3.6, 24 / 3.6))
    assert rng("ka") == (7.03, 18.66) and rng("kk") == (6.06, 13.86)
    assert rng("a") == (0.6e6, 1.0e6) and rng("b") == (1.38, 1.56) and rng("d") == (0.73, 0.75)
    # +-30 % of the preset's value elsewhere, in the user's unit (theta0 = 15 deg)
    assert rng("k1") == pytest.approx((4200.0, 7800.0))
    assert rng("k2", preset="liu_nigg2000") == pytest.approx((4200.0, 7800.0))
    assert rng("v1") == pytest.approx((-1.248, -0.672))
    assert rng("theta0") == pytest.approx((10.5, 19.5))
    assert rng("Ac", sole="hard") == pytest.approx((1.4, 2.6))  # a sole's, not a preset's, value
    # omega0 in deg/s; a range given replaces the default, the rest keep theirs
    assert rng("omega0") == pytest.approx((-195.0, -105.0))
    space = model_space(["ka", "g"], preset="andrade2015", sole="soft", ranges={"ka": (0.0, 60.0)})
    assert space.bounds == ((0.0, 60.0), pytest.approx((6.867, 12.753)))
    with pytest.raises(ParameterError, match="k5"):
        rng("k5")


def test_the_heat_map_shows_each_index_with_its_interval_and_explains_negative_ones():
    res = model_run(["k1", "ka"], n=8)
    fig = heatmap_figure(res)
    (ax,) = [a for a in fig.axes if a.get_images()]
    texts = {
        (round(t.get_position()[0]), round(t.get_position()[1])): t.get_text() for t in ax.texts
    }
    for i, m in enumerate(res.indices):
        if not m.estimated:
            continue
        for j, p in enumerate(res.space.names):
            v = m.values[p]
            assert texts[(j, i)] == (
                f"ST {v['ST']:.2f} ± {v['ST_conf']:.2f}\nS1 {v['S1']:.2f} ± {v['S1_conf']:.2f}"
            )
    (note,) = (t.get_text().replace("\n", " ") for t in fig.texts)
    assert "95 % confidence interval" in note
    assert "an index below 0 is estimator noise around 0" in note
