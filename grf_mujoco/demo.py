"""The demo (``grf-mujoco demo``, the README's first command): what a newcomer sees first.

:func:`run_demo` runs its stages into ``renders/`` (or ``out``), each
replacing its own files there:

* :func:`core_stage`: both models on both soles at the default preset:
  ``demo_grf.png`` (the four GRF curves), ``demo_metrics.csv`` and
  ``demo_metrics.md`` (their metrics), one ``demo_<model>_<sole>.csv`` curve
  per case;
* the reproduction of Andrade et al. 2015
  (:func:`grf_mujoco.reproduction.reproduce_stage`, ``reproduce_*``);
* the stance video (:func:`grf_mujoco.video.render.demo_stage`, ``demo_stance.*``).

``docs/outputs.md`` describes every file.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from grf_mujoco.engine.stance import simulate
from grf_mujoco.io import tables
from grf_mujoco.io.outputs import Content, write_files
from grf_mujoco.metrics import REQUIRED_FRICTION_NOTE
from grf_mujoco.params import make_params
from grf_mujoco.plots import grf_figure, save_png
from grf_mujoco.reproduction import reproduce_stage
from grf_mujoco.video.render import demo_stage as render_stage

DEFAULT_OUT = Path("renders")
CASES = [(kind, sole) for kind in ("4dof", "5dof") for sole in ("soft", "hard")]


def metrics_table(rows: Sequence[Mapping[str, Any]]) -> tuple[str, str]:
    """(CSV, Markdown) of rows of metrics dicts sharing the first row's keys."""
    keys = list(rows[0])
    md = tables.markdown_table(keys, rows)
    if "required_friction" in keys:
        md += ["", f"required_friction: {REQUIRED_FRICTION_NOTE}."]
    return tables.csv_text(keys, rows), "\n".join(md) + "\n"


def core_stage(out: Path) -> list[Path]:
    """Both models × both soles: plot, metrics tables, curves."""
    results, rows = [], []
    files: dict[str, Content] = {}
    for kind, sole in CASES:
        res = simulate(make_params(sole=sole), model=kind)
        results.append(res)
        rows.append({"model": kind, "sole": sole, **res.metrics_dict()})
        files[f"demo_{kind}_{sole}.csv"] = res.csv_text()
    fig = grf_figure(results, title="andrade2015 preset: 4-DOF vs 5-DOF, soft vs hard sole")
    files["demo_grf.png"] = lambda p: save_png(fig, p)
    files["demo_metrics.csv"], files["demo_metrics.md"] = metrics_table(rows)
    for res in results:
        print(res.summary())
    return write_files(out, files, overwrite=True)


#: the demo's stages, each ``stage(out_dir) -> written paths``
DEMO_STAGES: list[Callable[[Path], list[Path]]] = [core_stage, reproduce_stage, render_stage]


def run_demo(out: Path | str = DEFAULT_OUT) -> list[Path]:
    """Run every stage of :data:`DEMO_STAGES` into ``out``; returns the written paths."""
    written = []
    for stage in DEMO_STAGES:
        written += stage(Path(out))
    return written
