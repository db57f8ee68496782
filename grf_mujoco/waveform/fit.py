"""The impact parameters Δt1, Δv1 of the two-mass waveform, fitted to a force record.

Clark et al. (2017) measure the lower limb's vertical deceleration from its
motion; a force-only record has none, so here Δt1 and Δv1 are fitted to the
training stance's rising edge and then held fixed for other strides
(:meth:`TwoMassFit.at`), whose contact and aerial times set the rest.

The rising edge is the measured curve from touchdown to mid-stance,
t in [0, RISING_EDGE_FRACTION·t_c] with the fraction 0.5: it runs up to where
the model's impulse 2 peaks (t_c/2), so it holds the whole early part the
impact shapes, and it needs no peak detection, which a flat or single-peaked
(fore-foot) curve would make fragile.  It holds impulse 1 whole whenever
2·Δt1 <= t_c/2.

Bounds: Δt1 in [5, 60] ms (capped below t_c/2, which the model needs) and
Δv1 in [0.2, 6] m/s.  Start: the best of a small grid of (Δt1, Δv1) by the
rising edge's squared error, then ``scipy.optimize.least_squares`` (trf)
from there: the cost has more than one valley (a short hard impact and a
long soft one can both lift the early curve), and one start can find the
wrong one.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from grf_mujoco.checks import check_number
from grf_mujoco.errors import ParameterError
from grf_mujoco.waveform.scores import rmse
from grf_mujoco.waveform.two_mass import M1_SHARE, TwoMass

#: the rising edge: touchdown to this fraction of the contact time
RISING_EDGE_FRACTION = 0.5
#: Δt1 bounds (s) and Δv1 bounds (m/s)
DT_BOUNDS_S = (0.005, 0.060)
DV_BOUNDS_MS = (0.2, 6.0)
#: the start grid
DT_STARTS_S = (0.010, 0.020, 0.030, 0.045)
DV_STARTS_MS = (0.5, 1.5, 3.0)
#: Δt1's upper bound stays this far below t_c/2 (the model's strict limit)
DT_MARGIN = 0.999


@dataclass(frozen=True)
class TwoMassFit:
    """A fitted two-mass waveform.

    Attributes:
      model: the fitted :class:`TwoMass` at the training stride's timing.
      window_s: the rising edge fitted, (0, RISING_EDGE_FRACTION·t_c) in s.
      rmse_bw: the fit's RMSE on the window's samples (BW).
      n_samples: how many samples the window held.
    """

    model: TwoMass
    window_s: tuple[float, float]
    rmse_bw: float
    n_samples: int

    def at(self, *, contact_s: float, aerial_s: float) -> TwoMass:
        """The same impact (Δt1, Δv1, m1 share) at another stride's contact and aerial times (s)."""
        return replace(self.model, contact_s=contact_s, aerial_s=aerial_s)


def fit_impact(
    t_s: np.ndarray,
    measured_bw: np.ndarray,
    *,
    contact_s: float,
    aerial_s: float,
    m1_share: float = M1_SHARE,
) -> TwoMassFit:
    """Fit Δt1 and Δv1 to a measured stance's rising edge (module text: window, bounds, start).

    Args:
      t_s: times from touchdown (s), increasing, shape (p,).
      measured_bw: the measured vertical force (BW) at ``t_s``, shape (p,).
      contact_s, aerial_s: the training stride's contact and aerial times (s).
      m1_share: m1 / mb.
    """
    t, y = _window(t_s, measured_bw, contact_s=contact_s)
    check_number("aerial_s", aerial_s, "s")
    hi_dt = min(DT_BOUNDS_S[1], DT_MARGIN * 0.5 * contact_s)
    lower = np.array([DT_BOUNDS_S[0], DV_BOUNDS_MS[0]])
    upper = np.array([hi_dt, DV_BOUNDS_MS[1]])

    def model(p: np.ndarray) -> TwoMass:
        return TwoMass(contact_s, aerial_s, float(p[0]), float(p[1]), m1_share=m1_share)

    def residual(p: np.ndarray) -> np.ndarray:
        return model(p).bw(t) - y

    starts = [np.clip([dt, dv], lower, upper) for dt in DT_STARTS_S for dv in DV_STARTS_MS]
    start = min(starts, key=lambda p: float(np.sum(residual(p) ** 2)))
    sol = least_squares(residual, start, bounds=(lower, upper), method="trf", x_scale=[0.01, 1.0])
    best = model(sol.x)
    return TwoMassFit(
        model=best, window_s=(0.0, float(t[-1])), rmse_bw=rmse(y, best.bw(t)), n_samples=int(t.size)
    )


def _window(
    t_s: np.ndarray, measured_bw: np.ndarray, *, contact_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """The rising edge's samples, t in [0, RISING_EDGE_FRACTION·t_c]: shapes (w,), (w,)."""
    contact_s = check_number("contact_s", contact_s, "s")
    t = np.asarray(t_s, dtype=float)
    y = np.asarray(measured_bw, dtype=float)
    if t.ndim != 1 or t.shape != y.shape:
        raise ParameterError(
            f"t_s, measured_bw: shapes {t.shape}, {y.shape}; expected equal shapes (p,)"
        )
    keep = (t >= 0.0) & (t <= RISING_EDGE_FRACTION * contact_s)
    if np.count_nonzero(keep) < 4:
        raise ParameterError(
            f"t_s: {np.count_nonzero(keep)} samples in the rising edge [0, "
            f"{RISING_EDGE_FRACTION * contact_s:g}] s; at least 4 needed to fit 2 parameters"
        )
    return t[keep], y[keep]
