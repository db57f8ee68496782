"""``params.json``: the full parameter set and settings of a run, enough to rerun it exactly.

The SI values are written with Python's shortest round-trip float repr, so
reading them back gives the same bits; the user-unit values (deg, deg/s,
km/h where the CLI takes them) are there for people to read, and
``command`` is a ``grf-mujoco simulate`` line that reruns the run from the
file (``--params``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from grf_mujoco.errors import ParameterError
from grf_mujoco.params import PARAMETERS, Params
from grf_mujoco.result import StanceResult

FORMAT = "grf_mujoco.run/1"
#: simulate() settings a record holds besides the parameters
SETTINGS = ("model", "engine", "dt", "t_max", "integrator", "clamp", "ground", "stop_at_liftoff",
            "tol_bw")


def run_record(result: StanceResult, *, t_max: float, stop_at_liftoff: bool = True) -> dict[str, Any]:
    """The record of a run: parameters (SI and user units), what differs from the preset, settings."""
    from grf_mujoco import __version__

    p = result.params
    settings = {
        "model": result.kind, "engine": result.engine, "dt": result.dt, "t_max": float(t_max),
        "integrator": None if result.engine != "mujoco" else result.integrator,
        "clamp": result.clamp, "ground": result.ground, "stop_at_liftoff": bool(stop_at_liftoff),
        "tol_bw": result.tol_bw,
    }
    return {
        "format": FORMAT,
        "grf_mujoco": __version__,
        "preset": p.preset,
        "sole": p.sole,
        "settings": settings,
        "changed_from_preset": p.changed(),
        "params": p.user_values(),
        "units": {name: info.unit for name, info in PARAMETERS.items()},
        "params_si": {name: getattr(p, name) for name in PARAMETERS},
        "status": str(result.status),
    }


def record_json(record: dict[str, Any], *, path_hint: str = "params.json") -> str:
    record = dict(record, command=f"grf-mujoco simulate --params {path_hint} --out DIR")
    return json.dumps(record, indent=2) + "\n"


def load_run(path: str | Path) -> tuple[Params, dict[str, Any]]:
    """(Params, simulate() keyword settings) of a ``params.json``; the same bits as written."""
    path = Path(path)
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ParameterError(f"--params = {str(path)!r}: cannot read a run record ({exc})") from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise ParameterError(f"--params = {str(path)!r}: not a grf_mujoco params.json ({FORMAT})")
    values = record.get("params_si", {})
    missing = [n for n in PARAMETERS if n not in values]
    if missing:
        raise ParameterError(f"--params = {str(path)!r}: params_si lacks {', '.join(missing)}")
    params = Params(**{n: values[n] for n in PARAMETERS}, preset=str(record.get("preset", "custom")),
                    sole=str(record.get("sole", "custom")))
    settings = {k: v for k, v in record.get("settings", {}).items() if k in SETTINGS}
    return params, settings
