"""Claims 4-6 of Andrade et al. 2015: comparisons between soles, stiffnesses and models.

4. the soft sole's impact peak is about 0.5 BW below the hard sole's;
5. ka and kk, within the tested ranges, change the GRF little;
6. the 5-DOF model has a bigger impact peak and a smaller active peak than
   the 4-DOF model ("for all the simulations").
"""

from __future__ import annotations

from collections.abc import Sequence

from grf_mujoco.study.claims.verdicts import (
    CLAIMS,
    FAILS,
    HOLDS,
    LITTLE_BW,
    SOLE_DIFFERENCE_BW,
    SOLE_TOLERANCE_BW,
    UNTESTABLE,
    ClaimVerdict,
    PeakRow,
    combine,
    fmt,
    four_dof,
    num,
    select,
    soles_of,
)


def _case_key(r: PeakRow) -> tuple:
    return (r.get("series"), num(r.get("ka")), num(r.get("kk")), num(r.get("speed_kmh")))


def _case_name(r: PeakRow) -> str:
    s = r.get("series")
    if s == "speed":
        return f"{fmt(r['speed_kmh'], 1)} km/h"
    if s in ("ka", "kk"):
        return f"{s} = {fmt(r[s], 2)}"
    return str(s)


def _series_cases(rows: Sequence[PeakRow], engine: str, sole: str) -> dict:
    """The 5-DOF ka, kk and speed series rows of one sole, keyed by (series, ka, kk, speed)."""
    return {
        _case_key(r): r
        for r in select(rows, engine=engine, model="5dof", sole=sole)
        if r.get("series") in ("ka", "kk", "speed")
    }


def _four_dof_context(rows: Sequence[PeakRow], engine: str) -> list[str]:
    """The 4-DOF hard − soft impact difference, a table row for context (not tested)."""
    s4, h4 = four_dof(rows, engine, "soft"), four_dof(rows, engine, "hard")
    if s4 is None or h4 is None:
        return []
    a, b = num(s4["impact_peak_bw"]), num(h4["impact_peak_bw"])
    ctx = "–" if a is None or b is None else f"{b - a:+.3f}"
    return [f"| 4-DOF (context, not tested) | {fmt(a)} | {fmt(b)} | {ctx} | – |"]


def claim_sole_difference(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 4: hard − soft impact peak within 0.5 ± 0.25 BW for every matched 5-DOF pair.

    Pairs match on (series, ka, kk, speed).  A pair where either sole has no
    impact peak is listed and left out of the test; no comparable pair at
    all: not testable.  The 4-DOF difference is shown for context only (the
    paper states the claim for the 5-DOF curves).
    """
    lo, hi = SOLE_DIFFERENCE_BW - SOLE_TOLERANCE_BW, SOLE_DIFFERENCE_BW + SOLE_TOLERANCE_BW
    crit = (
        f"for every 5-DOF case run on both soles, impact_peak_bw(hard) − impact_peak_bw(soft) "
        f"lies in [{lo:g}, {hi:g}] BW (0.5 BW ± {SOLE_TOLERANCE_BW:g} BW: 'about 0.5' read as "
        "0.5 to the nearest half BW)"
    )
    soft, hard = (_series_cases(rows, engine, sole) for sole in ("soft", "hard"))
    lines = [
        "| case | soft impact (BW) | hard impact (BW) | hard − soft (BW) | within |",
        "|---|---|---|---|---|",
    ]
    reasons, diffs, bad = [], [], []
    for key in [k for k in soft if k in hard]:
        s, h = num(soft[key]["impact_peak_bw"]), num(hard[key]["impact_peak_bw"])
        name = _case_name(soft[key])
        if s is None or h is None:
            lines.append(f"| {name} | {fmt(s)} | {fmt(h)} | – | not comparable |")
            reasons.append(
                f"{name}: no impact peak on the {'soft' if s is None else 'hard'} sole "
                "(pair left out)"
            )
            continue
        d = h - s
        ok = lo <= d <= hi
        diffs.append(d)
        if not ok:
            bad.append(f"{name}: {d:+.3f} BW")
        lines.append(f"| {name} | {s:.3f} | {h:.3f} | {d:+.3f} | {'yes' if ok else 'no'} |")
    lines += _four_dof_context(rows, engine)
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
        reasons.append(
            f"hard − soft over {len(diffs)} pairs: min {srt[0]:+.3f}, "
            f"median {srt[len(srt) // 2]:+.3f}, max {srt[-1]:+.3f} BW"
        )
    return ClaimVerdict(4, CLAIMS[4], crit, verdict, lines, reasons)


def claim_stiffness_little(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 5: over each tested ka range and kk range, each peak moves by ≤ LITTLE_BW.

    Per sole, series (ka, kk) and peak (impact, active): the change is
    max − min of the peak over the series.  A peak present for some values
    and absent for others does not hold (a peak appearing or vanishing is
    not a little change); a peak absent for all values is not tested.  The
    speed series' change is shown for scale.
    """
    crit = (
        f"for each sole and each of the ka and kk series, max − min of impact_peak_bw and of "
        f"active_peak_bw is ≤ {LITTLE_BW:g} BW ('little'; {LITTLE_BW:g} BW is a quarter of the "
        "between-runner SD of measured peaks)"
    )
    lines = [
        "| sole | varied | values | impact peak change (BW) | active peak change (BW) | little |",
        "|---|---|---|---|---|---|",
    ]
    per: dict[str, str] = {}
    reasons: list[str] = []
    changes: list[tuple[float, str]] = []  # (change, what) over the tested ranges
    for sole in soles_of(rows, engine):
        sole_verdicts = []
        for var in ("ka", "kk", "speed"):
            col = "speed_kmh" if var == "speed" else var
            series = sorted(
                select(rows, engine=engine, model="5dof", sole=sole, series=var),
                key=lambda r: float(r[col]),  # the series variable is always set
            )
            if not series:
                continue
            line, verdict = _range_line(series, sole, var, reasons, changes)
            lines.append(line)
            if verdict is not None:
                sole_verdicts.append(verdict)
        per[sole] = combine(sole_verdicts)
    if changes:
        largest = max(changes, key=lambda c: c[0])  # the first of equal ones
        reasons.append(
            f"largest change over a tested range: {largest[0]:.3f} BW ({largest[1]}; "
            f"threshold {LITTLE_BW:g} BW)"
        )
    return ClaimVerdict(5, CLAIMS[5], crit, combine(per.values()), lines, reasons, per)


def _peak_change(
    series: Sequence[PeakRow], metric: str, sole: str, var: str, reasons: list[str]
) -> tuple[str, str | None, float | None]:
    """(table cell, verdict or None when untested, change in BW or None) of one peak."""
    col = "speed_kmh" if var == "speed" else var
    tested = var != "speed"  # the speed series is shown for scale only
    vals = [num(r[metric]) for r in series]
    present = [v for v in vals if v is not None]
    name = metric.split("_")[0]
    if not present:
        if tested:
            reasons.append(f"{sole}, {var}: no {name} peak for any value (not tested)")
        return "absent throughout", None, None
    if len(present) < len(vals):
        gone = ", ".join(fmt(r[col], 2) for r, v in zip(series, vals) if v is None)
        if tested:
            reasons.append(f"{sole}, {var}: the {name} peak vanishes at {var} = {gone}")
        return f"vanishes at {var} = {gone}", FAILS, None
    change = max(present) - min(present)
    ok = change <= LITTLE_BW
    if not ok and tested:
        reasons.append(f"{sole}, {var}: the {name} peak changes by {change:.3f} BW")
    return f"{change:.3f}", HOLDS if ok else FAILS, change


def _range_line(
    series: Sequence[PeakRow],
    sole: str,
    var: str,
    reasons: list[str],
    changes: list[tuple[float, str]],
) -> tuple[str, str | None]:
    """The table line of one sole's series, and its verdict (None for the speed series)."""
    cells, verdicts = [], []
    for metric in ("impact_peak_bw", "active_peak_bw"):
        cell, verdict, change = _peak_change(series, metric, sole, var, reasons)
        cells.append(cell)
        if verdict is not None:
            verdicts.append(verdict)
        if change is not None and var != "speed":
            changes.append((change, f"{sole}, {var}, {metric.split('_')[0]} peak"))
    col = "speed_kmh" if var == "speed" else var
    values = ", ".join(fmt(r[col], 2) for r in series)
    if var == "speed":
        return (
            f"| {sole} | speed (scale, not tested) | {values} km/h | {cells[0]} | {cells[1]} | – |"
        ), None
    if len(series) < 2:
        v = UNTESTABLE
        reasons.append(f"{sole}, {var}: fewer than two values")
    else:
        v = combine(verdicts) if verdicts else UNTESTABLE
    mark = "yes" if v == HOLDS else "no" if v == FAILS else "–"
    return f"| {sole} | {var} | {values} | {cells[0]} | {cells[1]} | {mark} |", v


def claim_5dof_vs_4dof(rows: Sequence[PeakRow], engine: str) -> ClaimVerdict:
    """Claim 6: every 5-DOF curve has impact > the 4-DOF's and active < the 4-DOF's.

    Compared per sole with that sole's 4-DOF curve, over all 5-DOF curves
    (the paper: "for all the simulations").  A 5-DOF curve without an impact
    peak fails the impact part; a 5-DOF curve without an active peak passes
    the active part (the peak vanished: smaller); a 4-DOF curve without the
    peak makes that part not testable.
    """
    crit = (
        "for each sole, every 5-DOF curve (ka, kk and speed series) has impact_peak_bw "
        "greater than, and active_peak_bw smaller than, the 4-DOF curve of the same sole; "
        "an absent 5-DOF active peak counts as smaller"
    )
    lines = [
        "| sole | 4-DOF impact / active (BW) | 5-DOF impact bigger | 5-DOF active smaller | "
        "5-DOF impact range (BW) | 5-DOF active range (BW) |",
        "|---|---|---|---|---|---|",
    ]
    per: dict[str, str] = {}
    reasons: list[str] = []
    for sole in soles_of(rows, engine):
        four = four_dof(rows, engine, sole)
        five = [
            r
            for r in select(rows, engine=engine, model="5dof", sole=sole)
            if r.get("series") in ("ka", "kk", "speed")
        ]
        if four is None or not five:
            per[sole] = UNTESTABLE
            reasons.append(f"{sole}: no 4-DOF curve" if four is None else f"{sole}: no 5-DOF curve")
            continue
        per[sole], line = _vs_4dof_sole(sole, four, five, reasons)
        lines.append(line)
    return ClaimVerdict(6, CLAIMS[6], crit, combine(per.values()), lines, reasons, per)


def _vs_4dof_sole(
    sole: str, four: PeakRow, five: Sequence[PeakRow], reasons: list[str]
) -> tuple[str, str]:
    """Claim 6 on one sole: (verdict, table line); appends the reasons."""
    i4, a4 = num(four["impact_peak_bw"]), num(four["active_peak_bw"])
    imp_fail, act_fail = [], []
    for r in five:
        i5, a5 = num(r["impact_peak_bw"]), num(r["active_peak_bw"])
        if not (i4 is not None and i5 is not None and i5 > i4):
            imp_fail.append(f"{_case_name(r)} ({fmt(i5)})")
        if not (a4 is not None and (a5 is None or a5 < a4)):
            act_fail.append(f"{_case_name(r)} ({fmt(a5)})")
    n = len(five)
    imp_ok, act_ok = n - len(imp_fail), n - len(act_fail)
    if i4 is None or a4 is None:
        verdict = UNTESTABLE
        reasons.append(
            f"{sole}: the 4-DOF curve has no {'impact' if i4 is None else 'active'} peak"
        )
    else:
        verdict = HOLDS if not imp_fail and not act_fail else FAILS
        if imp_fail:
            reasons.append(f"{sole}: impact not bigger than {i4:.3f}: {', '.join(imp_fail)}")
        if act_fail:
            reasons.append(f"{sole}: active not smaller than {a4:.3f}: {', '.join(act_fail)}")
    absent = [r for r in five if num(r["active_peak_bw"]) is None]
    if absent:
        reasons.append(
            f"{sole}: 5-DOF active peak absent (counted as smaller) at "
            + ", ".join(_case_name(r) for r in absent)
        )
    imps = [v for v in (num(r["impact_peak_bw"]) for r in five) if v is not None]
    acts = [v for v in (num(r["active_peak_bw"]) for r in five) if v is not None]

    def rng(xs: list[float]) -> str:
        return f"{min(xs):.3f}..{max(xs):.3f}" if xs else "none"

    return verdict, (
        f"| {sole} | {fmt(i4)} / {fmt(a4)} | {imp_ok}/{n} | {act_ok}/{n} | "
        f"{rng(imps)} | {rng(acts)} |"
    )
