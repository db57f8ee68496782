"""The ``grf-mujoco`` command line.

Every subcommand reads the same simulation options (:func:`add_simulate_options`,
:func:`simulate_kwargs`).  Bad input exits with code 2 and one line on
stderr; a failed simulation exits with code 1; neither prints a traceback.
Subcommands living in other modules register through :data:`SUBCOMMANDS`:
each module has ``add_parser(subparsers)`` that sets ``func`` on its parser.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

from grf_mujoco import __version__
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.model import KINDS
from grf_mujoco.params import (
    DEFAULT_PRESET,
    DEFAULT_SOLE,
    PARAMETERS,
    PRESETS,
    make_params,
    parse_assignment,
)
from grf_mujoco.engine.stance import DEFAULT_T_MAX, ENGINES, INTEGRATORS

#: modules adding subcommands (each defines ``add_parser(subparsers)``)
SUBCOMMANDS: list[str] = ["grf_mujoco.demo", "grf_mujoco.study.validate", "grf_mujoco.study.sweep", "grf_mujoco.study.reproduce", "grf_mujoco.video.render"]


def add_simulate_options(p: argparse.ArgumentParser, *, model: bool = True) -> None:
    """The options every simulating subcommand shares."""
    if model:
        p.add_argument("--model", default="5dof",
                       help="4dof, 5dof, or a path to an MJCF file (default 5dof)")
    p.add_argument("--preset", default=DEFAULT_PRESET, help=f"{', '.join(PRESETS)} (default {DEFAULT_PRESET})")
    p.add_argument("--sole", default=DEFAULT_SOLE, help=f"soft or hard (default {DEFAULT_SOLE})")
    p.add_argument("--speed", type=float, default=None, metavar="KMH",
                   help="running speed in km/h; sets omega0 = -v0/R3 for the 5-DOF model")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override a parameter (repeatable); names: " + " ".join(PARAMETERS)
                   + " (theta0 in deg, omega0 in deg/s, v0 in m/s, ka/kk in N*m/rad/kg, rest SI)")
    p.add_argument("--dt", type=float, default=None, metavar="SECONDS", help="time step (default 1e-4 s)")
    p.add_argument("--t-max", type=float, default=DEFAULT_T_MAX, metavar="SECONDS",
                   help=f"end of the run without liftoff (default {DEFAULT_T_MAX} s)")
    p.add_argument("--integrator", default=None, choices=list(INTEGRATORS),
                   help="MuJoCo integrator (default RK4)")
    p.add_argument("--no-clamp", action="store_true", help="do not clip the ground force at F >= 0")
    p.add_argument("--ground", default=None, choices=["callback", "plugin"],
                   help="apply the Cole force by a Python callback (default) or the native plugin")


def params_from_args(args: argparse.Namespace):
    """The Params an argparse namespace describes (None for an MJCF --model)."""
    if not _is_builtin(args.model):
        if args.set or args.speed is not None or args.preset != DEFAULT_PRESET or args.sole != DEFAULT_SOLE:
            raise ParameterError(
                f"--model = {args.model!r}: an MJCF file holds its own parameters; "
                "drop --preset/--sole/--speed/--set"
            )
        return None
    overrides = dict(parse_assignment(text) for text in args.set)
    return make_params(args.preset, args.sole, speed_kmh=args.speed, overrides=overrides)


def _is_builtin(model: str) -> bool:
    return model in KINDS


def simulate_kwargs(args: argparse.Namespace) -> dict:
    """Keyword arguments of :func:`grf_mujoco.simulate` from the namespace."""
    kwargs = dict(
        params=params_from_args(args),
        model=args.model,
        dt=args.dt,
        t_max=args.t_max,
        integrator=args.integrator,
        clamp=False if args.no_clamp else None,
    )
    if getattr(args, "engine", None) is not None:
        kwargs["engine"] = args.engine
    if args.ground is not None:
        kwargs["ground"] = args.ground
    return kwargs


def _cmd_simulate(args: argparse.Namespace) -> int:
    from grf_mujoco.io.outputs import check_out_dir, write_files
    from grf_mujoco.plots import grf_figure
    from grf_mujoco.engine.stance import simulate

    names = ("grf.csv", "metrics.json", "grf.png")
    check_out_dir(args.out, names, overwrite=args.overwrite)  # refuse before working
    result = simulate(**simulate_kwargs(args))
    fig = grf_figure([result])
    write_files(args.out, {
        "grf.csv": result.csv_text(),
        "metrics.json": result.metrics_json(),
        "grf.png": lambda path: fig.savefig(path, dpi=130),
    }, overwrite=args.overwrite)
    print(result.summary())
    print(f"wrote {', '.join(str(Path(args.out) / n) for n in names)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="grf-mujoco",
        description="Running GRF from lumped mass-spring-damper models in MuJoCo.",
    )
    parser.add_argument("--version", action="version", version=f"grf_mujoco {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("simulate", help="simulate one stance; write grf.csv, metrics.json, grf.png")
    add_simulate_options(p)
    p.add_argument("--engine", default=None, choices=list(ENGINES),
                   help="mujoco (default); reference: the scipy integrator of Lagrange's "
                   "equations; printed: the seed paper's equations as printed "
                   "(--integrator is MuJoCo's only; --dt spaces their samples)")
    p.add_argument("--out", type=Path, default=Path("grf_output"), metavar="DIR",
                   help="output folder (default ./grf_output)")
    p.add_argument("--overwrite", action="store_true", help="replace existing outputs in --out")
    p.set_defaults(func=_cmd_simulate)
    for module in SUBCOMMANDS:
        importlib.import_module(module).add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:
        print(f"grf-mujoco: error: {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"grf-mujoco: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
