"""The ground force: Cole et al. (1995), as fixed in model-spec.md.

F = Ac·[a·(−x1)^b + c·(−x1)^d·s(−ẋ1)] for x1 < 0, F = 0 for x1 ≥ 0, with
s(u) = sign(u)·abs(u)^e so that a non-integer e stays real during rebound, and
F clamped to F ≥ 0 by default (the ground cannot pull).  This is the only
implementation of the law: the MuJoCo callback, the reference integrator and
the logged GRF all call it.
"""

from __future__ import annotations

import math

import numpy as np


def cole_force(x1, xdot1, Ac, a, b, c, d, e, *, clamp: bool = True):
    """Vertical ground force on the foot (N).

    Args:
      x1: foot vertical position (m), negative in the ground; a float or an
        array of any shape.
      xdot1: foot vertical velocity (m/s), same shape as ``x1``.
      Ac, a, b, c, d, e: Cole coefficients (SI, x in metres).
      clamp: clip the force at 0 (default); ``False`` gives the raw law.

    Returns:
      A float for float inputs, else an array of the broadcast shape.

    Examples:
      The soft sole of the ``andrade2015`` preset, 1 cm into the ground and
      moving down at 0.5 m/s, then at rest at three depths (above the
      ground the force is 0):

      >>> from grf_mujoco import cole_force, make_params
      >>> p = make_params()
      >>> round(cole_force(-0.01, -0.5, p.Ac, p.a, p.b, p.c, p.d, p.e), 1)
      1603.8
      >>> x1 = np.array([0.01, -0.005, -0.01])
      >>> np.round(cole_force(x1, np.zeros(3), p.Ac, p.a, p.b, p.c, p.d, p.e), 1)
      array([  0. , 308.7, 910.3])
    """
    if isinstance(x1, float) and isinstance(xdot1, float):
        # Scalar path: the MuJoCo callback calls this at every force
        # evaluation, where NumPy's per-call overhead would dominate.
        if x1 >= 0.0:
            return 0.0
        pen = -x1
        u = -xdot1
        s = math.copysign(abs(u) ** e, u) if u != 0.0 else 0.0
        force = Ac * (a * pen**b + c * pen**d * s)
        return max(force, 0.0) if clamp else force
    x = np.asarray(x1, dtype=float)
    rate = -np.asarray(xdot1, dtype=float)
    depth = np.maximum(-x, 0.0)
    signed = np.sign(rate) * np.abs(rate) ** e
    raw = np.where(x < 0.0, Ac * (a * depth**b + c * depth**d * signed), 0.0)
    return np.maximum(raw, 0.0) if clamp else raw
