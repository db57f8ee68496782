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
from grf_mujoco.fit.result import FitResult, TrialFit
from grf_mujoco.fit.space import base_name
from grf_mujoco.fit.starts import starts_record
from grf_mujoco.fit.touchdown import LAW_PARAMETERS
from grf_mujoco.forceplate import MIN_LANDMARK_SHARE, StanceSet
from grf_mujoco.forceplate.peaks import StepPeaks, step_peaks
from grf_mujoco.io import tables
from grf_mujoco.io.run_record import record_json, run_record
from grf_mujoco.params import PARAMETERS
from grf_mujoco.result import StanceResult

FORMAT = "grf_mujoco.fit/1"
OUTPUTS = ("fit.json", "fit.csv", "params.json", "fit.png", "fit.md")
#: fit.json key -> (StepPeaks field, scale to the key's unit)
PEAKS = {
    "impact_peak_bw": ("impact_peak_bw", 1.0),
    "impact_peak_t_ms": ("impact_peak_t_s", 1e3),
    "active_peak_bw": ("active_peak_bw", 1.0),
    "active_peak_t_ms": ("active_peak_t_s", 1e3),
    "loading_rate_bw_s": ("loading_rate_bw_s", 1.0),
}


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


def peak_errors(
    stances: StanceSet, on_bw: float, result: StanceResult
) -> dict[str, dict[str, float | None]]:
    """Landmarks, measured (median and SD over the stances) and model, and model − measured.

    ``measured_n``: how many stances have the landmark.  Where fewer than
    ``MIN_LANDMARK_SHARE`` of them do (a runner whose impact is a shoulder, not a
    peak, once the plate noise is filtered), the measured value is None:
    a median of the few would describe no typical step.
    """
    s = stances
    peaks, top, t_top = model_peaks(result, on_bw)
    rows: dict[str, tuple[tuple[float | None, float | None], float | None]] = {}
    counts: dict[str, int] = {}
    for key, (name, scale) in PEAKS.items():
        med, sd, n = s.landmark_summary(name)
        counts[key] = n
        model = getattr(peaks, name)
        rows[key] = ((_scaled(med, scale), _scaled(sd, scale)), _scaled(model, scale))
    tops = s.curves_bw.max(axis=1)
    t_tops = s.t_s[np.argmax(s.curves_bw, axis=1)] * 1e3
    rows["peak_bw"] = ((float(np.median(tops)), _sd(tops)), top)
    rows["peak_t_ms"] = ((float(np.median(t_tops)), _sd(t_tops)), t_top * 1e3)
    rows["stance_s"] = ((s.mean_stance_s, _sd(s.stance_s)), model_stance_s(result, on_bw))
    return {
        key: {
            "measured": m,
            "measured_sd": sd,
            "model": model,
            "error": None if model is None or m is None else model - m,
            "measured_n": counts.get(key, s.n_steps),
        }
        for key, ((m, sd), model) in rows.items()
    }


def _scaled(v: float | None, scale: float) -> float | None:
    return None if v is None else v * scale


def _sd(values: np.ndarray) -> float | None:
    return float(values.std(ddof=1)) if values.size > 1 else None


def rerun_command(fr: FitResult, trial: int = 0) -> str:
    """The ``grf-mujoco simulate`` line that reruns a trial's fitted stance (what differs).

    Only the parameters that differ from the preset are named.
    """
    tf = fr.trials[trial]
    p = tf.params
    sets = " ".join(f"--set {n}={v!r}" for n, v in p.changed().items() if v is not None)
    return (
        f"grf-mujoco simulate --model {fr.model} --preset {p.preset} --sole {p.sole} "
        f"--ground plugin --tol {tf.result.tol_bw!r} --t-max {fr.t_max!r} {sets} "
        "--out DIR"
    )


def impulse_balance(tf: TrialFit) -> dict[str, float | None]:
    """The fitted stance's impulse against the step's, mb·g·(t_contact + t_aerial), in BW·s.

    Over a steady step the mean vertical force is body weight, so the
    stance's impulse is (t_c + t_a) BW·s; the model's is its curve's
    integral on the measured times (the measured mean's beside it).
    """
    a = tf.stances.timing.mean_aerial_s  # None without a flight in the record
    c = tf.stances.timing.mean_contact_s
    step = None if a is None or c is None else c + a
    t = tf.target.t_s
    model, measured = float(np.trapezoid(tf.curve_bw, t)), float(np.trapezoid(tf.target.mean_bw, t))
    return {
        "step_bw_s": step,
        "model_bw_s": model,
        "measured_bw_s": measured,
        "model_error": None if step is None else model / step - 1.0,
        "measured_error": None if step is None else measured / step - 1.0,
    }


def trial_record(fr: FitResult, i: int) -> dict[str, Any]:
    """One trial of ``fit.json["trials"]``: its data, params (``simulate --set`` units), RMSE."""
    tf = fr.trials[i]
    return {
        "source": list(tf.stances.sources),
        "speed_ms": tf.stances.speed_ms,
        "law": {n: v for n, v in fr.trial_values(i).items() if n in LAW_PARAMETERS},
        "n_steps": tf.stances.n_steps,
        "rmse_bw": tf.rmse_bw,
        "rmse_bw_preset": tf.rmse_bw_start,
        "params": {k: v for k, v in tf.params.user_values().items() if v is not None},
        "aerial_s": tf.aerial_s,
        "stride_timing": tf.stances.timing.as_dict(),
        "impulse": impulse_balance(tf),
        "peaks": peak_errors(tf.stances, tf.target.on_bw, tf.result),
        "command": rerun_command(fr, i),
        "measured": {
            "t_s": [float(x) for x in tf.target.t_s],
            "mean_bw": [float(x) for x in tf.target.mean_bw],
            "stance_s": tf.stances.mean_stance_s,
            "on_bw": tf.target.on_bw,
        },
    }


def fit_record(fr: FitResult) -> dict[str, Any]:
    """The content of ``fit.json`` (the top-level params, peaks, command: the first trial's)."""
    s, space = fr.stances, fr.space
    return {
        "format": FORMAT,
        "model": fr.model,
        "preset": space.start.preset,
        "sole": space.start.sole,
        "data": {
            "sources": list(s.sources),
            "steps_per_source": list(s.per_source),
            "rejected": s.rejected,
            "mass_kg": s.mass_kg,
            "bw_n": s.bw_n,
            "speed_ms": s.speed_ms,
            "touchdown_level_bw": s.on_bw,
        },
        "params": fr.params.user_values(),
        "units": {n: info.unit for n, info in PARAMETERS.items()},
        "free": list(space.names),
        "start": dict(zip(space.names, map(float, space.x0))),
        "bounds": {n: [float(lo), float(hi)] for n, lo, hi in zip(space.names, space.lo, space.hi)},
        "stderr": {n: _clean(float(e)) for n, e in zip(space.names, fr.stderr)},
        "at_bound": list(fr.at_bound),
        "identifiable": dict(zip(space.names, fr.identifiability.identifiable)),
        "identifiability": fr.identifiability.as_dict(),
        "touchdown": fr.touchdown,
        "law": {n: v for n, v in fr.trial_values(0).items() if n in LAW_PARAMETERS},
        "priors": None
        if fr.priors is None
        else {"weight_bw": fr.priors.weight_bw, "each": fr.priors.as_dict()},
        "trials": [trial_record(fr, i) for i in range(len(fr.trials))],
        "jacobian_condition": _clean(fr.condition),
        "rmse_bw": fr.rmse_bw,
        "rmse_bw_preset": fr.rmse_bw_start,
        "improvement": fr.rmse_bw_start / fr.rmse_bw if fr.rmse_bw > 0 else None,
        "peaks": peak_errors(s, fr.target.on_bw, fr.result),
        "peaks_preset": peak_errors(s, fr.target.on_bw, fr.start_result),
        "n_steps": s.n_steps,
        "stance_s": s.mean_stance_s,
        "n_sims": fr.n_sims,
        "n_failed": fr.n_failed,
        "wall_s": fr.wall_s,
        "starts": starts_record(list(fr.starts), fr.starts_requested),
        "t_max_s": fr.t_max,
        "tol_bw": fr.result.tol_bw,
        "command": rerun_command(fr),
    }


def finite(v: Any) -> Any:
    """``v`` with every non-finite float None, nested: JSON has no NaN or Infinity."""
    if isinstance(v, dict):
        return {k: finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [finite(x) for x in v]
    return _clean(float(v)) if isinstance(v, (float, np.floating)) else v


def fit_json(fr: FitResult) -> str:
    return json.dumps(finite(fit_record(fr)), indent=2, allow_nan=False) + "\n"


def params_json(fr: FitResult, *, path_hint: str) -> str:
    """``params.json``: the fitted run's record (``simulate --params`` reruns it exactly)."""
    return record_json(run_record(fr.result, t_max=fr.t_max), path_hint=path_hint)


def fit_csv(fr: FitResult) -> str:
    """t_s, measured mean and SD, fit and preset on the measured times (BW), 10 digits."""
    columns = ("t_s", "measured_mean_bw", "measured_sd_bw", "fit_bw", "preset_bw")
    data = (fr.target.t_s, fr.stances.mean_bw, fr.stances.sd_bw, fr.curve_bw, fr.start_curve_bw)
    rows = [dict(zip(columns, map(float, row))) for row in zip(*data)]
    return tables.csv_text(columns, rows)


def fit_figure(fr: FitResult) -> Figure:
    """Each trial's measured mean ± SD, the preset and the fit (top); the residuals (bottom).

    The verdict of :mod:`.identify` is written under the title.
    """
    fig = Figure(figsize=(8, 6.8))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    colours = ("tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown")
    for i, tf in enumerate(fr.trials):
        t, mean, sd = tf.target.t_s * 1e3, tf.stances.mean_bw, tf.stances.sd_bw
        col = colours[i % len(colours)]
        top.fill_between(t, mean - sd, mean + sd, color="0.85")
        top.plot(
            t,
            mean,
            color="k",
            lw=2 if i == 0 else 1.2,
            label=f"measured, {_speed(tf)} (n = {tf.stances.n_steps})",
        )
        top.plot(
            t,
            tf.start_curve_bw,
            color=col,
            ls=":",
            lw=1,
            label=f"preset (RMSE {tf.rmse_bw_start:.3f} BW)",
        )
        top.plot(t, tf.curve_bw, color=col, label=f"fit, {_speed(tf)} (RMSE {tf.rmse_bw:.3f} BW)")
        bottom.plot(t, tf.curve_bw - mean, color=col, label=f"fit − measured, {_speed(tf)}")
        if i == 0:
            bottom.fill_between(t, -sd, sd, color="0.85", label="± SD")
    ident = dict(zip(fr.space.names, fr.identifiability.identifiable))
    yes = [n for n, ok in ident.items() if ok]
    no = [n for n, ok in ident.items() if not ok]
    top.set_ylabel("vertical GRF (BW)")
    top.set_title(
        f"{fr.model} fit of {', '.join(fr.space.names)} ({fr.touchdown} touchdown)\n"
        f"identifiable: {', '.join(yes) or 'none'}; not: {', '.join(no) or 'none'} "
        f"({fr.n_converged} of {len(fr.starts)} starts converged)",
        fontsize=8,
    )
    top.legend(fontsize=7)
    bottom.axhline(0.0, color="k", lw=0.8)
    bottom.set_xlabel("time from touchdown (ms)")
    bottom.set_ylabel("residual (BW)")
    bottom.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _cutoff(fr: FitResult) -> str:
    cut = getattr(fr.stances, "cutoff_hz", None)
    return "unfiltered" if cut is None else f"{cut:g} Hz low-passed (zero lag)"


def _speed(tf: TrialFit) -> str:
    return "speed ?" if tf.stances.speed_ms is None else f"{tf.stances.speed_ms:g} m/s"


def _fmt(v: float | None, spec: str = ".4g") -> str:
    return "–" if v is None else format(v, spec)


def _parameter_table(fr: FitResult, rec: dict) -> list[str]:
    """fit.md's table of the fitted parameters, and the identifiability rule under it."""
    ident = rec["identifiability"]["parameters"]
    lines = [
        "",
        "| parameter | unit | start | fitted | stderr | range over the band | "
        "identifiable | bounds |",
        "|---|---|---|---|---|---|---|---|",
    ]
    values = fr.values
    for n, err in zip(fr.space.names, fr.stderr):
        lo, hi = rec["bounds"][n]
        flag = " (at bound)" if n in fr.at_bound else ""
        unit = PARAMETERS[base_name(n)].unit if base_name(n) in PARAMETERS else "1"
        r = ident[n]
        lines.append(
            f"| {n} | {unit} | {_fmt(rec['start'][n])} | {_fmt(values[n])}{flag} | "
            f"{_fmt(_clean(float(err)), '.2g')} | {_fmt(r['range'][0])}..{_fmt(r['range'][1])} | "
            f"{'yes' if r['identifiable'] else 'no: ' + r['reason']} | {lo:g}..{hi:g} |"
        )
    return [*lines, "", f"Identifiable: {rec['identifiability']['rule']}."]


def _landmark_table(fr: FitResult, rec: dict) -> list[str]:
    """fit.md's table of the measured landmarks against the fit's and the preset's."""
    lines = [
        "",
        f"Measured landmarks: on the {_cutoff(fr)} curves, medians over the stances that "
        f"have them (none where fewer than {MIN_LANDMARK_SHARE:.0%} do).",
        "",
        "| landmark | measured | stances with it | fit | error | preset |",
        "|---|---|---|---|---|---|",
    ]
    for key, row in rec["peaks"].items():
        lines.append(
            f"| {key} | {_fmt(row['measured'])} | {row['measured_n']} of "
            f"{fr.stances.n_steps} | {_fmt(row['model'])} | "
            f"{_fmt(row['error'])} | {_fmt(rec['peaks_preset'][key]['model'])} |"
        )
    return lines


def fit_markdown(fr: FitResult) -> str:
    """The short report, ``fit.md``."""
    rec = fit_record(fr)
    st = rec["starts"]
    lines = [
        f"# {fr.model} fit to {', '.join(s for tf in fr.trials for s in tf.stances.sources)}",
        "",
        f"Runner {fr.stances.mass_kg:g} kg; touchdown law: {fr.touchdown}; priors: "
        f"{'none' if fr.priors is None else f'{fr.priors.weight_bw:g} BW a prior SD'}. "
        f"RMSE over every trial: **{fr.rmse_bw:.3f} BW** (preset {fr.rmse_bw_start:.3f} BW); "
        f"{fr.n_sims} stances in {fr.wall_s:.1f} s.",
        f"Starts: {st['requested']} requested, {st['tried']} tried, {st['converged']} "
        f"converged, {len(st['failed'])} failed"
        + "".join(f"; start {f['start']}: {f['reason']}" for f in st["failed"])
        + ".",
        "",
        "| trial | steps | stance (ms) | aerial (ms) | RMSE (BW) | preset RMSE (BW) |",
        "|---|---|---|---|---|---|",
    ]
    for tf in fr.trials:
        aerial = "–" if tf.aerial_s is None else f"{tf.aerial_s * 1e3:.0f}"
        lines.append(
            f"| {tf.label} | {tf.stances.n_steps} | {tf.stances.mean_stance_s * 1e3:.0f} | "
            f"{aerial} | {tf.rmse_bw:.3f} | {tf.rmse_bw_start:.3f} |"
        )
    lines += _parameter_table(fr, rec)
    lines += _landmark_table(fr, rec)
    lines += [
        "",
        f"Standard errors are from the data rows of the Jacobian at the fit (condition "
        f"number {fr.condition:.2g}); the residuals of one curve are correlated, so they "
        "are lower bounds. The passive model has no push-off and its GRF need not return "
        "to zero (docs/fitting.md).",
        "",
        f"Rerun: `{rec['command']}` (or `grf-mujoco simulate --params params.json`); each "
        "trial's own command is in fit.json's `trials`.",
        "",
    ]
    return "\n".join(lines)
