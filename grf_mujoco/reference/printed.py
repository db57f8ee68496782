"""The equations of Andrade et al. (2015) exactly as printed.

State (x1, r2, x3, x4, θ) and rates, with r3 = x3 − x1: the variables the
paper writes its equations in.  Transcribed from docs/model-spec.md, term by
term, so that a reader can check them against the paper; only k4 + k5 is
folded into k45 and ka + kk into the absolute k_theta.  They define no single
mechanism (docs/printed-equations.md lists how they differ from Lagrange's).
"""

from __future__ import annotations

import numpy as np

from grf_mujoco.params import Params


def printed_accelerations(
    params: Params, y: np.ndarray, yd: np.ndarray, force: np.ndarray | float
) -> np.ndarray:
    """(ẍ1, r̈2, ẍ3, ẍ4, θ̈) of the equations as printed (Andrade et al. 2015).

    Args:
      y, yd: (x1, r2, x3, x4, θ) and their rates, shape (..., 5).
      force: the ground force (N), shape (...) or a float.

    Returns:
      shape (..., 5).
    """
    p = params
    x1, r2, x3, x4, th = np.moveaxis(np.asarray(y, dtype=float), -1, 0)
    x1d, r2d, x3d, x4d, thd = np.moveaxis(np.asarray(yd, dtype=float), -1, 0)
    r3, r3d = x3 - x1, x3d - x1d
    cos, sin = np.cos(th), np.sin(th)
    m1, m2, m3, m4, g = p.m1, p.m2, p.m3, p.m4, p.g
    k1, k2, k3, k45, c1, c2, c4 = p.k1, p.k2, p.k3, p.k45, p.c1, p.c2, p.c4
    R2, R3 = p.R2, p.R3
    I_G = p.I_shank + m2 * R2**2 + m3 * R3**2
    a1 = force / m1 + (c1 / m1) * r3d * cos + (k1 * r3 + c2 * r2d + k2 * r2) / m1 * cos - g
    a_r2 = -a1 * cos - (c2 / m2) * r2d + (thd**2 - (k2 + k3) / m2) * r2 + (k3 / m2) * r3 - g
    a3 = (
        (c4 / m3) * (x4d - x3d)
        + k45 / m3 * (x4 - x3)
        - (k1 * r3 + k3 * (r3 - r2)) / m3 * cos
        - (c1 / m3) * r3d * cos
        - g
    )
    a4 = -(c4 / m4) * (x4d - x3d) - k45 / m4 * (x4 - x3) - g
    a_th = (
        (m2 * R2 + m3 * R3) / I_G * a1 * sin
        - 2 * (m2 * R2 * r2d + m3 * R3 * r3d) / I_G * thd
        - p.k_theta / I_G * th
        + m2 * R2 * g / I_G * sin
    )
    return np.stack(np.broadcast_arrays(a1, a_r2, a3, a4, a_th), axis=-1)


def printed_touchdown(params: Params, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """The printed system's touchdown state (y, ẏ), each shape (5,).

    x1 = r2 = x3 = x4 = 0, θ = θ0; ẋ1 = v1, ṙ2 = v2 − v1, ẋ3 = v3, ẋ4 = v4,
    θ̇ = ω0 (model-spec.md).  For ``"4dof"`` the hinge is locked at θ ≡ 0,
    where the printed equations are the 4-DOF model's.
    """
    p = params
    th, om = (p.theta0, p.omega0_effective) if kind == "5dof" else (0.0, 0.0)
    y = np.array([0.0, 0.0, 0.0, 0.0, th])
    yd = np.array([p.v1, p.v2 - p.v1, p.v3, p.v4, om])
    return y, yd


def to_result_coords(kind: str, y: np.ndarray, yd: np.ndarray):
    """(x1, r2, x3, x4, θ) → the result's (x1, [θ,] r2, r3, r4); shapes (..., 5) → (..., n)."""

    def convert(a):
        x1, r2, x3, x4, th = np.moveaxis(a, -1, 0)
        cols = [x1, th, r2, x3 - x1, x4 - x3] if kind == "5dof" else [x1, r2, x3 - x1, x4 - x3]
        return np.stack(cols, axis=-1)

    return convert(y), convert(yd)
