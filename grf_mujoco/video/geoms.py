"""Drawing primitives of the 3D panels: geoms appended to a MuJoCo scene
(``mujoco.MjvScene``) after the model's own, for the springs, dampers, arrows
and backdrop that MuJoCo's model has no geoms for.  Points are world (x, y, z)
in m, shape (3,).
"""

from __future__ import annotations

import mujoco
import numpy as np

EYE = np.eye(3).ravel()  # an identity orientation, as MuJoCo's flat 3x3
ZERO3 = np.zeros(3)
SPRING_RGBA = np.array([0.16, 0.42, 0.78, 1.0], np.float32)
DAMPER_RGBA = np.array([0.22, 0.22, 0.25, 1.0], np.float32)
ROD_RGBA = np.array([0.7, 0.7, 0.72, 1.0], np.float32)
BACKDROP_RGBA = np.array([0.97, 0.975, 0.985, 1.0], np.float32)


def backdrop(scn: mujoco.MjvScene, look: np.ndarray) -> None:
    """A flat light wall behind the scene, centred on ``look`` (x, y, z): MuJoCo
    clears to black, and a skybox costs more than the whole scene with software OpenGL."""
    back = add_geom(
        scn,
        mujoco.mjtGeom.mjGEOM_BOX,
        np.array([50.0, 0.01, 50.0]),
        np.array([look[0], 1.5, look[2]]),
        EYE,
        BACKDROP_RGBA,
    )
    back.emission = 1.0
    back.castshadow = 0


def add_geom(
    scn: mujoco.MjvScene,
    gtype: int,
    size: np.ndarray,
    pos: np.ndarray,
    mat: np.ndarray,
    rgba: np.ndarray,
) -> mujoco.MjvGeom:
    """Append one geom to the scene (MuJoCo's own geoms come first)."""
    if scn.ngeom >= scn.maxgeom:
        raise RuntimeError(f"scene full: {scn.maxgeom} geoms")
    g = scn.geoms[scn.ngeom]
    scn.ngeom += 1
    mujoco.mjv_initGeom(g, gtype, size, pos, mat, rgba)
    return g


def connector(
    scn: mujoco.MjvScene, gtype: int, width: float, a: np.ndarray, b: np.ndarray, rgba: np.ndarray
) -> None:
    """A geom of type ``gtype`` and ``width`` (m) from point a to point b."""
    g = add_geom(scn, gtype, ZERO3, ZERO3, EYE, rgba)
    mujoco.mjv_connector(g, gtype, width, a, b)


def arrow(
    scn: mujoco.MjvScene, a: np.ndarray, b: np.ndarray, rgba: np.ndarray, width: float = 0.016
) -> None:
    """An arrow from a to its tip b, drawn as long as b - a."""
    g = add_geom(scn, mujoco.mjtGeom.mjGEOM_ARROW, ZERO3, ZERO3, EYE, rgba)
    mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_ARROW, width, a, b)
    # MuJoCo 4.0.1 draws an arrow geom half as long as mjv_connector's size[2]
    # (measured; a test checks the drawn length), so the GRF scale would be off by 2
    g.size[2] *= 2.0


def spring(
    scn: mujoco.MjvScene, a: np.ndarray, b: np.ndarray, *, coils: int = 7, amplitude: float = 0.016
) -> None:
    """A zigzag coil from a to b: the coil count is fixed, so its pitch shows the strain."""
    axis = b - a
    length = float(np.linalg.norm(axis))
    if length < 1e-6:
        return
    u = axis / length
    side = np.array([u[2], 0.0, -u[0]])  # in the sagittal plane, across the spring
    lead = min(0.012, 0.15 * length)
    pts = [a, a + lead * u]
    n = 2 * coils
    for i in range(n):
        f = (i + 0.5) / n
        pts.append(
            a
            + (lead + f * (length - 2 * lead)) * u
            + (amplitude if i % 2 == 0 else -amplitude) * side
        )
    pts += [b - lead * u, b]
    for p, q in zip(pts[:-1], pts[1:]):
        connector(scn, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.0045, p, q, SPRING_RGBA)


def damper(scn: mujoco.MjvScene, a: np.ndarray, b: np.ndarray, rest: float) -> None:
    """A dashpot: housing fixed to a, rod fixed to b sliding into it; sized by
    its length at rest, so the rod's travel shows the damper's stroke."""
    axis = b - a
    length = float(np.linalg.norm(axis))
    if length < 1e-6:
        return
    u = axis / length
    connector(scn, mujoco.mjtGeom.mjGEOM_CYLINDER, 0.013, a, a + 0.55 * rest * u, DAMPER_RGBA)
    connector(scn, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.0045, b, b - 0.6 * rest * u, ROD_RGBA)
    # the piston head, where the rod ends inside the housing
    head = b - 0.6 * rest * u
    connector(scn, mujoco.mjtGeom.mjGEOM_CYLINDER, 0.011, head, head + 0.01 * u, ROD_RGBA)
