"""Stride timing from a force record: contact and aerial times.

Contact time is a kept stance's duration, from the rise through ``on_n``
to its last fall through it, both interpolated between samples (as
:mod:`.steps` finds touchdown and liftoff, and :mod:`.ensemble` its stance
time).  Aerial time runs from one stance's liftoff to the next stance's
touchdown, and is taken only where the two are consecutive runs of the
record: a rejected run between them (partial, too short or too long, off the
median) means a step is missing or wrong, and the flight around it is not
one.  Both feet on one plate (a treadmill) give a flight between every two
steps; a record of single stances (overground, one plate) gives none, and
the aerial summary is then empty: its consumer must say so.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from grf_mujoco.forceplate.steps import Detection, Steps, detect_steps


def _mean(values: np.ndarray) -> float | None:
    return float(values.mean()) if values.size else None


def _sd(values: np.ndarray) -> float | None:
    return float(values.std(ddof=1)) if values.size > 1 else None


@dataclass(frozen=True)
class StrideTiming:
    """Contact and aerial times of one or more records.

    Attributes:
      contact_s: each kept stance's contact time (s), shape (k,).
      aerial_s: each flight between two consecutive kept stances of one
        record (s), shape (j,), j <= k - 1 per record; empty without flights.
    """

    contact_s: np.ndarray
    aerial_s: np.ndarray

    @property
    def mean_contact_s(self) -> float | None:
        return _mean(self.contact_s)

    @property
    def sd_contact_s(self) -> float | None:
        """ddof = 1; None under two stances."""
        return _sd(self.contact_s)

    @property
    def mean_aerial_s(self) -> float | None:
        """None without a flight (a record of single stances)."""
        return _mean(self.aerial_s)

    @property
    def sd_aerial_s(self) -> float | None:
        """ddof = 1; None under two flights."""
        return _sd(self.aerial_s)

    @property
    def mean_step_s(self) -> float | None:
        """Mean contact plus mean aerial time (s); None without either."""
        c, a = self.mean_contact_s, self.mean_aerial_s
        return None if c is None or a is None else c + a

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """The JSON-ready summary: {"contact_s"|"aerial_s": {"mean", "sd", "n"}}."""
        return {
            "contact_s": {
                "mean": self.mean_contact_s,
                "sd": self.sd_contact_s,
                "n": int(self.contact_s.size),
            },
            "aerial_s": {
                "mean": self.mean_aerial_s,
                "sd": self.sd_aerial_s,
                "n": int(self.aerial_s.size),
            },
        }


def steps_timing(steps: Steps) -> StrideTiming:
    """The timing of one record's detected stances (module text: the rules)."""
    consecutive = np.diff(steps.run_index) == 1  # no rejected run between the two
    aerial = (steps.touchdown_s[1:] - steps.liftoff_s[:-1])[consecutive]
    return StrideTiming(contact_s=steps.liftoff_s - steps.touchdown_s, aerial_s=aerial)


def stride_timing(
    force_n: np.ndarray, *, rate_hz: float, detection: Detection | None = None
) -> StrideTiming:
    """Contact and aerial times of one vertical force record.

    Args:
      force_n: vertical force (N), shape (n,).
      rate_hz: sampling rate (Hz).
      detection: the stance detection's levels (default :class:`Detection`).
    """
    return steps_timing(detect_steps(force_n, rate_hz=rate_hz, detection=detection))


def pool_timing(timings: Sequence[StrideTiming]) -> StrideTiming:
    """Several records' timings as one: their stances and their flights (never across records)."""
    return StrideTiming(
        contact_s=np.concatenate([np.zeros(0)] + [t.contact_s for t in timings]),
        aerial_s=np.concatenate([np.zeros(0)] + [t.aerial_s for t in timings]),
    )
