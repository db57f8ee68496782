"""Whether an explicit time step can follow the ground contact at all.

An explicit step needs |λ|·dt ≲ 1 for the fastest eigenvalue λ of the
linearised system; refused before stepping, the user gets the step to use
instead of a run that blows up halfway.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from grf_mujoco.errors import SimulationError
from grf_mujoco.limits import simulation_failure
from grf_mujoco.params import Params, touchdown_positions, touchdown_velocities

STIFFNESS_LOAD_BW = 5.0  # linearise the contact where it carries this load
MAX_LAMBDA_DT = 1.0  # |λ|·dt above this: the step is too large for the contact


#: the vertical chain's springs and dampers: (from mass, to mass, stiffness, damping) in x1..x4
_LINKS = ((0, 2, "k1", "c1"), (0, 1, "k2", "c2"), (1, 2, "k3", None), (2, 3, "k45", "c4"))


def _chain_matrices(
    params: Sequence[Params], k_contact: np.ndarray, c_contact: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and damping matrices (n, 4, 4) of the vertical chain in x1..x4, per set."""
    n = len(params)
    K, C = np.zeros((n, 4, 4)), np.zeros((n, 4, 4))
    for i, j, k_name, c_name in _LINKS:
        for mat, name in ((K, k_name), (C, c_name)):
            v = np.array([getattr(p, name) for p in params]) if name else np.zeros(n)
            mat[:, i, i] += v
            mat[:, j, j] += v
            mat[:, i, j] -= v
            mat[:, j, i] -= v
    K[:, 0, 0] += k_contact
    C[:, 0, 0] += c_contact
    return K, C


def fastest_rate(params: Params, kind: str = "5dof") -> float:
    """Largest |eigenvalue| (1/s) of the vertical chain linearised at a 5 BW contact.

    The contact's tangent stiffness and damping at the penetration where the
    spring part carries STIFFNESS_LOAD_BW body weights, added to the 4-DOF
    chain's own springs and dampers.  Raises a SimulationError (at touchdown,
    naming the values) for a set whose linearisation is not finite
    (:func:`not_linearisable`): no step can be picked for it.
    """
    rate = float(fastest_rates([params])[0])
    if not math.isfinite(rate):
        raise not_linearisable(params, kind)
    return rate


def fastest_rates(params: Sequence[Params]) -> np.ndarray:
    """:func:`fastest_rate` of each set, (n,): the batch's matrices and eigenvalues at once.

    NaN for a set whose linearised matrix is not finite (e.g. b = 1e-3: the
    penetration (5 BW/(Ac*a))^(1/b) under- or overflows, so the tangent
    stiffness is infinite): the caller fails that case alone
    (:func:`not_linearisable`), the batch runs on.
    """
    params = list(params)
    if not params:
        return np.zeros(0)
    Ac, a, b, c, d = (np.array([getattr(p, name) for p in params]) for name in "Ac a b c d".split())
    weight = np.array([p.body_weight for p in params])
    # an extreme exponent over- or underflows here; such a set is failed below, not warned on
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        pen = np.where(a > 0, (STIFFNESS_LOAD_BW * weight / (Ac * a)) ** (1.0 / b), 0.02)
        K, C = _chain_matrices(params, Ac * a * b * pen ** (b - 1.0), Ac * c * pen**d)
        minv = 1.0 / np.array([[p.m1, p.m2, p.m3, p.m4] for p in params])
        A = np.zeros((len(params), 8, 8))
        A[:, :4, 4:] = np.eye(4)
        A[:, 4:, :4] = -minv[:, :, None] * K
        A[:, 4:, 4:] = -minv[:, :, None] * C
    rates = np.full(len(params), np.nan)
    finite = np.isfinite(A).all(axis=(1, 2))
    if finite.any():
        try:
            rates[finite] = np.max(np.abs(np.linalg.eigvals(A[finite])), axis=1)
        except np.linalg.LinAlgError:  # one set's eigenvalues did not converge: find which
            for i in np.flatnonzero(finite):
                try:
                    rates[i] = np.max(np.abs(np.linalg.eigvals(A[i])))
                except np.linalg.LinAlgError:
                    pass  # NaN: failed alone by the caller
    return rates


def not_linearisable(params: Params, kind: str = "5dof") -> SimulationError:
    """The one-line error of a set whose contact or chain cannot be linearised (a NaN rate)."""
    Ac, a, b, c, d = (np.float64(getattr(params, name)) for name in "Ac a b c d".split())
    with np.errstate(all="ignore"):  # numpy's inf and 0 where Python's floats would raise
        pen = (STIFFNESS_LOAD_BW * params.body_weight / (Ac * a)) ** (1.0 / b)
        stiffness = Ac * a * b * pen ** (b - 1.0)
        damping = Ac * c * pen**d
    if math.isfinite(stiffness) and math.isfinite(damping):
        problem = (
            "the vertical chain's rates are not finite (stiffnesses over masses "
            "overflow, or its eigenvalues did not converge)"
        )
        fix = "check k1..k5, c1, c2, c4 and the masses m1..m4"
    else:
        problem = (
            f"the ground contact cannot be linearised at a {STIFFNESS_LOAD_BW:g} BW load: "
            f"the Cole law's penetration there, (load/(Ac*a))^(1/b) = {pen:.3g} m, gives "
            f"a tangent stiffness of {stiffness:.3g} N/m and damping {damping:.3g} N*s/m "
            f"(Ac = {Ac:g} m^2, a = {a:g}, b = {b:g}, d = {d:g})"
        )
        fix = "use an exponent b nearer the soles' 1.38-1.56"
    return simulation_failure(
        touchdown_positions(params, kind),
        touchdown_velocities(params, kind),
        0.0,
        f"no time step can follow this set: {problem}",
        fix,
    )


def check_time_step(params: Params, dt: float, kind: str) -> None:
    """Refuse, before running, a time step too large for the ground's stiffness."""
    rate = fastest_rate(params, kind)
    if rate * dt > MAX_LAMBDA_DT:
        state = np.concatenate(
            [touchdown_positions(params, kind), touchdown_velocities(params, kind)]
        )
        raise SimulationError(
            f"dt = {dt:g} s is too large for this contact (fastest rate {rate:.4g} 1/s "
            f"at a {STIFFNESS_LOAD_BW:g} BW load): use dt <= {MAX_LAMBDA_DT / rate:.2g} s",
            time=0.0,
            state=state,
        )
