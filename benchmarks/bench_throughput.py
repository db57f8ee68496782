"""Stances per second, every way this package runs a stance, each with its error, in one run.

    python benchmarks/bench_throughput.py [--sizes 100 1000 10000] [--out benchmarks/results.md]
    python benchmarks/bench_throughput.py --quick   # the ratios only, small sizes (~2 min)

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
* the ratios of issue 24 (:mod:`throughput_ratios`): a raw fixed-step
  rollout of the shipped plugin model, and every path (simulate_many, the
  floor, the sweep, sensitivity, reproduce and fit commands end to end, the
  reference) as a multiple of it and of the floor, in the same run.

Prints a table and writes it to ``--out`` (Markdown, with the machine).
Rates are wall clock; the machine may be shared, so compare rows of one run
only.
"""

from __future__ import annotations

import argparse
import copy
import os
import platform
import time
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout
from throughput_ratios import ratios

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
    """A model's rows: (path, threads and batch, stances/s, CPU ms/stance, error, estimate)."""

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
    ap.add_argument("--quick", action="store_true", help="the ratios only, at small sizes")
    ap.add_argument("--ratios-only", action="store_true", help="the ratios only, full sizes")
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    text = ""
    if not (args.quick or args.ratios_only):
        results = {kind: bench_kind(kind, args.sizes, cores) for kind in ("5dof", "4dof")}
        text = table(results)
        print(text)
    ratio_text, _ = ratios(cores, quick=args.quick)
    machine = (
        f"{cpu_name()}, {cores} cores, {platform.python_implementation()} "
        f"{platform.python_version()}, MuJoCo {mujoco.__version__}; load average "
        f"{load:.1f} at the start, {os.getloadavg()[0]:.1f} at the end; "
        f"{time.perf_counter() - t0:.0f} s in all"
    )
    flags = f"--sizes {' '.join(map(str, args.sizes))}"
    flags = "--quick" if args.quick else "--ratios-only" if args.ratios_only else flags
    body = f"`python benchmarks/bench_throughput.py {flags}`\n\nMachine: {machine}.\n\n"
    if text:
        body += (
            f"t_max = {T_MAX} s, clamped; batches stop each case at its stance's end; the "
            "sample: presets x soles at 5-30 km/h, jittered by up to 10 %.  stances/s is wall "
            "clock of one run; CPU ms/stance is the process's CPU time (all threads) per "
            f"stance.  The errors are against the reference integrator on {N_CHECKED} other "
            "cases of the same kind, over each stance; the estimate is the largest the "
            "results reported.  The floor is MuJoCo's rollout of as many RK4 steps per stance "
            "as the 1e-3 path rolled out (its run, the two coarser runs of the estimate and "
            f"the refinements, counted), nothing else.\n\n{text}\n\n"
        )
    body += f"### Ratios, 5-DOF, {cores} cores\n\n{ratio_text}\n"
    print(f"\n{body}")
    if not (args.quick or args.ratios_only):
        tmp = args.out.with_suffix(".tmp")
        tmp.write_text(f"# Throughput\n\n{body}{_other_sections(args.out)}")
        tmp.replace(args.out)
        print(f"wrote {args.out}")


def _other_sections(path: Path) -> str:
    """The file's top-level sections after Throughput (the hostile campaign's), kept."""
    text = path.read_text() if path.exists() else ""
    at = text.find("\n# ", 1)
    return "" if at < 0 else text[at:]


if __name__ == "__main__":
    main()
