"""The claims report (``reproduce_claims.md``): a summary table, each claim with its numbers."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from grf_mujoco.study.claims.verdicts import CLAIMS, ClaimVerdict


def claims_markdown(
    verdicts: Mapping[str, Sequence[ClaimVerdict]],
    *,
    engine_labels: Mapping[str, str] | None = None,
    preamble: Sequence[str] = (),
    appendix: Sequence[str] = (),
    notes: Mapping[int, Sequence[str]] | None = None,
) -> str:
    """The claims report: a summary table, then each claim with its numbers.

    ``verdicts`` maps an engine name to its :func:`evaluate_claims` list;
    ``notes``: claim number -> Markdown lines closing that claim's section
    (e.g. the global sensitivity check of claim 5).
    """
    labels = dict(engine_labels or {})
    engines = list(verdicts)
    out = ["# The claims of Andrade et al. 2015, tested", ""]
    out += list(preamble)
    out += [
        "",
        "Verdicts: **holds**, **does not hold**, or **not testable** (the numbers the "
        "test needs are missing). Every number below comes from the metrics table "
        "(`reproduce_metrics.csv`); metrics are defined in model-spec.md.",
        "",
        "| # | claim | " + " | ".join(labels.get(e, e) for e in engines) + " |",
        "|---|---|" + "---|" * len(engines),
    ]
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
        if notes and i in notes:
            out += [*notes[i], ""]
    out += list(appendix)
    return "\n".join(out).rstrip() + "\n"
