"""How fast is one stance?  Ratios measured in one run (machines are noisy).

    python benchmarks/bench_core.py

Prints µs per step for: MuJoCo stepping the model without the ground force
(the floor), with the Python mjcb_passive Cole force (what simulate() does
per step), and the whole simulate() call (checks, logging, horizontal GRF,
metrics) — each as a ratio to the floor.
"""

from __future__ import annotations

import time

import mujoco

from grf_mujoco import build_model, make_params, simulate
from grf_mujoco.callback import ground_force

N_STEPS = 4000  # 0.4 s at the default dt


def _time(fn, repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    params = make_params()
    print(f"{'model':6} {'case':28} {'us/step':>9} {'x floor':>8}")
    for kind in ("4dof", "5dof"):
        m = build_model(params, kind)
        d = mujoco.MjData(m)

        def bare():
            mujoco.mj_resetDataKeyframe(m, d, 0)
            for _ in range(N_STEPS):
                mujoco.mj_step(m, d)

        def with_force():
            with ground_force(m, params.cole):
                bare()

        def full():
            simulate(params, model=kind, t_max=N_STEPS * 1e-4, stop_at_liftoff=False)

        floor = _time(bare)
        for name, fn in (("mj_step, no ground force", bare), ("mj_step + Python Cole", with_force),
                         ("simulate() end to end", full)):
            t = floor if fn is bare else _time(fn)
            print(f"{kind:6} {name:28} {t / N_STEPS * 1e6:9.2f} {t / floor:8.2f}")


if __name__ == "__main__":
    main()
