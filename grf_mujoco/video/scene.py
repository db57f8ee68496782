"""The 3D panels of a stance video: MuJoCo's own model of a run, posed from the
result, with the springs, dampers, hinge and GRF arrows added as scene geoms.

The model is the one :func:`grf_mujoco.model.mjcf_string` generates for the
run's parameters, compiled here with visual-only changes (off-screen buffer
size, mesh quality); its joints and bodies are exactly the simulated
ones, so setting ``qpos`` from the result and calling ``mj_kinematics`` poses
the bodies where the simulation had them.

The drawing offsets of m2 and m4 (visual only) and the side view's
projection are :mod:`grf_mujoco.video.drawn`'s.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from grf_mujoco.engine.callback import compiling
from grf_mujoco.model import mjcf_string
from grf_mujoco.result import StanceResult
from grf_mujoco.video.drawn import M2_SIDE, M4_ABOVE, View, drawn_fx
from grf_mujoco.video.geoms import EYE, add_geom, arrow, backdrop, connector, damper, spring
from grf_mujoco.video.gl import OffscreenRenderer

ARROW_M_PER_BW = 0.15  # m of arrow per body weight of GRF
ELEVATION_DEG = -6.0  # main view looks slightly down, so the ground reads as a floor
ANCHOR = 0.06  # m along the leg from the foot point: top of the foot block
PAIR = 0.032  # m: half the spacing of a spring and damper acting in parallel
ARROW_Y = -0.2  # m: arrows drawn in front of the leg (toward the camera)
ARROW_X = -0.11  # m: arrows start under the heel, clear of the 4-DOF leg's springs
FOOT_X = (-0.08, 0.16)  # m: the foot block's extent along x (the MJCF's foot_geom: pos 0.04 ± 0.12)
INSET_HEIGHT = 0.09  # m of world shown by the contact close-up
INSET_CENTER = (0.14, -0.012)  # m: (x, z) the close-up looks at

BAR_RGBA = np.array([0.35, 0.35, 0.38, 1.0], np.float32)
HINGE_RGBA = np.array([0.1, 0.1, 0.1, 1.0], np.float32)
TORSION_RGBA = np.array([0.55, 0.2, 0.65, 1.0], np.float32)
FZ_RGBA = np.array([0.85, 0.1, 0.1, 1.0], np.float32)
FX_RGBA = np.array([0.1, 0.6, 0.2, 1.0], np.float32)
SOIL_RGBA = np.array([0.6, 0.45, 0.3, 0.35], np.float32)
SURFACE_RGBA = np.array([0.15, 0.1, 0.05, 1.0], np.float32)

# rotates a geom's local z onto world y: the hinge pin's axis
_Z_TO_Y = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]).ravel()


def _xyz(p2: np.ndarray, y: float = 0.0) -> np.ndarray:
    return np.array([p2[0], y, p2[1]], float)


class StanceScene:
    """One run's model, data and renderers (main view and contact close-up).

    Args:
      result: the run to draw.
      size: (width, height) of the main view in px.
      inset_size: side of the square close-up in px.
      view: the main view (shared between compared runs: same scale).
      shadows: MuJoCo shadows and reflections (slow with software GL).
    """

    def __init__(
        self,
        result: StanceResult,
        *,
        size: tuple[int, int],
        inset_size: int,
        view: View,
        shadows: bool,
        samples: int = 0,
        slices: int = 16,
    ) -> None:
        self.result = result
        self.view = view
        self.size = size
        self.inset_size = inset_size
        self.model = _render_model(
            result,
            max(size[0], inset_size),
            max(size[1], inset_size),
            samples=samples,
            slices=slices,
        )
        self.data = mujoco.MjData(self.model)
        m = self.model
        gid = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name)  # noqa: E731
        bid = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)  # noqa: E731
        self._geom_m2, self._geom_m4 = gid("shank_wobble_geom"), gid("upper_wobble_geom")
        self._geom_leg, self._geom_ground = gid("leg_geom"), gid("ground")
        self._body = {
            k: bid(v)
            for k, v in (
                ("foot", "foot"),
                ("m2", "shank_wobble"),
                ("m3", "upper_rigid"),
                ("m4", "upper_wobble"),
            )
        }
        self._body_leg = bid("leg")  # -1 in the 4-DOF model
        self._radius = {
            k: float(m.geom_size[g][0])
            for k, g in (
                ("m2", self._geom_m2),
                ("m3", gid("upper_rigid_geom")),
                ("m4", self._geom_m4),
            )
        }
        self._option = mujoco.MjvOption()
        self._option.sitegroup[:] = 0  # sites sit inside the spheres; they only add specks
        self._renderers: list[OffscreenRenderer] = []
        self.renderer = self._new_renderer(size[1], size[0], shadows)
        self.inset = self._new_renderer(inset_size, inset_size, shadows)
        # every spring is at its rest length at touchdown (model-spec: t = 0)
        self._rest = {
            name: float(np.linalg.norm(b - a))
            for name, (a, b) in self.elements(np.asarray(result.q[0], float)).items()
        }

    def _new_renderer(self, height: int, width: int, shadows: bool) -> OffscreenRenderer:
        r = OffscreenRenderer(self.model, height, width)
        self._renderers.append(r)
        for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
            r.scene.flags[flag] = bool(shadows)
        return r

    def close(self) -> None:
        for r in self._renderers:
            r.close()
        self._renderers.clear()

    # ---- posing ----------------------------------------------------------------
    def pose(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Set the state and run MuJoCo's kinematics; body positions (x, z), shape (2,)."""
        d = self.data
        d.qpos[:] = q
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_camlight(self.model, d)  # lights and cameras follow the world frame
        return {k: d.xpos[b][[0, 2]].copy() for k, b in self._body.items()}

    def leg_axis(self) -> tuple[np.ndarray, np.ndarray]:
        """(e, n) of the posed leg as (x, z), shape (2,) each, from MuJoCo's body frame."""
        if self._body_leg < 0:
            return np.array([0.0, 1.0]), np.array([1.0, 0.0])
        z_axis = self.data.xmat[self._body_leg].reshape(3, 3)[:, 2]
        e = np.array([z_axis[0], z_axis[2]])
        return e, np.array([e[1], -e[0]])

    def elements(self, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Endpoints (x, z) of every drawn element for state q (name -> (a, b))."""
        pos = self.pose(q)
        e, n = self.leg_axis()
        p1 = pos["foot"]
        d2 = pos["m2"] + M2_SIDE * n
        d4 = pos["m4"] + M4_ABOVE * e
        r2, r3, r4 = self._radius["m2"], self._radius["m3"], self._radius["m4"]
        foot_a = p1 + ANCHOR * e
        hip_lo = pos["m3"] - r3 * e
        hip_hi = pos["m3"] + r3 * e
        return {
            "k1": (foot_a - PAIR * n, hip_lo - PAIR * n),
            "c1": (foot_a + PAIR * n, hip_lo + PAIR * n),
            "k2": (foot_a + (M2_SIDE - PAIR) * n, d2 - r2 * e - PAIR * n),
            "c2": (foot_a + (M2_SIDE + PAIR) * n, d2 - r2 * e + PAIR * n),
            "k3": (d2 + r2 * e, hip_lo + M2_SIDE * n),
            "k45": (hip_hi - PAIR * n, d4 - r4 * e - PAIR * n),
            "c4": (hip_hi + PAIR * n, d4 - r4 * e + PAIR * n),
            "bar_foot": (foot_a - PAIR * n, foot_a + (M2_SIDE + PAIR) * n),
            "bar_hip": (hip_lo - PAIR * n, hip_lo + M2_SIDE * n),
            "bar_m2": (d2 - r2 * e - PAIR * n, d2 - r2 * e + PAIR * n),
            "bar_hip_hi": (hip_hi - PAIR * n, hip_hi + PAIR * n),
            "bar_m4": (d4 - r4 * e - PAIR * n, d4 - r4 * e + PAIR * n),
            "m2": (d2, d2),
            "m4": (d4, d4),
            "foot": (p1, p1),
        }

    # ---- drawing ---------------------------------------------------------------
    def render_main(
        self, q: np.ndarray, grf_bw: float, grf_x_bw: float | None, out: np.ndarray
    ) -> None:
        """Render the main view of state q into ``out``, shape (height, width, 3)."""
        el = self.elements(q)
        r = self.renderer
        r.update_scene(self.data, self._camera(self.view), self._option)
        scn = r.scene
        # 5-DOF: the leg is a rotating body (I_shank), shown faintly; 4-DOF has no such body
        self._retouch_model_geoms(scn, el, leg_alpha=0.25 if self.result.kind == "5dof" else 0.0)
        backdrop(scn, self.view.lookat())
        for name in ("k1", "k2", "k3", "k45"):
            a, b = el[name]
            spring(scn, _xyz(a), _xyz(b))
        for name in ("c1", "c2", "c4"):
            a, b = el[name]
            damper(scn, _xyz(a), _xyz(b), self._rest[name])
        for name in ("bar_foot", "bar_hip", "bar_m2", "bar_hip_hi", "bar_m4"):
            a, b = el[name]
            connector(scn, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.007, _xyz(a), _xyz(b), BAR_RGBA)
        p1 = el["foot"][0]
        if self.result.kind == "5dof":
            self._hinge(scn, p1)
        self._arrows(scn, p1, grf_bw, grf_x_bw)
        self._set_frustum(scn, self.view.height)
        r.render(out=out)

    def render_inset(self, q: np.ndarray, out: np.ndarray) -> None:
        """Render the contact close-up (true scale, translucent ground) into ``out``."""
        view = self.inset_view()
        self.pose(q)
        r = self.inset
        r.update_scene(self.data, self._camera(view), self._option)
        scn = r.scene
        for i in range(scn.ngeom):
            g = scn.geoms[i]
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.objid in (
                self._geom_ground,
                self._geom_leg,
            ):
                g.rgba[3] = 0.0  # edge-on plane and leg: replaced by the soil block
        backdrop(scn, view.lookat())
        # the ground as a translucent block, so the sunken part of the sole shows
        add_geom(
            scn,
            mujoco.mjtGeom.mjGEOM_BOX,
            np.array([0.6, 0.3, 0.1]),
            np.array([0.0, 0.0, -0.1]),
            EYE,
            SOIL_RGBA,
        )
        connector(
            scn,
            mujoco.mjtGeom.mjGEOM_CAPSULE,
            0.0006,
            np.array([-0.6, -0.31, 0.0]),
            np.array([0.6, -0.31, 0.0]),
            SURFACE_RGBA,
        )
        self._set_frustum(scn, view.height)
        r.render(out=out)

    def inset_view(self) -> View:
        return View(center=INSET_CENTER, height=INSET_HEIGHT, elevation=0.0)

    def _camera(self, view: View) -> mujoco.MjvCamera:
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.orthographic = 1
        cam.lookat[:] = view.lookat()
        cam.distance = 3.0
        cam.azimuth = 90.0
        cam.elevation = view.elevation
        return cam

    @staticmethod
    def _set_frustum(scn: mujoco.MjvScene, height: float) -> None:
        # an orthographic free camera shows vis.global.fovy metres; we want our own
        for cam in scn.camera:
            cam.frustum_bottom = -height / 2.0
            cam.frustum_top = height / 2.0

    def _retouch_model_geoms(
        self,
        scn: mujoco.MjvScene,
        el: dict[str, tuple[np.ndarray, np.ndarray]],
        *,
        leg_alpha: float,
    ) -> None:
        """Move m2's and m4's spheres to their drawn places; fade (or hide) the leg."""
        for i in range(scn.ngeom):
            g = scn.geoms[i]
            if g.objtype != mujoco.mjtObj.mjOBJ_GEOM:
                continue
            if g.objid == self._geom_m2:
                g.pos[:] = _xyz(el["m2"][0])
            elif g.objid == self._geom_m4:
                g.pos[:] = _xyz(el["m4"][0])
            elif g.objid == self._geom_leg:
                g.rgba[3] = leg_alpha

    def _hinge(self, scn: mujoco.MjvScene, p1: np.ndarray) -> None:
        # the pin in front of the foot block, so the block does not hide it
        add_geom(
            scn,
            mujoco.mjtGeom.mjGEOM_CYLINDER,
            np.array([0.026, 0.04, 0.0]),
            _xyz(p1, -0.09),
            _Z_TO_Y,
            HINGE_RGBA,
        )
        theta = float(self.data.qpos[1])
        # the torsional spring: an arc from its rest angle (leg vertical) to the leg
        radius = 0.17
        n_seg = max(2, int(abs(math.degrees(theta)) / 3.0))
        phis = np.linspace(0.0, theta, n_seg + 1)
        pts = [p1 + radius * np.array([-math.sin(f), math.cos(f)]) for f in phis]
        for a, b in zip(pts[:-1], pts[1:]):
            connector(
                scn,
                mujoco.mjtGeom.mjGEOM_CAPSULE,
                0.007,
                _xyz(a, -0.1),
                _xyz(b, -0.1),
                TORSION_RGBA,
            )
        connector(
            scn,
            mujoco.mjtGeom.mjGEOM_CAPSULE,
            0.0025,
            _xyz(p1, -0.1),
            _xyz(p1 + np.array([0.0, radius + 0.05]), -0.1),
            TORSION_RGBA,
        )

    def _arrows(self, scn: mujoco.MjvScene, p1: np.ndarray, fz: float, fx: float | None) -> None:
        # the foot is a point mass: where along it the arrows start is a drawing choice
        base = np.array([p1[0] + ARROW_X, ARROW_Y, 0.0])
        if fz > 0.005:
            arrow(scn, base, base + np.array([0.0, 0.0, fz * ARROW_M_PER_BW]), FZ_RGBA)
        fx = None if fx is None else float(drawn_fx(fz, fx))
        if fx is not None and abs(fx) > 0.005:
            lifted = base + np.array([0.0, 0.0, 0.02])
            arrow(scn, lifted, lifted + np.array([fx * ARROW_M_PER_BW, 0.0, 0.0]), FX_RGBA)


def _render_model(
    result: StanceResult, width: int, height: int, *, samples: int = 0, slices: int = 16
) -> mujoco.MjModel:
    """The run's own MJCF, with an off-screen buffer large enough for the panels.

    Software OpenGL (Mesa llvmpipe) pays per pixel and per triangle: no
    multisampling and coarser spheres and capsules halve the cost of a frame.
    """
    spec = mujoco.MjSpec.from_string(mjcf_string(result.params, result.kind))
    spec.visual.global_.offwidth = max(int(width), 64)
    spec.visual.global_.offheight = max(int(height), 64)
    spec.visual.quality.offsamples = int(samples)
    spec.visual.quality.numslices = int(slices)
    spec.visual.quality.numstacks = max(4, int(slices) // 2)
    with compiling():
        return spec.compile()
