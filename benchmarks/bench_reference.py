"""How much slower is the reference integrator than the engine?  Ratios in one run.

    python benchmarks/bench_reference.py

Per model: one whole stance (0.4 s) with the MuJoCo engine at its defaults
(RK4, dt = 1e-4 s, Python ground callback) and with the reference (DOP853,
rtol 1e-10, same output samples), best of a few repeats; prints seconds,
right-hand-side calls of the reference, the ratio, and the largest GRF
difference between the two (so a fast but wrong reference would show).
"""

from __future__ import annotations

import time

import numpy as np

from grf_mujoco import make_params, simulate


def _best(fn, repeat: int = 3):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    params = make_params(speed_kmh=16)
    print(
        f"{'model':6} {'engine s':>9} {'reference s':>12} {'ref nfev':>9} {'ratio':>7} "
        f"{'max|dGRF| BW':>13}"
    )
    for kind in ("4dof", "5dof"):
        t_eng, eng = _best(lambda: simulate(params, model=kind, stop_at_liftoff=False))
        t_ref, ref = _best(
            lambda: simulate(params, model=kind, engine="reference", stop_at_liftoff=False)
        )
        diff = float(np.max(np.abs(eng.grf_bw - ref.grf_bw)))
        print(
            f"{kind:6} {t_eng:9.3f} {t_ref:12.3f} {ref.reference.nfev:9d} "
            f"{t_ref / t_eng:7.2f} {diff:13.2e}"
        )


if __name__ == "__main__":
    main()
