"""``params.json``: the full parameter set and settings of a run, enough to rerun it exactly.

The SI values are written with Python's shortest round-trip float repr, so
reading them back gives the same bits; the user-unit values (deg, deg/s,
km/h where the CLI takes them) are there for people to read, and
``command`` is a ``grf-mujoco simulate`` line that reruns the run from the
file (``--params``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from grf_mujoco.errors import ParameterError
from grf_mujoco.params import PARAMETERS, Params
from grf_mujoco.result import StanceResult

FORMAT = "grf_mujoco.run/1"
#: simulate() settings a record holds besides the parameters
SETTINGS = (
    "model",
    "engine",
    "dt",
    "t_max",
    "integrator",
    "clamp",
    "ground",
    "stop_at_liftoff",
    "tol_bw",
)


def run_record(
    result: StanceResult, *, t_max: float, stop_at_liftoff: bool = True
) -> dict[str, Any]:
    """A run's record: parameters (SI and user units), what differs from the preset, settings."""
    from grf_mujoco.version import __version__

    p = result.params
    settings = {
        "model": result.kind,
        "engine": result.engine,
        "dt": result.dt,
        "t_max": float(t_max),
        "integrator": None if result.engine != "mujoco" else result.integrator,
        "clamp": result.clamp,
        "ground": result.ground,
        "stop_at_liftoff": bool(stop_at_liftoff),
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


#: the keys a record holds (run_record()'s and record_json()'s): any other is refused, not ignored
RECORD_KEYS = (
    "format",
    "grf_mujoco",
    "preset",
    "sole",
    "settings",
    "changed_from_preset",
    "params",
    "units",
    "params_si",
    "status",
    "command",
)
#: bytes: a record is about 3 kB; this bounds what a mistaken --params (a data file) reads
MAX_RECORD_BYTES = 1 << 20


def load_run(path: str | Path) -> tuple[Params, dict[str, Any]]:
    """(Params, simulate() keyword settings) of a ``params.json``; the same bits as written.

    Raises a one-line ParameterError naming the file for anything else: not a
    regular file (a directory, a device, /proc/self/mem), over
    MAX_RECORD_BYTES, not JSON (nested past Python's recursion limit
    included), another format, a missing or unknown key, or a section that
    is not an object.
    """
    from grf_mujoco.checks import read_regular_file

    path = Path(path)
    where = f"--params = {str(path)!r}"
    data = read_regular_file(path, "--params", max_bytes=MAX_RECORD_BYTES)
    try:
        record = json.loads(data.decode("utf-8"))
    except ValueError as exc:  # UnicodeDecodeError and JSONDecodeError are ValueErrors
        raise ParameterError(f"{where}: cannot read a run record ({exc})") from None
    except RecursionError:  # json nests by recursion: e.g. 100,000 opening brackets
        raise ParameterError(f"{where}: cannot read a run record (nested too deep)") from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise ParameterError(f"{where}: not a grf_mujoco params.json ({FORMAT})")
    _refuse_unknown(where, "", record, RECORD_KEYS)
    values = _section(where, record, "params_si")
    _refuse_unknown(where, "params_si.", values, PARAMETERS)
    missing = [n for n in PARAMETERS if n not in values]
    if missing:
        raise ParameterError(f"{where}: params_si lacks {', '.join(missing)}")
    params = Params(
        **{n: values[n] for n in PARAMETERS},
        preset=str(record.get("preset", "custom")),
        sole=str(record.get("sole", "custom")),
    )
    settings = _section(where, record, "settings")
    _refuse_unknown(where, "settings.", settings, SETTINGS)
    _check_setting_types(where, settings)
    return params, dict(settings)


def _check_setting_types(where: str, settings: dict[str, Any]) -> None:
    """Each setting is a value simulate() takes as written: text, a number, a flag or null."""
    for key, value in settings.items():
        if key in ("clamp", "stop_at_liftoff"):
            ok, rule = isinstance(value, bool), "true, false or null"
        elif key in ("dt", "t_max", "tol_bw"):
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            ok = ok and abs(value) <= sys.float_info.max  # JSON's 1e400 written as an integer
            rule = "a number" if key == "t_max" else "a number or null"
        else:
            ok, rule = isinstance(value, str), "text" if key == "model" else "text or null"
        if not (ok or (value is None and key not in ("model", "t_max"))):
            raise ParameterError(
                f"{where}: settings.{key} = {json.dumps(value)[:40]}: must be {rule}"
            )


def _section(where: str, record: dict[str, Any], key: str) -> dict[str, Any]:
    """record[key], an object (a missing one reads as empty: its check names what lacks)."""
    value = record.get(key, {})
    if not isinstance(value, dict):
        raise ParameterError(
            f"{where}: {key} = {json.dumps(value)[:40]}: must be an object ({{...}})"
        )
    return value


def _refuse_unknown(where: str, prefix: str, section: dict[str, Any], known) -> None:
    """A key a record never holds is a mistake to name (a misspelt one would be silently lost)."""
    unknown = [k for k in section if k not in known]
    if unknown:
        raise ParameterError(
            f"{where}: unknown key {prefix}{unknown[0][:40]!r}; valid: {' '.join(known)}"
        )
