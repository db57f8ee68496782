"""The heat map of a sensitivity analysis: metrics (rows) × parameters (columns).

Colour: the total index ST (Sobol'; each cell prints ST and S1 with their 95 %
confidence intervals), or mu* relative to the metric's largest (Morris, with
its interval); a metric that was not estimated is a grey row saying so.  A
note under the map says what the intervals are and why an index can be
negative.  Matplotlib's object API only: no global state.
"""

from __future__ import annotations

import textwrap

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from grf_mujoco.sensitivity.answer import influence
from grf_mujoco.sensitivity.evaluate import METRICS

CMAP = "viridis"
#: the figure's note: what the ± are, and why an index below zero is no error
NOTE_SOBOL = (
    "± : 95 % confidence interval (SALib's bootstrap). The indices are estimated from "
    "N samples: an index below 0 is estimator noise around 0, and does not differ from 0 "
    "where its interval includes 0."
)
NOTE_MORRIS = "± : 95 % confidence interval of mu* (SALib's bootstrap)."


def cell_text(values: dict[str, float], *, sobol: bool, relative: float) -> str:
    """One cell: ST and S1 with their intervals (Sobol'), or relative mu* and its interval."""
    if sobol:
        return (
            f"ST {values['ST']:.2f} ± {values['ST_conf']:.2f}\n"
            f"S1 {values['S1']:.2f} ± {values['S1_conf']:.2f}"
        )
    scale = relative / values["mu_star"] if values["mu_star"] else 0.0
    return f"{relative:.2f} ± {values['mu_star_conf'] * scale:.2f}"


def index_matrix(result) -> np.ndarray:
    """Shape (metrics, params): the coloured value, NaN where not estimated."""
    names = result.space.names
    M = np.full((len(result.indices), len(names)), np.nan)
    for i, m in enumerate(result.indices):
        if m.estimated:
            M[i] = [influence(m, p).value for p in names]
    return M


def heatmap_figure(result) -> Figure:
    """The figure (``result``: a :class:`~grf_mujoco.sensitivity.pipeline.SensitivityResult`)."""
    names = result.space.names
    sobol = result.design.method == "sobol"
    M = index_matrix(result)
    fig = Figure(
        figsize=(1.6 * len(names) + 3.2, 0.7 * len(result.indices) + 2.2), layout="constrained"
    )
    ax = fig.add_subplot()
    cmap = colormaps[CMAP].with_extremes(bad="0.85")  # grey: not estimated
    image = ax.imshow(np.clip(M, 0, 1), cmap=cmap, vmin=0, vmax=1, aspect="auto")
    ax.set_xticks(
        range(len(names)), [result.space.label(n) for n in names], rotation=30, ha="right"
    )
    ax.set_yticks(
        range(len(result.indices)), [METRICS.get(m.metric, m.metric) for m in result.indices]
    )
    for i, m in enumerate(result.indices):
        if not m.estimated:
            ax.text(
                (len(names) - 1) / 2,
                i,
                "not estimated (the report says why: summary.md, or reproduce_claims.md)",
                ha="center",
                va="center",
                fontsize=8,
                color="0.3",
            )
            continue
        for j, p in enumerate(names):
            ax.text(
                j,
                i,
                cell_text(m.values[p], sobol=sobol, relative=M[i, j]),
                ha="center",
                va="center",
                fontsize=7,
                color="white" if M[i, j] < 0.6 else "black",
            )
    what = (
        "total ST and first-order S1 (colour: ST)" if sobol else "mu* / largest mu* of the metric"
    )
    ax.set_title(
        f"{'Sobol' if sobol else 'Morris'} indices, N = {result.design.n}: {what}", fontsize=10
    )
    fig.colorbar(image, ax=ax, label="ST" if sobol else "relative mu*")
    width = int(fig.get_figwidth() * 15)  # characters of 7-pt text a line holds
    note = textwrap.fill(NOTE_SOBOL if sobol else NOTE_MORRIS, width)
    fig.supxlabel(note, fontsize=7)
    return fig
