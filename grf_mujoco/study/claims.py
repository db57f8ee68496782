"""The seed paper's six claims, tested on a table of GRF metrics.

Andrade, Zanetti & Ghoneim (2015) state, from their Figures 3 and 4:

1. the impact (first) peak rises with running speed;
2. the active (second) peak falls with speed (it "tends to disappear");
3. the stance shortens with speed;
4. the soft sole's impact peak is about 0.5 BW below the hard sole's;
5. ka and kk, within the tested ranges, change the GRF little;
6. the 5-DOF model has a bigger impact peak and a smaller active peak than
   the 4-DOF model ("for all the simulations").

:func:`evaluate_claims` turns each into a numerical test on rows of metrics
(the reproduction's table, :mod:`grf_mujoco.study.reproduce`) and returns a
:class:`ClaimVerdict` with the numbers behind it; :func:`claims_markdown`
writes the report.  Nothing here simulates: the verdicts are functions of the
table, so a test can feed constructed numbers and watch each verdict flip.

Rows are mappings with the keys ``engine``, ``model`` (``"4dof"`` /
``"5dof"``), ``sole``, ``series`` (``"ka"``, ``"kk"``, ``"speed"`` or
``"4dof"``; other series are ignored), ``ka``, ``kk``, ``speed_kmh`` and the
metric names of ``metrics.json`` (``impact_peak_bw``, ``active_peak_bw``,
``stance_end_t_s``, ...), None where a metric is undefined.

Undefined metrics are part of the verdicts, never silently dropped; each rule
says what an absent peak means in its docstring and in the report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

HOLDS = "holds"
FAILS = "does not hold"
UNTESTABLE = "not testable"

#: claim 4: "about 0.5 BW" read as 0.5 ± 0.25 BW, i.e. 0.5 BW to the nearest half BW
SOLE_DIFFERENCE_BW = 0.5
SOLE_TOLERANCE_BW = 0.25
#: claim 5: "little" = the peak moves by at most this over a tested range.  It is
#: a quarter of the between-runner SD of measured peaks (0.3-0.4 BW, Cavanagh &
#: Lafortune 1980) and ~4 % of a 2.5 BW peak.
LITTLE_BW = 0.1

CLAIMS: dict[int, str] = {
    1: "The impact (first) peak rises with running speed.",
    2: "The active (second) peak falls with running speed.",
    3: "The stance shortens with running speed.",
    4: "The soft sole's impact peak is about 0.5 BW below the hard sole's.",
    5: "Ankle and knee stiffness (ka, kk), within the tested ranges, change the peaks little.",
    6: "The 5-DOF model has a bigger impact peak and a smaller active peak than the 4-DOF model.",
}

PeakRow = Mapping[str, Any]


@dataclass(frozen=True)
class ClaimVerdict:
    """One claim tested on one engine's curves.

    Attributes:
      number: 1..6.
      claim: the paper's claim, in words.
      criterion: the numerical test applied.
      verdict: :data:`HOLDS`, :data:`FAILS` or :data:`UNTESTABLE` (the numbers
        needed are missing, e.g. fewer than two speeds).
      evidence: Markdown lines (a table) with the numbers.
      reasons: why it does not hold, and how absent metrics were treated.
      per_sole: sole -> that sole's verdict, where the test is per sole.
    """

    number: int
    claim: str
    criterion: str
    verdict: str
    evidence: list[str] = field(default_factory=list)
    reasons: list[str] = field(default_factory=list)
    per_sole: dict[str, str] = field(default_factory=dict)


def combine(verdicts: Iterable[str]) -> str:
    """All hold -> holds; any fails -> does not hold; else not testable."""
    verdicts = list(verdicts)
    if not verdicts:
        return UNTESTABLE
    if FAILS in verdicts:
        return FAILS
    if UNTESTABLE in verdicts:
        return UNTESTABLE
    return HOLDS


def _num(v: Any) -> float | None:
    """A metric as float, or None when undefined (None, '', NaN)."""
    if v is None or v == "":
        return None
    x = float(v)
    return x if math.isfinite(x) else None


def _fmt(v: Any, digits: int = 3) -> str:
    x = _num(v) if not isinstance(v, str) else v
    if x is None:
        return "none"
    if isinstance(x, str):
        return x
    return f"{x:.{digits}f}"


def _ms(v: Any) -> str:
    x = _num(v)
    return "none" if x is None else f"{x * 1e3:.1f}"


def _select(rows: Sequence[PeakRow], **want: Any) -> list[PeakRow]:
    return [r for r in rows if all(r.get(k) == v for k, v in want.items())]


def _speed_series(rows: Sequence[PeakRow], engine: str, sole: str) -> list[PeakRow]:
    got = _select(rows, engine=engine, model="5dof", sole=sole, series="speed")
    return sorted(got, key=lambda r: _num(r["speed_kmh"]))


def _four_dof(rows: Sequence[PeakRow], engine: str, sole: str) -> PeakRow | None:
    """The 4-DOF row of a sole: the same engine's if there is one, else any engine's.

    The 4-DOF model does not depend on the engine's reading of the 5-DOF
    equations (both reduce to it at θ = 0), so one 4-DOF curve serves all.
    """
    same = _select(rows, engine=engine, model="4dof", sole=sole)
    if same:
        return same[0]
    anyeng = _select(rows, model="4dof", sole=sole)
    return anyeng[0] if anyeng else None


def _soles(rows: Sequence[PeakRow], engine: str) -> list[str]:
    return list(dict.fromkeys(r["sole"] for r in rows if r.get("engine") == engine
                              and r.get("model") == "5dof"))


def _strictly(values: Sequence[float], rising: bool) -> bool:
    pairs = zip(values, values[1:])
    return all((b > a) if rising else (b < a) for a, b in pairs)


# ---- the six tests --------------------------------------------------------------


def claim_impact_rises(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 1: 5-DOF impact peak strictly rising from each tested speed to the next.

    A speed without an impact peak makes the claim fail: a rising peak
    cannot be missing.  Fewer than two speeds: not testable.
    """
    crit = "impact_peak_bw of the 5-DOF speed series strictly increases with speed, for each sole"
    per_sole, reasons, table = {}, [], {}
    for sole in _soles(rows, engine):
        series = _speed_series(rows, engine, sole)
        table[sole] = series
        values = [_num(r["impact_peak_bw"]) for r in series]
        if len(series) < 2:
            per_sole[sole] = UNTESTABLE
            reasons.append(f"{sole}: fewer than two speeds")
        elif None in values:
            missing = [_fmt(r["speed_kmh"], 1) for r, v in zip(series, values) if v is None]
            per_sole[sole] = FAILS
            reasons.append(f"{sole}: no impact peak at {', '.join(missing)} km/h")
        elif _strictly(values, rising=True):
            per_sole[sole] = HOLDS
        else:
            per_sole[sole] = FAILS
            reasons.append(f"{sole}: not increasing ({_steps(series, values)})")
    return ClaimVerdict(1, CLAIMS[1], crit, combine(per_sole.values()),
                        _series_table(table, "impact_peak_bw", "impact peak (BW)"), reasons, per_sole)


def claim_active_falls(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 2: the 5-DOF active peak falls with speed.

    The paper says the active peak "tends to disappear while the speed
    increases", so an active peak that vanishes counts as having fallen,
    provided it stays absent at every higher speed.  The peaks present must
    strictly decrease.  Absent at a speed and present again at a higher one:
    does not hold.  Absent at every speed, or fewer than two speeds: not
    testable.
    """
    crit = ("active_peak_bw of the 5-DOF speed series strictly decreases with speed, for each "
            "sole; an absent active peak counts as fallen if it stays absent at all higher speeds")
    per_sole, reasons, table = {}, [], {}
    for sole in _soles(rows, engine):
        series = _speed_series(rows, engine, sole)
        table[sole] = series
        values = [_num(r["active_peak_bw"]) for r in series]
        present = [v for v in values if v is not None]
        first_gap = next((i for i, v in enumerate(values) if v is None), None)
        if len(series) < 2:
            per_sole[sole], why = UNTESTABLE, "fewer than two speeds"
        elif not present:
            per_sole[sole], why = UNTESTABLE, "no active peak at any speed"
        elif first_gap is not None and any(v is not None for v in values[first_gap:]):
            back = next(r for r, v in zip(series[first_gap:], values[first_gap:]) if v is not None)
            per_sole[sole] = FAILS
            why = (f"the active peak vanishes at {_fmt(series[first_gap]['speed_kmh'], 1)} km/h "
                   f"and is back at {_fmt(back['speed_kmh'], 1)} km/h")
        elif _strictly(present, rising=False):
            per_sole[sole] = HOLDS
            why = (None if first_gap is None else
                   f"the active peak is absent from {_fmt(series[first_gap]['speed_kmh'], 1)} km/h "
                   "up (counted as fallen)")
        else:
            kept = [(r, v) for r, v in zip(series, values) if v is not None]
            per_sole[sole] = FAILS
            why = f"not decreasing ({_steps([r for r, _ in kept], [v for _, v in kept])})"
        if why:
            reasons.append(f"{sole}: {why}")
    return ClaimVerdict(2, CLAIMS[2], crit, combine(per_sole.values()),
                        _series_table(table, "active_peak_bw", "active peak (BW)"), reasons, per_sole)


def _cut_off(r: PeakRow) -> bool:
    """True when the run ended at t_max with the GRF still falling: stance ≥ t_max.

    Needs the row's ``t_max_s``; without it a stance end is taken as exact.
    """
    t_max, end = _num(r.get("t_max_s")), _num(r.get("stance_end_t_s"))
    return (t_max is not None and end is not None and _num(r.get("liftoff_t_s")) is None
            and end >= t_max - 1e-9)


def claim_stance_shortens(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 3: the 5-DOF stance end (liftoff, else the end of the stance wave) strictly decreases.

    A stance cut off by t_max (the GRF still falling there) is only known to
    last at least t_max: from a cut-off stance to a shorter complete one is a
    decrease; from a complete stance to a cut-off one is not; two cut-off
    stances in a row cannot be ordered (not testable: run longer).  An
    undefined stance end (only possible in a hand-made table) makes that sole
    not testable.
    """
    crit = ("stance_end_t_s (liftoff, else the GRF minimum ending the stance wave; model-spec.md) "
            "of the 5-DOF speed series strictly decreases with speed, for each sole; a stance cut "
            "off at t_max counts as ≥ t_max")
    per_sole, reasons, table = {}, [], {}
    for sole in _soles(rows, engine):
        series = _speed_series(rows, engine, sole)
        table[sole] = series
        values = [_num(r["stance_end_t_s"]) for r in series]
        if len(series) < 2 or None in values:
            per_sole[sole] = UNTESTABLE
            reasons.append(f"{sole}: " + ("fewer than two speeds" if len(series) < 2
                                          else "a stance end is undefined"))
            continue
        cut = [_cut_off(r) for r in series]
        steps = []
        for i in range(len(series) - 1):
            a, b = values[i], values[i + 1]
            if cut[i] and cut[i + 1]:
                steps.append(UNTESTABLE)
            elif cut[i + 1]:
                steps.append(FAILS)  # b ≥ t_max ≥ a
            elif cut[i]:
                # a ≥ t_max: a decrease if b < t_max, unknown if b reaches t_max itself
                steps.append(HOLDS if b < _num(series[i]["t_max_s"]) - 1e-9 else UNTESTABLE)
            else:
                steps.append(HOLDS if b < a else FAILS)
        per_sole[sole] = combine(steps)
        if any(cut):
            reasons.append(f"{sole}: stance cut off by t_max (≥ {_ms(series[0].get('t_max_s'))} ms) "
                           "at " + ", ".join(f"{_fmt(r['speed_kmh'], 1)} km/h"
                                             for r, c in zip(series, cut) if c))
        if per_sole[sole] == FAILS:
            reasons.append(f"{sole}: not decreasing ({_steps(series, values, ms=True)})")
        elif per_sole[sole] == UNTESTABLE:
            reasons.append(f"{sole}: consecutive cut-off stances cannot be ordered; run with a "
                           "longer t_max")
    return ClaimVerdict(3, CLAIMS[3], crit, combine(per_sole.values()),
                        _series_table(table, "stance_end_t_s", "stance end (ms)", ms=True),
                        reasons, per_sole)


def _case_key(r: PeakRow) -> tuple:
    return (r.get("series"), _num(r.get("ka")), _num(r.get("kk")), _num(r.get("speed_kmh")))


def _case_name(r: PeakRow) -> str:
    s = r.get("series")
    if s == "speed":
        return f"{_fmt(r['speed_kmh'], 1)} km/h"
    if s in ("ka", "kk"):
        return f"{s} = {_fmt(r[s], 2)}"
    return str(s)


def claim_sole_difference(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 4: hard − soft impact peak within 0.5 ± 0.25 BW for every matched 5-DOF pair.

    Pairs match on (series, ka, kk, speed).  A pair where either sole has no
    impact peak is listed and left out of the test; no comparable pair at
    all: not testable.  The 4-DOF difference is shown for context only (the
    paper states the claim for the 5-DOF curves).
    """
    lo, hi = SOLE_DIFFERENCE_BW - SOLE_TOLERANCE_BW, SOLE_DIFFERENCE_BW + SOLE_TOLERANCE_BW
    crit = (f"for every 5-DOF case run on both soles, impact_peak_bw(hard) − impact_peak_bw(soft) "
            f"lies in [{lo:g}, {hi:g}] BW (0.5 BW ± {SOLE_TOLERANCE_BW:g} BW: 'about 0.5' read as "
            "0.5 to the nearest half BW)")
    soft = {_case_key(r): r for r in _select(rows, engine=engine, model="5dof", sole="soft")
            if r.get("series") in ("ka", "kk", "speed")}
    hard = {_case_key(r): r for r in _select(rows, engine=engine, model="5dof", sole="hard")
            if r.get("series") in ("ka", "kk", "speed")}
    lines = ["| case | soft impact (BW) | hard impact (BW) | hard − soft (BW) | within |",
             "|---|---|---|---|---|"]
    reasons, diffs, bad = [], [], []
    for key in [k for k in soft if k in hard]:
        s, h = _num(soft[key]["impact_peak_bw"]), _num(hard[key]["impact_peak_bw"])
        name = _case_name(soft[key])
        if s is None or h is None:
            lines.append(f"| {name} | {_fmt(s)} | {_fmt(h)} | – | not comparable |")
            reasons.append(f"{name}: no impact peak on the {'soft' if s is None else 'hard'} sole "
                           "(pair left out)")
            continue
        d = h - s
        ok = lo <= d <= hi
        diffs.append(d)
        if not ok:
            bad.append(f"{name}: {d:+.3f} BW")
        lines.append(f"| {name} | {s:.3f} | {h:.3f} | {d:+.3f} | {'yes' if ok else 'no'} |")
    s4, h4 = _four_dof(rows, engine, "soft"), _four_dof(rows, engine, "hard")
    if s4 is not None and h4 is not None:
        a, b = _num(s4["impact_peak_bw"]), _num(h4["impact_peak_bw"])
        ctx = "–" if a is None or b is None else f"{b - a:+.3f}"
        lines.append(f"| 4-DOF (context, not tested) | {_fmt(a)} | {_fmt(b)} | {ctx} | – |")
    if not diffs:
        verdict = UNTESTABLE
        reasons.append("no 5-DOF case with an impact peak on both soles")
    elif bad:
        verdict = FAILS
        reasons.append(f"outside [{lo:g}, {hi:g}] BW: " + "; ".join(bad))
    else:
        verdict = HOLDS
    if diffs:
        srt = sorted(diffs)
        reasons.append(f"hard − soft over {len(diffs)} pairs: min {srt[0]:+.3f}, "
                       f"median {srt[len(srt) // 2]:+.3f}, max {srt[-1]:+.3f} BW")
    return ClaimVerdict(4, CLAIMS[4], crit, verdict, lines, reasons)


def claim_stiffness_little(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 5: over each tested ka range and kk range, each peak moves by ≤ LITTLE_BW.

    Per sole, series (ka, kk) and peak (impact, active): the change is
    max − min of the peak over the series.  A peak present for some values
    and absent for others does not hold (a peak appearing or vanishing is
    not a little change); a peak absent for all values is not tested.  The
    speed series' change is shown for scale.
    """
    crit = (f"for each sole and each of the ka and kk series, max − min of impact_peak_bw and of "
            f"active_peak_bw is ≤ {LITTLE_BW:g} BW ('little'; {LITTLE_BW:g} BW is a quarter of the "
            "between-runner SD of measured peaks)")
    lines = ["| sole | varied | values | impact peak change (BW) | active peak change (BW) | little |",
             "|---|---|---|---|---|---|"]
    per, reasons = {}, []
    largest: tuple[float, str] | None = None
    for sole in _soles(rows, engine):
        sole_verdicts = []
        for var in ("ka", "kk", "speed"):
            col = "speed_kmh" if var == "speed" else var
            series = sorted(_select(rows, engine=engine, model="5dof", sole=sole, series=var),
                            key=lambda r: _num(r[col]))
            if not series:
                continue
            cells, verdicts = [], []
            for metric in ("impact_peak_bw", "active_peak_bw"):
                vals = [_num(r[metric]) for r in series]
                present = [v for v in vals if v is not None]
                name = metric.split("_")[0]
                if not present:
                    cells.append("absent throughout")
                    if var != "speed":
                        reasons.append(f"{sole}, {var}: no {name} peak for any value (not tested)")
                    continue
                if len(present) < len(vals):
                    gone = [_fmt(r[col], 2) for r, v in zip(series, vals) if v is None]
                    cells.append(f"vanishes at {var} = {', '.join(gone)}")
                    verdicts.append(FAILS)
                    if var != "speed":
                        reasons.append(f"{sole}, {var}: the {name} peak vanishes at "
                                       f"{var} = {', '.join(gone)}")
                    continue
                change = max(present) - min(present)
                if var != "speed" and (largest is None or change > largest[0]):
                    largest = (change, f"{sole}, {var}, {name} peak")
                cells.append(f"{change:.3f}")
                ok = change <= LITTLE_BW
                verdicts.append(HOLDS if ok else FAILS)
                if not ok and var != "speed":
                    reasons.append(f"{sole}, {var}: the {name} peak changes by {change:.3f} BW")
            values = ", ".join(_fmt(r[col], 2) for r in series)
            if var == "speed":
                lines.append(f"| {sole} | speed (scale, not tested) | {values} km/h | "
                             f"{cells[0]} | {cells[1]} | – |")
                continue
            if len(series) < 2:
                v = UNTESTABLE
                reasons.append(f"{sole}, {var}: fewer than two values")
            else:
                v = combine(verdicts) if verdicts else UNTESTABLE
            sole_verdicts.append(v)
            lines.append(f"| {sole} | {var} | {values} | {cells[0]} | {cells[1]} | "
                         f"{'yes' if v == HOLDS else 'no' if v == FAILS else '–'} |")
        per[sole] = combine(sole_verdicts)
    if largest is not None:
        reasons.append(f"largest change over a tested range: {largest[0]:.3f} BW ({largest[1]}; "
                       f"threshold {LITTLE_BW:g} BW)")
    return ClaimVerdict(5, CLAIMS[5], crit, combine(per.values()), lines, reasons, per)


def claim_5dof_vs_4dof(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 6: every 5-DOF curve has impact > the 4-DOF's and active < the 4-DOF's.

    Compared per sole with that sole's 4-DOF curve, over all 5-DOF curves
    (the paper: "for all the simulations").  A 5-DOF curve without an impact
    peak fails the impact part; a 5-DOF curve without an active peak passes
    the active part (the peak vanished: smaller); a 4-DOF curve without the
    peak makes that part not testable.
    """
    crit = ("for each sole, every 5-DOF curve (ka, kk and speed series) has impact_peak_bw "
            "greater than, and active_peak_bw smaller than, the 4-DOF curve of the same sole; "
            "an absent 5-DOF active peak counts as smaller")
    lines = ["| sole | 4-DOF impact / active (BW) | 5-DOF impact bigger | 5-DOF active smaller | "
             "5-DOF impact range (BW) | 5-DOF active range (BW) |", "|---|---|---|---|---|---|"]
    per, reasons = {}, []
    for sole in _soles(rows, engine):
        four = _four_dof(rows, engine, sole)
        five = [r for r in _select(rows, engine=engine, model="5dof", sole=sole)
                if r.get("series") in ("ka", "kk", "speed")]
        if four is None or not five:
            per[sole] = UNTESTABLE
            reasons.append(f"{sole}: no 4-DOF curve" if four is None else f"{sole}: no 5-DOF curve")
            continue
        i4, a4 = _num(four["impact_peak_bw"]), _num(four["active_peak_bw"])
        imp_ok = act_ok = 0
        parts = []
        imp_fail, act_fail = [], []
        for r in five:
            i5, a5 = _num(r["impact_peak_bw"]), _num(r["active_peak_bw"])
            if i4 is not None and i5 is not None and i5 > i4:
                imp_ok += 1
            else:
                imp_fail.append(f"{_case_name(r)} ({_fmt(i5)})")
            if a4 is not None and (a5 is None or a5 < a4):
                act_ok += 1
            else:
                act_fail.append(f"{_case_name(r)} ({_fmt(a5)})")
        n = len(five)
        if i4 is None or a4 is None:
            per[sole] = UNTESTABLE
            reasons.append(f"{sole}: the 4-DOF curve has no {'impact' if i4 is None else 'active'} peak")
        else:
            per[sole] = HOLDS if imp_ok == n and act_ok == n else FAILS
            if imp_fail:
                parts.append(f"impact not bigger than {i4:.3f}: {', '.join(imp_fail)}")
            if act_fail:
                parts.append(f"active not smaller than {a4:.3f}: {', '.join(act_fail)}")
            reasons.extend(f"{sole}: {p}" for p in parts)
        absent = [r for r in five if _num(r["active_peak_bw"]) is None]
        if absent:
            reasons.append(f"{sole}: 5-DOF active peak absent (counted as smaller) at "
                           + ", ".join(_case_name(r) for r in absent))
        imps = [v for v in (_num(r["impact_peak_bw"]) for r in five) if v is not None]
        acts = [v for v in (_num(r["active_peak_bw"]) for r in five) if v is not None]
        rng = (lambda xs: f"{min(xs):.3f}..{max(xs):.3f}" if xs else "none")
        lines.append(f"| {sole} | {_fmt(i4)} / {_fmt(a4)} | {imp_ok}/{n} | {act_ok}/{n} | "
                     f"{rng(imps)} | {rng(acts)} |")
    return ClaimVerdict(6, CLAIMS[6], crit, combine(per.values()), lines, reasons, per)


CLAIM_TESTS = (claim_impact_rises, claim_active_falls, claim_stance_shortens,
               claim_sole_difference, claim_stiffness_little, claim_5dof_vs_4dof)


def evaluate_claims(rows: Sequence[PeakRow], *, engine: str = "mujoco") -> list[ClaimVerdict]:
    """The six verdicts for one engine's curves in ``rows`` (see the module docstring)."""
    rows = list(rows)
    for r in rows:
        missing = [k for k in ("engine", "model", "sole", "series") if k not in r]
        if missing:
            raise KeyError(f"claims: a row lacks {', '.join(missing)}: {dict(r)!r}")
    return [test(rows, engine) for test in CLAIM_TESTS]


# ---- presentation ------------------------------------------------------------------


def _steps(series: Sequence[PeakRow], values: Sequence[float], *, ms: bool = False) -> str:
    def show(v):
        return f"{v * 1e3:.1f} ms" if ms else f"{v:.3f}"

    return ", ".join(f"{_fmt(r['speed_kmh'], 1)} km/h: {show(v)}" for r, v in zip(series, values))


def _series_table(table: Mapping[str, Sequence[PeakRow]], metric: str, title: str,
                  *, ms: bool = False) -> list[str]:
    soles = list(table)
    if not soles:
        return []
    speeds = sorted({_num(r["speed_kmh"]) for s in soles for r in table[s]})
    lines = ["| speed (km/h) | " + " | ".join(f"{s}: {title}" for s in soles) + " |",
             "|---|" + "---|" * len(soles)]
    for v in speeds:
        cells = []
        for s in soles:
            r = next((r for r in table[s] if _num(r["speed_kmh"]) == v), None)
            cells.append("–" if r is None else (_ms(r[metric]) if ms else _fmt(r[metric])))
        lines.append(f"| {v:g} | " + " | ".join(cells) + " |")
    return lines


def claims_markdown(
    verdicts: Mapping[str, Sequence[ClaimVerdict]],
    *,
    engine_labels: Mapping[str, str] | None = None,
    preamble: Sequence[str] = (),
    appendix: Sequence[str] = (),
) -> str:
    """The claims report: a summary table, then each claim with its numbers.

    ``verdicts`` maps an engine name to its :func:`evaluate_claims` list.
    """
    labels = dict(engine_labels or {})
    engines = list(verdicts)
    out = ["# The seed paper's claims, tested", ""]
    out += list(preamble)
    out += ["", "Verdicts: **holds**, **does not hold**, or **not testable** (the numbers the "
            "test needs are missing). Every number below comes from the metrics table "
            "(`reproduce_metrics.csv`); metrics are defined in model-spec.md.", "",
            "| # | claim | " + " | ".join(labels.get(e, e) for e in engines) + " |",
            "|---|---|" + "---|" * len(engines)]
    for i, claim in CLAIMS.items():
        cells = []
        for e in engines:
            v = next(c for c in verdicts[e] if c.number == i)
            cells.append(f"**{v.verdict}**")
        out.append(f"| {i} | {claim} | " + " | ".join(cells) + " |")
    for i, claim in CLAIMS.items():
        out += ["", f"## Claim {i}: {claim}", ""]
        first = next(c for c in verdicts[engines[0]] if c.number == i)
        out += [f"Test: {first.criterion}.", ""]
        for e in engines:
            v = next(c for c in verdicts[e] if c.number == i)
            sole_note = ""
            if v.per_sole:
                sole_note = " (" + ", ".join(f"{s}: {x}" for s, x in v.per_sole.items()) + ")"
            out += [f"### {labels.get(e, e)}: **{v.verdict}**{sole_note}", ""]
            out += v.evidence
            if v.reasons:
                out += [""] + [f"- {r}" for r in v.reasons]
            out.append("")
    out += list(appendix)
    return "\n".join(out).rstrip() + "\n"
