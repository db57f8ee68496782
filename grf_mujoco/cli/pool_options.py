"""Options of the subcommands that run many cases (sweep, reproduce, validate): where they run."""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from concurrent.futures import Executor

from grf_mujoco.study.pool import check_workers, dask_executor


def add_pool_options(p: argparse.ArgumentParser, *, scheduler: bool = True) -> None:
    """--workers, --scheduler (optional) and --progress."""
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="processes (default: one per core; 1 runs in this process)",
    )
    if scheduler:
        p.add_argument(
            "--scheduler",
            default=None,
            metavar="ADDRESS",
            help="run on a Dask distributed cluster at ADDRESS (e.g. tcp://host:8786)",
        )
    add_progress_option(p)


def add_progress_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: on a terminal, once the run has taken 2 s)",
    )


@contextlib.contextmanager
def executor_from_args(args: argparse.Namespace) -> Iterator[Executor | None]:
    """The executor --scheduler names (closed on leaving), else None (a local pool).

    Checks --workers first, so that bad input fails before any connection.
    """
    check_workers(args.workers, "--workers")
    if not getattr(args, "scheduler", None):
        yield None
        return
    with dask_executor(args.scheduler) as executor:
        yield executor
