"""The result object: its outputs hold for every metric being undefined."""

import dataclasses
import json

import pytest

from grf_mujoco import make_params, simulate
from grf_mujoco.metrics import Metrics
from grf_mujoco.plots import grf_figure
from grf_mujoco.result import Status


@pytest.fixture(scope="module")
def run5():
    return simulate(make_params(), model="5dof", t_max=0.15)


METRIC_NAMES = [f.name for f in dataclasses.fields(Metrics) if f.name != "body_mass_kg"]
NOT_IN_SUMMARY = {"liftoff_t_s", "peak_bw", "peak_t_s"}  # liftoff shows as "(liftoff)"


@pytest.mark.parametrize("name", METRIC_NAMES)
def test_every_output_holds_when_a_metric_is_missing(run5, name):
    r = dataclasses.replace(run5, metrics=dataclasses.replace(run5.metrics, **{name: None}))
    text = r.summary()
    assert ("none" in text) == (name not in NOT_IN_SUMMARY)
    assert json.loads(r.metrics_json())[name] is None
    grf_figure([r])  # draws what is defined


def test_summary_with_no_metrics_at_all(run5):
    empty = dataclasses.replace(run5.metrics, **{n: None for n in METRIC_NAMES})
    text = dataclasses.replace(run5, metrics=empty).summary()
    assert "impact peak  none" in text and "loading rate none (max none)" in text
    assert "stance end   none" in text and "required friction none" in text


def test_status_and_success(run5):
    assert run5.status is Status.T_MAX and run5.success and not run5.liftoff
    assert run5.run_info()["status"] == "t_max" and run5.ground == "plugin"  # the default ground
    assert run5.reference is None
    ref = simulate(make_params(), model="4dof", t_max=0.05, engine="reference")
    assert ref.ground is None and ref.reference.equations == "lagrange" and ref.reference.nfev > 0


@pytest.mark.parametrize("name", METRIC_NAMES)
def test_tables_video_text_and_frames_hold_when_a_metric_is_missing(run5, name):
    from grf_mujoco.demo import metrics_table
    from grf_mujoco.video.frames import plan_frames
    from grf_mujoco.video.layout import caption_lines, peaks_text

    r = dataclasses.replace(run5, metrics=dataclasses.replace(run5.metrics, **{name: None}))
    csv_text, md = metrics_table([r.metrics_dict()])
    header, row = csv_text.splitlines()
    assert row.split(",")[header.split(",").index(name)] == ""  # empty CSV cell
    assert "–" in md  # the Markdown table's undefined mark
    assert "none" in peaks_text(r) or name not in {
        "impact_peak_bw",
        "impact_peak_t_s",
        "active_peak_bw",
        "active_peak_t_s",
    }
    caption_lines(r)
    plan = plan_frames(r, fps=10.0)
    assert plan.t[-1] <= r.t[-1] + 1e-12


def test_the_reproduction_figures_draw_a_curve_without_a_stance_end():
    from matplotlib.figure import Figure

    from grf_mujoco.study.cases import CaseSpec, run_case
    from grf_mujoco.study.figures import Panels

    outcome = run_case(CaseSpec(model="5dof", t_max=0.1), keep_curves=True)
    outcome = dataclasses.replace(outcome, metrics={**outcome.metrics, "stance_end_t_s": None})
    fig = Figure()
    Panels(fig).curve(fig.subplots(), "a", "label", "5dof", outcome, color="C0")
    (drawn,) = fig.axes[0].get_lines()  # one curve, no faint tail: no stance end to cut at
    assert fig.axes[0].get_gid() == "panel:a"
    assert len(drawn.get_xdata()) == len(outcome.t)  # drawn (before: None * 1e3 raised)
