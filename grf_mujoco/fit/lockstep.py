"""Independent least-squares solves run side by side, their evaluations in one batch.

The starts of a fit and the refits of its profiles do not depend on each
other, and each asks for a few stances at a time (a residual: one point; a
Jacobian: one point per free parameter).  Run one after another, every
batch is a handful of stances: too few for the engine's rollout threads,
and each batch pays the engine's per-batch costs.  :func:`solve_together`
runs each solve on its own thread; an evaluation waits until every solve
still running has asked for its own, and one
:class:`~grf_mujoco.fit.objective.Evaluator` call runs them all.  A stance's
result does not depend on the batch it runs in (the engine's bit-for-bit
tests, and ``tests/test_fit.py`` for whole fits), so every solve takes the
same steps it takes alone, and the fit's result is the same.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")


class _Request:
    def __init__(self, zs: list[np.ndarray]) -> None:
        self.zs = zs
        self.out: tuple[np.ndarray, list] | None = None
        self.error: BaseException | None = None


class Lockstep:
    """An evaluator shared by ``n`` solves: a call returns once every live solve has called.

    It reads as the evaluator it wraps (``space``, ``targets``, ...), so a
    :class:`~grf_mujoco.fit.problem.Problem` takes it in the evaluator's place.
    """

    def __init__(self, evaluate: Any, n: int) -> None:
        self._evaluate = evaluate
        self._cond = threading.Condition()
        self._live = n
        self._pending: list[_Request] = []

    def __getattr__(self, name: str) -> Any:
        return getattr(self._evaluate, name)

    def __call__(self, zs: Sequence[np.ndarray]) -> tuple[np.ndarray, list]:
        """As the evaluator's call: residual rows (len(zs), P) and each point's results."""
        request = _Request(list(zs))
        with self._cond:
            self._pending.append(request)
            self._run_if_all_asked()
            while request.out is None and request.error is None:
                self._cond.wait()
        if request.error is not None:
            raise request.error
        assert request.out is not None
        return request.out

    def leave(self) -> None:
        """A solve has ended: the others no longer wait for it."""
        with self._cond:
            self._live -= 1
            self._run_if_all_asked()

    def _run_if_all_asked(self) -> None:
        # under the lock: every other live solve waits in __call__, so running here blocks no one
        if not self._pending or len(self._pending) < self._live:
            return
        batch, self._pending = self._pending, []
        try:
            rows, results = self._evaluate([z for r in batch for z in r.zs])
        except BaseException as exc:  # noqa: BLE001 - each solve that asked raises it
            for r in batch:
                r.error = exc
        else:
            i = 0
            for r in batch:
                r.out = (rows[i : i + len(r.zs)], results[i : i + len(r.zs)])
                i += len(r.zs)
        self._cond.notify_all()


def solve_together(tasks: Sequence[Callable[[Any], T]], evaluate: Any) -> list[T]:
    """Each ``task(evaluator)`` on its own thread, sharing one :class:`Lockstep`; their results.

    One task runs here, on ``evaluate`` itself.  The first task's error (in
    task order) is raised once every task has ended.
    """
    if len(tasks) <= 1:
        return [task(evaluate) for task in tasks]
    step = Lockstep(evaluate, len(tasks))
    results: list[Any] = [None] * len(tasks)
    errors: list[BaseException | None] = [None] * len(tasks)

    def run(i: int) -> None:
        try:
            results[i] = tasks[i](step)
        except BaseException as exc:  # noqa: BLE001 - re-raised below, in the caller's thread
            errors[i] = exc
        finally:
            step.leave()

    threads = [threading.Thread(target=run, args=(i,), daemon=True) for i in range(len(tasks))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for exc in errors:
        if exc is not None:
            raise exc
    return results
