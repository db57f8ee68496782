"""Stances per second, every way this package runs a stance, each with its measured error, in one run.

    python benchmarks/bench_throughput.py [--sizes 100 1000 10000] [--out benchmarks/results.md]

For each model (5-DOF, 4-DOF), on the same sample of parameter sets (the
presets and soles at 5-30 km/h, each parameter jittered by up to 10 %):

* the scipy reference integrator (DOP853, rtol 1e-10), one by one;
* ``simulate()`` one by one: the Python callback at the former fixed step
  (RK4, dt = 1e-4 s), the plugin at that step, and the plugin at the steps
  the engine picks for the default tolerance (1e-4 BW) and the study one (1e-3);
* ``simulate_many`` (``stop="stance"``, as the studies run it): at the former
  fixed step (the "before" of this issue), and at both tolerances on 1
  thread and on all cores, for each batch size (is the rate linear in it?);
* each row's largest vertical-GRF error against the reference on a sample
  of the cases, and its largest own estimate (``error_estimate_bw``);
* the floor: MuJoCo's ``rollout`` of as many steps per stance as the 1e-3
  path rolled out (its run, the two coarser ones of the estimate, the
  refinements: counted), nothing else, on 1 thread and on all cores;
* end to end: ``grf-mujoco sweep --tol 1e-3`` of 10,000 5-DOF cases, a
  6-parameter Sobol' study at N = 1024 with second order (14,336 stances), and
  the ``reproduce`` model grid (the MuJoCo cases; the printed equations and
  the measured data aside).

Prints a table and writes it to ``--out`` (Markdown, with the machine).
Rates are wall clock; the machine may be shared, so compare rows of one run
only.
"""

from __future__ import annotations

import argparse
import copy
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from grf_mujoco import make_params, simulate
from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW, STUDY_TOL_BW
from grf_mujoco.engine.batch import simulate_many
from grf_mujoco.engine.callback import exclusive
from grf_mujoco.engine.fast import FULL, template_for
from grf_mujoco.params import PARAMETERS, Params
from grf_mujoco.reference import grf_at

JITTER = ("m1", "m2", "m3", "m4", "k1", "k2", "k3", "k4", "c1", "c2", "c4", "a", "c")
T_MAX = 0.4  # s
N_CHECKED = 6  # cases of each row compared with the reference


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


def timed(fn) -> tuple[float, float, object]:
    """(wall s, CPU s of all threads, value) of one call."""
    w0, c0 = time.perf_counter(), time.process_time()
    value = fn()
    return time.perf_counter() - w0, time.process_time() - c0, value


def true_error(results, references) -> float:
    """The largest |ΔGRF| (BW) of results against their references, over each stance."""
    worst = 0.0
    for r, ref in zip(results, references):
        keep = (r.t <= ref.t[-1]) & (r.t <= r.metrics.stance_end_t_s)
        exact, _ = grf_at(ref, r.t[keep])
        worst = max(worst, float(np.max(np.abs(r.grf_n[keep] - exact))) / r.params.body_weight)
    return worst


class Bench:
    """The rows of one model: (path, threads and batch, stances/s, CPU ms/stance, error, estimate)."""

    def __init__(self, kind: str, cores: int) -> None:
        self.kind, self.cores, self.rows = kind, cores, []
        self.checked = sample(N_CHECKED, seed=1)
        self.refs = [simulate(p, model=kind, t_max=T_MAX, engine="reference") for p in self.checked]

    def add(self, what: str, how: str, n: int, fn, check=None) -> object:
        wall, cpu, value = timed(fn)
        error = estimate = None
        if check is not None:
            results = check(self.checked)
            error = true_error(results, self.refs)
            estimates = [r.error_estimate_bw for r in results if r.error_estimate_bw is not None]
            estimate = max(estimates) if estimates else None
        self.rows.append((what, how, n / wall, 1e3 * cpu / n, error, estimate))
        return value


def one_by_one(kind: str, **kwargs):
    return lambda params: [simulate(p, model=kind, t_max=T_MAX, **kwargs) for p in params]


def batch(kind: str, nthread: int, **kwargs):
    return lambda params: simulate_many(
        params, model=kind, t_max=T_MAX, stop="stance", nthread=nthread, **kwargs
    )


def bench_kind(kind: str, sizes: list[int], cores: int) -> list[tuple]:
    b = Bench(kind, cores)
    small = sample(10)
    b.add(
        "scipy reference",
        "1 process, 4",
        4,
        lambda: [simulate(p, model=kind, t_max=T_MAX, engine="reference") for p in small[:4]],
    )
    for what, kwargs in (
        ("simulate(), callback, dt = 1e-4 s", dict(ground="callback", dt=1e-4)),
        ("simulate(), plugin, dt = 1e-4 s", dict(dt=1e-4)),
        (f"simulate(), tol {DEFAULT_TOL_BW:g}", {}),
        (f"simulate(), tol {STUDY_TOL_BW:g}", dict(tol_bw=STUDY_TOL_BW)),
    ):
        b.add(
            what,
            "1 thread, 10",
            10,
            lambda: one_by_one(kind, **kwargs)(small),
            one_by_one(kind, **kwargs),
        )
    base = sample(sizes[0])
    fixed = batch(kind, cores, dt=1e-4)
    b.add(
        "simulate_many, dt = 1e-4 s (before)",
        f"{cores} threads, {len(base)}",
        len(base),
        lambda: fixed(base),
        fixed,
    )
    for tol in (DEFAULT_TOL_BW, STUDY_TOL_BW):
        run1 = batch(kind, 1, tol_bw=tol)
        b.add(
            f"simulate_many, tol {tol:g}",
            f"1 thread, {len(base)}",
            len(base),
            lambda: run1(base),
            run1,
        )
        run = batch(kind, cores, tol_bw=tol)
        for n in sizes if tol == STUDY_TOL_BW else sizes[:1]:
            cases = sample(n)
            b.add(
                f"simulate_many, tol {tol:g}",
                f"{cores} threads, {n}",
                n,
                lambda: run(cases),
                run if n == sizes[0] else None,
            )
    steps = steps_taken(kind, sample(sizes[0]))
    for threads in sorted({1, cores}):
        b.rows.append(
            (
                f"floor: MuJoCo's steps only ({steps:.0f} per stance)",
                f"{threads} thread{'s' if threads > 1 else ''}",
                *floor(kind, int(steps), threads),
                None,
                None,
            )
        )
    return b.rows


def steps_taken(kind: str, cases: list[Params]) -> float:
    """MuJoCo steps per stance the 1e-3 path rolls out (its runs, the estimate's, refinements)."""
    counted = [0]
    original = rollout.Rollout.rollout

    def counting(self, models, *args, nstep=None, **kwargs):
        counted[0] += len(models) * nstep
        return original(self, models, *args, nstep=nstep, **kwargs)

    rollout.Rollout.rollout = counting
    try:
        batch(kind, 1, tol_bw=STUDY_TOL_BW)(cases)
    finally:
        rollout.Rollout.rollout = original
    return counted[0] / len(cases)


def floor(kind: str, steps: int, threads: int) -> tuple[float, float]:
    """Stances/s and CPU ms per stance if a stance cost only its MuJoCo steps."""
    m = template_for(kind, "RK4", True).copy()
    m.opt.timestep = 1e-4
    d = mujoco.MjData(m)
    init = np.empty((1, mujoco.mj_stateSize(m, FULL)))
    mujoco.mj_resetDataKeyframe(m, d, m.key("touchdown").id)
    mujoco.mj_getState(m, d, init[0], FULL)
    n = 50 * threads  # stances, one model each, on a pool of `threads`
    models, inits = [copy.copy(m) for _ in range(n)], np.repeat(init, n, axis=0)
    datas = [mujoco.MjData(m) for _ in range(threads)]
    with exclusive(), rollout.Rollout(nthread=threads if threads > 1 else 0) as pool:
        wall, cpu, _ = timed(lambda: pool.rollout(models, datas, inits, nstep=steps))
    return n / wall, 1e3 * cpu / n


def end_to_end(cores: int) -> list[str]:
    """The sweep command on 10,000 5-DOF cases, and the reproduce model grid."""
    lines = []
    speeds = ",".join(f"{v:.4g}" for v in np.linspace(6.0, 24.0, 100))
    kas = ",".join(f"{v:.4g}" for v in np.linspace(3.0, 30.0, 50))
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [
            sys.executable,
            "-m",
            "grf_mujoco.cli",
            "sweep",
            "--model",
            "5dof",
            "--tol",
            str(STUDY_TOL_BW),
            "--grid",
            f"speed={speeds}",
            "--grid",
            f"ka={kas}",
            "--grid",
            "sole=soft,hard",
            "--out",
            str(Path(tmp) / "sweep"),
        ]
        wall, _, proc = timed(lambda: subprocess.run(cmd, capture_output=True, text=True))
        said = proc.stdout.strip().splitlines()[-1] if proc.returncode == 0 else proc.stderr
        lines.append(
            f"* `grf-mujoco sweep --tol 1e-3`, 10,000 5-DOF cases (100 speeds x 50 ka "
            f"x 2 soles), {cores} cores: {wall:.1f} s end to end, the interpreter's "
            f'start and the files included; it said: "{said}".'
        )
    from grf_mujoco.study.paper_cases import study_cases
    from grf_mujoco.study.sweep import run_cases

    with tempfile.TemporaryDirectory() as tmp:
        cmd = [
            sys.executable,
            "-m",
            "grf_mujoco.cli",
            "sensitivity",
            "--params",
            "speed,a,ka,kk,b,c",
            "--n",
            "1024",
            "--no-progress",
            "--out",
            str(Path(tmp) / "s"),
        ]
        wall, _, proc = timed(lambda: subprocess.run(cmd, capture_output=True, text=True))
        said = proc.stdout.strip().splitlines()[-1] if proc.returncode == 0 else proc.stderr
        lines.append(
            f"* `grf-mujoco sensitivity --params speed,a,ka,kk,b,c --n 1024` (Saltelli "
            f"with second order, tol 1e-3), {cores} cores: {wall:.1f} s end to end; it "
            f'said: "{said}".'
        )
    specs = [c.spec for c in study_cases(engines=("mujoco",))]
    wall, cpu, _ = timed(lambda: run_cases(specs, workers=cores, keep_curves=True))
    lines.append(
        f"* `reproduce`'s MuJoCo model grid ({len(specs)} runs, curves kept, default "
        f"tolerance): {wall:.2f} s wall, {cpu:.2f} s CPU."
    )
    return lines


def table(results: dict[str, list[tuple]]) -> str:
    lines = [
        "| model | path | threads, batch | stances/s | CPU ms/stance | max GRF error (BW) "
        "| max estimate (BW) |",
        "|---|---|---|---:|---:|---:|---:|",
    ]
    fmt = lambda x: "" if x is None else f"{x:.2g}"  # noqa: E731
    for kind, rows in results.items():
        lines += [
            f"| {kind} | {what} | {how} | {r:.1f} | {cpu:.2f} | {fmt(err)} | {fmt(est)} |"
            for what, how, r, cpu, err, est in rows
        ]
    return "\n".join(lines)


def cpu_name() -> str:
    try:
        text = Path("/proc/cpuinfo").read_text()
        return next(
            line.split(":", 1)[1].strip()
            for line in text.splitlines()
            if line.startswith("model name")
        )
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000])
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    results = {kind: bench_kind(kind, args.sizes, cores) for kind in ("5dof", "4dof")}
    text = table(results)
    print(text)
    tail = "\n".join(end_to_end(cores))
    print(tail)
    machine = (
        f"{cpu_name()}, {cores} cores, {platform.python_implementation()} "
        f"{platform.python_version()}, MuJoCo {mujoco.__version__}; load average "
        f"{load:.1f} at the start, {os.getloadavg()[0]:.1f} at the end; "
        f"{time.perf_counter() - t0:.0f} s in all"
    )
    command = f"python benchmarks/bench_throughput.py --sizes {' '.join(map(str, args.sizes))}"
    body = (
        f"# Throughput\n\n`{command}`\n\nMachine: {machine}.  t_max = {T_MAX} s, clamped; "
        "batches stop each case at its stance's end; the sample: presets x soles at 5-30 "
        "km/h, jittered by up to 10 %.  stances/s is wall clock of one run; CPU ms/stance "
        "is the process's CPU time (all threads) per stance.  The errors are against the "
        f"reference integrator on {N_CHECKED} other cases of the same kind, over each "
        "stance; the estimate is the largest the results reported.  The floor is MuJoCo's "
        "rollout of as many RK4 steps per stance as the 1e-3 path rolled out (its run, the "
        "two coarser runs of the estimate and the refinements, counted), nothing else.\n\n"
        f"{text}\n\n{tail}\n"
    )
    tmp = args.out.with_suffix(".tmp")
    tmp.write_text(body)
    tmp.replace(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
