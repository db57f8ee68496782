"""Does a sweep scale?  Serial vs process pool, as a ratio measured in one run.

    python benchmarks/bench_sweep.py [--cases N] [--workers W]

Runs the same grid (5-DOF, both soles, N/2 speeds, t_max 0.4 s) in this
process and on a process pool of W workers (default: one per core), checks
that the two tables are identical, and prints cases per second and the
speed-up.  The pool's start-up (spawned interpreters importing MuJoCo) is
included: that is what a user waits for.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from grf_mujoco.study.cases import CaseSpec
from grf_mujoco.study.sweep import run_sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=40)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    grid = {
        "sole": ["soft", "hard"],
        "speed": [float(v) for v in np.linspace(8.0, 24.0, max(args.cases // 2, 1))],
    }
    base = CaseSpec(model="5dof")
    t0 = time.perf_counter()
    serial = run_sweep(grid, base=base, workers=1)
    t_serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    pool = run_sweep(grid, base=base, workers=args.workers)
    t_pool = time.perf_counter() - t0
    n = len(serial.outcomes)
    same = serial.csv_text() == pool.csv_text()
    print(
        f"{n} cases; serial {t_serial:.2f} s ({n / t_serial:.1f} cases/s); "
        f"pool of {args.workers} {t_pool:.2f} s ({n / t_pool:.1f} cases/s); "
        f"speed-up x{t_serial / t_pool:.2f}; tables identical: {same}"
    )


if __name__ == "__main__":
    main()
