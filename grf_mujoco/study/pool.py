"""Running many independent cases: in this process, on a process pool, or on any Executor.

Every study (sweep, reproduce, validate) runs its cases through
:func:`map_cases`, so there is one pool path and one progress bar:

* no executor, ``workers=1`` (or a single case): in this process;
* no executor otherwise: a :func:`process_pool` of ``workers`` processes
  (default one per core), started and shut down by :func:`map_cases`;
* an executor you pass (a thread pool, your own process pool, a Dask
  cluster's, see :func:`dask_executor`): used as is, never shut down here.

The function and its items must pickle for a process pool or a cluster (a
module-level function or a :func:`functools.partial` of one, and plain data),
and each case must be the same computation wherever it runs: then the result
does not depend on the executor (tests compare serial, process-pool and Dask
runs).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from typing import Any, TextIO, TypeVar

from tqdm import tqdm

from grf_mujoco.errors import ParameterError
from grf_mujoco.progress import PROGRESS_DELAY_S
from grf_mujoco.progress import progress_bar as shared_bar

T = TypeVar("T")
R = TypeVar("R")


def check_workers(workers: Any, name: str = "workers") -> int | None:
    """``workers`` as an int >= 1, or None (one per core); ParameterError otherwise."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"{name} = {workers!r}: must be an integer >= 1")
    return workers


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A process pool of ``workers`` processes, started with ``spawn``.

    ``spawn``, not ``fork``: the parent may hold threads (a Dask client, a GUI,
    MuJoCo's own), and forking a process with threads can deadlock a child.
    """
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))


@contextlib.contextmanager
def dask_executor(address: str, *, timeout_s: float = 10.0) -> Iterator[Executor]:
    """An Executor running on the Dask distributed scheduler at ``address``.

    ``with dask_executor("tcp://host:8786") as ex: map_cases(fn, items, executor=ex)``;
    the client is closed on leaving the block.  Needs the ``distributed``
    package (``pip install grf_mujoco[distributed]``).
    """
    try:
        from distributed import Client
    except ImportError:
        raise ParameterError(
            f"scheduler = {address!r}: needs the distributed package "
            "(pip install grf_mujoco[distributed])"
        ) from None
    try:
        client = Client(address, timeout=timeout_s)
    except (OSError, TimeoutError) as exc:
        raise ParameterError(f"scheduler = {address!r}: cannot connect ({exc})") from None
    try:
        yield client.get_executor()
    finally:
        client.close()


def progress_bar(
    total: int, *, enabled: bool | None = None, stream: TextIO | None = None, label: str = "cases"
) -> tqdm:
    """The cases' bar (:func:`grf_mujoco.progress.progress_bar`, after :data:`PROGRESS_DELAY_S`)."""
    return shared_bar(total, enabled=enabled, stream=stream, label=label, delay_s=PROGRESS_DELAY_S)


def map_cases(
    fn: Callable[[T], R],
    items: Sequence[T],
    *,
    executor: Executor | None = None,
    workers: int | None = None,
    progress: bool | None = None,
    stream: TextIO | None = None,
    label: str = "cases",
    sizes: Sequence[int] | None = None,
) -> list[R]:
    """``[fn(item) for item in items]``, run as the module docstring says; results in order.

    Args:
      fn, items: the work; both must pickle unless it runs in this process.
      executor: where to run (used as is, not shut down); None: see ``workers``.
      workers: processes of the pool started here (default: one per core);
        1 runs in this process.
      progress, stream, label: the progress bar (see :func:`progress_bar`).
      sizes: how many cases each item holds (a chunk of a batch), for the bar;
        default 1 each.

    The first exception a case raises propagates; the cases not yet started
    are cancelled.
    """
    workers = check_workers(workers)
    items = list(items)
    if not items:
        return []
    sizes = [1] * len(items) if sizes is None else list(sizes)
    with progress_bar(sum(sizes), enabled=progress, stream=stream, label=label) as bar:
        if executor is None and (workers == 1 or len(items) == 1):
            results = []
            for item, size in zip(items, sizes):
                results.append(fn(item))
                bar.update(size)
            return results
        if executor is not None:
            return _map_on(executor, fn, items, bar, sizes)
        with process_pool(min(workers or os.cpu_count() or 1, len(items))) as pool:
            try:
                return _map_on(pool, fn, items, bar, sizes)
            finally:
                pool.shutdown(wait=True, cancel_futures=True)


def _map_on(
    executor: Executor, fn: Callable[[T], R], items: list[T], bar: tqdm, sizes: list[int]
) -> list[R]:
    futures: dict[Future, int] = {executor.submit(fn, item): i for i, item in enumerate(items)}
    results: list[Any] = [None] * len(items)
    try:
        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
            bar.update(sizes[futures[fut]])
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return results
