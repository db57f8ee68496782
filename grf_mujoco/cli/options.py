"""The simulation options every simulating subcommand shares, and their reading."""

from __future__ import annotations

import argparse

from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW
from grf_mujoco.engine.stance import DEFAULT_T_MAX, INTEGRATORS
from grf_mujoco.errors import ParameterError
from grf_mujoco.model import KINDS
from grf_mujoco.params import (
    DEFAULT_PRESET,
    DEFAULT_SOLE,
    DEG,
    KMH,
    PARAMETERS,
    PRESETS,
    make_params,
    parse_assignments,
)

_DEFAULT = make_params()
_DEFAULT_OMEGA0_DEG_S = _DEFAULT.omega0_effective / DEG
_DEFAULT_SPEED_KMH = -_DEFAULT.omega0_effective * _DEFAULT.R3 / KMH


def _add_parameter_options(p: argparse.ArgumentParser) -> None:
    """The run's parameters: preset, sole, speed and single overrides."""
    p.add_argument(
        "--preset", default=DEFAULT_PRESET, help=f"{', '.join(PRESETS)} (default {DEFAULT_PRESET})"
    )
    p.add_argument("--sole", default=DEFAULT_SOLE, help=f"soft or hard (default {DEFAULT_SOLE})")
    p.add_argument(
        "--speed",
        type=float,
        default=None,
        metavar="KMH",
        help="running speed in km/h, 5-DOF model only: sets the leg's angular "
        "velocity at touchdown, omega0 = -v0/R3 (default: omega0 = "
        f"{_DEFAULT_OMEGA0_DEG_S:g} deg/s of Andrade et al. 2015, i.e. about "
        f"{_DEFAULT_SPEED_KMH:.0f} km/h)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter (repeatable): `grf-mujoco params` lists what each "
        "name is, with its unit, plausible range and default (also docs/parameters.md); "
        "names: " + " ".join(PARAMETERS) + " (theta0 in deg, omega0 in deg/s, v0 in m/s, "
        "ka/kk in N*m/rad/kg, the rest SI; theta0, omega0, v0: 5-DOF only)",
    )


def _add_engine_options(p: argparse.ArgumentParser) -> None:
    """How the engine runs: the integrator, the clamp, the ground, the plausibility check."""
    p.add_argument(
        "--integrator",
        default=None,
        choices=list(INTEGRATORS),
        help="MuJoCo integrator (default RK4)",
    )
    p.add_argument("--no-clamp", action="store_true", help="do not clip the ground force at F >= 0")
    p.add_argument(
        "--ground",
        default=None,
        choices=["callback", "plugin"],
        help="apply the Cole force by the native plugin (default) or a Python callback",
    )
    p.add_argument(
        "--allow-unphysical",
        action="store_true",
        help="run parameters outside a running human's bounds (refused by default; "
        "the ranges: docs/parameters.md)",
    )


def add_simulate_options(
    p: argparse.ArgumentParser,
    *,
    model: bool = True,
    tol: float | None = DEFAULT_TOL_BW,
    t_max: float = DEFAULT_T_MAX,
) -> None:
    """The options every simulating subcommand shares (``tol``, ``t_max``: this command's defaults;
    ``tol`` None: a command that steps at dt, without ``--tol``)."""
    if model:
        p.add_argument(
            "--model", default="5dof", help="4dof, 5dof, or a path to an MJCF file (default 5dof)"
        )
    _add_parameter_options(p)
    if tol is not None:
        p.add_argument(
            "--tol",
            type=float,
            default=tol,
            metavar="BW",
            dest="tol_bw",
            help="the largest vertical-GRF error accepted (BW, against the exact "
            f"solution; default {tol:g}): the engine picks its steps to meet it and "
            "every result reports its estimate",
        )
    p.add_argument(
        "--dt",
        type=float,
        default=None,
        metavar="SECONDS",
        help="a uniform time step (default: steps picked to meet --tol; an MJCF's own "
        "dt; the callback ground 1e-4 s); with --engine reference or printed, the "
        "spacing of the output samples k*dt (the solver picks its own steps)",
    )
    p.add_argument(
        "--t-max",
        type=float,
        default=t_max,
        metavar="SECONDS",
        help=f"end of the run without liftoff (default {t_max:g} s)",
    )
    _add_engine_options(p)


def params_from_args(args: argparse.Namespace):
    """The Params an argparse namespace describes (None for an MJCF --model)."""
    if not _is_builtin(args.model):
        if (
            args.set
            or args.speed is not None
            or args.preset != DEFAULT_PRESET
            or args.sole != DEFAULT_SOLE
        ):
            raise ParameterError(
                f"--model = {args.model!r}: an MJCF file holds its own parameters; "
                "drop --preset/--sole/--speed/--set"
            )
        return None
    overrides = parse_assignments(args.set)
    return make_params(
        args.preset, args.sole, speed_kmh=args.speed, overrides=overrides, model=args.model
    )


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
        tol_bw=getattr(args, "tol_bw", None),
    )
    if args.allow_unphysical:
        kwargs["allow_unphysical"] = True
    if getattr(args, "engine", None) is not None:
        kwargs["engine"] = args.engine
    if args.ground is not None:
        kwargs["ground"] = args.ground
    return kwargs
