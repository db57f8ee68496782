"""The landmarks of one measured stance: impact and active peak, as the models define them.

The models' definitions (:mod:`grf_mujoco.metrics`): the impact peak is the
first local maximum within the first 50 ms, the active peak the highest
local maximum after it; measured curves carry noise of a few hundredths of
BW, so a maximum needs ``MEASURED_PROMINENCE_BW`` (the models' 0.005 BW
would call those wiggles peaks, an "active peak" at 40 ms).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from grf_mujoco.metrics import IMPACT_WINDOW_S

MEASURED_PROMINENCE_BW = 0.05


@dataclass(frozen=True)
class StepPeaks:
    """Landmarks of one measured stance (None where the curve has none).

    impact: the first local maximum within the first 50 ms (as for the
    models); active: the highest local maximum after it (after touchdown
    when there is no impact peak).  Both need ``MEASURED_PROMINENCE_BW``.
    """

    impact_peak_bw: float | None
    impact_peak_t_s: float | None
    active_peak_bw: float | None
    active_peak_t_s: float | None
    stance_s: float


def step_peaks(t_s: np.ndarray, grf_bw: np.ndarray) -> StepPeaks:
    """Impact and active peak of one measured stance; t_s, grf_bw shape (n,)."""
    t = np.asarray(t_s, dtype=float)
    y = np.asarray(grf_bw, dtype=float)
    maxima, _ = find_peaks(y, prominence=MEASURED_PROMINENCE_BW)
    early = maxima[t[maxima] <= IMPACT_WINDOW_S]
    i_imp = int(early[0]) if early.size else None
    later = maxima[maxima > (i_imp if i_imp is not None else 0)]
    i_act = int(later[np.argmax(y[later])]) if later.size else None

    def at(i):
        return (None, None) if i is None else (float(y[i]), float(t[i]))

    (imp, t_imp), (act, t_act) = at(i_imp), at(i_act)
    return StepPeaks(imp, t_imp, act, t_act, float(t[-1] - t[0]))
