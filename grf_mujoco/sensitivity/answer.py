"""The paper's question, answered globally: do ka and kk matter compared to speed and sole?

Andrade et al. (2015) varied ka and kk one at a time and found that they
change the GRF little.  Here a parameter *matters* for a metric when its
total index is above :data:`MATTERS_ST` even at the low end of its
confidence interval (ST − conf > 0.05: it drives more than 5 % of the
metric's variance, alone or with others), is *negligible* when ST + conf <
0.05, and is *unclear* otherwise.  5 % is the usual screening threshold
for total indices (Saltelli et al. 2008, Global Sensitivity Analysis: The
Primer).  Morris gives effects, not shares of variance: there the value is
mu* relative to the metric's largest mu* (its interval likewise), and the
threshold is √0.05 ≈ 0.22, since a share of variance scales with the
square of an effect (exactly so for an additive model) — a screen, not an
index.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from grf_mujoco.sensitivity.analysis import MetricIndices
from grf_mujoco.sensitivity.evaluate import METRICS
from grf_mujoco.sensitivity.space import SPEED

MATTERS_ST = 0.05
MATTERS_MORRIS = math.sqrt(MATTERS_ST)  # relative mu*
STIFFNESS = ("ka", "kk")
#: the paper's other factors: running speed and the sole (the Cole law's a, b, d)
SPEED_AND_SOLE = (SPEED, "v0", "a", "b", "d")
MATTERS, NEGLIGIBLE, UNCLEAR = "matters", "negligible", "unclear"


@dataclass(frozen=True)
class Influence:
    """One parameter's influence on one metric."""

    metric: str
    param: str
    value: float  # ST (Sobol') or relative mu* (Morris)
    conf: float  # its interval's half width (0 for Morris)
    verdict: str


def influence(m: MetricIndices, param: str) -> Influence:
    """How much ``param`` drives metric ``m`` (module docstring); m must be estimated."""
    v = m.values[param]
    if "ST" in v:
        value, conf, threshold = v["ST"], v["ST_conf"], MATTERS_ST
    else:
        top = max(x["mu_star"] for x in m.values.values())
        scale = 1.0 / top if top > 0 else 0.0
        value, conf, threshold = v["mu_star"] * scale, v["mu_star_conf"] * scale, MATTERS_MORRIS
    if value - conf > threshold:
        verdict = MATTERS
    elif value + conf < threshold:
        verdict = NEGLIGIBLE
    else:
        verdict = UNCLEAR
    return Influence(m.metric, param, value, conf, verdict)


def influences(indices: Sequence[MetricIndices], params: Sequence[str]) -> list[Influence]:
    """Every (estimated metric, parameter of ``params``) pair."""
    return [influence(m, p) for m in indices if m.estimated for p in params if p in m.values]


def answer_lines(indices: Sequence[MetricIndices], names: Sequence[str], method: str) -> list[str]:
    """Markdown: the answer, with the numbers, for the parameters among ``names``."""
    stiff = [p for p in STIFFNESS if p in names]
    other = [p for p in SPEED_AND_SOLE if p in names]
    what, threshold = (
        ("total index ST", MATTERS_ST)
        if method == "sobol"
        else ("mu* relative to the metric's largest (a screen)", MATTERS_MORRIS)
    )
    lines = [
        f"A parameter matters for a metric when its {what} exceeds {threshold:.2g} "
        f"beyond its 95 % interval, and is negligible when it stays below "
        f"{threshold:.2g} within it.",
        "",
    ]
    if not stiff or not other:
        return lines + [
            "Not answered: the analysis needs ka or kk and the speed or a sole "
            "parameter among --params."
        ]
    rows = influences(indices, [*stiff, *other])
    if not rows:
        return lines + ["Not answered: no metric could be estimated (see above)."]
    lines += [
        "| metric | " + " | ".join(stiff + other) + " |",
        "|---|" + "---|" * (len(stiff) + len(other)),
    ]
    for m in indices:
        cells = [
            _cell(r)
            for p in [*stiff, *other]
            for r in rows
            if r.metric == m.metric and r.param == p
        ]
        if cells:
            lines.append(f"| {METRICS.get(m.metric, m.metric)} | " + " | ".join(cells) + " |")
    return lines + ["", verdict_sentence(rows, stiff, other)]


def _cell(r: Influence) -> str:
    return f"{r.value:.3f} ± {r.conf:.3f} ({r.verdict})"


def verdict_sentence(rows: Sequence[Influence], stiff: Sequence[str], other: Sequence[str]) -> str:
    """One paragraph: the largest influence of ka/kk against that of speed and sole."""
    top_stiff = max((r for r in rows if r.param in stiff), key=lambda r: r.value)
    top_other = max((r for r in rows if r.param in other), key=lambda r: r.value)
    stiff_matter = [r for r in rows if r.param in stiff and r.verdict == MATTERS]
    other_matter = sorted({r.param for r in rows if r.param in other and r.verdict == MATTERS})
    head = (
        f"**{' and '.join(stiff)}: largest influence {top_stiff.value:.3f} "
        f"({top_stiff.param} on {METRICS.get(top_stiff.metric, top_stiff.metric)}); "
        f"speed and sole: largest {top_other.value:.3f} ({top_other.param} on "
        f"{METRICS.get(top_other.metric, top_other.metric)}).**"
    )
    if stiff_matter:
        named = ", ".join(
            f"{r.param} on {METRICS.get(r.metric, r.metric)} ({r.value:.3f})" for r in stiff_matter
        )
        tail = f" Over these ranges ka/kk do matter for some metrics: {named}."
    elif all(r.verdict == NEGLIGIBLE for r in rows if r.param in stiff):
        tail = (
            f" Over these ranges {' and '.join(stiff)} are negligible for every metric "
            "estimated, as the paper found one at a time"
        )
        tail += f", while {', '.join(other_matter)} matter." if other_matter else "."
    else:
        tail = (
            f" {' and '.join(stiff)} never clearly matter, but not every index is clearly "
            "below the threshold (see the table)."
        )
    return head + tail
