"""Accuracy as a number the caller sets: the tolerances on the vertical GRF (BW).

A tolerance is the largest vertical-GRF error, in body weights over the
stance, against the exact solution of the same equations, that a caller
accepts.  The default is what the former fixed numerics (RK4 at 1e-4 s)
achieved on the presets; studies that run thousands of stances use the
fast setting.
"""

from __future__ import annotations

DEFAULT_TOL_BW = 1e-4  # simulate() and simulate_many() unless told otherwise
STUDY_TOL_BW = 1e-3  # the fast setting: sweeps, fits, sensitivity, the explorer
