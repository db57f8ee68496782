"""A fit's outputs: ``fit.json``, ``fit.csv``, ``params.json``, ``fit.png``, ``fit.md``.

``fit.json`` holds every parameter in the units ``grf-mujoco simulate --set``
takes (``command`` is that line; ``params.json`` reruns it bit for bit with
``--params``), the free ones with their bounds and standard errors, the RMSE
of the fit and of the unfitted preset on the same curve, and the peak value
and time errors.  Both curves' landmarks have one definition,
:func:`grf_mujoco.forceplate.peaks.step_peaks` (the model's impact and active
peak, :mod:`grf_mujoco.metrics`, with a prominence that ignores measurement
noise), plus the highest GRF and its time; measured values are medians over
the stances, the model's from its curve, times from the touchdown both are
aligned on.  Stance time: the measured stances' mean; the model's liftoff,
else the end of its stance wave (:mod:`grf_mujoco.metrics`).
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from grf_mujoco.fit.objective import touchdown_time
from grf_mujoco.fit.solve import FitResult
from grf_mujoco.io import tables
from grf_mujoco.io.run_record import record_json, run_record
from grf_mujoco.params import PARAMETERS
from grf_mujoco.result import StanceResult
from grf_mujoco.forceplate.peaks import StepPeaks, step_peaks

FORMAT = "grf_mujoco.fit/1"
OUTPUTS = ("fit.json", "fit.csv", "params.json", "fit.png", "fit.md")
#: fit.json key -> (StepPeaks field, scale to the key's unit)
PEAKS = {"impact_peak_bw": ("impact_peak_bw", 1.0), "impact_peak_t_ms": ("impact_peak_t_s", 1e3),
         "active_peak_bw": ("active_peak_bw", 1.0), "active_peak_t_ms": ("active_peak_t_s", 1e3)}


def _clean(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def model_stance_s(result: StanceResult, on_bw: float) -> float:
    """The model's stance time from its touchdown (the measured definition's level)."""
    m = result.metrics
    end = m.liftoff_t_s if m.liftoff_t_s is not None else m.stance_end_t_s
    return float(end - (touchdown_time(result, on_bw) or 0.0))


def model_peaks(result: StanceResult, on_bw: float) -> tuple[StepPeaks, float, float]:
    """The model's landmarks by the measured definitions, and its highest GRF (BW) and its time (s).

    Over its stance, from its touchdown (the rise through ``on_bw``).
    """
    t0 = touchdown_time(result, on_bw) or 0.0
    end = t0 + model_stance_s(result, on_bw)
    inside = (result.t >= t0) & (result.t <= end)
    t, y = result.t[inside] - t0, result.grf_bw[inside]
    return step_peaks(t, y), float(y.max()), float(t[np.argmax(y)])


def peak_errors(fr: FitResult, result: StanceResult) -> dict[str, dict[str, float | None]]:
    """Landmarks, measured (median and SD over the stances) and model, and model − measured."""
    s = fr.stances
    peaks, top, t_top = model_peaks(result, fr.target.on_bw)
    rows: dict[str, tuple[tuple[float | None, float | None], float | None]] = {}
    for key, (name, scale) in PEAKS.items():
        med, sd, _ = s.peak_summary(name)
        model = getattr(peaks, name)
        rows[key] = ((_scaled(med, scale), _scaled(sd, scale)), _scaled(model, scale))
    tops = s.curves_bw.max(axis=1)
    t_tops = s.t_s[np.argmax(s.curves_bw, axis=1)] * 1e3
    rows["peak_bw"] = ((float(np.median(tops)), _sd(tops)), top)
    rows["peak_t_ms"] = ((float(np.median(t_tops)), _sd(t_tops)), t_top * 1e3)
    rows["stance_s"] = ((s.mean_stance_s, _sd(s.stance_s)), model_stance_s(result, fr.target.on_bw))
    return {key: {"measured": m, "measured_sd": sd, "model": model,
                  "error": None if model is None or m is None else model - m}
            for key, ((m, sd), model) in rows.items()}


def _scaled(v: float | None, scale: float) -> float | None:
    return None if v is None else v * scale


def _sd(values: np.ndarray) -> float | None:
    return float(values.std(ddof=1)) if values.size > 1 else None


def rerun_command(fr: FitResult) -> str:
    """The ``grf-mujoco simulate`` line that reruns the fitted stance (what differs from the preset)."""
    p = fr.params
    sets = " ".join(f"--set {n}={v!r}" for n, v in p.changed().items() if v is not None)
    return (f"grf-mujoco simulate --model {fr.model} --preset {p.preset} --sole {p.sole} "
            f"--ground plugin --tol {fr.result.tol_bw!r} --t-max {fr.target.t_max!r} {sets} "
            "--out DIR")


def fit_record(fr: FitResult) -> dict[str, Any]:
    """The content of ``fit.json``."""
    s, space = fr.stances, fr.space
    start = space.start.user_values()
    return {
        "format": FORMAT, "model": fr.model, "preset": space.start.preset, "sole": space.start.sole,
        "data": {"sources": list(s.sources), "steps_per_source": list(s.per_source),
                 "rejected": s.rejected, "mass_kg": s.mass_kg, "bw_n": s.bw_n,
                 "speed_ms": s.speed_ms, "touchdown_level_bw": s.on_bw},
        "params": fr.params.user_values(),
        "units": {n: info.unit for n, info in PARAMETERS.items()},
        "free": list(space.names),
        "start": {n: start[n] for n in space.names},
        "bounds": {n: [float(lo), float(hi)] for n, lo, hi in zip(space.names, space.lo, space.hi)},
        "stderr": {n: _clean(float(e)) for n, e in zip(space.names, fr.stderr)},
        "at_bound": list(fr.at_bound),
        "jacobian_condition": _clean(fr.condition),
        "rmse_bw": fr.rmse_bw, "rmse_bw_preset": fr.rmse_bw_start,
        "improvement": fr.rmse_bw_start / fr.rmse_bw if fr.rmse_bw > 0 else None,
        "peaks": peak_errors(fr, fr.result), "peaks_preset": peak_errors(fr, fr.start_result),
        "n_steps": s.n_steps, "stance_s": s.mean_stance_s,
        "n_sims": fr.n_sims, "n_failed": fr.n_failed, "wall_s": fr.wall_s,
        "starts": [{"cost": o.cost, "nfev": o.nfev, "message": o.message} for o in fr.starts],
        "t_max_s": fr.target.t_max, "tol_bw": fr.result.tol_bw,
        "command": rerun_command(fr),
    }


def fit_json(fr: FitResult) -> str:
    return json.dumps(fit_record(fr), indent=2) + "\n"


def params_json(fr: FitResult, *, path_hint: str) -> str:
    """``params.json``: the fitted run's record (``simulate --params`` reruns it exactly)."""
    return record_json(run_record(fr.result, t_max=fr.target.t_max), path_hint=path_hint)


def fit_csv(fr: FitResult) -> str:
    """t_s, measured mean and SD, fit and preset on the measured times (BW), exact floats."""
    columns = ("t_s", "measured_mean_bw", "measured_sd_bw", "fit_bw", "preset_bw")
    data = (fr.target.t_s, fr.stances.mean_bw, fr.stances.sd_bw, fr.curve_bw, fr.start_curve_bw)
    rows = [dict(zip(columns, map(float, row))) for row in zip(*data)]
    return tables.csv_text(columns, rows)


def fit_figure(fr: FitResult) -> Figure:
    """Measured mean ± SD, the preset and the fit (top); the residuals (bottom)."""
    fig = Figure(figsize=(8, 6.4))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    t = fr.target.t_s * 1e3
    mean, sd = fr.stances.mean_bw, fr.stances.sd_bw
    top.fill_between(t, mean - sd, mean + sd, color="0.8", label="measured ± SD")
    top.plot(t, mean, color="k", lw=2, label=f"measured mean (n = {fr.stances.n_steps})")
    top.plot(t, fr.start_curve_bw, color="tab:blue", ls="--",
             label=f"preset (RMSE {fr.rmse_bw_start:.3f} BW)")
    top.plot(t, fr.curve_bw, color="tab:red", label=f"fit (RMSE {fr.rmse_bw:.3f} BW)")
    top.set_ylabel("vertical GRF (BW)")
    top.set_title(f"{fr.model} fit of {', '.join(fr.space.names)}\nto {', '.join(fr.stances.sources)}",
                  fontsize=9)
    top.legend(fontsize=8)
    bottom.fill_between(t, -sd, sd, color="0.85", label="± SD")
    bottom.plot(t, fr.curve_bw - mean, color="tab:red", label="fit − measured")
    bottom.axhline(0.0, color="k", lw=0.8)
    bottom.set_xlabel("time from touchdown (ms)")
    bottom.set_ylabel("residual (BW)")
    bottom.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _fmt(v: float | None, spec: str = ".4g") -> str:
    return "–" if v is None else format(v, spec)


def fit_markdown(fr: FitResult) -> str:
    """The short report, ``fit.md``."""
    rec = fit_record(fr)
    lines = [f"# {fr.model} fit to {', '.join(fr.stances.sources)}", "",
             f"{fr.stances.n_steps} stances (rejected: {rec['data']['rejected'] or 'none'}), "
             f"runner {fr.stances.mass_kg:g} kg, mean stance {fr.stances.mean_stance_s * 1e3:.0f} ms.",
             f"RMSE against the measured mean: **{fr.rmse_bw:.3f} BW** (preset "
             f"{fr.rmse_bw_start:.3f} BW); {fr.n_sims} stances in {fr.wall_s:.1f} s.", "",
             "| parameter | unit | start | fitted | stderr | bounds |", "|---|---|---|---|---|---|"]
    for n in fr.space.names:
        lo, hi = rec["bounds"][n]
        flag = " (at bound)" if n in fr.at_bound else ""
        lines.append(f"| {n} | {PARAMETERS[n].unit} | {_fmt(rec['start'][n])} | "
                     f"{_fmt(rec['params'][n])}{flag} | {_fmt(rec['stderr'][n], '.2g')} | "
                     f"{lo:g}..{hi:g} |")
    lines += ["", "| landmark | measured | fit | error | preset |", "|---|---|---|---|---|"]
    for key, row in rec["peaks"].items():
        lines.append(f"| {key} | {_fmt(row['measured'])} | {_fmt(row['model'])} | "
                     f"{_fmt(row['error'])} | {_fmt(rec['peaks_preset'][key]['model'])} |")
    lines += ["", f"Standard errors are from the Jacobian at the fit (condition number "
              f"{fr.condition:.2g}: the free parameters trade off against each other); the "
              "residuals of one curve are correlated, so they are lower bounds. The passive model "
              "has no push-off and "
              "its GRF need not return to zero (docs/fitting.md).", "",
              f"Rerun: `{rec['command']}` (or `grf-mujoco simulate --params params.json`).", ""]
    return "\n".join(lines)

