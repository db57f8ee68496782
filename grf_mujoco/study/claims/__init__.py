"""The six claims of Andrade et al. 2015, tested on a table of GRF metrics.

Andrade, Zanetti & Ghoneim (2015) state, from their Figures 3 and 4:

1. the impact (first) peak rises with running speed;
2. the active (second) peak falls with speed (it "tends to disappear");
3. the stance shortens with speed;
4. the soft sole's impact peak is about 0.5 BW below the hard sole's;
5. ka and kk, within the tested ranges, change the GRF little;
6. the 5-DOF model has a bigger impact peak and a smaller active peak than
   the 4-DOF model ("for all the simulations").

:func:`evaluate_claims` turns each into a numerical test on rows of metrics
(the reproduction's table, :mod:`grf_mujoco.study.reproduce`; the row keys
are in :mod:`~grf_mujoco.study.claims.verdicts`) and returns a
:class:`ClaimVerdict` with the numbers behind it; :func:`claims_markdown`
writes the report.  Nothing here simulates: the verdicts are functions of the
table, so a test can feed constructed numbers and watch each verdict flip.
Claims 1-3 live in :mod:`~grf_mujoco.study.claims.speed`, 4-6 in
:mod:`~grf_mujoco.study.claims.comparisons`.

:func:`trends_markdown` (:mod:`~grf_mujoco.study.claims.trends_report`, on
:mod:`~grf_mujoco.study.claims.trends`) sets the same speed series beside
published measured trends of running (context, not a claim).

Undefined metrics are part of the verdicts, never silently dropped; each rule
says what an absent peak means in its docstring and in the report.
"""

from __future__ import annotations

from collections.abc import Sequence

from grf_mujoco.study.claims.comparisons import (
    claim_5dof_vs_4dof,
    claim_sole_difference,
    claim_stiffness_little,
)
from grf_mujoco.study.claims.report import claims_markdown
from grf_mujoco.study.claims.speed import (
    claim_active_falls,
    claim_impact_rises,
    claim_stance_shortens,
)
from grf_mujoco.study.claims.trends import speed_trends
from grf_mujoco.study.claims.trends_report import trends_markdown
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
)

__all__ = [
    "CLAIMS",
    "CLAIM_TESTS",
    "FAILS",
    "HOLDS",
    "LITTLE_BW",
    "SOLE_DIFFERENCE_BW",
    "SOLE_TOLERANCE_BW",
    "UNTESTABLE",
    "ClaimVerdict",
    "claim_5dof_vs_4dof",
    "claim_active_falls",
    "claim_impact_rises",
    "claim_sole_difference",
    "claim_stance_shortens",
    "claim_stiffness_little",
    "claims_markdown",
    "combine",
    "evaluate_claims",
    "speed_trends",
    "trends_markdown",
]

CLAIM_TESTS = (
    claim_impact_rises,
    claim_active_falls,
    claim_stance_shortens,
    claim_sole_difference,
    claim_stiffness_little,
    claim_5dof_vs_4dof,
)


def evaluate_claims(rows: Sequence[PeakRow], *, engine: str = "mujoco") -> list[ClaimVerdict]:
    """The six verdicts for one engine's curves in ``rows`` (see the module docstring)."""
    rows = list(rows)
    for r in rows:
        missing = [k for k in ("engine", "model", "sole", "series") if k not in r]
        if missing:
            raise KeyError(f"claims: a row lacks {', '.join(missing)}: {dict(r)!r}")
    return [test(rows, engine) for test in CLAIM_TESTS]
