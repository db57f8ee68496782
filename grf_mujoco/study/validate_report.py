"""The text, table and figure of ``grf-mujoco validate``.

* :func:`cases_csv`: ``validate_cases.csv``, one line per engine run;
* :func:`summary_text`: the printed summary (default-setting cases,
  convergence, verdict), also the start of ``validate_summary.md``
  (:func:`summary_markdown`);
* :func:`convergence_figure`: ``validate_convergence.png``.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import asdict

from grf_mujoco import reference
from grf_mujoco.opensim.engine import DEFAULT_ACCURACY, INTEGRATOR
from grf_mujoco.study.convergence import SLOPE_FLOOR_BW, worst_curve
from grf_mujoco.study.validate import ADAPTIVE_ROW, DEFAULT_SETTING, OPENSIM_ROW, Report, Row


def fmt(v: float | None, spec: str = ".2e") -> str:
    """A number in ``spec`` format, "-" when undefined."""
    return "-" if v is None else format(v, spec)


def _step(r: Row) -> str:
    """The dt column: the time step, or ``tol <tol_bw>`` at the engine's own steps."""
    return f"{r.dt_s:>8.1e}" if r.dt_s is not None else f"{'tol ' + format(r.tol_bw, '.0e'):>8}"


def case_table(rows: Sequence[Row]) -> str:
    """Fixed-width table, one line per row."""
    head = (
        f"{'preset':<13}{'model':<6}{'sole':<5}{'km/h':>5} {'integ':<6}{'dt (s)':>8}"
        f"{'max|dGRF|':>11}{'max|dGRFx|':>11}{'d impact':>10}{'d t imp':>9}"
        f"{'d active':>10}{'d t act':>9}{'smooth':>10}{'estimate':>10}"
    )
    units = (
        f"{'':<13}{'':<6}{'':<5}{'':>5} {'':<6}{'':>8}{'(BW)':>11}{'(BW)':>11}"
        f"{'(BW)':>10}{'(ms)':>9}{'(BW)':>10}{'(ms)':>9}{'(BW)':>10}{'(BW)':>10}"
    )
    lines = [head, units]
    for r in rows:
        if r.error:
            lines.append(
                f"{r.preset:<13}{r.kind:<6}{r.sole:<5}{r.speed:>5} {r.integrator:<6}"
                f"{_step(r)}  FAILED: {r.error[:90]}"
            )
            continue
        lines.append(
            f"{r.preset:<13}{r.kind:<6}{r.sole:<5}{r.speed:>5} {r.integrator:<6}{_step(r)}"
            f"{fmt(r.max_dgrf_bw):>11}{fmt(r.max_dgrf_x_bw):>11}{fmt(r.d_impact_bw, '+.1e'):>10}"
            f"{fmt(r.d_impact_t_ms, '+.3f'):>9}{fmt(r.d_active_bw, '+.1e'):>10}"
            f"{fmt(r.d_active_t_ms, '+.3f'):>9}{fmt(r.smooth_max_dgrf_bw):>10}"
            f"{fmt(r.estimate_bw, '.1e'):>10}"
        )
    return "\n".join(lines)


def _mujoco_integrators(report: Report) -> list[str]:
    """The MuJoCo integrators of the rows, in order (OpenSim's rows have no convergence)."""
    return list(
        dict.fromkeys(
            r.integrator for r in report.rows if r.integrator not in (OPENSIM_ROW, ADAPTIVE_ROW)
        )
    )


def convergence_table(report: Report) -> str:
    """Worst case over the grid per (integrator, dt), and the fitted orders."""
    integrators = _mujoco_integrators(report)
    lines = [f"{'integ':<7}{'dt (s)':>9}{'whole stance (BW)':>19}{'smooth window (BW)':>20}"]
    for integ in integrators:
        dts, whole = worst_curve(report.rows, integ, "max_dgrf_bw")
        _, smooth = worst_curve(report.rows, integ, "smooth_max_dgrf_bw")
        for dt, w, s in zip(dts, whole, smooth):
            lines.append(f"{integ:<7}{dt:>9.1e}{fmt(w):>19}{fmt(s):>20}")
    for which, slopes in report.slopes.items():
        parts = ", ".join(f"{k} {fmt(v, '.2f')}" for k, v in slopes.items())
        lines.append(f"observed order ({which}, errors above {SLOPE_FLOOR_BW:g} BW): {parts}")
    return "\n".join(lines)


def summary_text(report: Report) -> str:
    """The printed (and markdown) summary: default-setting cases, convergence, verdict."""
    default = [r for r in report.rows if r.is_default]
    opensim = [r for r in report.rows if r.integrator == OPENSIM_ROW]
    own = [r for r in report.rows if r.integrator == ADAPTIVE_ROW]
    fails = report.failures()
    also = " and every OpenSim case" if opensim else ""
    own_note = ", and every run at the engine's own steps within its tol_bw" if own else ""
    verdict = (
        f"PASS: every default-setting case (RK4, dt = {DEFAULT_SETTING[1]:g} s){also} is "
        f"within {report.tolerance_bw:g} BW of the reference{own_note}"
        if not fails
        else f"FAIL: {len(fails)} default-setting{' or OpenSim' if opensim else ''}"
        f"{' or own-steps' if own else ''} case(s) beyond their gate or failed"
    )
    sections = []
    if own:
        sections.append(
            "The engine's own steps (native plugin, RK4 at the steps it picks for "
            "tol_bw; differences over the stance, which tol_bw covers), per case:\n"
            + case_table(own)
        )
    if opensim:
        sections.append(
            f"OpenSim (Simbody, {INTEGRATOR}, accuracy {DEFAULT_ACCURACY:g}, samples "
            f"every {DEFAULT_SETTING[1]:g} s) vs reference, per case:\n" + case_table(opensim)
        )
    elif not report.opensim:
        sections.append("OpenSim: not installed, not compared (pip install 'grf_mujoco[opensim]')")
    return "\n\n".join(
        [
            f"Engine (MuJoCo, ground force by {report.ground}) vs reference (scipy "
            f"{reference.METHOD}, rtol {reference.DEFAULT_RTOL:g}), t_max = {report.t_max:g} s; "
            "differences are engine - reference, on the engine's samples.",
            "Default setting, per case:\n" + case_table(default),
            *sections,
            "Convergence (largest difference over the cases):\n" + convergence_table(report),
            verdict,
        ]
    )


def cases_csv(rows: Sequence[Row]) -> str:
    buf = io.StringIO()
    names = list(asdict(rows[0]).keys()) if rows else list(Row.__dataclass_fields__)
    writer = csv.DictWriter(buf, fieldnames=names, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: ("" if v is None else v) for k, v in asdict(r).items()})
    return buf.getvalue()


def _case_curves(report: Report, cases: list, integ: str, attr: str) -> list[list[tuple]]:
    """Each case's (dt, error) points of one integrator, sorted by dt (cases without any out)."""
    out = []
    for case in cases:
        pts = sorted(
            (r.dt_s, getattr(r, attr))
            for r in report.rows
            if (r.preset, r.kind, r.sole, r.speed) == case
            and r.integrator == integ
            and getattr(r, attr) is not None
        )
        if pts:
            out.append(pts)
    return out


def convergence_figure(report: Report):
    """Log-log error vs dt: whole stance and smooth window, per integrator.

    Thin lines are the cases, thick lines the worst case with its fitted slope.
    """
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    fig = Figure(figsize=(10, 4.4), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    integrators = _mujoco_integrators(report)
    colors = {name: f"C{i}" for i, name in enumerate(integrators)}
    cases = sorted({(r.preset, r.kind, r.sole, r.speed) for r in report.rows})
    for ax, (which, attr) in zip(
        axes, (("whole stance", "max_dgrf_bw"), ("smooth window", "smooth_max_dgrf_bw"))
    ):
        for integ in integrators:
            for pts in _case_curves(report, cases, integ, attr):
                ax.loglog(*zip(*pts), color=colors[integ], lw=0.5, alpha=0.35)
            dts, worst = worst_curve(report.rows, integ, attr)
            pts = [(d, w) for d, w in zip(dts, worst) if w is not None]
            if not pts:
                continue
            slope = report.slopes.get(which, {}).get(integ)
            label = f"{integ}, worst case: slope {fmt(slope, '.2f')}"
            ax.loglog(*zip(*pts), "o-", color=colors[integ], lw=2, label=label)
        ax.axhline(
            report.tolerance_bw,
            color="0.4",
            ls="--",
            lw=0.8,
            label=f"gate at the default setting ({report.tolerance_bw:g} BW)",
        )
        ax.axhline(
            SLOPE_FLOOR_BW,
            color="0.7",
            ls=":",
            lw=0.8,
            label=f"below: not fitted ({SLOPE_FLOOR_BW:g} BW)",
        )
        ax.xaxis.set_minor_formatter(NullFormatter())  # the minor labels overlap
        ax.set_xlabel("time step dt (s)")
        ax.set_title(
            f"{which}" + (" (from 20 ms, 40 ms long)" if attr.startswith("smooth") else ""),
            fontsize=10,
        )
        ax.grid(alpha=0.3, which="both")
        slopes = [ln for ln in ax.get_lines() if ln.get_label().startswith(tuple(integrators))]
        ax.legend(handles=slopes, fontsize=8, loc="lower right")
    axes[0].set_ylabel("largest |GRF engine - reference| (BW)")
    guides = [ln for ln in axes[0].get_lines() if ln.get_label().startswith(("gate", "below"))]
    fig.legend(handles=guides, loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle("MuJoCo engine vs reference integrator: convergence", fontsize=11)
    return fig


def summary_markdown(report: Report) -> str:
    """``validate_summary.md``: the summary, then every run."""
    return (
        "# Engine vs reference\n\n```\n"
        + summary_text(report)
        + "\n```\n\nAll runs:\n\n```\n"
        + case_table(report.rows)
        + "\n```\n"
    )
