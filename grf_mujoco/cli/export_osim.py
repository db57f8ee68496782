"""``grf-mujoco export-osim``: the model as an OpenSim ``.osim``, and optionally its GRF as ``.mot``.

The model takes simulate's parameter options (``--model`` 4dof/5dof or an
MJCF, ``--preset``, ``--sole``, ``--speed``, ``--set``, ``--no-clamp``);
``--mot FILE`` also runs the stance (``--engine``, ``--dt``, ``--t-max``,
``--integrator``, ``--ground`` as for simulate) and writes its GRF in
OpenSim's external-loads layout (:mod:`grf_mujoco.opensim.mot`).  Both files
are written through the staged writer: a failed run writes neither.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from grf_mujoco.cli.options import add_simulate_options, params_from_args, simulate_kwargs
from grf_mujoco.engine.stance import ENGINES
from grf_mujoco.errors import ParameterError

RUN_OPTIONS = ("engine", "dt", "t_max", "integrator", "ground")  # used only with --mot


def add_parser(sub) -> None:
    p = sub.add_parser(
        "export-osim", help="write the model as an OpenSim .osim (and its GRF as .mot)",
        description="Write the 4-DOF or 5-DOF model with the chosen parameters as an OpenSim "
        "model (bodies, slider and pin joints, coordinate springs and dampers, the k3 "
        "coupling, the Cole ground force; the touchdown state as the default coordinate "
        "values and speeds). Needs the extra: pip install 'grf_mujoco[opensim]'.")
    add_simulate_options(p)
    p.add_argument("--engine", default=None, choices=list(ENGINES),
                   help="engine of the --mot run (default mujoco)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.osim",
                   help="the OpenSim model file to write")
    p.add_argument("--mot", type=Path, default=None, metavar="FILE.mot",
                   help="also simulate the stance and write its GRF as an OpenSim external-loads "
                   "file (.mot or .sto; --engine, --dt, --t-max, --integrator, --ground apply "
                   "to this run only)")
    p.add_argument("--overwrite", action="store_true", help="replace existing files")
    p.set_defaults(func=_cmd_export_osim, parser=p)


def _check_paths(args: argparse.Namespace) -> None:
    if args.out.suffix != ".osim":
        raise ParameterError(f"--out = {str(args.out)!r}: an OpenSim model file ends in .osim")
    if args.mot is None:
        given = [f"--{k.replace('_', '-')}" for k in RUN_OPTIONS
                 if getattr(args, k) != args.parser.get_default(k)]
        if given:
            raise ParameterError(f"{given[0]}: applies to the --mot run only; add --mot FILE.mot "
                                 "or drop it")
        return
    if args.mot.suffix not in (".mot", ".sto"):
        raise ParameterError(f"--mot = {str(args.mot)!r}: an OpenSim external-loads file ends "
                             "in .mot or .sto")
    if args.mot.resolve() == args.out.resolve():
        raise ParameterError(f"--mot = {str(args.mot)!r}: the same file as --out")


def _model_params(args: argparse.Namespace):
    """(Params, kind) of the options: built-in model, or an MJCF's own."""
    from grf_mujoco import model as mjcf
    from grf_mujoco.params import check_plausible

    params = params_from_args(args)
    if params is None:
        params, kind = mjcf.params_from_model(mjcf.load_model(args.model))
    else:
        kind = args.model
    if not args.allow_unphysical:
        check_plausible(params)
    return params, kind


def _cmd_export_osim(args: argparse.Namespace) -> int:
    from grf_mujoco.io.outputs import check_out_dir, write_files
    from grf_mujoco.opensim import available, mot_text, write_osim

    _check_paths(args)
    if not available():
        raise ParameterError("export-osim needs OpenSim: pip install 'grf_mujoco[opensim]'")
    targets = [args.out] + ([args.mot] if args.mot is not None else [])
    folders: dict[Path, dict] = {}
    for path in targets:
        folders.setdefault(path.parent, {})[path.name] = None
    for folder, names in folders.items():  # refuse before working
        check_out_dir(folder, list(names), overwrite=args.overwrite)
    params, kind = _model_params(args)
    clamp = not args.no_clamp
    folders[args.out.parent][args.out.name] = lambda path: write_osim(params, kind, path,
                                                                      clamp=clamp)
    result = None
    if args.mot is not None:
        from grf_mujoco.engine.stance import simulate

        result = simulate(**simulate_kwargs(args), progress=None)
        folders[args.mot.parent][args.mot.name] = mot_text(result, name=args.mot.name)
    for folder, files in folders.items():
        write_files(folder, files, overwrite=args.overwrite)
    if result is not None:
        print(result.summary())
    print(f"wrote {', '.join(str(p) for p in targets)} ({kind} model, preset {params.preset}, "
          f"sole {params.sole})")
    return 0
