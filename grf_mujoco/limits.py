"""The limits a trustworthy stance state stays within, shared by every engine.

MuJoCo's runner checks them after each step, the reference integrator as a
terminal event, so both fail alike and with the same words.
"""

from __future__ import annotations

import math

import numpy as np

from grf_mujoco.errors import SimulationError

MAX_PENETRATION = 0.15  # m: a sole compressed this far is not physical
MAX_STRETCH = 1.0  # m: a spring stretched this far is not physical
MAX_LEG_ANGLE = math.radians(89.0)  # the leg lies flat on the ground

_SMALLER_DT = "try a smaller dt"
_CHECK_PARAMS = "check the parameters (a ground or a spring too soft for these masses?)"


def spring_coords(q: np.ndarray, kind: str) -> np.ndarray:
    """The spring coordinates (r2, r3, r4) of states q, shape (..., nq) -> (..., 3)."""
    return q[..., 1:] if kind == "4dof" else q[..., 2:]


def unphysical_rows(q: np.ndarray, qd: np.ndarray, kind: str) -> np.ndarray:
    """Which samples :func:`check_state` rejects (warnings aside); q, qd (n, nq) -> (n,) bool."""
    bad = ~(np.isfinite(q).all(axis=1) & np.isfinite(qd).all(axis=1))
    with np.errstate(invalid="ignore"):
        bad |= q[:, 0] < -MAX_PENETRATION
        bad |= np.abs(spring_coords(q, kind)).max(axis=1) > MAX_STRETCH
        if kind == "5dof":
            bad |= np.abs(q[:, 1]) > MAX_LEG_ANGLE
    return bad


def _problem(q: np.ndarray, qd: np.ndarray, kind: str, warnings) -> tuple[str, str] | None:
    """(what is wrong, what to do) for this state, or None when it is sane."""
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        return "the state is not finite", _SMALLER_DT
    if warnings:
        return f"MuJoCo warned: {', '.join(warnings)}", _SMALLER_DT
    if q[0] < -MAX_PENETRATION:
        return (
            f"the foot is {-q[0] * 100:.1f} cm in the ground (limit {MAX_PENETRATION * 100:g} cm)",
            "check the Cole coefficients Ac, a, b (the sole is too soft to hold the body)",
        )
    if np.max(np.abs(spring_coords(q, kind))) > MAX_STRETCH:
        return f"a spring is stretched beyond {MAX_STRETCH:g} m", _CHECK_PARAMS
    if kind == "5dof" and abs(q[1]) > MAX_LEG_ANGLE:
        return (
            f"the leg angle is {math.degrees(q[1]):.1f} deg (the leg fell over)",
            "check ka, kk, theta0 and omega0 (the hinge is too soft or spun too fast)",
        )
    return None


def check_state(q, qd, t: float, kind: str, warnings=()) -> None:
    """Raise SimulationError (time, state, suggestion) if this state is not trustworthy."""
    found = _problem(q, qd, kind, warnings)
    if found:
        raise simulation_failure(q, qd, t, *found)


def check_foot_entered_ground(q: np.ndarray, qd: np.ndarray, dt: float) -> None:
    """Raise SimulationError when the foot never went into the ground after touchdown.

    q, qd: (n, nq), sampled every dt from touchdown.  A foot lifted within its
    first step (dampers or touchdown velocities pulling it up faster than it
    falls, or a contact shorter than a step) leaves every GRF sample 0: there
    is no stance, and "reached t_max" would be false.
    """
    if len(q) < 2 or np.any(q[1:, 0] < 0.0):
        return
    raise simulation_failure(
        q[1],
        qd[1],
        dt,
        f"the foot rose {q[1, 0] * 1e3:.3g} mm out of the ground in the first step and never "
        "came back down (no stance)",
        "check v1..v4, c1 and c2 (they lift the foot at touchdown), or try a smaller dt "
        "(a contact shorter than one step)",
    )


def simulation_failure(
    q: np.ndarray, qd: np.ndarray, t: float, problem: str, fix: str
) -> SimulationError:
    """The one-line error of a run that failed at time t in state (q, qd), shape (nq,) each."""
    state = ", ".join(f"{v:.4g}" for v in np.concatenate([q, qd]))
    return SimulationError(
        f"simulation failed at t = {t:.5f} s: {problem}; state (q, qd) = [{state}]; {fix}",
        time=t,
        state=np.concatenate([q, qd]),
    )
