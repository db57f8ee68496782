"""The GRF of a stance as an OpenSim external-loads file (``.mot``; ``.sto`` is the same text).

The layout OpenSim's ``Storage`` and ``TimeSeriesTable`` read, and the one its
force-plate files use::

    grf.mot
    version=1
    nRows=<samples>
    nColumns=10
    inDegrees=no
    endheader
    time  ground_force_vx  ground_force_vy  ground_force_vz  ground_force_px ... ground_torque_z

tab-separated, in OpenSim's frame (X forward, Y up, Z right), N, m, N·m, s:
v is the force of the ground on the foot (vy the vertical GRF, vx the 5-DOF
horizontal GRF, 0 for the 4-DOF model), p the point where it acts, the foot's
contact point on the ground surface (0, 0, 0) as a force plate sees it (the foot
does not slip), and the free torque 0.  Numbers are written with 17 significant
digits, so a file reads back exactly.  Needs no OpenSim to write.

:func:`states_text` writes the stance's coordinates the same way, as an OpenSim
states file (columns ``/jointset/<joint>/<coordinate>/value`` and ``/speed``,
θ in rad), which OpenSim maps onto the exported model's states (to play
the stance back, or feed its analyses).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from grf_mujoco.io.outputs import write_files
from grf_mujoco.opensim.build import K3_FORCE, joint_name
from grf_mujoco.result import StanceResult

MOT_COLUMNS = (
    "time",
    "ground_force_vx",
    "ground_force_vy",
    "ground_force_vz",
    "ground_force_px",
    "ground_force_py",
    "ground_force_pz",
    "ground_torque_x",
    "ground_torque_y",
    "ground_torque_z",
)


def mot_table(result: StanceResult) -> np.ndarray:
    """The file's numbers, shape (n, 10), in :data:`MOT_COLUMNS` order."""
    n = len(result.t)
    table = np.zeros((n, len(MOT_COLUMNS)))
    table[:, 0] = result.t
    if result.grf_x_n is not None:
        table[:, 1] = result.grf_x_n
    table[:, 2] = result.grf_n
    return table


def _text(name: str, columns, table: np.ndarray) -> str:
    head = [
        name,
        "version=1",
        f"nRows={table.shape[0]}",
        f"nColumns={table.shape[1]}",
        "inDegrees=no",
        "endheader",
        "\t".join(columns),
    ]
    rows = ("\t".join(f"{v:.17g}" for v in row) for row in table)
    return "\n".join([*head, *rows]) + "\n"


def mot_text(result: StanceResult, *, name: str = "grf.mot") -> str:
    """The ``.mot`` text of one result (``name``: the header's first line, the file's name)."""
    return _text(name, MOT_COLUMNS, mot_table(result))


def state_columns(coords) -> list[str]:
    """The states file's columns: time, each coordinate's value and speed, the k3 bushing state."""
    paths = [f"/jointset/{joint_name(c)}/{c}" for c in coords]
    return [
        "time",
        *(f"{p}/value" for p in paths),
        *(f"{p}/speed" for p in paths),
        f"/forceset/{K3_FORCE}/dissipated_energy",
    ]


def states_text(result: StanceResult, *, name: str = "states.sto") -> str:
    """The result's coordinates and speeds as an OpenSim states file, shape (n, 2 + 2·nq).

    Every state of the exported model is a column: the k3 bushing has no
    damping, so the energy it dissipates is 0 throughout.
    """
    table = np.column_stack([result.t, result.q, result.qd, np.zeros(len(result.t))])
    return _text(name, state_columns(result.coords), table)


def write_mot(result: StanceResult, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write :func:`mot_text` to ``path`` (``.mot``/``.sto``) by the staged writer; returns it."""
    path = Path(path)
    write_files(path.parent, {path.name: mot_text(result, name=path.name)}, overwrite=overwrite)
    return path
