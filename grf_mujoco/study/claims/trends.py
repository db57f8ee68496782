"""The model's speed trends against published measured trends of running (context, not a claim).

Claims 1-3 test what Andrade et al. (2015) say their 5-DOF speed series
does.  This module sets the same rows beside what running does, as the
project's literature notes (docs/references.md) record it:

* Keller et al. (1996), Clin Biomech 11:253-259: the active (thrust) peak
  rises about linearly with speed, to about 2.5 BW at 6 m/s, then levels
  off; loading rate 8-30 BW/s;
* Munro, Miller & Fuglevand (1987), J Biomech 20:147-155: over 2.5-5.5 m/s,
  impact peak, loading rate and the thrust maximum (active peak) all
  increase with speed, and stance time decreases (p < 0.001);
* Cavanagh & Lafortune (1980), J Biomech 13:397, rearfoot strikers at
  4.5 m/s (:data:`grf_mujoco.study.measured.CAVANAGH_LAFORTUNE_1980`).

:func:`speed_trends` gives, per engine, sole and landmark, the model's change
per m/s over the speed series and a verdict against the measured sign
(:data:`RULE`); :func:`at_speed` reads a landmark at one speed (linear
interpolation between the neighbouring speeds of the series);
:func:`centripetal` says why the 5-DOF model moves as it does;
:mod:`.trends_report` writes the section of ``reproduce_claims.md``.
Every model number comes from the rows; nothing here simulates.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from grf_mujoco.params import KMH, G
from grf_mujoco.study.claims.speed import cut_off
from grf_mujoco.study.claims.verdicts import PeakRow, num, soles_of, speed_series
from grf_mujoco.study.measured import CAVANAGH_LAFORTUNE_1980 as CL

MEASURED_WAY = "moves the measured way"
AGAINST = "moves against the measured trend"
NOT_COMPARABLE = "cannot be compared"

KELLER = "Keller et al. (1996), Clin Biomech 11:253–259"
MUNRO = "Munro, Miller & Fuglevand (1987), J Biomech 20:147–155"
CAVANAGH = "Cavanagh & Lafortune (1980), J Biomech 13:397"
#: Keller et al. (1996): the loading rate's range, BW/s
KELLER_LOADING_RATE_BW_S = (8.0, 30.0)


@dataclass(frozen=True)
class Landmark:
    """A metric of the rows, how it is shown, and the sign of its measured change with speed."""

    metric: str
    label: str
    unit: str
    measured_sign: int  # +1 rises with speed, -1 falls
    measured: str  # the measured trend in words, with its sources
    scale: float = 1.0  # shown value = metric · scale
    digits: int = 3

    def show(self, v: float | None) -> str:
        return "none" if v is None else f"{v * self.scale:.{self.digits}f}"


LANDMARKS = (
    Landmark("impact_peak_bw", "impact peak", "BW", +1, "rises (Munro et al. 1987)"),
    Landmark(
        "loading_rate_bw_s",
        "loading rate",
        "BW/s",
        +1,
        "rises (Munro et al. 1987); 8–30 BW/s (Keller et al. 1996)",
        digits=1,
    ),
    Landmark(
        "active_peak_bw",
        "active peak",
        "BW",
        +1,
        "rises (Munro et al. 1987; Keller et al. 1996: about linearly, to about 2.5 BW at "
        "6 m/s, then levels off)",
    ),
    Landmark(
        "stance_end_t_s", "stance", "ms", -1, "shortens (Munro et al. 1987)", scale=1e3, digits=1
    ),
)
BY_METRIC = {lm.metric: lm for lm in LANDMARKS}

RULE = (
    "the sign of the model's change from the lowest to the highest speed of the series "
    "against the measured sign: the same sign → **" + MEASURED_WAY + "**, the opposite "
    "sign or no change → **" + AGAINST + "**; a landmark absent at the lowest speed, fewer "
    "than two speeds, or a stance cut off by t_max at both ends → **"
    + NOT_COMPARABLE
    + "**. A peak present at the lowest speed and absent at the highest counts as fallen "
    "(as in claim 2), unless that run stops at t_max inside the stance (cannot be "
    "compared); a stance cut off by t_max counts as ≥ t_max (as in claim 3)"
)


@dataclass(frozen=True)
class Trend:
    """One landmark of one engine's and sole's speed series, lowest to highest speed.

    Attributes:
      speeds_kmh, values: the series (values None where undefined; stances in s).
      change_per_ms: (last present value − first) / (its speed − the first's), in the
        metric's unit per m/s; None with fewer than two present values or a cut-off stance.
      vanishes_kmh: the speed from which the landmark is absent up to the highest speed.
      sign: the sign of the change from the lowest to the highest speed (None: unknown).
      verdict: :data:`MEASURED_WAY`, :data:`AGAINST` or :data:`NOT_COMPARABLE`.
      note: why it cannot be compared, or how cut-off stances were read.
    """

    engine: str
    sole: str
    landmark: Landmark
    speeds_kmh: tuple[float, ...]
    values: tuple[float | None, ...]
    change_per_ms: float | None
    vanishes_kmh: float | None
    sign: int | None
    verdict: str
    note: str = ""


def _sign(x: float) -> int:
    return (x > 0) - (x < 0)


def _verdict(sign: int | None, measured: int) -> str:
    if sign is None:
        return NOT_COMPARABLE
    return MEASURED_WAY if sign == measured else AGAINST


def _stance_sign(
    series: Sequence[PeakRow], values: Sequence[float | None]
) -> tuple[int | None, str]:
    """The stance's change lowest -> highest speed, its sign; cut-off stances read as ≥ t_max."""
    a, b = values[0], values[-1]
    if a is None or b is None:
        return None, "a stance end is undefined"
    cut_a, cut_b = cut_off(series[0]), cut_off(series[-1])
    if cut_a and cut_b:
        return None, "the stance is cut off by t_max at the lowest and the highest speed"
    if cut_b:
        return +1, "the stance at the highest speed is cut off by t_max (≥ t_max)"
    if cut_a:
        t_max = num(series[0].get("t_max_s"))
        assert t_max is not None  # cut_off(series[0]) read it
        if b < t_max - 1e-9:
            return -1, "the stance at the lowest speed is cut off by t_max (≥ t_max)"
        return None, "the stance at the lowest speed is cut off by t_max and the highest reaches it"
    return _sign(b - a), ""


def _speed(r: PeakRow) -> float:
    """A speed series row's speed (km/h): every one has it (:func:`speed_series` sorts by it)."""
    speed = num(r["speed_kmh"])
    if speed is None:
        raise ValueError(f"a speed series row without a speed: {r}")
    return speed


def trend(rows: Sequence[PeakRow], engine: str, sole: str, landmark: Landmark) -> Trend:
    """The model's trend of one landmark over an engine's and sole's speed series (:data:`RULE`)."""
    series = speed_series(rows, engine, sole)
    speeds = tuple(_speed(r) for r in series)
    values = tuple(num(r.get(landmark.metric)) for r in series)
    kw: dict[str, Any] = dict(
        engine=engine, sole=sole, landmark=landmark, speeds_kmh=speeds, values=values
    )
    if len(series) < 2:
        return Trend(
            **kw,
            change_per_ms=None,
            vanishes_kmh=None,
            sign=None,
            verdict=NOT_COMPARABLE,
            note="fewer than two speeds",
        )
    first, last = values[0], values[-1]
    if first is None:
        return Trend(
            **kw,
            change_per_ms=None,
            vanishes_kmh=None,
            sign=None,
            verdict=NOT_COMPARABLE,
            note=f"no {landmark.label} at the lowest speed ({speeds[0]:g} km/h)",
        )
    if last is None and cut_off(series[-1]):
        return Trend(
            **kw,
            change_per_ms=None,
            vanishes_kmh=None,
            sign=None,
            verdict=NOT_COMPARABLE,
            note=f"no {landmark.label} at {speeds[-1]:g} km/h, whose run stops at t_max "
            "inside the stance",
        )
    present = [(v, x) for v, x in zip(speeds, values) if x is not None]
    vanishes = None
    if last is None:
        first_gap = max(i for i, x in enumerate(values) if x is not None) + 1
        vanishes = speeds[first_gap]
    note = ""
    if landmark.metric == "stance_end_t_s":
        sign, note = _stance_sign(series, values)
        cut = any(cut_off(r) for r in series)
    else:
        sign = -1 if last is None else _sign(last - first)  # None: it vanishes
        cut = False
    change = None
    if len(present) >= 2 and not cut:
        (v0, x0), (v1, x1) = present[0], present[-1]
        change = (x1 - x0) / ((v1 - v0) * KMH)
    return Trend(
        **kw,
        change_per_ms=change,
        vanishes_kmh=vanishes,
        sign=sign,
        verdict=_verdict(sign, landmark.measured_sign),
        note=note,
    )


def speed_trends(rows: Sequence[PeakRow], engine: str) -> dict[str, list[Trend]]:
    """sole -> the trend of each of :data:`LANDMARKS` over that sole's speed series."""
    return {
        sole: [trend(rows, engine, sole, lm) for lm in LANDMARKS]
        for sole in soles_of(rows, engine)
        if speed_series(rows, engine, sole)
    }


@dataclass(frozen=True)
class AtSpeed:
    """A landmark read at one speed from the speed series.

    ``value`` None when it cannot be read (``how`` says why); ``how`` names the
    row or the two rows interpolated between.
    """

    value: float | None
    how: str


def at_speed(series: Sequence[PeakRow], metric: str, speed_kmh: float) -> AtSpeed:
    """``metric`` at ``speed_kmh``: the series' row at that speed, else linear between neighbours.

    Not read (None) outside the series, or where a neighbour lacks the metric
    or its stance is cut off by t_max.
    """
    pts = [(float(r["speed_kmh"]), r) for r in series]  # a speed series: always set
    exact = [r for v, r in pts if abs(v - speed_kmh) < 1e-9]
    if exact:
        x = num(exact[0].get(metric))
        return AtSpeed(
            x, f"the run at {speed_kmh:g} km/h" if x is not None else f"none at {speed_kmh:g} km/h"
        )
    lo = [(v, r) for v, r in pts if v < speed_kmh]
    hi = [(v, r) for v, r in pts if v > speed_kmh]
    if not lo or not hi:
        span = f"{pts[0][0]:g}–{pts[-1][0]:g} km/h" if pts else "empty"
        return AtSpeed(None, f"{speed_kmh:g} km/h is outside the series ({span}); not extrapolated")
    (va, ra), (vb, rb) = lo[-1], hi[0]
    xa, xb = num(ra.get(metric)), num(rb.get(metric))
    between = f"{va:g} and {vb:g} km/h"
    if xa is None or xb is None:
        which = " and ".join(f"{v:g} km/h" for v, x in ((va, xa), (vb, xb)) if x is None)
        return AtSpeed(None, f"none at {which}: not interpolated between {between}")
    if metric == "stance_end_t_s" and (cut_off(ra) or cut_off(rb)):
        return AtSpeed(None, f"a stance cut off by t_max: not interpolated between {between}")
    w = (speed_kmh - va) / (vb - va)
    return AtSpeed(xa + w * (xb - xa), f"interpolated linearly between {between}")


#: the landmarks compared with Cavanagh & Lafortune (1980): metric, label, their mean ± SD,
#: the row's value times ``scale`` in the measured unit
CL_LANDMARKS = (
    ("impact_peak_bw", "impact peak (BW)", CL.impact_peak_bw, 1.0, 3),
    ("impact_peak_t_s", "impact peak time (ms)", CL.impact_peak_t_ms, 1e3, 1),
    ("active_peak_bw", "active peak (BW)", CL.active_peak_bw, 1.0, 3),
    ("stance_end_t_s", "stance / contact (ms)", CL.contact_time_ms, 1e3, 1),
)


@dataclass(frozen=True)
class Centripetal:
    """The hip's centripetal acceleration at one speed of the series."""

    speed_kmh: float
    v0_ms: float
    omega0_deg_s: float | None  # the row's ω0
    accel_ms2: float  # v0² / R3
    g: float = G

    @property
    def in_g(self) -> float:
        return self.accel_ms2 / self.g


def centripetal(series: Sequence[PeakRow], r3: float, g: float = G) -> list[Centripetal]:
    """v0 and v0²/R3 at each speed of ``series`` (with the row's ω0, which is −v0/R3)."""
    out = []
    for r in series:
        speed_kmh = float(r["speed_kmh"])  # a speed series: always set
        v = speed_kmh * KMH
        out.append(Centripetal(speed_kmh, v, num(r.get("omega0_deg_s")), v * v / r3, g))
    return out
