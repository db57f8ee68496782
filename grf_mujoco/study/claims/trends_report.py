"""The speed-trends section of ``reproduce_claims.md``: the model's trends beside measured
running (:mod:`.trends` computes them; this writes them)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from grf_mujoco.params import KMH, G
from grf_mujoco.study.claims.trends import (
    CAVANAGH,
    CL_LANDMARKS,
    KELLER,
    KELLER_LOADING_RATE_BW_S,
    MUNRO,
    RULE,
    Trend,
    at_speed,
    centripetal,
    speed_trends,
)
from grf_mujoco.study.claims.verdicts import PeakRow, num, select, speed_series
from grf_mujoco.study.measured import CAVANAGH_LAFORTUNE_1980 as CL


def _change_text(t: Trend) -> str:
    lm = t.landmark
    parts = []
    if t.change_per_ms is not None:
        present = [v for v, x in zip(t.speeds_kmh, t.values) if x is not None]
        span = (
            ""
            if t.vanishes_kmh is None
            else f" ({present[0] * KMH:.2f}–{present[-1] * KMH:.2f} m/s)"
        )
        parts.append(f"{t.change_per_ms * lm.scale:+.{lm.digits}f} {lm.unit} per m/s{span}")
    if t.vanishes_kmh is not None:
        parts.append(f"vanishes at {t.vanishes_kmh * KMH:.2f} m/s ({t.vanishes_kmh:g} km/h)")
    if not parts:
        parts.append("–")
    return ", ".join(parts)


def _values_text(t: Trend) -> str:
    lm = t.landmark
    if not t.values:
        return "–"
    return (
        f"{lm.show(t.values[0])} at {t.speeds_kmh[0] * KMH:.2f} m/s → "
        f"{lm.show(t.values[-1])} at {t.speeds_kmh[-1] * KMH:.2f} m/s"
    )


def _trend_table(trends: Mapping[str, Sequence[Trend]]) -> list[str]:
    lines = [
        "| sole | landmark | measured | model, lowest → highest speed | model's change | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for sole, ts in trends.items():
        for t in ts:
            note = f" ({t.note})" if t.note else ""
            lines.append(
                f"| {sole} | {t.landmark.label} ({t.landmark.unit}) | "
                f"{t.landmark.measured} | {_values_text(t)} | {_change_text(t)} | "
                f"**{t.verdict}**{note} |"
            )
    return lines


def _loading_rate_line(rows: Sequence[PeakRow], engine: str, soles: Sequence[str]) -> list[str]:
    lo, hi = KELLER_LOADING_RATE_BW_S
    parts = []
    for sole in soles:
        xs = [
            x
            for x in (num(r.get("loading_rate_bw_s")) for r in speed_series(rows, engine, sole))
            if x is not None
        ]
        if not xs:
            parts.append(f"{sole}: none")
            continue
        where = "within" if lo <= min(xs) and max(xs) <= hi else "outside"
        parts.append(
            f"{sole}: {min(xs):.1f}–{max(xs):.1f} BW/s, {where} {lo:g}–{hi:g} BW/s"
            + (f" ({min(xs) / hi:.1f}–{max(xs) / hi:.1f} times its top)" if min(xs) > hi else "")
        )
    return [
        f"Loading rate over the series (`loading_rate_bw_s`: the mean slope over 20–80 % of "
        f"the rise to the impact peak, model-spec.md) against Keller et al. (1996)'s "
        f"{lo:g}–{hi:g} BW/s: " + "; ".join(parts) + ". The project's notes do not restate "
        "Keller's definition of the loading rate: a comparison of magnitude only."
    ]


def _cl_table(rows: Sequence[PeakRow], engine: str, soles: Sequence[str]) -> list[str]:
    speed = round(CL.speed_kmh, 6)
    lines = [
        f"| sole | landmark | measured, mean ± SD | model at {speed:g} km/h | read as "
        f"| direct run at {speed:g} km/h (`compare` row, context) | within mean ± SD "
        "| (model − mean) / SD |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for sole in soles:
        series = speed_series(rows, engine, sole)
        direct = [
            r
            for r in select(rows, engine=engine, model="5dof", sole=sole, series="compare")
            if (v := num(r.get("speed_kmh"))) is not None and abs(v - speed) < 1e-6
        ]
        for metric, label, ref, scale, digits in CL_LANDMARKS:
            got = at_speed(series, metric, speed)
            d = num(direct[0].get(metric)) if direct else None
            d_text = "–" if not direct else ("none" if d is None else f"{d * scale:.{digits}f}")
            ref_text = f"{ref.mean:g}" + ("" if ref.sd is None else f" ± {ref.sd:g}")
            if got.value is None:
                lines.append(
                    f"| {sole} | {label} | {ref_text} | none | {got.how} | {d_text} | – | – |"
                )
                continue
            x = got.value * scale
            if ref.sd is None:
                within, z = "– (no SD given)", f"{x - ref.mean:+.{digits}f} ms from the mean"
            else:
                within = "yes" if abs(x - ref.mean) <= ref.sd else "no"
                z = f"{(x - ref.mean) / ref.sd:+.1f}"
            lines.append(
                f"| {sole} | {label} | {ref_text} | {x:.{digits}f} | {got.how} | {d_text} "
                f"| {within} | {z} |"
            )
    return lines


def _why(
    rows: Sequence[PeakRow],
    engine: str,
    trends: Mapping[str, Sequence[Trend]],
    r3: float,
    g: float,
    preset: str | None,
) -> list[str]:
    soles = list(trends)
    if not soles:
        return []
    series = speed_series(rows, engine, soles[0])
    cs = centripetal(series, r3, g)
    v_g = math.sqrt(g * r3)
    above = [c for c in cs if c.accel_ms2 > g]
    omegas = ", ".join(
        f"{c.omega0_deg_s:.1f}" if c.omega0_deg_s is not None else "none" for c in cs
    )
    accels = ", ".join(f"{c.accel_ms2:.2f}" for c in cs)
    ratios = ", ".join(f"{c.in_g:.2f}" for c in cs)
    speeds = ", ".join(f"{c.speed_kmh:g}" for c in cs)
    preset_text = f", preset `{preset}`" if preset else ""
    act, signs = _active_changes(trends)
    above_text = f"from {above[0].speed_kmh:g} km/h up" if above else "at no speed of the series"
    text = (
        f"Why: in the 5-DOF model the running speed enters only through the leg's angular "
        f"velocity at touchdown, ω0 = −v0/R3 (R3 = {r3:g} m{preset_text}; ω0 = {omegas} °/s "
        f"at {speeds} km/h). The hip (m3) then swings about the ankle hinge on a circle of "
        f"radius R3, and its centripetal acceleration v0²/R3 = {accels} m/s² ({ratios} g) exceeds "
        f"g = {g:g} m/s² above √(g·R3) = {v_g:.2f} m/s ({v_g / KMH:.1f} km/h), i.e. "
        f"{above_text}: gravity alone no longer holds the body on that circle, and the leg "
        f"unloads"
    )
    if all(x == -1 for x in signs):
        text += (
            f", so the active peak falls with speed ({'; '.join(act)}) while measured "
            f"active peaks rise (Munro et al. 1987; Keller et al. 1996, to about 2.5 BW "
            f"at 6 m/s)."
        )
    elif any(x is not None and x >= 0 for x in signs):
        text += (
            f"; yet in these rows the active peak does not fall at every sole ({'; '.join(act)})."
        )
    else:
        text += (
            f"; these rows cannot tell whether the active peak falls ({'; '.join(act)}; "
            "see the table)."
        )
    return [text + _FLIGHT_LAW]


#: how the package does what the model's fixed touchdown cannot (closes the "why")
_FLIGHT_LAW = (
    " In real running the touchdown velocities and the leg stiffness also change with "
    "speed. The package's fit has a flight touchdown law (`grf_mujoco.fit.touchdown`, "
    '`touchdown="flight"`, the fit\'s default; docs/fitting.md) in which each '
    "trial's touchdown velocities follow its "
    "measured aerial time: that is the documented option for a speed-dependent "
    "touchdown (no fit is run here)."
)


def _active_changes(trends: Mapping[str, Sequence[Trend]]) -> tuple[list[str], list]:
    """Per sole: the active peak's change over the series in words, and its sign."""
    act, signs = [], []
    for sole in trends:
        t = next(t for t in trends[sole] if t.landmark.metric == "active_peak_bw")
        first = f"{t.landmark.show(t.values[0])} BW at {t.speeds_kmh[0]:g} km/h"
        if t.vanishes_kmh is not None:
            act.append(f"{sole}: {first}, absent from {t.vanishes_kmh:g} km/h up")
        else:
            last = f"{t.landmark.show(t.values[-1])} BW at {t.speeds_kmh[-1]:g} km/h"
            act.append(f"{sole}: {first} → {last}")
        signs.append(t.sign)
    return act, signs


def trends_markdown(
    rows: Sequence[PeakRow],
    engines: Sequence[str],
    *,
    r3: float,
    g: float = G,
    engine_labels: Mapping[str, str] | None = None,
    preset: str | None = None,
    why_engine: str = "mujoco",
) -> list[str]:
    """The section of ``reproduce_claims.md``: the speed trends against measured running.

    ``r3``, ``g``: the preset's R3 (m) and g (m/s²), for v0²/R3; the "why" paragraph is
    written for ``why_engine`` (the consistent mechanics), when it is among ``engines``.
    """
    labels = dict(engine_labels or {})
    out = [
        "",
        "## The model's speed trends against measured running (context; not one of the "
        "paper's claims)",
        "",
        "Measured (docs/references.md):",
        "",
        f"- {KELLER}: the active (thrust) peak rises about linearly with speed, to about "
        "2.5 BW at 6 m/s, then levels off; loading rate 8–30 BW/s.",
        f"- {MUNRO}: over 2.5–5.5 m/s, impact peak, loading rate and the thrust maximum "
        "(active peak) all increase with speed, and stance time decreases (p < 0.001).",
        f"- {CAVANAGH}: at {CL.speed_ms:g} m/s, rearfoot strikers: impact peak "
        f"{CL.impact_peak_bw.mean:g} ± {CL.impact_peak_bw.sd:g} BW at "
        f"{CL.impact_peak_t_ms.mean:g} ms; active peak {CL.active_peak_bw.mean:g} ± "
        f"{CL.active_peak_bw.sd:g} BW; contact {CL.contact_time_ms.mean:g} ± "
        f"{CL.contact_time_ms.sd:g} ms.",
        "",
        f"Verdict per landmark: {RULE}. The model's change is (value at the highest speed "
        "where the landmark is present − value at the lowest) / (their speed difference), "
        "from the 5-DOF speed series (`speed` rows of `reproduce_metrics.csv`); the measured "
        "trends hold over 2.5–5.5 m/s (Munro) and up to 6 m/s (Keller), the verdicts compare "
        "signs only.",
    ]
    for e in engines:
        trends = speed_trends(rows, e)
        out += ["", f"### {labels.get(e, e)}", ""]
        if not trends:
            out += ["No 5-DOF speed series in the rows."]
            continue
        soles = list(trends)
        out += _trend_table(trends) + [""]
        out += _loading_rate_line(rows, e, soles) + [""]
        out += [
            f"At {CL.speed_ms:g} m/s ({round(CL.speed_kmh, 6):g} km/h) against {CAVANAGH}, "
            "rearfoot strikers; the model's value read from the speed series (linear "
            "between the neighbouring speeds where the series lacks 16.2 km/h; not "
            "interpolated where a neighbour lacks the landmark):",
            "",
        ]
        out += _cl_table(rows, e, soles)
        if e == why_engine:
            out += [""] + _why(rows, e, trends, r3, g, preset)
    return out
