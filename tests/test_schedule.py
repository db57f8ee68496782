"""Schedule's step counts and times, against the plain chunk-by-chunk loops they replace."""

from __future__ import annotations

import math

import numpy as np

from grf_mujoco.engine.schedule import Schedule


def _steps_to(s: Schedule, t_end: float) -> int:
    """Whole chunks of growth while they stay short of t_end, then single steps."""
    if s.is_uniform:
        return int(math.ceil(t_end / s.first_s - 1e-9))
    n, t, k = 0, 0.0, 0
    while s.step(k) < s.largest_s:
        h = s.step(k)
        if t + s.chunk * h >= t_end * (1 - 1e-12):
            break
        n, t, k = n + s.chunk, t + s.chunk * h, k + 1
    return n + int(math.ceil((t_end - t) / s.step(k) - 1e-9))


def _time_at(s: Schedule, n: int) -> float:
    if s.is_uniform:
        return n * s.first_s
    t, k = 0.0, 0
    while n > 0 and s.step(k) < s.largest_s:
        m = min(n, s.chunk)
        t, n, k = t + m * s.step(k), n - m, k + 1
    return t + n * s.step(k)


def test_step_counts_and_times_are_the_loops_bit_for_bit():
    rng = np.random.default_rng(24)
    for _ in range(2000):
        first = 10 ** rng.uniform(-6, -2.5)
        s = Schedule(
            first,
            first * 10 ** rng.uniform(0, 3),
            float(rng.choice([1.0, 1.5, 2.0])),
            int(rng.choice([2, 4, 8, 16, 32])),
        )
        ends = [*rng.uniform(0.0, 0.5, 4), 1e-7, s.time_at(3 * s.chunk)]  # one on a boundary
        for t_end in ends:
            assert s.steps_to(t_end) == _steps_to(s, t_end), (s, t_end)
        for n in [0, 1, s.chunk, 3 * s.chunk + 1, *rng.integers(0, 3000, 4).tolist()]:
            assert s.time_at(n) == _time_at(s, n), (s, n)
