"""Checks several test modules share (imported by name: pytest puts tests/ on sys.path)."""

import numpy as np


def peak_room(t, y, end: float) -> float:
    """How far a refined peak may lie above the highest sample up to ``end`` (BW).

    A third of the larger drop from that sample to its neighbours: the bound
    of :func:`grf_mujoco.metrics._vertex` for spacings within twofold of each other.
    """
    y = np.asarray(y, dtype=float)[
        : int(np.searchsorted(np.asarray(t, dtype=float), end, side="right"))
    ]
    i = int(np.argmax(y))
    return 0.0 if i in (0, len(y) - 1) else (y[i] - min(y[i - 1], y[i + 1])) / 3 + 1e-12
