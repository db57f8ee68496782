"""``grf-mujoco reproduce``: the seed paper's Figures 3 and 4, its claims, and measured data.

What is run (the andrade2015 preset unless told otherwise), per engine
(``"mujoco"``: the consistent 5-DOF mechanics; ``"printed"``: the seed's
equations as printed, from :mod:`grf_mujoco.reference`) and per sole:

* the **Table-3 case**: the 5-DOF model with the seed's touchdown
  (θ0 = 15°, ω0 = −150°/s, which is 8 km/h through ω0 = −v0/R3) and the
  middle ka, kk (Figure 4);
* the **ka series**: ka = 7.03, 11.54, 18.66 N·m/rad/kg (kk at the preset's
  8.46), Table-3 touchdown;
* the **kk series**: kk = 6.06, 8.46, 13.86 (ka at 11.54), same touchdown;
* the **speed series**: 8, 12, 16, 20, 24 km/h (ω0 = −v0/R3);
* the **4-DOF** model of Nigg & Liu on each sole (it has no hinge, so ka, kk
  and the speed do not enter: one curve per sole, shared by both engines);
* for the measured comparison, the 5-DOF model at 12.6 km/h (3.5 m/s, the
  Fukuchi et al. 2017 trial) and 16.2 km/h (4.5 m/s, Cavanagh & Lafortune 1980).

Identical runs (the Table-3 case is also the middle of the ka and kk series)
are run once.  All runs go through :func:`grf_mujoco.study.sweep.run_cases`, on a
process pool by default.  t_max is 0.4 s, 0.5 s for the printed equations
(see :data:`REPRODUCE_T_MAX` for why).

Written to ``renders/`` (or ``--out``), replacing this command's own files:

* ``reproduce_fig3_<engine>.png``: Figure 3's equivalent, rows ka / kk /
  speed, columns soft / hard, each panel with the 4-DOF curve; the speed
  panels also carry the measured curve (mean ± SD) and markers;
* ``reproduce_fig4_<engine>.png``: Figure 4's equivalent, 5-DOF vs 4-DOF
  at the Table-3 touchdown (the printed engine's figure also shows the
  consistent 5-DOF curve, so the difference is visible in one panel);
* ``reproduce_measured.png``: the models at the measured speeds against the
  measured data;
* ``reproduce_metrics.csv`` / ``.md``: the metrics of every curve;
* ``reproduce_claims.md``: the six claims tested (:mod:`grf_mujoco.study.claims`);
* ``reproduce_fukuchi2017_mean_sd.csv``: the measured mean ± SD curve.

Curves are drawn solid up to the stance end (model-spec.md) and faint after
it: these passive models have no push-off and sink back onto the ground.
Every figure keeps the data it drew in ``fig.panels`` (panel name -> list of
:class:`PlottedCurve` / :class:`PlottedMarker`) and its axes in
``fig.panel_axes``, for checks; the drawn lines carry a ``gid``
(``curve:<kind>``, ``tail:<kind>``, ``marker:measured``, ``band:measured``).
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from grf_mujoco.study import claims as claims_mod
from grf_mujoco.study import measured as meas
from grf_mujoco.errors import ParameterError
from grf_mujoco.io.outputs import write_files
from grf_mujoco.params import (
    DEFAULT_PRESET,
    DEG,
    PAPER_KA,
    PAPER_KK,
    PAPER_SPEEDS_KMH,
    PRESETS,
)
from grf_mujoco.study.sweep import METRIC_NAMES, CaseOutcome, CaseSpec, run_cases, validate_case

DEFAULT_OUT = Path("renders")
DEFAULT_ENGINES = ("mujoco", "printed")
ENGINE_LABELS = {
    "mujoco": "consistent mechanics (MuJoCo)",
    "reference": "consistent mechanics (reference integrator)",
    "printed": "seed's printed equations",
}
SOLES = ("soft", "hard")
FUKUCHI_SPEED_KMH = round(meas.FUKUCHI_SPEED_MS * 3.6, 6)  # 12.6
CL_SPEED_KMH = round(meas.CAVANAGH_LAFORTUNE_1980.speed_kmh, 6)  # 16.2
DPI = 100  # the figures are read on screen; 100 dpi keeps each PNG small
ID_COLUMNS = ("engine", "model", "sole", "series", "ka", "kk", "speed_kmh", "omega0_deg_s",
              "t_max_s")
# t_max per engine.  The printed equations' stance wave ends at 0.40-0.44 s
# (8-24 km/h), past simulate's 0.4 s, and a stance cut off by t_max leaves
# claim 3 untestable: they get 0.5 s.  The consistent models' stance waves end
# by 0.3 s, so 0.4 s suffices (the metrics do not depend on t_max beyond the
# stance end: the body sinking back afterwards is never an active peak).
REPRODUCE_T_MAX: dict[str, float] = {"mujoco": 0.4, "reference": 0.4, "printed": 0.5}
FALLBACK_T_MAX = 0.4
MD_COLUMNS = ("engine", "model", "sole", "series", "ka", "kk", "speed_kmh", "omega0_deg_s",
              "impact_peak_bw", "impact_peak_t_s", "trough_bw", "active_peak_bw",
              "active_peak_t_s", "loading_rate_bw_s", "stance_end_t_s", "impulse_bw_s", "status")


def available_engines() -> tuple[str, ...]:
    from grf_mujoco.engine import stance

    return tuple(stance.ENGINES)


# ---- what is plotted ---------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PlottedCurve:
    """One curve drawn in a panel.

    kind: ``"5dof"``, ``"4dof"``, ``"5dof-consistent"`` (the consistent
    curve drawn for reference in a printed-equations figure) or
    ``"measured"``.  t_ms, grf_bw: shape (n,); sd_bw: shape (n,) for a
    mean ± SD band, else None.
    """

    label: str
    kind: str
    t_ms: np.ndarray
    grf_bw: np.ndarray
    sd_bw: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class PlottedMarker:
    """Measured group values drawn as markers with error bars; arrays shape (m,)."""

    label: str
    t_ms: np.ndarray
    grf_bw: np.ndarray
    t_err_ms: np.ndarray
    grf_err_bw: np.ndarray


@dataclass(frozen=True)
class Case:
    """A curve of the study: how it is labelled, and the run behind it."""

    engine: str
    model: str
    sole: str
    series: str  # "table3", "ka", "kk", "speed", "4dof", "compare"
    spec: CaseSpec
    ka: float
    kk: float
    speed_kmh: float | None
    omega0_deg_s: float

    def ids(self) -> dict[str, Any]:
        return {"engine": self.engine, "model": self.model, "sole": self.sole,
                "series": self.series, "ka": self.ka, "kk": self.kk,
                "speed_kmh": self.speed_kmh, "omega0_deg_s": self.omega0_deg_s,
                "t_max_s": self.spec.t_max}


@dataclass
class Reproduction:
    """What :func:`reproduce` made: files, figures, table rows and verdicts."""

    paths: list[Path]
    figures: dict[str, Figure]
    rows: list[dict[str, Any]]
    verdicts: dict[str, list[claims_mod.ClaimVerdict]]
    cases: list[Case]
    outcomes: list[CaseOutcome]
    ensemble: meas.StanceEnsemble | None
    seconds: float = 0.0
    notes: list[str] = field(default_factory=list)


# ---- the study's cases ---------------------------------------------------------------


def _case(engine: str, model: str, sole: str, series: str, *, preset: str,
          t_max: float, dt: float | None, speed_kmh: float | None = None,
          **over: float) -> Case:
    defaults = PRESETS[preset]  # SI; only ka and kk come here, whose SI is the user unit
    # overrides equal to the preset are dropped, so the ka and kk series'
    # middle case and the Table-3 case are one run, not three
    kept = {k: float(v) for k, v in over.items() if not math.isclose(v, defaults[k])}
    spec = CaseSpec(preset=preset, sole=sole, model=model, speed_kmh=speed_kmh,
                    overrides=tuple(sorted(kept.items())), engine=engine, dt=dt, t_max=t_max)
    validate_case(spec)
    p = spec.params()
    return Case(engine, model, sole, series, spec, ka=p.ka, kk=p.kk,
                speed_kmh=None if speed_kmh is None else float(speed_kmh),
                omega0_deg_s=p.omega0_effective / DEG)


def study_cases(
    *,
    engines: Sequence[str],
    soles: Sequence[str] = SOLES,
    speeds: Sequence[float] = PAPER_SPEEDS_KMH,
    ka_values: Sequence[float] = PAPER_KA,
    kk_values: Sequence[float] = PAPER_KK,
    compare_speeds: Sequence[float] = (FUKUCHI_SPEED_KMH, CL_SPEED_KMH),
    preset: str = DEFAULT_PRESET,
    t_max: float | Mapping[str, float] | None = None,
    dt: float | None = None,
) -> list[Case]:
    """Every curve of the reproduction, in plotting order (see the module docstring).

    ``t_max``: one value for every run, or engine -> value (default
    :data:`REPRODUCE_T_MAX`).
    """
    def kw_for(engine: str) -> dict[str, Any]:
        return dict(preset=preset, t_max=engine_t_max(t_max, engine), dt=dt)

    kw = kw_for("mujoco")
    cases = [_case("mujoco", "4dof", sole, "4dof", **kw) for sole in soles]
    for engine in engines:
        kw = kw_for(engine)
        for sole in soles:
            cases.append(_case(engine, "5dof", sole, "table3", **kw))
            cases += [_case(engine, "5dof", sole, "ka", ka=v, **kw) for v in ka_values]
            cases += [_case(engine, "5dof", sole, "kk", kk=v, **kw) for v in kk_values]
            cases += [_case(engine, "5dof", sole, "speed", speed_kmh=v, **kw) for v in speeds]
            cases += [_case(engine, "5dof", sole, "compare", speed_kmh=v, **kw)
                      for v in compare_speeds]
    return cases


def engine_t_max(t_max: float | Mapping[str, float] | None, engine: str) -> float:
    """The t_max (s) of an engine's runs: one value for all, or a per-engine mapping."""
    if t_max is None:
        t_max = REPRODUCE_T_MAX
    if isinstance(t_max, Mapping):
        return float(t_max.get(engine, FALLBACK_T_MAX))
    return t_max


def _row(case: Case, outcome: CaseOutcome) -> dict[str, Any]:
    row = case.ids()
    row.update({m: (outcome.metrics or {}).get(m) for m in METRIC_NAMES})
    row.update(status=outcome.status, error=outcome.error)
    return row


def _measured_rows(ensemble: meas.StanceEnsemble | None) -> list[dict[str, Any]]:
    """Rows for the measured data (peak columns only; medians over the stances)."""
    rows = []
    blank = {m: None for m in METRIC_NAMES}
    if ensemble is not None:
        med = {n: ensemble.metric_summary(n)[0] for n in
               ("impact_peak_bw", "impact_peak_t_s", "active_peak_bw", "active_peak_t_s", "stance_s")}
        rows.append({
            "engine": "measured", "model": "Fukuchi et al. 2017 (RBDS008)", "sole": None,
            "series": "measured", "ka": None, "kk": None, "speed_kmh": FUKUCHI_SPEED_KMH,
            "omega0_deg_s": None, **blank,
            "body_mass_kg": ensemble.bw_n / meas.G,
            "impact_peak_bw": med["impact_peak_bw"], "impact_peak_t_s": med["impact_peak_t_s"],
            "active_peak_bw": med["active_peak_bw"], "active_peak_t_s": med["active_peak_t_s"],
            "stance_end_t_s": med["stance_s"],
            "status": f"median of {ensemble.n_steps} stances", "error": None,
        })
    cl = meas.CAVANAGH_LAFORTUNE_1980
    rows.append({
        "engine": "measured", "model": "Cavanagh & Lafortune 1980", "sole": None,
        "series": "measured", "ka": None, "kk": None, "speed_kmh": CL_SPEED_KMH,
        "omega0_deg_s": None, **blank,
        "impact_peak_bw": cl.impact_peak_bw.mean, "impact_peak_t_s": cl.impact_peak_t_ms.mean / 1e3,
        "active_peak_bw": cl.active_peak_bw.mean, "active_peak_t_s": cl.active_peak_t_ms.mean / 1e3,
        "stance_end_t_s": cl.contact_time_ms.mean / 1e3,
        "status": "group mean, rearfoot strikers", "error": None,
    })
    return rows


# ---- drawing ---------------------------------------------------------------------------


class _Panels:
    """Draws into axes and records what it drew (``fig.panels``)."""

    def __init__(self, fig: Figure) -> None:
        self.fig = fig
        fig.panels = {}
        fig.panel_axes = {}

    def _items(self, ax: Axes, name: str) -> list:
        self.fig.panel_axes[name] = ax
        return self.fig.panels.setdefault(name, [])

    def curve(self, ax: Axes, name: str, label: str, kind: str, outcome: CaseOutcome, *,
              color, ls: str = "-", lw: float = 1.5) -> None:
        items = self._items(ax, name)
        if not outcome.ok or outcome.t is None:
            ax.text(0.02, 0.02 + 0.06 * len(items), f"{label}: failed", transform=ax.transAxes,
                    fontsize=7, color="red")
            return
        t_ms, y = outcome.t * 1e3, outcome.grf_bw
        end = outcome.metrics["stance_end_t_s"] * 1e3
        i = int(np.searchsorted(t_ms, end, side="right"))
        ax.plot(t_ms[:i], y[:i], color=color, ls=ls, lw=lw, label=label, gid=f"curve:{kind}")
        if i < len(t_ms):
            ax.plot(t_ms[i - 1:], y[i - 1:], color=color, ls=ls, lw=0.7, alpha=0.3, gid=f"tail:{kind}")
        items.append(PlottedCurve(label, kind, t_ms, y))

    def fukuchi(self, ax: Axes, name: str, ensemble: meas.StanceEnsemble) -> None:
        t, m, s = ensemble.t_ms, ensemble.mean_bw, ensemble.sd_bw
        ax.fill_between(t, m - s, m + s, color="0.5", alpha=0.25, lw=0, gid="band:measured")
        label = "Fukuchi 2017, 3.5 m/s, mean ± SD"
        ax.plot(t, m, color="0.15", ls="--", lw=1.3, label=label, gid="curve:measured")
        self._items(ax, name).append(PlottedCurve(label, "measured", t, m, s))

    def cavanagh(self, ax: Axes, name: str) -> None:
        cl = meas.CAVANAGH_LAFORTUNE_1980
        t = np.array([cl.impact_peak_t_ms.mean, cl.active_peak_t_ms.mean, cl.contact_time_ms.mean])
        y = np.array([cl.impact_peak_bw.mean, cl.active_peak_bw.mean, 0.0])
        terr = np.array([cl.impact_peak_t_ms.sd or 0.0, cl.active_peak_t_ms.sd or 0.0,
                         cl.contact_time_ms.sd or 0.0])
        yerr = np.array([cl.impact_peak_bw.sd or 0.0, cl.active_peak_bw.sd or 0.0, 0.0])
        label = "Cavanagh & Lafortune 1980, 4.5 m/s"
        cont = ax.errorbar(t, y, xerr=terr, yerr=yerr, fmt="D", ms=5, color="crimson",
                           ecolor="crimson", capsize=3, lw=1.2, label=label)
        cont.lines[0].set_gid("marker:measured")
        self._items(ax, name).append(PlottedMarker(label, t, y, terr, yerr))


_MEASURED_CAPTION = (
    "4-DOF: Nigg & Liu's model (no hinge: ka, kk and speed do not enter). Faint: after the stance "
    "end (these passive models have no push-off).\n"
    "Measured: Fukuchi et al. 2017 (CC BY 4.0), one runner at 3.5 m/s, mean ± SD of {n} stances, "
    "time-normalised to the mean stance duration;\n"
    "Cavanagh & Lafortune 1980, rearfoot strikers at 4.5 m/s: impact peak, active peak and "
    "contact time (drawn at 0 BW), mean ± SD."
)


def _style(ax: Axes, title: str, t_max_ms: float) -> None:
    ax.set_title(title, fontsize=9)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set_xlim(0, t_max_ms)
    # headroom above the highest curve (~3.2 BW) keeps the legend off the data
    ax.set_ylim(-0.1, 4.3)
    ax.grid(alpha=0.3)
    n = len(ax.get_legend_handles_labels()[1])
    ax.legend(fontsize=6.5, loc="upper right", ncol=2 if n > 4 else 1)


def _xlim(cases: Sequence[Case], t_max: float | None) -> float:
    """The time axis' end (ms): ``t_max``, else the longest run's."""
    if t_max is None:
        t_max = max((c.spec.t_max for c in cases), default=FALLBACK_T_MAX)
    return t_max * 1e3


def _colors(n: int, cmap: str = "viridis") -> list:
    from matplotlib import colormaps

    cm = colormaps[cmap]
    return [cm(0.1 + 0.75 * i / max(n - 1, 1)) for i in range(n)]


def _pick(cases: Sequence[Case], outcomes: Sequence[CaseOutcome],
          **want: Any) -> list[tuple[Case, CaseOutcome]]:
    return [(c, o) for c, o in zip(cases, outcomes)
            if all(getattr(c, k) == v for k, v in want.items())]


def figure3(cases: Sequence[Case], outcomes: Sequence[CaseOutcome], *, engine: str,
            ensemble: meas.StanceEnsemble | None, soles: Sequence[str] = SOLES,
            t_max: float | None = None, preset: str = DEFAULT_PRESET) -> Figure:
    """Figure 3's equivalent: rows ka / kk / speed, a column per sole.

    Panel names ``"<sole>/<series>"``.  Each has the series' 5-DOF curves and
    the sole's 4-DOF curve; speed panels also the measured data.
    """
    fig = Figure(figsize=(11, 11.5), layout="constrained")
    axes = fig.subplots(3, len(soles), sharex=True, sharey=True, squeeze=False)
    draw = _Panels(fig)
    kk0, ka0 = PRESETS[preset]["kk"], PRESETS[preset]["ka"]
    unit = "N·m/rad/kg"
    titles = {"ka": f"ankle stiffness ka ({unit}; kk = {kk0:g}, Table-3 touchdown)",
              "kk": f"knee stiffness kk ({unit}; ka = {ka0:g}, Table-3 touchdown)",
              "speed": "running speed (ω0 = −v0/R3)"}
    for col, sole in enumerate(soles):
        four = _pick(cases, outcomes, model="4dof", sole=sole)
        for row, series in enumerate(("ka", "kk", "speed")):
            ax, name = axes[row, col], f"{sole}/{series}"
            items = _pick(cases, outcomes, engine=engine, model="5dof", sole=sole, series=series)
            for (c, o), color in zip(items, _colors(len(items))):
                value = f"{c.speed_kmh:g} km/h" if series == "speed" else f"{series} = {getattr(c, series):g}"
                draw.curve(ax, name, f"5-DOF, {value}", "5dof", o, color=color)
            for c, o in four:
                draw.curve(ax, name, "4-DOF", "4dof", o, color="black", ls=":", lw=1.6)
            if series == "speed" and ensemble is not None:
                draw.fukuchi(ax, name, ensemble)
                draw.cavanagh(ax, name)
            _style(ax, f"{sole} sole: {titles[series]}", _xlim(cases, t_max))
            if col == 0:
                ax.set_ylabel("vertical GRF (BW)")
            if row == 2:
                ax.set_xlabel("time since touchdown (ms)")
    fig.suptitle(f"Figure 3 equivalent: {ENGINE_LABELS.get(engine, engine)}, {preset} preset",
                 fontsize=11)
    if ensemble is not None:
        fig.supxlabel(_MEASURED_CAPTION.format(n=ensemble.n_steps), fontsize=7.5)
    return fig


def figure4(cases: Sequence[Case], outcomes: Sequence[CaseOutcome], *, engine: str,
            soles: Sequence[str] = SOLES, t_max: float | None = None,
            preset: str = DEFAULT_PRESET) -> Figure:
    """Figure 4's equivalent: 5-DOF vs 4-DOF at the Table-3 touchdown, a panel per sole.

    Panel names are the soles.  A figure of another engine than "mujoco"
    also shows the consistent 5-DOF curve (kind ``"5dof-consistent"``) when
    it was run.
    """
    fig = Figure(figsize=(11, 4.6), layout="constrained")
    axes = fig.subplots(1, len(soles), sharey=True, squeeze=False)[0]
    draw = _Panels(fig)
    ka0, kk0 = PRESETS[preset]["ka"], PRESETS[preset]["kk"]

    def baseline(eng, sole):
        return _pick(cases, outcomes, engine=eng, model="5dof", sole=sole, series="table3")

    for ax, sole in zip(axes, soles):
        for c, o in baseline(engine, sole):
            draw.curve(ax, sole, f"5-DOF ({ENGINE_LABELS.get(engine, engine)})", "5dof", o, color="C0")
        if engine != "mujoco":
            for c, o in baseline("mujoco", sole):
                draw.curve(ax, sole, "5-DOF (consistent mechanics, MuJoCo)", "5dof-consistent", o,
                           color="C2", ls="-.", lw=1.2)
        for c, o in _pick(cases, outcomes, model="4dof", sole=sole):
            draw.curve(ax, sole, "4-DOF (Nigg & Liu)", "4dof", o, color="black", ls=":", lw=1.6)
        _style(ax, f"{sole} sole, Table-3 touchdown (θ0 = 15°, ω0 = −150°/s), "
                   f"ka = {ka0:g}, kk = {kk0:g}", _xlim(cases, t_max))
        ax.set_xlabel("time since touchdown (ms)")
    axes[0].set_ylabel("vertical GRF (BW)")
    fig.suptitle(f"Figure 4 equivalent: 5-DOF vs 4-DOF, {ENGINE_LABELS.get(engine, engine)}",
                 fontsize=11)
    return fig


def figure_measured(cases: Sequence[Case], outcomes: Sequence[CaseOutcome], *,
                    engines: Sequence[str], ensemble: meas.StanceEnsemble | None,
                    soles: Sequence[str] = SOLES, t_max: float | None = None) -> Figure:
    """The models at the measured speeds against the measured data.

    Rows: 12.6 km/h (Fukuchi et al. 2017 mean ± SD) and 16.2 km/h (Cavanagh &
    Lafortune 1980 markers); a column per sole.  Panel names ``"<sole>/<speed>"``.
    """
    fig = Figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(2, len(soles), sharex=True, sharey=True, squeeze=False)
    draw = _Panels(fig)
    styles = {"mujoco": ("C0", "-"), "reference": ("C0", "-"), "printed": ("C3", "-.")}
    for col, sole in enumerate(soles):
        for row, speed in enumerate((FUKUCHI_SPEED_KMH, CL_SPEED_KMH)):
            ax, name = axes[row, col], f"{sole}/{speed:g}"
            for engine in engines:
                color, ls = styles.get(engine, ("C4", "--"))
                for c, o in _pick(cases, outcomes, engine=engine, model="5dof", sole=sole,
                                  series="compare"):
                    if math.isclose(c.speed_kmh, speed):
                        draw.curve(ax, name, f"5-DOF, {ENGINE_LABELS.get(engine, engine)}",
                                   "5dof", o, color=color, ls=ls)
            for c, o in _pick(cases, outcomes, model="4dof", sole=sole):
                draw.curve(ax, name, "4-DOF", "4dof", o, color="black", ls=":", lw=1.6)
            if row == 0 and ensemble is not None:
                draw.fukuchi(ax, name, ensemble)
            if row == 1:
                draw.cavanagh(ax, name)
            _style(ax, f"{sole} sole (model), {speed:g} km/h = {speed / 3.6:.1f} m/s",
                   _xlim(cases, t_max))
            if col == 0:
                ax.set_ylabel("vertical GRF (BW)")
            if row == 1:
                ax.set_xlabel("time since touchdown (ms)")
    fig.suptitle("Models at the measured running speeds vs measured GRF "
                 "(neither model sole is matched to the measured runners' footwear)", fontsize=11)
    if ensemble is not None:
        fig.supxlabel(_MEASURED_CAPTION.format(n=ensemble.n_steps), fontsize=7.5)
    return fig


# ---- tables and report ------------------------------------------------------------------


def save_png(fig: Figure, path: Path, *, dpi: int = DPI) -> None:
    """Save as a 256-colour palette PNG.

    A third of the size of matplotlib's RGBA output with no visible loss on
    line plots; the renders are committed, so size matters.
    """
    from PIL import Image  # a dependency of matplotlib

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    buf.seek(0)
    with Image.open(buf) as im:
        im.convert("RGB").quantize(colors=256).save(path, format="PNG", optimize=True)


def _cell(v: Any) -> str:
    if v is None:
        return ""
    return repr(v) if isinstance(v, float) else str(v)


def metrics_csv(rows: Sequence[dict[str, Any]]) -> str:
    """Every row, every column (floats round-trip; undefined values empty)."""
    cols = [*ID_COLUMNS, *METRIC_NAMES, "status", "error"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow(_cell(r.get(c)) for c in cols)
    return buf.getvalue()


def metrics_markdown(rows: Sequence[dict[str, Any]]) -> str:
    """The main columns as a Markdown table ('–': undefined; times in s)."""
    def cell(v):
        if v is None:
            return "–"
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    out = ["# Metrics of every curve", "",
           "Columns as in `metrics.json` (model-spec.md); `–` = undefined (e.g. no active peak). "
           "speed_kmh empty: the seed's Table-3 touchdown (ω0 = −150°/s). Measured rows: "
           "medians over the trial's stances (Fukuchi) or group means (Cavanagh & Lafortune). "
           "All columns: `reproduce_metrics.csv`.", "",
           "| " + " | ".join(MD_COLUMNS) + " |", "|" + "---|" * len(MD_COLUMNS)]
    out += ["| " + " | ".join(cell(r.get(c)) for c in MD_COLUMNS) + " |" for r in rows]
    return "\n".join(out) + "\n"


def _measured_comparison(rows: Sequence[dict[str, Any]], ensemble: meas.StanceEnsemble | None,
                         engines: Sequence[str]) -> list[str]:
    """Markdown: the models at the measured speeds next to the measured values."""
    def f(v, ms=False):
        if v is None:
            return "none"
        return f"{v * 1e3:.0f}" if ms else f"{v:.2f}"

    cl = meas.CAVANAGH_LAFORTUNE_1980
    out = ["## Comparison with measured running (context; not one of the paper's claims)", "",
           "| curve | impact peak (BW) | at (ms) | active peak (BW) | at (ms) | stance (ms) |",
           "|---|---|---|---|---|---|"]
    if ensemble is not None:
        s = {n: ensemble.metric_summary(n) for n in
             ("impact_peak_bw", "impact_peak_t_s", "active_peak_bw", "active_peak_t_s", "stance_s")}
        out.append(
            f"| measured, 3.5 m/s, Fukuchi et al. 2017, median ± SD ({ensemble.n_steps} stances; "
            f"impact peak in {s['impact_peak_bw'][2]}) | {f(s['impact_peak_bw'][0])} ± "
            f"{f(s['impact_peak_bw'][1])} | {f(s['impact_peak_t_s'][0], True)} | "
            f"{f(s['active_peak_bw'][0])} ± {f(s['active_peak_bw'][1])} | "
            f"{f(s['active_peak_t_s'][0], True)} | {f(s['stance_s'][0], True)} ± "
            f"{f(s['stance_s'][1], True)} |")
    for speed in (FUKUCHI_SPEED_KMH, CL_SPEED_KMH):
        if speed == CL_SPEED_KMH:
            out.append(f"| measured, 4.5 m/s, Cavanagh & Lafortune 1980, mean ± SD | "
                       f"{cl.impact_peak_bw.mean:.2f} ± {cl.impact_peak_bw.sd:.2f} | "
                       f"{cl.impact_peak_t_ms.mean:.0f} | {cl.active_peak_bw.mean:.2f} ± "
                       f"{cl.active_peak_bw.sd:.2f} | {cl.active_peak_t_ms.mean:.0f} ± "
                       f"{cl.active_peak_t_ms.sd:.0f} | {cl.contact_time_ms.mean:.0f} ± "
                       f"{cl.contact_time_ms.sd:.0f} |")
        for r in rows:
            if r.get("series") == "compare" and r.get("engine") in engines and \
                    r.get("speed_kmh") is not None and math.isclose(r["speed_kmh"], speed):
                out.append(f"| 5-DOF, {speed:g} km/h, {r['sole']}, "
                           f"{ENGINE_LABELS.get(r['engine'], r['engine'])} | "
                           f"{f(r['impact_peak_bw'])} | {f(r['impact_peak_t_s'], True)} | "
                           f"{f(r['active_peak_bw'])} | {f(r['active_peak_t_s'], True)} | "
                           f"{f(r['stance_end_t_s'], True)} |")
    for r in rows:
        if r.get("model") == "4dof":
            out.append(f"| 4-DOF, {r['sole']} (no speed input) | {f(r['impact_peak_bw'])} | "
                       f"{f(r['impact_peak_t_s'], True)} | {f(r['active_peak_bw'])} | "
                       f"{f(r['active_peak_t_s'], True)} | {f(r['stance_end_t_s'], True)} |")
    out += ["", "Measured stances: contiguous runs of vertical force above "
            f"{meas.DEFAULT_THRESHOLD_N:g} N (gaps ≤ {meas.DEFAULT_MAX_GAP_S * 1e3:g} ms merged, "
            f"runs < {meas.DEFAULT_MIN_STANCE_S * 1e3:g} ms and cut-off runs dropped), divided by "
            "the subject's weight (69 kg × 9.81 m/s²), time-normalised to 0–100 % of stance and "
            "drawn against the mean stance duration. The mean curve smooths the impact peak into "
            "a shoulder (its timing varies between stances); the medians above are per stance, "
            f"peaks with prominence ≥ {meas.MEASURED_PROMINENCE_BW:g} BW. Model stance: liftoff, "
            "else the end of the stance wave (model-spec.md); these passive models have no "
            "push-off.", ""]
    return out


def _preamble(*, preset: str, soles: Sequence[str], speeds: Sequence[float],
              ka_values: Sequence[float], kk_values: Sequence[float],
              t_max: float | Mapping[str, float] | None, dt: float | None,
              engines: Sequence[str], notes: Sequence[str]) -> list[str]:
    dt_text = "1e-4 s (default)" if dt is None else f"{dt:g} s"
    t_text = ", ".join(f"{engine_t_max(t_max, e):g} s ({e})" for e in dict.fromkeys(["mujoco", *engines]))
    lines = [
        f"Model runs: preset `{preset}`, soles {', '.join(soles)}; 5-DOF ka series "
        f"{', '.join(f'{v:g}' for v in ka_values)} and kk series "
        f"{', '.join(f'{v:g}' for v in kk_values)} N·m/rad/kg at the seed's Table-3 touchdown "
        f"(θ0 = 15°, ω0 = −150°/s); speed series {', '.join(f'{v:g}' for v in speeds)} km/h "
        f"(ω0 = −v0/R3); the 4-DOF model on each sole; t_max = {t_text}, dt = {dt_text}.",
        "",
        "Why t_max differs: the printed equations' stance wave ends at 0.40–0.44 s, past 0.4 s "
        "(a stance cut off by t_max cannot be ordered for claim 3). The consistent models' "
        "stance waves end by 0.3 s, so they keep 0.4 s.",
        "",
        "Engines: " + "; ".join(f"`{e}` = {ENGINE_LABELS.get(e, e)}" for e in engines) + ". "
        "The 4-DOF curve is the same for both (the printed equations reduce to it at θ = 0).",
        "",
        "Figures: " + ", ".join(f"`reproduce_fig3_{e}.png`, `reproduce_fig4_{e}.png`" for e in engines)
        + ", `reproduce_measured.png`.",
    ]
    lines += [""] + [f"Note: {n}" for n in notes] if notes else []
    return lines


# ---- the command ----------------------------------------------------------------------------


def reproduce(
    out: Path | str = DEFAULT_OUT,
    *,
    engines: Sequence[str] | None = None,
    soles: Sequence[str] = SOLES,
    speeds: Sequence[float] = PAPER_SPEEDS_KMH,
    ka_values: Sequence[float] = PAPER_KA,
    kk_values: Sequence[float] = PAPER_KK,
    preset: str = DEFAULT_PRESET,
    t_max: float | Mapping[str, float] | None = None,
    dt: float | None = None,
    measured: bool = True,
    trial: meas.Trial | str | Path | None = None,
    executor: Executor | None = None,
    workers: int | None = None,
    progress: bool | None = None,
    write: bool = True,
) -> Reproduction:
    """Run the study and write its figures, tables and claims report to ``out``.

    Args:
      out: output folder (this command's own files there are replaced).
      engines: default ("mujoco", "printed"), leaving out (with a note in the
        report) an engine this installation lacks; an engine asked for
        explicitly must exist.
      soles, speeds (km/h), ka_values, kk_values (N·m/rad/kg): the grids; a
        reduced grid gives a quick reproduction (tests).
      preset, dt (s): as for ``simulate``.
      t_max (s): one value, or engine -> value; default :data:`REPRODUCE_T_MAX`
        (0.4 s, 0.5 s for the printed equations, whose stance wave ends later).
      measured: draw and tabulate the measured data; ``trial``: a
        :class:`~grf_mujoco.study.measured.Trial` or a path (default: the shipped
        Fukuchi et al. 2017 trial).
      executor, workers, progress: as for :func:`grf_mujoco.study.sweep.run_cases`.
      write: False builds everything but writes nothing (``paths`` empty).
    """
    start = time.perf_counter()
    notes: list[str] = []
    have = available_engines()
    if engines is None:
        engines = [e for e in DEFAULT_ENGINES if e in have]
        missing = [e for e in DEFAULT_ENGINES if e not in have]
        if missing:
            notes.append(f"engine(s) {', '.join(missing)} not available in this installation "
                         f"(grf_mujoco.engine.stance.ENGINES = {', '.join(have)}); their figures are missing")
    else:
        engines = list(dict.fromkeys(engines))
        for e in engines:
            if e not in have:
                raise ParameterError(f"engine = {e!r}: unknown; valid: {', '.join(have)}")
    if not engines:
        raise ParameterError("engines: none given")
    for name, values in (("soles", soles), ("speeds", speeds), ("ka_values", ka_values),
                         ("kk_values", kk_values)):
        if len(values) == 0:
            raise ParameterError(f"{name}: empty")
    soles = list(dict.fromkeys(soles))
    cases = study_cases(engines=engines, soles=soles, speeds=speeds, ka_values=ka_values,
                        kk_values=kk_values, preset=preset, t_max=t_max, dt=dt,
                        compare_speeds=(FUKUCHI_SPEED_KMH, CL_SPEED_KMH) if measured else ())
    ensemble = None
    if measured:
        if trial is None or isinstance(trial, (str, Path)):
            trial = meas.load_trial(trial)
        ensemble = meas.stance_ensemble(trial)
    outcomes = run_cases([c.spec for c in cases], executor=executor, workers=workers,
                         keep_curves=True, progress=progress)
    rows = [_row(c, o) for c, o in zip(cases, outcomes)]
    failed = [(c, o) for c, o in zip(cases, outcomes) if not o.ok]
    for c, o in failed:
        notes.append(f"{c.engine} {c.model} {c.sole} {c.series} (ka {c.ka:g}, kk {c.kk:g}, "
                     f"speed {c.speed_kmh}): {o.error}")
    all_rows = rows + (_measured_rows(ensemble) if measured else [])
    verdicts = {e: claims_mod.evaluate_claims(rows, engine=e) for e in engines}

    figures: dict[str, Figure] = {}
    for e in engines:
        end = engine_t_max(t_max, e)
        figures[f"reproduce_fig3_{e}.png"] = figure3(cases, outcomes, engine=e, ensemble=ensemble,
                                                     soles=soles, preset=preset, t_max=end)
        figures[f"reproduce_fig4_{e}.png"] = figure4(cases, outcomes, engine=e, soles=soles,
                                                     preset=preset, t_max=end)
    if measured:
        figures["reproduce_measured.png"] = figure_measured(cases, outcomes, engines=engines,
                                                            ensemble=ensemble, soles=soles)
    report = claims_mod.claims_markdown(
        verdicts, engine_labels=ENGINE_LABELS,
        preamble=_preamble(preset=preset, soles=soles, speeds=speeds, ka_values=ka_values,
                           kk_values=kk_values, t_max=t_max, dt=dt, engines=engines, notes=notes),
        appendix=_measured_comparison(all_rows, ensemble, engines) if measured else (),
    )
    files: dict[str, Any] = {name: (lambda p, fig=fig: save_png(fig, p))
                             for name, fig in figures.items()}
    files["reproduce_metrics.csv"] = metrics_csv(all_rows)
    files["reproduce_metrics.md"] = metrics_markdown(all_rows)
    files["reproduce_claims.md"] = report
    if ensemble is not None:
        files["reproduce_fukuchi2017_mean_sd.csv"] = ensemble.csv_text()
    paths = write_files(Path(out), files, overwrite=True) if write else []
    return Reproduction(paths, figures, all_rows, verdicts, cases, outcomes, ensemble,
                        time.perf_counter() - start, notes)


def reproduce_stage(out: Path) -> list[Path]:
    """The demo's stage: the full reproduction into ``out``, on a process pool."""
    rep = reproduce(out)
    for e, vs in rep.verdicts.items():
        print(f"claims, {ENGINE_LABELS.get(e, e)}: "
              + "; ".join(f"({v.number}) {v.verdict}" for v in vs))
    print(f"reproduction: {len(rep.cases)} curves in {rep.seconds:.1f} s")
    return rep.paths


def _floats(text: str, name: str) -> tuple[float, ...]:
    items = [s.strip() for s in text.split(",")]
    try:
        values = tuple(float(s) for s in items)
    except ValueError:
        raise ParameterError(f"--{name} {text!r}: expected numbers V1,V2,...") from None
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise ParameterError(f"--{name} {text!r}: values must be finite and > 0")
    return values


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from grf_mujoco.study.sweep import _dask_executor

    executor, close = (None, lambda: None)
    kwargs = dict(
        engines=None if args.engines is None else [e.strip() for e in args.engines.split(",")],
        soles=[s.strip() for s in args.soles.split(",")],
        speeds=_floats(args.speeds, "speeds"), ka_values=_floats(args.ka, "ka"),
        kk_values=_floats(args.kk, "kk"), preset=args.preset, t_max=args.t_max, dt=args.dt,
        measured=not args.no_measured, trial=args.trial, workers=args.workers,
        progress=args.progress,
    )
    if args.scheduler:
        executor, close = _dask_executor(args.scheduler)
    try:
        rep = reproduce(args.out, executor=executor, **kwargs)
    finally:
        close()
    for e, vs in rep.verdicts.items():
        print(f"claims, {ENGINE_LABELS.get(e, e)}:")
        for v in vs:
            print(f"  ({v.number}) {v.verdict}: {v.claim}")
    for n in rep.notes:
        print(f"note: {n}")
    print(f"{len(rep.cases)} curves in {rep.seconds:.1f} s; wrote {len(rep.paths)} files to {args.out}/")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "reproduce", help="the seed paper's Figures 3 and 4, its claims tested, measured data",
        description="Run the seed paper's study (ka, kk and speed series, both soles, 4-DOF "
                    "comparison) and write its figures, a metrics table and a claims report to "
                    "--out (default renders/), replacing this command's own files there.",
    )
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                   help="output folder (default renders/)")
    p.add_argument("--engines", default=None, metavar="E1,E2",
                   help="engines to run (default mujoco,printed, those installed)")
    p.add_argument("--soles", default=",".join(SOLES), metavar="S1,S2", help="default soft,hard")
    p.add_argument("--speeds", default=",".join(f"{v:g}" for v in PAPER_SPEEDS_KMH), metavar="KMH,...",
                   help="speed series in km/h (default the paper's 8,12,16,20,24)")
    p.add_argument("--ka", default=",".join(f"{v:g}" for v in PAPER_KA), metavar="V,...",
                   help="ka series, N*m/rad/kg (default 7.03,11.54,18.66)")
    p.add_argument("--kk", default=",".join(f"{v:g}" for v in PAPER_KK), metavar="V,...",
                   help="kk series, N*m/rad/kg (default 6.06,8.46,13.86)")
    p.add_argument("--preset", default=DEFAULT_PRESET, help=f"parameter preset (default {DEFAULT_PRESET})")
    p.add_argument("--t-max", type=float, default=None, metavar="SECONDS",
                   help="end of each run without liftoff (default 0.4 s; 0.5 s for the printed "
                        "equations, whose stance wave ends at 0.40-0.44 s)")
    p.add_argument("--dt", type=float, default=None, metavar="SECONDS", help="time step (default 1e-4 s)")
    p.add_argument("--trial", type=Path, default=None, metavar="PATH",
                   help="a Fukuchi et al. (2017) force file (default: the shipped RBDS008 3.5 m/s trial)")
    p.add_argument("--no-measured", action="store_true", help="leave the measured data out")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes (default: one per core; 1 runs in this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a Dask distributed cluster at ADDRESS")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr (default: on a terminal, for runs over 1 s)")
    p.set_defaults(func=_cmd_reproduce)
