"""``grf-mujoco validate``: the MuJoCo engine against the reference integrator.

For every case of the grid (preset × model × sole × running speed) the
reference (:mod:`grf_mujoco.reference`, Lagrange's equations, DOP853 at
rtol 1e-10) is run once, and the engine at several time steps with Euler and
RK4.  Each engine run is compared with the reference's dense solution at the
engine's own sample times:

* the largest |ΔGRF| over the run (BW), vertical and (5-DOF) horizontal;
* the impact and active peaks (value and time) as :mod:`grf_mujoco.metrics`
  finds them on the engine's curve and on the reference sampled on the same
  grid, so that a difference is integration error, not sampling.

Two convergence measurements, because they answer different questions:

* *whole stance*: the error above.  RK4's observed order is only about
  1 + d ≈ 1.7 there: the Cole damping term grows like t^d (d ≈ 0.73) from
  touchdown, which no fixed-step method resolves to higher order.
* *smooth window*: the engine started mid-stance (t = 20 ms) from the
  reference's state and run for 40 ms while the foot stays in the ground and
  the force is smooth, against a reference integrated at rtol 1e-13 from the
  same state.  There Euler shows order 1 and RK4 order 4.

The 4-DOF model has no rotation, so the running speed does not enter it: its
cases run once per sole and show speed "any".

The command exits 1 when any case at the default setting (RK4, dt = 1e-4 s)
is further than ``--tolerance`` (1e-3 BW) from the reference, or failed.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import csv
import io
import math
import multiprocessing
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Sequence

import mujoco
import numpy as np

from grf_mujoco import model as mjcf
from grf_mujoco import reference
from grf_mujoco.engine.callback import ground_force
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.ground import cole_force
from grf_mujoco.metrics import compute_metrics
from grf_mujoco.params import PAPER_SPEEDS_KMH, PRESETS, SOLES, Params, make_params
from grf_mujoco.result import StanceResult
from grf_mujoco.engine.stance import DEFAULT_T_MAX, INTEGRATORS, simulate

DEFAULT_DTS = (4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5)  # s
DEFAULT_INTEGRATORS = ("Euler", "RK4")
DEFAULT_SETTING = (mjcf.DEFAULT_INTEGRATOR, mjcf.DEFAULT_DT)  # the gate applies here
TOLERANCE_BW = 1e-3
SMOOTH_WINDOW = (0.020, 0.040)  # (start, length) in s: after the impact transient
SMOOTH_RTOL = 1e-13  # the window's reference; DOP853 still converges there
SMOOTH_ATOL = 1e-15
# Below this the engine's error is round-off and the reference's own error:
# such points are shown but not used for the slopes.
SLOPE_FLOOR_BW = 1e-10
OUTPUT_NAMES = ("validate_cases.csv", "validate_summary.md", "validate_convergence.png")


@dataclass(frozen=True)
class Case:
    """One point of the grid; ``speed_kmh`` None for 4-DOF (speed does not enter it)."""

    preset: str
    kind: str
    sole: str
    speed_kmh: float | None

    def params(self) -> Params:
        return make_params(self.preset, self.sole, speed_kmh=self.speed_kmh)

    @property
    def speed_label(self) -> str:
        return "any" if self.speed_kmh is None else f"{self.speed_kmh:g}"


@dataclass
class Row:
    """One engine run compared with the reference (differences engine − reference)."""

    preset: str
    kind: str
    sole: str
    speed: str
    integrator: str
    dt_s: float
    max_dgrf_bw: float | None = None
    max_dgrf_x_bw: float | None = None
    d_impact_bw: float | None = None
    d_impact_t_ms: float | None = None
    d_active_bw: float | None = None
    d_active_t_ms: float | None = None
    smooth_max_dgrf_bw: float | None = None
    engine_s: float | None = None
    reference_s: float | None = None
    error: str = ""

    @property
    def is_default(self) -> bool:
        return (self.integrator, self.dt_s) == DEFAULT_SETTING


@dataclass
class Report:
    """Everything a validation run found."""

    rows: list[Row]
    tolerance_bw: float
    t_max: float
    ground: str = "callback"
    wall_s: float = 0.0
    slopes: dict[str, dict[str, float | None]] = field(default_factory=dict)

    def failures(self) -> list[Row]:
        """Default-setting rows beyond the tolerance, or that failed to run."""
        return [r for r in self.rows if r.is_default and (
            r.error or r.max_dgrf_bw is None or r.max_dgrf_bw > self.tolerance_bw)]


# ---- one comparison ------------------------------------------------------------


def compare(engine: StanceResult, ref: StanceResult) -> dict[str, float | None]:
    """Differences (engine − reference) of one engine run, on the engine's grid.

    ``ref`` must be a reference result covering the engine's times (run it
    with ``stop_at_liftoff=False``).  Returns ``max_dgrf_bw``,
    ``max_dgrf_x_bw`` (None for 4-DOF) and the peak differences
    ``d_impact_bw``, ``d_impact_t_ms``, ``d_active_bw``, ``d_active_t_ms``
    (None where either curve has no such peak).
    """
    bw = engine.params.body_weight
    force, force_x = reference.grf_at(ref, engine.t)
    out: dict[str, float | None] = {
        "max_dgrf_bw": float(np.max(np.abs(engine.grf_n - force))) / bw,
        "max_dgrf_x_bw": None,
    }
    if engine.grf_x_n is not None and force_x is not None:
        out["max_dgrf_x_bw"] = float(np.max(np.abs(engine.grf_x_n - force_x))) / bw
    m_ref = compute_metrics(engine.t, force / bw, body_mass_kg=engine.params.body_mass,
                            liftoff_t_s=engine.metrics.liftoff_t_s)
    m_eng = engine.metrics
    for name, value, when in (("impact", "impact_peak_bw", "impact_peak_t_s"),
                              ("active", "active_peak_bw", "active_peak_t_s")):
        a, b = getattr(m_eng, value), getattr(m_ref, value)
        ta, tb = getattr(m_eng, when), getattr(m_ref, when)
        both = a is not None and b is not None
        out[f"d_{name}_bw"] = a - b if both else None
        out[f"d_{name}_t_ms"] = (ta - tb) * 1e3 if both else None
    return out


def engine_from_state(
    params: Params,
    kind: str,
    q0: np.ndarray,
    qd0: np.ndarray,
    *,
    dt: float,
    n_steps: int,
    integrator: str,
    clamp: bool = True,
    ground: str = "callback",
) -> tuple[np.ndarray, np.ndarray]:
    """The MuJoCo engine (the project's MJCF and ground force) from any state.

    :func:`~grf_mujoco.engine.stance.simulate` always starts at touchdown; a
    convergence measurement on a smooth part of the stance needs to start
    inside it.  q0, qd0: shape (n,).  ``ground``: "callback" (Python
    mjcb_passive) or "plugin" (the native plugin).  Returns (q, qd), each
    shape (n_steps + 1, n), sampled every ``dt`` from the start.
    """
    if integrator not in INTEGRATORS:
        raise ParameterError(f"integrator = {integrator!r}: unknown; valid: {', '.join(INTEGRATORS)}")
    if ground not in mjcf.GROUNDS:
        raise ParameterError(f"ground = {ground!r}: unknown; valid: {', '.join(mjcf.GROUNDS)}")
    m = mjcf.build_model(params, kind, dt=dt, integrator=integrator, clamp=clamp, ground=ground)
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = q0, qd0
    q = np.empty((n_steps + 1, m.nq))
    qd = np.empty((n_steps + 1, m.nv))
    q[0], qd[0] = d.qpos, d.qvel
    force = (contextlib.nullcontext() if ground == "plugin"  # the plugin is in the model
             else ground_force(m, params.cole, clamp=clamp))
    with force:
        for i in range(1, n_steps + 1):
            mujoco.mj_step(m, d)
            q[i], qd[i] = d.qpos, d.qvel
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        raise SimulationError(f"engine run from a given state diverged (dt = {dt:g} s, {integrator})")
    return q, qd


def smooth_window_reference(params: Params, kind: str, ref: StanceResult,
                            window: tuple[float, float] = SMOOTH_WINDOW):
    """(q0, qd0, dense) for the smooth window, or None where it is not smooth.

    q0, qd0: the reference state at the window's start, shape (n,); dense: a
    :class:`~grf_mujoco.reference.DenseState` from there at rtol 1e-13.
    Smooth means the foot stays in the ground and the unclamped Cole force
    stays positive, so the right-hand side is analytic over the window.
    """
    t0, length = window
    q0, qd0 = (a[0] for a in ref.reference.dense(np.array([t0])))
    dense, liftoff_t, _ = reference.integrate(
        params, kind, np.concatenate((q0, qd0)), (t0, t0 + length), clamp=ref.clamp,
        stop_at_liftoff=True, rtol=SMOOTH_RTOL, atol=SMOOTH_ATOL)
    if liftoff_t is not None:
        return None
    q, qd = dense(np.linspace(t0, t0 + length, 401))
    raw = cole_force(q[:, 0], qd[:, 0], *params.cole, clamp=False)
    if q[:, 0].max() >= -1e-4 or raw.min() <= 0.0:  # 0.1 mm: clear of the x1 = 0 kink
        return None
    return q0, qd0, dense


def smooth_window_error(params: Params, kind: str, smooth, *, dt: float, integrator: str,
                        ground: str = "callback",
                        window: tuple[float, float] = SMOOTH_WINDOW) -> float:
    """Largest |ΔGRF| (BW) of the engine over the smooth window, from the same state."""
    q0, qd0, dense = smooth
    t0, length = window
    n = int(round(length / dt))
    q, qd = engine_from_state(params, kind, q0, qd0, dt=dt, n_steps=n, integrator=integrator,
                              ground=ground)
    qr, qdr = dense(t0 + dt * np.arange(n + 1))
    force = cole_force(q[:, 0], qd[:, 0], *params.cole)
    force_ref = cole_force(qr[:, 0], qdr[:, 0], *params.cole)
    return float(np.max(np.abs(force - force_ref))) / params.body_weight


def observed_order(dts: Sequence[float], errors: Sequence[float | None],
                   floor: float = SLOPE_FLOOR_BW) -> float | None:
    """Least-squares slope of log(error) against log(dt), above ``floor``.

    None with fewer than two usable points.
    """
    pts = [(d, e) for d, e in zip(dts, errors) if e is not None and e > floor]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


# ---- the grid ------------------------------------------------------------------


def grid(presets: Sequence[str], kinds: Sequence[str], soles: Sequence[str],
         speeds: Sequence[float]) -> list[Case]:
    """The cases; 4-DOF once per (preset, sole), as speed does not enter it."""
    cases = []
    for preset in presets:
        for kind in kinds:
            for sole in soles:
                for speed in (speeds if kind == "5dof" else (None,)):
                    cases.append(Case(preset, kind, sole, speed))
    return cases


def run_case(case: Case, dts: Sequence[float], integrators: Sequence[str],
             t_max: float, ground: str = "callback") -> list[Row]:
    """Every (integrator, dt) of one case against one reference run."""
    params = case.params()
    base = dict(preset=case.preset, kind=case.kind, sole=case.sole, speed=case.speed_label)
    start = time.perf_counter()
    try:
        ref = reference.simulate_reference(params, model=case.kind, t_max=t_max,
                                           stop_at_liftoff=False)
        smooth = smooth_window_reference(params, case.kind, ref)
    except (ParameterError, SimulationError) as exc:
        return [Row(**base, integrator=i, dt_s=d, error=f"reference: {exc}")
                for i in integrators for d in dts]
    ref_s = time.perf_counter() - start
    rows = []
    for integrator in integrators:
        for dt in dts:
            row = Row(**base, integrator=integrator, dt_s=dt, reference_s=ref_s)
            try:
                start = time.perf_counter()
                eng = simulate(params, model=case.kind, dt=dt, integrator=integrator,
                               t_max=t_max, ground=ground)
                row.engine_s = time.perf_counter() - start
                for key, value in compare(eng, ref).items():
                    setattr(row, key, value)
                if smooth is not None:
                    row.smooth_max_dgrf_bw = smooth_window_error(
                        params, case.kind, smooth, dt=dt, integrator=integrator, ground=ground)
            except (ParameterError, SimulationError) as exc:
                row.error = " ".join(str(exc).split())
            rows.append(row)
    return rows


def _run_case_args(args) -> list[Row]:
    return run_case(*args)


def validate(
    *,
    presets: Sequence[str] = tuple(PRESETS),
    kinds: Sequence[str] = mjcf.KINDS,
    soles: Sequence[str] = ("soft", "hard"),
    speeds: Sequence[float] = PAPER_SPEEDS_KMH,
    dts: Sequence[float] = DEFAULT_DTS,
    integrators: Sequence[str] = DEFAULT_INTEGRATORS,
    t_max: float = DEFAULT_T_MAX,
    tolerance_bw: float = TOLERANCE_BW,
    ground: str = "callback",
    jobs: int = 1,
) -> Report:
    """Run the cross-validation grid; the default setting (RK4, 1e-4 s) is always included.

    Args:
      presets, kinds, soles, speeds: the grid (speeds in km/h, 5-DOF only).
      dts, integrators: the engine settings compared per case.
      t_max: length of each run (s).
      tolerance_bw: the gate on the default-setting cases.
      ground: how MuJoCo applies the Cole force, "callback" or "plugin".
      jobs: worker processes (1: in this process).
    """
    for name, values, valid in (("preset", presets, PRESETS), ("model", kinds, mjcf.KINDS),
                                ("sole", soles, ("soft", "hard")),
                                ("integrator", integrators, INTEGRATORS),
                                ("ground", [ground], mjcf.GROUNDS)):
        for v in values:
            if v not in valid:
                raise ParameterError(f"{name} = {v!r}: unknown; valid: {', '.join(valid)}")
    for dt in dts:
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ParameterError(f"dt = {dt} s: must be finite and > 0")
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ParameterError(f"jobs = {jobs}: must be an integer >= 1")
    integrators = list(dict.fromkeys([*integrators, DEFAULT_SETTING[0]]))
    dts = sorted(set(dts) | {DEFAULT_SETTING[1]}, reverse=True)
    # Only the default setting's (integrator, dt) pair is forced in: rows of
    # other integrators at 1e-4 s are cheap, so the grid stays a product.
    cases = grid(presets, kinds, soles, speeds)
    start = time.perf_counter()
    work = [(c, tuple(dts), tuple(integrators), t_max, ground) for c in cases]
    if jobs == 1 or len(work) == 1:
        chunks = [_run_case_args(w) for w in work]
    else:
        # spawn: MuJoCo's callback state and threads must not be forked
        ctx = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            chunks = list(pool.map(_run_case_args, work))
    rows = [r for chunk in chunks for r in chunk]
    report = Report(rows=rows, tolerance_bw=tolerance_bw, t_max=t_max, ground=ground,
                    wall_s=time.perf_counter() - start)
    for which, attr in (("whole stance", "max_dgrf_bw"), ("smooth window", "smooth_max_dgrf_bw")):
        report.slopes[which] = {
            integ: observed_order(*_worst_curve(rows, integ, attr)) for integ in integrators
        }
    return report


def _worst_curve(rows: Sequence[Row], integrator: str, attr: str) -> tuple[list[float], list]:
    """(dts, largest error over the cases at each dt) for one integrator."""
    dts = sorted({r.dt_s for r in rows if r.integrator == integrator})
    worst = []
    for dt in dts:
        vals = [getattr(r, attr) for r in rows if r.integrator == integrator and r.dt_s == dt]
        vals = [v for v in vals if v is not None]
        worst.append(max(vals) if vals else None)
    return dts, worst


# ---- output --------------------------------------------------------------------


def _fmt(v, spec: str = ".2e") -> str:
    return "-" if v is None else format(v, spec)


def case_table(rows: Sequence[Row]) -> str:
    """Fixed-width table, one line per row."""
    head = (f"{'preset':<13}{'model':<6}{'sole':<5}{'km/h':>5} {'integ':<6}{'dt (s)':>8}"
            f"{'max|dGRF|':>11}{'max|dGRFx|':>11}{'d impact':>10}{'d t imp':>9}"
            f"{'d active':>10}{'d t act':>9}{'smooth':>10}")
    units = (f"{'':<13}{'':<6}{'':<5}{'':>5} {'':<6}{'':>8}{'(BW)':>11}{'(BW)':>11}"
             f"{'(BW)':>10}{'(ms)':>9}{'(BW)':>10}{'(ms)':>9}{'(BW)':>10}")
    lines = [head, units]
    for r in rows:
        if r.error:
            lines.append(f"{r.preset:<13}{r.kind:<6}{r.sole:<5}{r.speed:>5} {r.integrator:<6}"
                         f"{r.dt_s:>8.1e}  FAILED: {r.error[:90]}")
            continue
        lines.append(
            f"{r.preset:<13}{r.kind:<6}{r.sole:<5}{r.speed:>5} {r.integrator:<6}{r.dt_s:>8.1e}"
            f"{_fmt(r.max_dgrf_bw):>11}{_fmt(r.max_dgrf_x_bw):>11}{_fmt(r.d_impact_bw, '+.1e'):>10}"
            f"{_fmt(r.d_impact_t_ms, '+.3f'):>9}{_fmt(r.d_active_bw, '+.1e'):>10}"
            f"{_fmt(r.d_active_t_ms, '+.3f'):>9}{_fmt(r.smooth_max_dgrf_bw):>10}")
    return "\n".join(lines)


def convergence_table(report: Report) -> str:
    """Worst case over the grid per (integrator, dt), and the fitted orders."""
    integrators = list(dict.fromkeys(r.integrator for r in report.rows))
    lines = [f"{'integ':<7}{'dt (s)':>9}{'whole stance (BW)':>19}{'smooth window (BW)':>20}"]
    for integ in integrators:
        dts, whole = _worst_curve(report.rows, integ, "max_dgrf_bw")
        _, smooth = _worst_curve(report.rows, integ, "smooth_max_dgrf_bw")
        for dt, w, s in zip(dts, whole, smooth):
            lines.append(f"{integ:<7}{dt:>9.1e}{_fmt(w):>19}{_fmt(s):>20}")
    for which, slopes in report.slopes.items():
        parts = ", ".join(f"{k} {_fmt(v, '.2f')}" for k, v in slopes.items())
        lines.append(f"observed order ({which}, errors above {SLOPE_FLOOR_BW:g} BW): {parts}")
    return "\n".join(lines)


def summary_text(report: Report) -> str:
    """The printed (and markdown) summary: default-setting cases, convergence, verdict."""
    default = [r for r in report.rows if r.is_default]
    fails = report.failures()
    verdict = (f"PASS: every default-setting case (RK4, dt = {DEFAULT_SETTING[1]:g} s) is within "
               f"{report.tolerance_bw:g} BW of the reference" if not fails else
               f"FAIL: {len(fails)} default-setting case(s) beyond {report.tolerance_bw:g} BW "
               "or failed")
    return "\n\n".join([
        f"Engine (MuJoCo, ground force by {report.ground}) vs reference (scipy "
        f"{reference.METHOD}, rtol {reference.DEFAULT_RTOL:g}), t_max = {report.t_max:g} s; "
        "differences are engine - reference, on the engine's samples.",
        "Default setting, per case:\n" + case_table(default),
        "Convergence (largest difference over the cases):\n" + convergence_table(report),
        verdict,
    ])


def cases_csv(rows: Sequence[Row]) -> str:
    buf = io.StringIO()
    names = list(asdict(rows[0]).keys()) if rows else list(Row.__dataclass_fields__)
    writer = csv.DictWriter(buf, fieldnames=names, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: ("" if v is None else v) for k, v in asdict(r).items()})
    return buf.getvalue()


def convergence_figure(report: Report):
    """Log-log error vs dt: whole stance and smooth window, per integrator.

    Thin lines are the cases, thick lines the worst case with its fitted slope.
    """
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    fig = Figure(figsize=(10, 4.4), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    integrators = list(dict.fromkeys(r.integrator for r in report.rows))
    colors = {name: f"C{i}" for i, name in enumerate(integrators)}
    cases = sorted({(r.preset, r.kind, r.sole, r.speed) for r in report.rows})
    for ax, (which, attr) in zip(axes, (("whole stance", "max_dgrf_bw"),
                                        ("smooth window", "smooth_max_dgrf_bw"))):
        for integ in integrators:
            for case in cases:
                pts = sorted((r.dt_s, getattr(r, attr)) for r in report.rows
                             if (r.preset, r.kind, r.sole, r.speed) == case
                             and r.integrator == integ and getattr(r, attr) is not None)
                if pts:
                    ax.loglog(*zip(*pts), color=colors[integ], lw=0.5, alpha=0.35)
            dts, worst = _worst_curve(report.rows, integ, attr)
            pts = [(d, w) for d, w in zip(dts, worst) if w is not None]
            if not pts:
                continue
            slope = report.slopes.get(which, {}).get(integ)
            label = f"{integ}, worst case: slope {_fmt(slope, '.2f')}"
            ax.loglog(*zip(*pts), "o-", color=colors[integ], lw=2, label=label)
        ax.axhline(report.tolerance_bw, color="0.4", ls="--", lw=0.8,
                   label=f"gate at the default setting ({report.tolerance_bw:g} BW)")
        ax.axhline(SLOPE_FLOOR_BW, color="0.7", ls=":", lw=0.8,
                   label=f"below: not fitted ({SLOPE_FLOOR_BW:g} BW)")
        ax.xaxis.set_minor_formatter(NullFormatter())  # the minor labels overlap
        ax.set_xlabel("time step dt (s)")
        ax.set_title(f"{which}" + (" (from 20 ms, 40 ms long)" if attr.startswith("smooth") else ""),
                     fontsize=10)
        ax.grid(alpha=0.3, which="both")
        slopes = [ln for ln in ax.get_lines() if ln.get_label().startswith(tuple(integrators))]
        ax.legend(handles=slopes, fontsize=8, loc="lower right")
    axes[0].set_ylabel("largest |GRF engine - reference| (BW)")
    guides = [ln for ln in axes[0].get_lines() if ln.get_label().startswith(("gate", "below"))]
    fig.legend(handles=guides, loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle("MuJoCo engine vs reference integrator: convergence", fontsize=11)
    return fig


# ---- the command ---------------------------------------------------------------


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(f"{text!r}: expected comma-separated numbers") from None


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "validate", help="cross-validate the MuJoCo engine against the reference integrator",
        description="Cross-validate the MuJoCo engine against the scipy reference integrator "
        "over a grid of models, soles and speeds, at several time steps and integrators.")
    p.add_argument("--preset", action="append", choices=list(PRESETS), default=None,
                   help="preset (repeatable; default all)")
    p.add_argument("--model", action="append", choices=list(mjcf.KINDS), default=None,
                   help="model (repeatable; default both)")
    p.add_argument("--sole", action="append", choices=sorted(SOLES["andrade2015"]), default=None,
                   help="sole (repeatable; default both)")
    p.add_argument("--speeds", default=",".join(f"{v:g}" for v in PAPER_SPEEDS_KMH),
                   metavar="KMH,...", help="running speeds for the 5-DOF model (default the paper's)")
    p.add_argument("--dts", default=",".join(f"{v:g}" for v in DEFAULT_DTS), metavar="S,...",
                   help="engine time steps (default %(default)s; 1e-4 is always included)")
    p.add_argument("--integrators", default=",".join(DEFAULT_INTEGRATORS), metavar="NAME,...",
                   help=f"engine integrators (default %(default)s; RK4 always included); "
                   f"valid: {', '.join(INTEGRATORS)}")
    p.add_argument("--t-max", type=float, default=DEFAULT_T_MAX, metavar="SECONDS",
                   help=f"length of each run (default {DEFAULT_T_MAX} s)")
    p.add_argument("--tolerance", type=float, default=TOLERANCE_BW, metavar="BW",
                   help=f"largest allowed |dGRF| at the default setting (default {TOLERANCE_BW:g} BW)")
    p.add_argument("--ground", choices=list(mjcf.GROUNDS), default="callback",
                   help="how MuJoCo applies the Cole force (default callback)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                   help="worker processes (default min(2, CPUs))")
    p.add_argument("--out", type=Path, default=Path("renders"), metavar="DIR",
                   help=f"output folder for {', '.join(OUTPUT_NAMES)} (default ./renders)")
    p.add_argument("--overwrite", action="store_true", help="replace existing outputs in --out")
    p.set_defaults(func=_cmd_validate)


def _cmd_validate(args: argparse.Namespace) -> int:
    from grf_mujoco.io.outputs import check_out_dir, write_files

    if not (math.isfinite(args.tolerance) and args.tolerance > 0):
        raise ParameterError(f"--tolerance = {args.tolerance} BW: must be finite and > 0")
    if not (math.isfinite(args.t_max) and args.t_max > 0):
        raise ParameterError(f"--t-max = {args.t_max} s: must be finite and > 0")
    speeds = _floats(args.speeds)
    for v in speeds:
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"--speeds: {v} km/h: must be finite and > 0")
    check_out_dir(args.out, OUTPUT_NAMES, overwrite=args.overwrite)  # refuse before working
    report = validate(
        presets=args.preset or tuple(PRESETS), kinds=args.model or mjcf.KINDS,
        soles=args.sole or ("soft", "hard"), speeds=speeds, dts=_floats(args.dts),
        integrators=[v.strip() for v in args.integrators.split(",") if v.strip()],
        t_max=args.t_max, tolerance_bw=args.tolerance, ground=args.ground, jobs=args.jobs,
    )
    text = summary_text(report)
    fig = convergence_figure(report)
    markdown = ("# Engine vs reference\n\n```\n" + text + "\n```\n\nAll runs:\n\n```\n"
                + case_table(report.rows) + "\n```\n")
    write_files(args.out, {
        "validate_cases.csv": cases_csv(report.rows),
        "validate_summary.md": markdown,
        "validate_convergence.png": lambda path: fig.savefig(path, dpi=130),
    }, overwrite=args.overwrite)
    print(text)
    print(f"{len(report.rows)} engine runs in {report.wall_s:.1f} s; wrote "
          + ", ".join(str(Path(args.out) / n) for n in OUTPUT_NAMES))
    fails = report.failures()
    if fails:
        for r in fails:
            what = r.error or f"max|dGRF| = {_fmt(r.max_dgrf_bw)} BW"
            print(f"grf-mujoco validate: {r.preset} {r.kind} {r.sole} {r.speed} km/h: {what}",
                  file=sys.stderr)
        return 1
    return 0
