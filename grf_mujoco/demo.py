"""``grf-mujoco demo``: the README's main job.

Runs both models on both soles at the default preset and writes, to
``renders/`` (or ``--out``): ``demo_grf.png`` (the four GRF curves),
``demo_metrics.csv`` and ``demo_metrics.md`` (their metrics), and one
``demo_<model>_<sole>.csv`` curve per case.  Further stages (the paper's
reproduction, a video) are appended to :data:`DEMO_STAGES`.
"""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path
from typing import Callable

from grf_mujoco.io.outputs import write_files
from grf_mujoco.params import make_params
from grf_mujoco.plots import grf_figure
from grf_mujoco.video.render import demo_stage as render_stage
from grf_mujoco.study.reproduce import reproduce_stage
from grf_mujoco.engine.stance import simulate

DEFAULT_OUT = Path("renders")
CASES = [(kind, sole) for kind in ("4dof", "5dof") for sole in ("soft", "hard")]


def metrics_table(rows: list[dict]) -> tuple[str, str]:
    """(CSV, Markdown) of rows of metrics dicts sharing keys."""
    keys = list(rows[0])
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)

    def cell(v):
        if v is None:
            return "–"
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    md = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    md += ["| " + " | ".join(cell(r[k]) for k in keys) + " |" for r in rows]
    return buf.getvalue(), "\n".join(md) + "\n"


def core_stage(out: Path) -> list[Path]:
    """Both models × both soles: plot, metrics tables, curves."""
    results, rows, files = [], [], {}
    for kind, sole in CASES:
        res = simulate(make_params(sole=sole), model=kind)
        results.append(res)
        rows.append({"model": kind, "sole": sole, **res.metrics_dict()})
        files[f"demo_{kind}_{sole}.csv"] = res.csv_text()
    fig = grf_figure(results, title="andrade2015 preset: 4-DOF vs 5-DOF, soft vs hard sole")
    files["demo_grf.png"] = lambda p: fig.savefig(p, dpi=130)
    files["demo_metrics.csv"], files["demo_metrics.md"] = metrics_table(rows)
    for res in results:
        print(res.summary())
    return write_files(out, files, overwrite=True)


#: the demo's stages, each ``stage(out_dir) -> written paths``
DEMO_STAGES: list[Callable[[Path], list[Path]]] = [core_stage, reproduce_stage, render_stage]


def run_demo(out: Path = DEFAULT_OUT) -> list[Path]:
    written = []
    for stage in DEMO_STAGES:
        written += stage(Path(out))
    return written


def _cmd_demo(args: argparse.Namespace) -> int:
    written = run_demo(args.out)
    print(f"wrote {len(written)} files to {args.out}/")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="run both models on both soles; write plots and tables to renders/")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                   help="output folder (default renders/; the demo replaces its own files)")
    p.set_defaults(func=_cmd_demo)
