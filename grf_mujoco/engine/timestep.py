"""Whether an explicit time step can follow the ground contact at all.

An explicit step needs |λ|·dt ≲ 1 for the fastest eigenvalue λ of the
linearised system; refused before stepping, the user gets the step to use
instead of a run that blows up halfway.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from grf_mujoco.errors import SimulationError
from grf_mujoco.params import Params, touchdown_positions, touchdown_velocities

STIFFNESS_LOAD_BW = 5.0  # linearise the contact where it carries this load
MAX_LAMBDA_DT = 1.0  # |λ|·dt above this: the step is too large for the contact


def _chain_matrices(p: Params, k_contact: float, c_contact: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and damping matrices (4, 4) of the vertical chain in x1..x4."""
    K = np.zeros((4, 4))
    C = np.zeros((4, 4))
    for (i, j, k, c) in ((0, 2, p.k1, p.c1), (0, 1, p.k2, p.c2), (1, 2, p.k3, 0.0),
                         (2, 3, p.k45, p.c4)):
        for mat, v in ((K, k), (C, c)):
            mat[i, i] += v
            mat[j, j] += v
            mat[i, j] -= v
            mat[j, i] -= v
    K[0, 0] += k_contact
    C[0, 0] += c_contact
    return K, C


def fastest_rate(params: Params) -> float:
    """Largest |eigenvalue| (1/s) of the vertical chain linearised at a 5 BW contact.

    The contact's tangent stiffness and damping at the penetration where the
    spring part carries STIFFNESS_LOAD_BW body weights, added to the 4-DOF
    chain's own springs and dampers.
    """
    return float(fastest_rates([params])[0])


def fastest_rates(params: Sequence[Params]) -> np.ndarray:
    """:func:`fastest_rate` of each set, (n,): one eigenvalue call for the batch."""
    if not params:
        return np.zeros(0)
    return np.max(np.abs(np.linalg.eigvals(np.stack([_linearised(p) for p in params]))), axis=1)


def _linearised(p: Params) -> np.ndarray:
    """The chain's state matrix (8, 8) at the STIFFNESS_LOAD_BW contact."""
    pen = (STIFFNESS_LOAD_BW * p.body_weight / (p.Ac * p.a)) ** (1.0 / p.b) if p.a > 0 else 0.02
    K, C = _chain_matrices(p, p.Ac * p.a * p.b * pen ** (p.b - 1.0), p.Ac * p.c * pen**p.d)
    minv = np.diag(1.0 / np.array([p.m1, p.m2, p.m3, p.m4]))
    return np.block([[np.zeros((4, 4)), np.eye(4)], [-minv @ K, -minv @ C]])


def check_time_step(params: Params, dt: float, kind: str) -> None:
    """Refuse, before running, a time step too large for the ground's stiffness."""
    rate = fastest_rate(params)
    if rate * dt > MAX_LAMBDA_DT:
        state = np.concatenate([touchdown_positions(params, kind), touchdown_velocities(params, kind)])
        raise SimulationError(
            f"dt = {dt:g} s is too large for this contact (fastest rate {rate:.4g} 1/s "
            f"at a {STIFFNESS_LOAD_BW:g} BW load): use dt <= {MAX_LAMBDA_DT / rate:.2g} s",
            time=0.0, state=state,
        )
