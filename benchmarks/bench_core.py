"""How fast is one stance?  Ratios measured in one run (machines are noisy).

    python benchmarks/bench_core.py

Prints µs per step for: MuJoCo stepping the model without the ground force
(the floor), with the Python mjcb_passive Cole force, with the native plugin,
and the whole simulate() call (checks, logging, horizontal GRF, metrics)
with each — as ratios to the floor; then stances per second of simulate()
one by one against batch.simulate_many (rollout threads + plugin).
"""

from __future__ import annotations

import time

import mujoco

from grf_mujoco import build_model, make_params, simulate
from grf_mujoco.engine.batch import simulate_many
from grf_mujoco.engine.callback import ground_force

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
        mp = build_model(params, kind, ground="plugin")
        d, dp = mujoco.MjData(m), mujoco.MjData(mp)

        def steps(model, data):
            mujoco.mj_resetDataKeyframe(model, data, 0)
            for _ in range(N_STEPS):
                mujoco.mj_step(model, data)

        def with_force():
            with ground_force(m, params.cole):
                steps(m, d)

        def full(ground):
            return lambda: simulate(
                params, model=kind, t_max=N_STEPS * 1e-4, stop_at_liftoff=False, ground=ground
            )

        floor = _time(lambda: steps(m, d))
        cases = (
            ("mj_step + Python Cole", with_force),
            ("mj_step + native plugin", lambda: steps(mp, dp)),
            ("simulate(), callback", full("callback")),
            ("simulate(), plugin", full("plugin")),
        )
        print(f"{kind:6} {'mj_step, no ground force':28} {floor / N_STEPS * 1e6:9.2f} {1.0:8.2f}")
        for name, fn in cases:
            t = _time(fn)
            print(f"{kind:6} {name:28} {t / N_STEPS * 1e6:9.2f} {t / floor:8.2f}")

    batch = [make_params(sole=s, speed_kmh=v) for s in ("soft", "hard") for v in range(8, 25, 2)]
    for kind in ("4dof", "5dof"):
        one = _time(lambda: [simulate(p, model=kind) for p in batch], repeat=1)
        many = _time(lambda: simulate_many(batch, model=kind), repeat=1)
        print(
            f"{kind}: {len(batch)} stances: simulate() one by one {len(batch) / one:6.1f}/s, "
            f"simulate_many {len(batch) / many:6.1f}/s  (x{one / many:.1f})"
        )


if __name__ == "__main__":
    main()
