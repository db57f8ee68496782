"""``grf-mujoco simulate``: one stance; grf.csv, metrics.json, grf.png."""

from __future__ import annotations

import argparse
from pathlib import Path

from grf_mujoco.cli.options import add_simulate_options, simulate_kwargs
from grf_mujoco.engine.stance import ENGINES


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


def add_parser(sub) -> None:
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
