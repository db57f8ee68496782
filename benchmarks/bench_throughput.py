"""Stances per second, every way this package runs MuJoCo, measured in one run.

    python benchmarks/bench_throughput.py [--sizes 100 1000] [--out benchmarks/results.md]

For each model (5-DOF, 4-DOF), on the same sample of parameter sets (the
presets and soles at 5-30 km/h, each parameter jittered by up to 10 %):

* ``simulate()`` one by one, with the Python callback and with the plugin;
* the old batch path (what ``simulate_many`` did before the fast path): a
  compile per case, every case rolled out to t_max, the horizontal GRF by a
  Python loop; reimplemented here from the public pieces;
* ``simulate_many`` (the fast path) with ``stop="liftoff"`` (the default,
  bit for bit ``simulate()``) and ``stop="stance"`` (ends each case once its
  stance is over), on 1 thread and on all cores, at each batch size;
* the floor: MuJoCo's own stepping (``rollout``, 1 thread) of the steps
  the fast path needed, without anything else.

Checks that the old and new paths give identical results, prints a table
and writes it to ``--out`` (Markdown, with the machine).  Rates are wall
clock; the machine may be shared, so compare rows of one run only.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from grf_mujoco import make_params, simulate
from grf_mujoco.engine.batch import simulate_many
from grf_mujoco.engine.callback import exclusive
from grf_mujoco.engine.fast import FULL, Template
from grf_mujoco.engine.stance import liftoff_time, n_steps_of, prepare_model, result_of
from grf_mujoco.params import DEFAULT_T_MAX, PARAMETERS, Params

JITTER = ("m1", "m2", "m3", "m4", "k1", "k2", "k3", "k4", "c1", "c2", "c4", "a", "c")


def sample(n: int, seed: int = 0) -> list[Params]:
    """n plausible parameter sets: presets x soles x speeds, each jittered by up to 10 %."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        preset, sole = ("andrade2015", "liu_nigg2000")[i % 2], ("soft", "hard")[(i // 2) % 2]
        base = make_params(preset, sole, speed_kmh=float(rng.uniform(5.0, 30.0)))
        values = {k: getattr(base, k) * float(rng.uniform(0.9, 1.1)) for k in JITTER}
        values = {k: float(np.clip(v, *PARAMETERS[k].plausible)) for k, v in values.items()}
        out.append(make_params(preset, sole, speed_kmh=base.v0 * 3.6, **values))
    return out


def old_simulate_many(params: list[Params], kind: str, nthread: int) -> list:
    """The batch path before the fast path: compile per case, roll out to t_max, then cut."""
    preps = [prepare_model(p, kind, ground="plugin") for p in params]
    inits = []
    for prep in preps:
        d = mujoco.MjData(prep.model)
        mujoco.mj_resetDataKeyframe(prep.model, d, prep.model.key("touchdown").id)
        state = np.empty(mujoco.mj_stateSize(prep.model, FULL))
        mujoco.mj_getState(prep.model, d, state, FULL)
        inits.append(state)
    n_steps = n_steps_of(DEFAULT_T_MAX, preps[0].dt)
    datas = [mujoco.MjData(preps[0].model) for _ in range(nthread)]
    with exclusive(), rollout.Rollout(nthread=nthread if nthread > 1 else 0) as pool:
        states, _ = pool.rollout([p.model for p in preps], datas, np.stack(inits), nstep=n_steps)
    out = []
    for prep, init, st in zip(preps, inits, states):
        st = np.concatenate([init[None], st])
        q, qd = st[:, 1:1 + prep.model.nq], st[:, 1 + prep.model.nq:1 + 2 * prep.model.nq]
        up = np.flatnonzero((q[1:, 0] >= 0.0) & (q[:-1, 0] < 0.0))
        end = int(up[0]) + 1 if up.size else len(q) - 1
        lift = liftoff_time(end, q[end - 1, 0], q[end, 0], prep.dt) if up.size else None
        out.append(result_of(prep, q[:end + 1].copy(), qd[:end + 1].copy(), lift))
    return out


Row = tuple[str, str, float, float]  # what, threads and batch, stances/s, CPU ms per stance


def rate(fn, n: int, repeat: int = 1) -> tuple[float, float, object]:
    """(stances/s, CPU ms per stance, the value), the best of `repeat` (the machine may be shared)."""
    best_wall = best_cpu = float("inf")
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        value = fn()
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return n / best_wall, 1e3 * best_cpu / n, value


def floor(params: list[Params], kind: str, steps: int) -> tuple[float, float]:
    """Stances/s and CPU ms per stance if a stance cost only its `steps` MuJoCo steps (1 thread)."""
    m = Template(kind, dt=1e-4, integrator="RK4", clamp=True).model
    d = mujoco.MjData(m)
    init = np.empty((1, mujoco.mj_stateSize(m, FULL)))
    mujoco.mj_resetDataKeyframe(m, d, m.key("touchdown").id)
    mujoco.mj_getState(m, d, init[0], FULL)
    with exclusive():
        r, cpu, _ = rate(lambda: rollout.rollout(m, d, init, nstep=20 * steps), 20, repeat=5)
    return r, cpu


def same(a, b) -> bool:
    return all(np.array_equal(getattr(a, k), getattr(b, k)) for k in ("t", "q", "qd", "grf_n")) \
        and (a.grf_x_n is None or np.array_equal(a.grf_x_n, b.grf_x_n)) and a.metrics == b.metrics


def bench_kind(kind: str, sizes: list[int], cores: int) -> list[Row]:
    rows: list[Row] = []

    def add(what: str, how: str, n: int, fn, repeat: int = 1):
        r, cpu, value = rate(fn, n, repeat)
        rows.append((what, how, r, cpu))
        return value

    small, base = sample(10), sample(sizes[0])
    add("simulate(), callback", "1 thread, 10", 10, lambda: [simulate(p, model=kind) for p in small])
    add("simulate(), plugin", "1 thread, 10", 10,
        lambda: [simulate(p, model=kind, ground="plugin") for p in small])
    old = add("old batch: compile per case, to t_max", f"{cores} threads, {len(base)}", len(base),
              lambda: old_simulate_many(base, kind, cores), repeat=3)
    new = add("fast path, stop=liftoff", f"1 thread, {len(base)}", len(base),
              lambda: simulate_many(base, model=kind, nthread=1), repeat=3)
    assert all(same(a, b) for a, b in zip(new, old)), "the fast path differs from the old batch"
    for stop in ("liftoff", "stance"):
        for n in sizes:
            cases = sample(n)
            results = add(f"fast path, stop={stop}", f"{cores} threads, {n}", n,
                          lambda: simulate_many(cases, model=kind, nthread=cores, stop=stop),
                          repeat=3 if n <= 100 else 1)
        steps = float(np.mean([len(x.t) - 1 for x in results]))
        r, cpu = floor(cases, kind, int(steps))
        rows.append((f"floor: MuJoCo's steps only ({steps:.0f} per stance, stop={stop})",
                     "1 thread", r, cpu))
    return rows


def table(results: dict[str, list[Row]]) -> str:
    """Markdown: each row's rate, its ratio to the old batch path of its model, its CPU time."""
    lines = ["| model | path | threads, batch | stances/s | x old batch | CPU ms/stance "
             "| cores used |", "|---|---|---|---:|---:|---:|---:|"]
    for kind, rows in results.items():
        old = next(r for what, _, r, _ in rows if what.startswith("old batch"))
        lines += [f"| {kind} | {what} | {how} | {r:.1f} | {r / old:.2f} | {cpu:.1f} "
                  f"| {cpu * r / 1e3:.2f} |" for what, how, r, cpu in rows]
    return "\n".join(lines)


def _cpu(rows: list[Row], what: str, how: str = "") -> float:
    """CPU ms per stance of the last row named `what` (its threads and batch starting `how`)."""
    return [c for w, h, _, c in rows if w.startswith(what) and h.startswith(how)][-1]


def reading(results: dict[str, list[Row]]) -> str:
    """A few sentences from the numbers: CPU time per stance, which the load disturbs least."""
    lines = []
    for kind, rows in results.items():
        old = _cpu(rows, "old batch")
        fast = {stop: _cpu(rows, f"fast path, stop={stop}", f"{os.cpu_count()} threads")
                for stop in ("liftoff", "stance")}
        steps = dict(zip(("liftoff", "stance"), [c for w, _, _, c in rows if w.startswith("floor")]))
        lines.append(
            f"* {kind}: CPU time per stance {old:.1f} ms on the old batch path, "
            f"{fast['liftoff']:.1f} ms on the fast path (x{old / fast['liftoff']:.2f} less), "
            f"{fast['stance']:.1f} ms with stop=stance (x{old / fast['stance']:.2f}); MuJoCo's "
            f"own steps are {steps['liftoff'] / fast['liftoff']:.0%} and "
            f"{steps['stance'] / fast['stance']:.0%} of it.  simulate() one by one: "
            f"{_cpu(rows, 'simulate(), plugin'):.0f} ms (plugin), "
            f"{_cpu(rows, 'simulate(), callback'):.0f} ms (callback).")
    return "\n".join(lines)


def cpu_name() -> str:
    try:
        text = Path("/proc/cpuinfo").read_text()
        return next(line.split(":", 1)[1].strip() for line in text.splitlines()
                    if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 1000])
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    results = {kind: bench_kind(kind, args.sizes, cores) for kind in ("5dof", "4dof")}
    text = table(results)
    print(text)
    machine = (f"{cpu_name()}, {cores} cores (shared with other work), "
               f"{platform.python_implementation()} {platform.python_version()}, "
               f"MuJoCo {mujoco.__version__}; load average {load:.1f} at the start, "
               f"{os.getloadavg()[0]:.1f} at the end; {time.perf_counter() - t0:.0f} s in all")
    command = f"python benchmarks/bench_throughput.py --sizes {' '.join(map(str, args.sizes))}"
    body = (f"# Throughput\n\n`{command}`"
            f"\n\nMachine: {machine}.  RK4, dt = 1e-4 s, t_max = {DEFAULT_T_MAX} s, clamped; "
            "the sample: presets x soles at 5-30 km/h, jittered by up to 10 %.  The old and the "
            "fast batch path gave identical results (bit for bit) on the first sample.  "
            "stances/s is wall clock, the best of 3 runs for batches of 100 (of 5 for the "
            "floor), 1 run for larger ones; CPU ms/stance is the process's CPU time (all "
            "threads) per stance, which another tenant's load disturbs less, and cores used "
            "their ratio (CPU time over wall time).  The floor is "
            "MuJoCo's rollout of the same number of steps per stance and nothing else.\n\n"
            f"{text}\n\n{reading(results)}\n")
    tmp = args.out.with_suffix(".tmp")
    tmp.write_text(body)
    tmp.replace(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
