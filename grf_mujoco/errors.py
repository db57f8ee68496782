"""The two errors grf_mujoco raises on purpose, and its one warning."""

from __future__ import annotations


class ParameterError(ValueError):
    """A bad input: the message is one line naming the parameter, value and unit."""


class SimulationError(RuntimeError):
    """A run that went wrong: the message says when, in what state, and what to try.

    Attributes:
      time: simulation time (s) at which the failure was detected, or None.
      state: the generalized positions and velocities there, or None.
    """

    def __init__(self, message: str, *, time: float | None = None, state=None):
        super().__init__(message)
        self.time = time
        self.state = state


class AccuracyWarning(UserWarning):
    """A result whose error estimate exceeds the tolerance asked for (explicit numerics)."""
