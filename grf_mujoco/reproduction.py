"""The reproduction of Andrade et al. 2015, whole: a stage above the study and the sensitivity.

:func:`reproduce` is :func:`grf_mujoco.study.reproduce.reproduce` with the
global sensitivity check of claim 5 as its section
(:class:`grf_mujoco.sensitivity.paper.GlobalCheck`).  Wiring them here keeps
the two stages in one direction: the sensitivity stage imports the study (its
pool, its section type), the study never imports the sensitivity stage.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from grf_mujoco.sensitivity.paper import DEFAULT_PAPER_N, GlobalCheck
from grf_mujoco.study import reproduce as study
from grf_mujoco.study.paper_cases import engine_label

DEFAULT_OUT = study.DEFAULT_OUT
Reproduction = study.Reproduction


def reproduce(
    out: Path | str = DEFAULT_OUT,
    *,
    sensitivity_n: int | None = DEFAULT_PAPER_N,
    **study_kwargs: Any,
) -> study.Reproduction:
    """Run the study and its global check, and write everything to ``out``.

    Args:
      out: output folder (this command's own files there are replaced).
      sensitivity_n: Sobol' base points of the global check of claim 5
        (:class:`~grf_mujoco.sensitivity.paper.GlobalCheck`); 0 or None leaves it out.
      study_kwargs: the keyword arguments of
        :func:`grf_mujoco.study.reproduce.reproduce` (engines, grids, measured
        data, pool, ``write``), except ``section``.
    """
    return study.reproduce(out, section=GlobalCheck(sensitivity_n), **study_kwargs)


def reproduce_stage(out: Path) -> list[Path]:
    """The demo's stage: the full reproduction into ``out``, on a process pool."""
    rep = reproduce(out)
    for e, vs in rep.verdicts.items():
        print(f"claims, {engine_label(e)}: " + "; ".join(f"({v.number}) {v.verdict}" for v in vs))
    print(f"reproduction: {len(rep.cases)} curves in {rep.seconds:.1f} s")
    return rep.paths
