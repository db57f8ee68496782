"""Where a stance video draws things: the side view's projection and the
drawn positions of the masses, pure NumPy (framing, labels, the 3D scene).

Drawing offsets (visual only, stated in the video's legend): in both models
m2 and m3 lie on the leg axis, and m4 sits at the hip (R4 = 0), so the masses
would hide each other.  m2 is drawn :data:`M2_SIDE` beside the leg axis and
m4 :data:`M4_ABOVE` further along it; the springs and dampers are drawn
between the drawn positions, so their length *changes* are the simulated
ones.  Everything else is at true scale.  The GRF's horizontal arrow is drawn
only where the foot is loaded (:func:`drawn_fx`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from grf_mujoco.metrics import FRICTION_MIN_LOAD_BW
from grf_mujoco.model import mass_radius as _model_radius
from grf_mujoco.result import StanceResult

M2_SIDE = 0.14  # m: m2 drawn this far beside the leg axis (toward the front)
M4_ABOVE = 0.38  # m: m4 drawn this far beyond the hip along the leg


@dataclass(frozen=True)
class View:
    """An orthographic side view: what world point sits where on the panel.

    ``center`` (x, z) in m maps to the panel centre; ``height`` is the world
    height (m) the panel shows; ``elevation`` in degrees (negative: looking down).
    """

    center: tuple[float, float]
    height: float
    elevation: float

    def basis(self) -> tuple[np.ndarray, np.ndarray]:
        """(right, up) unit vectors of the image plane in world coordinates, shape (3,)."""
        el = math.radians(self.elevation)
        # free camera at azimuth 90 deg: looking along +y, x to the right
        up = np.array([0.0, -math.sin(el), math.cos(el)])
        return np.array([1.0, 0.0, 0.0]), up

    def lookat(self) -> np.ndarray:
        """World point at the panel centre, on the plane y = 0, shape (3,)."""
        _, up = self.basis()
        cx, cz = self.center
        # the point on y = 0 whose image is the centre: (cx, 0, z) with z·up_z = cz
        return np.array([cx, 0.0, cz / up[2]])

    def project(self, points: np.ndarray, width: int, height: int) -> np.ndarray:
        """Pixel (column, row) of world points, shape (..., 3) -> (..., 2)."""
        right, up = self.basis()
        rel = np.asarray(points, float) - self.lookat()
        scale = height / self.height  # px per m
        col = width / 2.0 + (rel @ right) * scale
        row = height / 2.0 - (rel @ up) * scale
        return np.stack([col, row], axis=-1)


def drawn_fx(fz_bw: float | np.ndarray, fx_bw: float | np.ndarray) -> float | np.ndarray:
    """The horizontal GRF (BW) the green arrow shows: ``fx_bw`` where the
    vertical GRF ``fz_bw`` (BW) exceeds FRICTION_MIN_LOAD_BW, else 0 (no arrow).

    The 5-DOF model's hinge spring rests at the vertical, so it pushes
    horizontally from touchdown on, before the foot carries any load: a force
    no ground could give there (the friction it needs, abs(Fx)/Fz, is unbounded).
    :mod:`grf_mujoco.metrics` counts the required friction on the same loaded
    samples only.  Scalars, or arrays of one shape.
    """
    drawn = np.where(np.asarray(fz_bw) > FRICTION_MIN_LOAD_BW, fx_bw, 0.0)
    return float(drawn) if drawn.ndim == 0 else drawn


def mass_radius(mass: float) -> float:
    """Radius (m) of a mass's sphere: grf_mujoco.model.mass_radius, not a copy."""
    return float(_model_radius(mass))


def _leg_frame(kind: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leg axis e and its forward normal n per sample, shapes (n, 2) (x, z)."""
    th = q[:, 1] if kind == "5dof" else np.zeros(len(q))
    e = np.stack([-np.sin(th), np.cos(th)], axis=1)
    n = np.stack([np.cos(th), np.sin(th)], axis=1)
    return e, n


def drawn_points(result: StanceResult, q: np.ndarray) -> dict[str, np.ndarray]:
    """Where the masses are *drawn* for states ``q`` (n, nq): name -> (n, 2) (x, z).

    ``foot``, ``m3`` are the simulated positions; ``m2`` and ``m4`` carry the
    drawing offsets of the module docstring.  Pure NumPy, for framing and labels.
    """
    p = result.params
    cols = {name: q[:, i] for i, name in enumerate(result.coords)}
    x1, r2, r3, r4 = cols["x1"], cols["r2"], cols["r3"], cols["r4"]
    e, n = _leg_frame(result.kind, q)
    foot = np.stack([np.zeros_like(x1), x1], axis=1)
    return {
        "foot": foot,
        "m2": foot + (p.R2 + r2)[:, None] * e + M2_SIDE * n,
        "m3": foot + (p.R3 + r3)[:, None] * e,
        "m4": foot + (p.R3 + p.R4 + M4_ABOVE + r3 + r4)[:, None] * e,
    }
