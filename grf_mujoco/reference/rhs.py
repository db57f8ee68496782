"""The right-hand side f(t, y) the reference run hands to ``solve_ivp``, guarded.

Why guarded: with ``allow_unphysical`` a touchdown velocity of 1e8 m/s or a
leg rotating at 1e12 rad/s is accepted, and float64 then overflows inside
the equations.  NumPy would only warn and hand the solver inf or NaN, which
it may step on or stop on (a "result" of NaN, or one sample), so every call
runs with floating-point errors raised, checks its input and its output, and
stops the run with :class:`NonFiniteState`; :func:`run_failure` turns that
and :class:`TooManyCalls` into one-line SimulationErrors.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from grf_mujoco import model as mjcf
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.ground import cole_force
from grf_mujoco.params import Params
from grf_mujoco.reference import lagrange, printed

MAX_NFEV = 20_000_000  # right-hand side calls: bounds every run

Rhs = Callable[[float, np.ndarray], np.ndarray]


class TooManyCalls(Exception):
    """The run used MAX_NFEV right-hand-side calls (at time t, state y)."""

    def __init__(self, t: float, y: np.ndarray):
        super().__init__()
        self.t, self.y = float(t), np.array(y)


class NonFiniteState(Exception):
    """The equations overflowed or met a non-finite state (at time t, state y)."""

    def __init__(self, t: float, y: np.ndarray, what: str):
        super().__init__()
        self.t, self.y, self.what = float(t), np.array(y), what


def _state_text(y: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in y) + "]"


def run_failure(exc: TooManyCalls | NonFiniteState) -> SimulationError:
    """The one-line SimulationError (time, state, what to try) of a stopped run."""
    if isinstance(exc, TooManyCalls):
        return SimulationError(
            f"reference integration stopped at t = {exc.t:.5f} s after {MAX_NFEV} "
            "right-hand-side calls; loosen rtol/atol or check the parameters",
            time=exc.t,
            state=exc.y,
        )
    return SimulationError(
        f"reference run failed at t = {exc.t:.5g} s: {exc.what}; state = {_state_text(exc.y)}; "
        "velocities, stiffnesses or masses this far from a running human's overflow float64: "
        "check the parameters (the plausible ranges hold without --allow-unphysical)",
        time=exc.t,
        state=exc.y,
    )


def right_hand_side(
    params: Params, kind: str, equations: str, clamp: bool
) -> tuple[Rhs, list[int]]:
    """f(t, y) for solve_ivp and a one-element call counter; raises the two exceptions above."""
    build = _printed if equations == "printed" else _lagrange
    raw = build(params, kind, clamp)
    calls = [0]

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        calls[0] += 1
        if calls[0] > MAX_NFEV:
            raise TooManyCalls(t, y)
        if not np.all(np.isfinite(y)):
            raise NonFiniteState(t, y, "the solver reached a non-finite state")
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                out = raw(y)
        except ParameterError:
            raise
        except (ArithmeticError, ValueError) as exc:  # FloatingPointError, LinAlgError, ...
            raise NonFiniteState(t, y, f"the equations of motion failed ({_why(exc)})") from None
        if not np.all(np.isfinite(out)):
            raise NonFiniteState(t, y, "the equations of motion gave a non-finite rate")
        return out

    return rhs, calls


def _why(exc: Exception) -> str:
    if isinstance(exc, FloatingPointError):
        return str(exc)  # NumPy's: "overflow encountered in multiply"
    if isinstance(exc, OverflowError):
        return "float overflow"  # Python's own reads "(34, 'Numerical result out of range')"
    if isinstance(exc, np.linalg.LinAlgError):
        return f"singular mass matrix: {exc}"
    return f"{type(exc).__name__}: {exc}"


def _printed(params: Params, kind: str, clamp: bool) -> Callable[[np.ndarray], np.ndarray]:
    cole = tuple(float(v) for v in params.cole)

    def raw(y: np.ndarray) -> np.ndarray:
        F = cole_force(float(y[0]), float(y[5]), *cole, clamp=clamp)
        acc = printed.printed_accelerations(params, y[:5], y[5:], F)
        if kind == "4dof":
            acc[4] = 0.0  # hinge locked (it stays at 0 anyway)
        return np.concatenate((y[5:], acc))

    return raw


def _lagrange(params: Params, kind: str, clamp: bool) -> Callable[[np.ndarray], np.ndarray]:
    cole = tuple(float(v) for v in params.cole)
    p = lagrange.param_vector(params)
    mass, forces = lagrange.mass_matrix_fn(kind), lagrange.forces_fn(kind)
    n = len(mjcf.JOINTS[kind])
    M4 = mass(np.zeros(n), p) if kind == "4dof" else None  # constant in these coordinates

    def raw(y: np.ndarray) -> np.ndarray:
        q, qd = y[:n], y[n:]
        F = cole_force(float(y[0]), float(y[n]), *cole, clamp=clamp)
        M = M4 if M4 is not None else mass(q, p)
        return np.concatenate((qd, np.linalg.solve(M, forces(q, qd, F, p))))

    return raw
