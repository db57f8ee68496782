"""What the claims tests share: the verdict type, the claims in words, reading rows.

Rows are mappings with the keys ``engine``, ``model`` (``"4dof"`` /
``"5dof"``), ``sole``, ``series`` (``"ka"``, ``"kk"``, ``"speed"`` or
``"4dof"``; other series are ignored), ``ka``, ``kk``, ``speed_kmh`` and the
metric names of ``metrics.json`` (``impact_peak_bw``, ``active_peak_bw``,
``stance_end_t_s``, ...), None (or an empty string, as read from a CSV file)
where a metric is undefined.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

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


def num(v: Any) -> float | None:
    """A metric as float, or None when undefined (None, '', NaN)."""
    if v is None or v == "":
        return None
    x = float(v)
    return x if math.isfinite(x) else None


def fmt(v: Any, digits: int = 3) -> str:
    """A metric with ``digits`` decimals, "none" when undefined (text as it is)."""
    x = num(v) if not isinstance(v, str) else v
    if x is None:
        return "none"
    if isinstance(x, str):
        return x
    return f"{x:.{digits}f}"


def ms_text(v: Any) -> str:
    """A time in s shown in ms (one decimal), "none" when undefined."""
    x = num(v)
    return "none" if x is None else f"{x * 1e3:.1f}"


def select(rows: Sequence[PeakRow], **want: Any) -> list[PeakRow]:
    """The rows whose keys equal ``want``."""
    return [r for r in rows if all(r.get(k) == v for k, v in want.items())]


def speed_series(rows: Sequence[PeakRow], engine: str, sole: str) -> list[PeakRow]:
    """The 5-DOF speed series of one engine and sole, slowest first."""
    got = select(rows, engine=engine, model="5dof", sole=sole, series="speed")
    return sorted(got, key=lambda r: float(r["speed_kmh"]))  # a speed series: always set


def four_dof(rows: Sequence[PeakRow], engine: str, sole: str) -> PeakRow | None:
    """The 4-DOF row of a sole: the same engine's if there is one, else any engine's.

    The 4-DOF model does not depend on the engine's reading of the 5-DOF
    equations (both reduce to it at θ = 0), so one 4-DOF curve serves all.
    """
    same = select(rows, engine=engine, model="4dof", sole=sole)
    if same:
        return same[0]
    anyeng = select(rows, model="4dof", sole=sole)
    return anyeng[0] if anyeng else None


def soles_of(rows: Sequence[PeakRow], engine: str) -> list[str]:
    """The soles of an engine's 5-DOF rows, in table order."""
    return list(
        dict.fromkeys(
            r["sole"] for r in rows if r.get("engine") == engine and r.get("model") == "5dof"
        )
    )


def strictly(values: Sequence[float], rising: bool) -> bool:
    """True when each value is above (``rising``) or below the one before."""
    pairs = zip(values, values[1:])
    return all((b > a) if rising else (b < a) for a, b in pairs)


def steps_text(series: Sequence[PeakRow], values: Sequence[float], *, ms: bool = False) -> str:
    """ "8 km/h: 2.100, 12 km/h: ..." for a reason line (``ms``: values are times in s)."""

    def show(v):
        return f"{v * 1e3:.1f} ms" if ms else f"{v:.3f}"

    return ", ".join(f"{fmt(r['speed_kmh'], 1)} km/h: {show(v)}" for r, v in zip(series, values))


def series_table(
    table: Mapping[str, Sequence[PeakRow]], metric: str, title: str, *, ms: bool = False
) -> list[str]:
    """Markdown lines: one row per speed, one column per sole (``table``: sole -> rows)."""
    soles = list(table)
    if not soles:
        return []
    speeds = sorted({float(r["speed_kmh"]) for s in soles for r in table[s]})
    lines = [
        "| speed (km/h) | " + " | ".join(f"{s}: {title}" for s in soles) + " |",
        "|---|" + "---|" * len(soles),
    ]
    for v in speeds:
        cells = []
        for s in soles:
            r = next((r for r in table[s] if num(r["speed_kmh"]) == v), None)
            cells.append("–" if r is None else (ms_text(r[metric]) if ms else fmt(r[metric])))
        lines.append(f"| {v:g} | " + " | ".join(cells) + " |")
    return lines
