"""The heat map of a sensitivity analysis: metrics (rows) × parameters (columns).

Colour: the total index ST (Sobol'; each cell also prints S1 / ST), or mu*
relative to the metric's largest (Morris); a metric that was not estimated
is a grey row saying so.  Matplotlib's object API only: no global state.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from grf_mujoco.sensitivity.answer import influence
from grf_mujoco.sensitivity.evaluate import METRICS

CMAP = "viridis"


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
        figsize=(1.3 * len(names) + 3.2, 0.55 * len(result.indices) + 1.8), layout="constrained"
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
                "not estimated (summary.md says why)",
                ha="center",
                va="center",
                fontsize=8,
                color="0.3",
            )
            continue
        for j, p in enumerate(names):
            text = (
                f"{m.values[p]['S1']:.2f} / {m.values[p]['ST']:.2f}" if sobol else f"{M[i, j]:.2f}"
            )
            ax.text(
                j,
                i,
                text,
                ha="center",
                va="center",
                fontsize=8,
                color="white" if M[i, j] < 0.6 else "black",
            )
    what = "S1 / ST (colour: ST)" if sobol else "mu* / largest mu* of the metric"
    ax.set_title(
        f"{'Sobol' if sobol else 'Morris'} indices, N = {result.design.n}: {what}", fontsize=10
    )
    fig.colorbar(image, ax=ax, label="ST" if sobol else "relative mu*")
    return fig
