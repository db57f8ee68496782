"""The two-mass vertical GRF waveform of Clark, Ryan & Weyand (2017).

Clark, K. P., Ryan, L. J., Weyand, P. G. (2017). A general relationship links
gait mechanics and running ground reaction forces. J Exp Biol 220:247–258,
doi:10.1242/jeb.138057; earlier Clark, K. P., Weyand, P. G. (2014). Foot
speed, foot-strike and footwear: linking gait mechanics and running ground
reaction forces. J Exp Biol 217:2037–2040, doi:10.1242/jeb.099523.

The body's mass mb is split into the stance foot and shank, m1 = 0.08·mb, and
the rest, m2 = 0.92·mb (both stated in the 2017 abstract).  The vertical force
of one stance is the sum of two impulses, each a raised-cosine ("bell") curve
(see docs/two-mass.md for what was checked against the paper and what is our
reading of it)::

    F_i(t) = A_i · ½ [1 + cos(π (t − B_i) / C_i)]   for |t − B_i| <= C_i, else 0
    ∫ F_i dt = A_i · C_i

    impulse 1 (m1, the lower limb's collision):
        B1 = C1 = Δt1                 (starts at touchdown, peaks at Δt1)
        t1 = 2·Δt1                    (its duration)
        J1 = m1 · (Δv1 + g·t1)        (momentum change plus m1's weight over t1)
        A1 = J1 / C1
    impulse 2 (m2, the rest of the body):
        B2 = C2 = t_c / 2             (spans the whole contact)
        J2 = J_total − J1,  J_total = mb·g·(t_c + t_a)
        A2 = J2 / C2
    F(t) = F1(t) + F2(t)

``J_total`` holds because over one step (contact t_c plus aerial t_a) the mean
vertical force is body weight.  Here forces are in body weights (F / (mb·g)),
impulses in BW·s and times in s, so J_total = t_c + t_a BW·s whatever mb is.
g is the models' g (:data:`grf_mujoco.forceplate.readers.G`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grf_mujoco.checks import check_number
from grf_mujoco.errors import ParameterError
from grf_mujoco.forceplate.readers import G

#: m1 / mb: the stance foot and shank (Clark et al. 2017)
M1_SHARE = 0.08


def bell(t_s: np.ndarray, *, amplitude: float, center_s: float, half_width_s: float) -> np.ndarray:
    """The raised cosine A·½[1 + cos(π(t − B)/C)] on abs(t − B) <= C, zero outside.

    Args:
      t_s: times (s), any shape.
      amplitude: A, the peak (at t = B), in the caller's force unit.
      center_s: B (s); half_width_s: C (s), > 0.  Its integral is A·C.
    Returns: an array of ``t_s``'s shape.
    """
    t = np.asarray(t_s, dtype=float)
    phase = (t - center_s) / half_width_s
    inside = np.abs(phase) <= 1.0
    return np.where(
        inside, amplitude * 0.5 * (1.0 + np.cos(np.pi * np.clip(phase, -1.0, 1.0))), 0.0
    )


@dataclass(frozen=True)
class TwoMass:
    """One stride's two-mass waveform.

    Attributes:
      contact_s: contact time t_c (s).
      aerial_s: aerial time t_a (s), from liftoff to the next touchdown.
      impact_dt_s: Δt1 (s), touchdown to the end of the lower limb's
        deceleration; impulse 1 lasts 2·Δt1.
      impact_dv_ms: Δv1 (m/s), the lower limb's vertical velocity change over
        Δt1, > 0 for a downward velocity removed (= a1·Δt1 for a measured mean
        deceleration a1).
      m1_share: m1 / mb (default :data:`M1_SHARE`).
      g: gravity (m/s²) (default the models' :data:`~grf_mujoco.forceplate.readers.G`).
    """

    contact_s: float
    aerial_s: float
    impact_dt_s: float
    impact_dv_ms: float
    m1_share: float = M1_SHARE
    g: float = G

    def __post_init__(self) -> None:
        check_number("contact_s", self.contact_s, "s")
        check_number("aerial_s", self.aerial_s, "s")
        check_number("impact_dt_s", self.impact_dt_s, "s")
        check_number("impact_dv_ms", self.impact_dv_ms, "m/s")
        check_number("m1_share", self.m1_share, upper=1.0)
        check_number("g", self.g, "m/s²")
        # Impulse 1 spans [0, 2·Δt1]; past t_c it would push on a foot in the
        # air and the step's impulse would no longer be mb·g·(t_c + t_a).
        if not self.impact_dt_s < 0.5 * self.contact_s:
            raise ParameterError(
                f"impact_dt_s = {self.impact_dt_s:g} s: must be < contact_s/2 = "
                f"{0.5 * self.contact_s:g} s (impulse 1 lasts 2·Δt1 within the contact)"
            )
        if not self.j2_bw_s > 0.0:
            raise ParameterError(
                f"impact_dv_ms = {self.impact_dv_ms:g} m/s: impulse 1 ({self.j1_bw_s:g} BW·s) "
                f"must be < the step's impulse t_c + t_a = {self.impulse_bw_s():g} BW·s"
            )

    def impulse_bw_s(self) -> float:
        """The step's total vertical impulse, J_total / (mb·g) = t_c + t_a (BW·s)."""
        return float(self.contact_s + self.aerial_s)

    @property
    def j1_bw_s(self) -> float:
        """Impulse 1, m1·(Δv1 + g·2Δt1) / (mb·g) (BW·s)."""
        return self.m1_share * (self.impact_dv_ms + self.g * 2.0 * self.impact_dt_s) / self.g

    @property
    def j2_bw_s(self) -> float:
        """Impulse 2, J_total − J1 (BW·s)."""
        return self.impulse_bw_s() - self.j1_bw_s

    @property
    def a1_bw(self) -> float:
        """Impulse 1's peak A1 = J1/Δt1 (BW), at t = Δt1."""
        return self.j1_bw_s / self.impact_dt_s

    @property
    def a2_bw(self) -> float:
        """Impulse 2's peak A2 = J2/(t_c/2) (BW), at t = t_c/2."""
        return self.j2_bw_s / (0.5 * self.contact_s)

    def components_bw(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Impulse 1's and 2's curves (BW) at times ``t_s`` (s) from touchdown, shaped as t_s."""
        f1 = bell(
            t_s, amplitude=self.a1_bw, center_s=self.impact_dt_s, half_width_s=self.impact_dt_s
        )
        half = 0.5 * self.contact_s
        f2 = bell(t_s, amplitude=self.a2_bw, center_s=half, half_width_s=half)
        return f1, f2

    def bw(self, t_s: np.ndarray) -> np.ndarray:
        """The waveform F1 + F2 (BW) at times ``t_s`` (s) from touchdown; zero outside [0, t_c]."""
        f1, f2 = self.components_bw(t_s)
        return f1 + f2
