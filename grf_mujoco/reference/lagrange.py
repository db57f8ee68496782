"""Lagrange's equations of the two mechanisms, from the generated NumPy code.

:mod:`grf_mujoco.reference.derive_eom` derives them with sympy into
:mod:`grf_mujoco.reference._eom_generated`; this module evaluates them:
accelerations, the 5-DOF horizontal GRF and the energies.
"""

from __future__ import annotations

import numpy as np

from grf_mujoco.errors import ParameterError
from grf_mujoco.params import Params
from grf_mujoco.reference import _eom_generated as eom
from grf_mujoco.result import StanceResult

_MASS = {"4dof": eom.mass_matrix_4dof, "5dof": eom.mass_matrix_5dof}
_FORCES = {"4dof": eom.forces_4dof, "5dof": eom.forces_5dof}
_KINETIC = {"4dof": eom.kinetic_energy_4dof, "5dof": eom.kinetic_energy_5dof}
_POTENTIAL = {"4dof": eom.potential_energy_4dof, "5dof": eom.potential_energy_5dof}
_DISSIPATED = {"4dof": eom.dissipated_power_4dof, "5dof": eom.dissipated_power_5dof}


def param_vector(params: Params) -> tuple[float, ...]:
    """The generated functions' ``p``: floats in the order of ``eom.PARAM_NAMES``."""
    derived = {"k45": params.k45, "k_theta": params.k_theta}
    return tuple(
        float(derived[n]) if n in derived else float(getattr(params, n)) for n in eom.PARAM_NAMES
    )


def accelerations(
    params: Params, kind: str, q: np.ndarray, qd: np.ndarray, force: np.ndarray | float
) -> np.ndarray:
    """q̈ from Lagrange's equations, M(q)·q̈ = f(q, q̇, F).

    Args:
      params: the parameters.
      kind: ``"4dof"`` or ``"5dof"``.
      q, qd: generalized positions and velocities, shape (..., n), columns in
        ``model.JOINTS[kind]`` order.
      force: the ground force on x1 (N), shape (...) or a float.

    Returns:
      q̈, shape (..., n).
    """
    p = param_vector(params)
    M = _MASS[kind](q, p)
    f = _FORCES[kind](q, qd, force, p)
    return np.linalg.solve(M, f[..., None])[..., 0]


def horizontal_grf(
    params: Params, q: np.ndarray, qd: np.ndarray, force: np.ndarray | float
) -> np.ndarray:
    """Horizontal force of the world on the foot (N, +x forward), 5-DOF.

    The rate of the point masses' total horizontal momentum (the foot's x is
    held, and nothing else pushes horizontally).  q, qd: shape (..., 5);
    returns shape (...).
    """
    qdd = accelerations(params, "5dof", q, qd, force)
    return eom.horizontal_grf_5dof(q, qd, qdd, param_vector(params))


def energies(result: StanceResult) -> dict[str, np.ndarray]:
    """Energies along a result of either engine, from the generated formulas.

    Returns ``kinetic``, ``potential`` (gravity from the touchdown foot point
    plus springs) and ``dissipated_power`` (W, the dampers'), each shape (n,),
    and ``ground_power`` (W, F·ẋ1, the power the ground puts in).
    Only for the consistent mechanics (the printed system has no energy).
    """
    if result.engine == "printed":
        raise ParameterError("engine = 'printed': the printed equations conserve no energy")
    p = param_vector(result.params)
    kind = result.kind
    return {
        "kinetic": _KINETIC[kind](result.q, result.qd, p),
        "potential": _POTENTIAL[kind](result.q, p),
        "dissipated_power": _DISSIPATED[kind](result.q, result.qd, p),
        "ground_power": result.grf_n * result.qd[:, 0],
    }


def mass_matrix_fn(kind: str):
    """The generated M(q, p) of ``kind`` (the solver's hot loop calls it with p fixed)."""
    return _MASS[kind]


def forces_fn(kind: str):
    """The generated f(q, q̇, F, p) of ``kind``."""
    return _FORCES[kind]
