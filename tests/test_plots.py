"""The GRF figure reads as a biomechanist expects: solid stance, faint tail, a legend for
every mark, the horizontal panel's caveat; figures saved at one DPI."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.image import imread

from grf_mujoco import make_params, simulate
from grf_mujoco.plots import DPI, MECHANISM_CAVEAT, TAIL_ALPHA, grf_figure, save_png


@pytest.fixture(scope="module")
def runs():
    return [simulate(make_params(sole="hard"), model=m) for m in ("4dof", "5dof")]


def curve_lines(ax):
    """(solid, tail) lines per run: a labelled line, then its faint tail."""
    # curves: more than the two points of a marker-free axhline, solid
    lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2 and ln.get_linestyle() == "-"]
    out, i = [], 0
    while i < len(lines):
        solid = lines[i]
        tail = lines[i + 1] if i + 1 < len(lines) and lines[i + 1].get_alpha() else None
        out.append((solid, tail))
        i += 2 if tail is not None else 1
    return out


def test_the_curve_is_solid_to_the_stance_end_and_faint_after(runs):
    fig = grf_figure(runs)
    for (solid, tail), r in zip(curve_lines(fig.axes[0]), runs):
        end_ms = r.metrics.stance_end_t_s * 1e3
        x, y = np.asarray(solid.get_xdata()), np.asarray(solid.get_ydata())
        assert x[-1] <= end_ms < x[-1] + r.t[1] * 1e3 + 1e-9 or x[-1] == pytest.approx(end_ms)
        assert solid.get_alpha() is None
        assert tail is not None and tail.get_alpha() == TAIL_ALPHA
        tx, ty = np.asarray(tail.get_xdata()), np.asarray(tail.get_ydata())
        assert tx[0] == x[-1]  # the tail starts where the solid curve ends
        np.testing.assert_array_equal(np.concatenate([y, ty[1:]]), r.grf_bw)  # what was run
        np.testing.assert_array_equal(np.concatenate([x, tx[1:]]), r.t * 1e3)


def test_the_legend_names_the_runs_the_markers_and_the_lines(runs):
    fig = grf_figure(runs)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert texts == [
        "4dof, hard sole",
        "5dof, hard sole",
        "impact / active peak",
        "trough between them",
        "stance end",
        "after it (no push-off)",
    ]
    # each run's stance end is drawn where its metrics put it
    ends = sorted(ln.get_xdata()[0] for ln in fig.axes[0].get_lines() if ln.get_linestyle() == ":")
    assert ends == sorted(r.metrics.stance_end_t_s * 1e3 for r in runs)


def test_the_horizontal_panel_has_its_caveat_and_no_invisible_shading(runs):
    fig = grf_figure(runs)
    ax = fig.axes[1]
    assert ax.get_title() == MECHANISM_CAVEAT
    assert "grey" not in ax.get_title()
    assert not ax.collections  # nothing shaded that a caption would have to name
    ((solid, tail),) = curve_lines(ax)  # the 5-DOF run only: the 4-DOF has no horizontal GRF
    np.testing.assert_array_equal(
        np.concatenate([solid.get_ydata(), tail.get_ydata()[1:]]), runs[1].grf_x_bw
    )


def test_saved_at_the_one_dpi(runs, tmp_path):
    fig = grf_figure(runs)
    save_png(fig, tmp_path / "g.png")
    h, w, _ = imread(tmp_path / "g.png").shape
    assert (w, h) == (round(fig.get_figwidth() * DPI), round(fig.get_figheight() * DPI))


def test_required_friction_carries_its_caveat_where_it_is_printed(runs):
    from grf_mujoco.demo import metrics_table
    from grf_mujoco.metrics import REQUIRED_FRICTION_NOTE

    five = runs[1]
    line = next(ln for ln in five.summary().splitlines() if "required friction" in ln)
    assert line.endswith(
        f"required friction {five.metrics.required_friction:.3f} ({REQUIRED_FRICTION_NOTE})"
    )
    _, md = metrics_table([{"model": r.kind, **r.metrics_dict()} for r in runs])
    assert md.endswith(f"\n\nrequired_friction: {REQUIRED_FRICTION_NOTE}.\n")
