"""``--model FILE.xml`` for the commands that vary parameters (sweep, sensitivity).

An MJCF file fixes its parameters, time step, integrator, ground-force path
and clamp.  A sweep or a sensitivity study on it starts from all of those:
its cases are the built model of the file's kind with the file's values,
changed only where the grid, the study or ``--set`` says, stepped at the
file's dt with its integrator.  A case that changes nothing is the file's own
run: ``simulate --model FILE.xml``'s numbers (within 2e-15 BW on the shipped
files, tests/test_model_files.py), since the shipped files and a user's edit
of them (``model/read.py``) are read back into exactly those values.
"""

from __future__ import annotations

from dataclasses import dataclass

from grf_mujoco.mjstate import INTEGRATORS
from grf_mujoco.model import KINDS
from grf_mujoco.model.read import load_model, numeric, params_from_model, uses_plugin
from grf_mujoco.params.inputs import UNUSED


@dataclass(frozen=True)
class FileModel:
    """What an MJCF file fixes, as a command's options would give it."""

    kind: str
    overrides: dict[str, float]  # every parameter the kind uses, in --set units
    dt: float
    integrator: str
    ground: str
    clamp: bool


def is_file(model: str) -> bool:
    """Whether ``--model`` names a file rather than a built kind."""
    return model not in KINDS


def read_file_model(path: str, *, speed_given: bool = False) -> FileModel:
    """The file's values (ParameterError, one line, on a file that is not a model).

    ``speed_given``: a --speed or a grid over speed replaces the file's
    touchdown rotation (omega0, v0), as it replaces a preset's.
    """
    m = load_model(path)
    params, kind = params_from_model(m)
    drop = set(UNUSED.get(kind, ())) | ({"omega0", "v0"} if speed_given else set())
    overrides = {
        name: value
        for name, value in params.user_values().items()
        if value is not None and name not in drop
    }
    integrator = next(name for name, code in INTEGRATORS.items() if code == m.opt.integrator)
    return FileModel(
        kind=kind,
        overrides=overrides,
        dt=float(m.opt.timestep),
        integrator=integrator,
        ground="plugin" if uses_plugin(m) else "callback",
        clamp=numeric(m, "cole_clamp") != 0.0,
    )
