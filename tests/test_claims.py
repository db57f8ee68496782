"""The claims' verdicts are functions of the metrics table: constructed numbers flip them."""

from __future__ import annotations

import copy

import pytest

from grf_mujoco.study.claims import (
    FAILS,
    HOLDS,
    LITTLE_BW,
    SOLE_DIFFERENCE_BW,
    SOLE_TOLERANCE_BW,
    UNTESTABLE,
    claims_markdown,
    evaluate_claims,
)

SPEEDS = (8.0, 12.0, 16.0, 20.0, 24.0)
KA = (7.03, 11.54, 18.66)
KK = (6.06, 8.46, 13.86)


def row(
    sole,
    series,
    *,
    model="5dof",
    engine="mujoco",
    ka=11.54,
    kk=8.46,
    speed=None,
    impact=2.0,
    active=2.4,
    stance=0.3,
    t_max=0.4,
    liftoff=None,
):
    return {
        "engine": engine,
        "model": model,
        "sole": sole,
        "series": series,
        "ka": ka,
        "kk": kk,
        "speed_kmh": speed,
        "t_max_s": t_max,
        "impact_peak_bw": impact,
        "active_peak_bw": active,
        "stance_end_t_s": stance,
        "liftoff_t_s": liftoff,
    }


def table():
    """A table on which all six claims hold, with margins."""
    rows = []
    for sole, lift in (("soft", 0.0), ("hard", 0.5)):
        rows.append(row(sole, "4dof", model="4dof", impact=1.7 + lift, active=2.6))
        for j, v in enumerate(KA):
            rows.append(row(sole, "ka", ka=v, impact=2.0 + lift + 0.01 * j, active=2.45 - 0.01 * j))
        for j, v in enumerate(KK):
            rows.append(row(sole, "kk", kk=v, impact=2.0 + lift + 0.02 * j, active=2.45 - 0.02 * j))
        for i, v in enumerate(SPEEDS):
            rows.append(
                row(
                    sole,
                    "speed",
                    speed=v,
                    impact=2.0 + lift + 0.1 * i,
                    active=2.5 - 0.1 * i,
                    stance=0.3 - 0.03 * i,
                )
            )
        # rows of other series are ignored by every claim
        rows.append(row(sole, "compare", speed=12.6, impact=0.1, active=9.0, stance=0.9))
    return rows


def verdicts(rows, engine="mujoco"):
    return {v.number: v for v in evaluate_claims(rows, engine=engine)}


def find(rows, sole, series, **match):
    hits = [
        r
        for r in rows
        if r["sole"] == sole and r["series"] == series and all(r[k] == v for k, v in match.items())
    ]
    assert len(hits) == 1
    return hits[0]


def test_all_hold_on_the_constructed_table():
    v = verdicts(table())
    assert {n: x.verdict for n, x in v.items()} == {n: HOLDS for n in range(1, 7)}


def test_verdicts_are_per_engine():
    rows = table() + [dict(r, engine="printed") for r in table() if r["model"] == "5dof"]
    for r in rows:
        if r["engine"] == "printed" and r["series"] == "speed":
            r["impact_peak_bw"] = 5.0 - r["speed_kmh"] / 10  # falling: claim 1 fails
    assert verdicts(rows, "mujoco")[1].verdict == HOLDS
    assert verdicts(rows, "printed")[1].verdict == FAILS
    # the printed engine has no 4-DOF rows of its own: the shared 4-DOF curve is used
    assert verdicts(rows, "printed")[6].verdict == HOLDS


def test_claim1_impact_rises():
    rows = table()
    find(rows, "hard", "speed", speed_kmh=16.0)["impact_peak_bw"] = 2.5  # below 12 km/h's 2.6
    v = verdicts(rows)[1]
    assert v.verdict == FAILS and v.per_sole == {"soft": HOLDS, "hard": FAILS}
    rows = table()
    find(rows, "soft", "speed", speed_kmh=24.0)["impact_peak_bw"] = None
    v = verdicts(rows)[1]
    assert v.verdict == FAILS and any("no impact peak at 24" in r for r in v.reasons)
    rows = [r for r in table() if not (r["series"] == "speed" and r["speed_kmh"] != 8.0)]
    assert verdicts(rows)[1].verdict == UNTESTABLE


def test_claim2_active_falls_and_vanishing_peaks():
    rows = table()
    find(rows, "soft", "speed", speed_kmh=20.0)["active_peak_bw"] = 2.3  # as at 16 km/h
    assert verdicts(rows)[2].verdict == FAILS  # equal is not a fall
    rows = table()
    for v in (20.0, 24.0):
        find(rows, "soft", "speed", speed_kmh=v)["active_peak_bw"] = None
    v = verdicts(rows)[2]
    assert v.verdict == HOLDS
    assert any("absent from 20.0 km/h up" in r for r in v.reasons)
    find(rows, "soft", "speed", speed_kmh=24.0)["active_peak_bw"] = 1.0  # comes back
    v = verdicts(rows)[2]
    assert v.verdict == FAILS and any("vanishes at 20.0" in r for r in v.reasons)
    rows = table()
    for r in rows:
        if r["series"] == "speed":
            r["active_peak_bw"] = None
    assert verdicts(rows)[2].verdict == UNTESTABLE


def test_claim3_stance_shortens_and_cut_off_stances():
    rows = table()
    find(rows, "hard", "speed", speed_kmh=24.0)["stance_end_t_s"] = 0.25  # longer than 20's 0.21
    assert verdicts(rows)[3].verdict == FAILS
    # cut off at t_max at the lowest speed only: still a decrease
    rows = table()
    find(rows, "soft", "speed", speed_kmh=8.0)["stance_end_t_s"] = 0.4
    assert verdicts(rows)[3].verdict == HOLDS
    # cut off at two consecutive speeds: cannot be ordered
    find(rows, "soft", "speed", speed_kmh=12.0)["stance_end_t_s"] = 0.4
    v = verdicts(rows)[3]
    assert v.verdict == UNTESTABLE and any("longer t_max" in r for r in v.reasons)
    # complete, then cut off at a higher speed: the stance lengthened
    rows = table()
    find(rows, "soft", "speed", speed_kmh=20.0)["stance_end_t_s"] = 0.4
    assert verdicts(rows)[3].verdict == FAILS
    # with a liftoff the same time is exact, not a lower bound: still longer
    find(rows, "soft", "speed", speed_kmh=20.0)["liftoff_t_s"] = 0.4
    assert verdicts(rows)[3].verdict == FAILS
    # and a lower bound at the lowest speed followed by a liftoff at t_max is unordered
    rows = table()
    find(rows, "soft", "speed", speed_kmh=8.0)["stance_end_t_s"] = 0.4
    r = find(rows, "soft", "speed", speed_kmh=12.0)
    r["stance_end_t_s"], r["liftoff_t_s"] = 0.4, 0.4
    assert verdicts(rows)[3].verdict == UNTESTABLE  # 0.4 exact vs a stance of >= 0.4


@pytest.mark.parametrize(
    "diff, expected",
    [
        (SOLE_DIFFERENCE_BW, HOLDS),
        (SOLE_DIFFERENCE_BW - SOLE_TOLERANCE_BW + 0.01, HOLDS),
        (SOLE_DIFFERENCE_BW + SOLE_TOLERANCE_BW - 0.01, HOLDS),
        (SOLE_DIFFERENCE_BW - SOLE_TOLERANCE_BW - 0.01, FAILS),
        (SOLE_DIFFERENCE_BW + SOLE_TOLERANCE_BW + 0.01, FAILS),
        (-0.5, FAILS),
    ],
)
def test_claim4_sole_difference_tolerance(diff, expected):
    rows = table()
    soft = find(rows, "soft", "kk", kk=13.86)
    find(rows, "hard", "kk", kk=13.86)["impact_peak_bw"] = soft["impact_peak_bw"] + diff
    assert verdicts(rows)[4].verdict == expected


def test_claim4_missing_impact_peaks():
    rows = table()
    find(rows, "hard", "ka", ka=7.03)["impact_peak_bw"] = None
    v = verdicts(rows)[4]
    assert v.verdict == HOLDS  # the pair is left out, and says so
    assert any("ka = 7.03: no impact peak on the hard sole" in r for r in v.reasons)
    for r in rows:
        if r["sole"] == "soft" and r["model"] == "5dof":
            r["impact_peak_bw"] = None
    assert verdicts(rows)[4].verdict == UNTESTABLE
    # the 4-DOF difference is context only
    rows = table()
    find(rows, "hard", "4dof")["impact_peak_bw"] = 9.0
    assert verdicts(rows)[4].verdict == HOLDS


def test_claim5_little_means_at_most_little_bw():
    rows = table()
    find(rows, "soft", "ka", ka=18.66)["impact_peak_bw"] = 2.0 + LITTLE_BW - 0.001
    assert verdicts(rows)[5].verdict == HOLDS
    find(rows, "soft", "ka", ka=18.66)["impact_peak_bw"] = 2.0 + LITTLE_BW + 0.001
    v = verdicts(rows)[5]
    assert v.verdict == FAILS and v.per_sole == {"soft": FAILS, "hard": HOLDS}
    rows = table()
    find(rows, "hard", "kk", kk=6.06)["active_peak_bw"] = 2.65  # the others: 2.43, 2.41
    assert verdicts(rows)[5].verdict == FAILS
    # the speed series is shown for scale, never tested: a big speed effect is fine
    rows = table()
    find(rows, "soft", "speed", speed_kmh=24.0)["impact_peak_bw"] = 5.0
    assert verdicts(rows)[5].verdict == HOLDS


def test_claim5_absent_peaks():
    rows = table()
    find(rows, "soft", "kk", kk=13.86)["active_peak_bw"] = None  # vanishes for one value
    v = verdicts(rows)[5]
    assert v.verdict == FAILS and any("vanishes at kk = 13.86" in r for r in v.reasons)
    rows = table()
    for r in rows:
        if r["series"] in ("ka", "kk"):
            r["active_peak_bw"] = None  # absent throughout: only the impact peak is tested
    v = verdicts(rows)[5]
    assert v.verdict == HOLDS and any("not tested" in r for r in v.reasons)


def test_claim6_5dof_vs_4dof():
    rows = table()
    find(rows, "hard", "ka", ka=7.03)["active_peak_bw"] = 2.61  # above the 4-DOF's 2.6
    v = verdicts(rows)[6]
    assert v.verdict == FAILS and v.per_sole["hard"] == FAILS and v.per_sole["soft"] == HOLDS
    rows = table()
    find(rows, "soft", "speed", speed_kmh=8.0)["impact_peak_bw"] = 1.69  # below the 4-DOF's 1.7
    assert verdicts(rows)[6].verdict == FAILS
    rows = table()
    find(rows, "soft", "speed", speed_kmh=8.0)["impact_peak_bw"] = None
    assert verdicts(rows)[6].verdict == FAILS  # no impact peak is not a bigger one
    rows = table()
    find(rows, "soft", "speed", speed_kmh=24.0)["active_peak_bw"] = None
    v = verdicts(rows)[6]
    assert v.verdict == HOLDS and any("counted as smaller" in r for r in v.reasons)
    find(rows, "soft", "4dof")["active_peak_bw"] = None
    assert verdicts(rows)[6].verdict == UNTESTABLE


def test_csv_strings_give_the_same_verdicts():
    # the report may be recomputed from reproduce_metrics.csv, where numbers are text
    rows = table()
    find(rows, "soft", "speed", speed_kmh=24.0)["active_peak_bw"] = None
    as_text = [{k: ("" if v is None else str(v)) for k, v in r.items()} for r in rows]
    a = [(v.number, v.verdict, v.reasons) for v in evaluate_claims(rows)]
    b = [(v.number, v.verdict, v.reasons) for v in evaluate_claims(as_text)]
    assert a == b


def test_markdown_report_carries_verdicts_and_numbers():
    rows = table()
    base = evaluate_claims(rows)
    broken = copy.deepcopy(rows)
    find(broken, "hard", "speed", speed_kmh=16.0)["impact_peak_bw"] = 2.5
    md = claims_markdown(
        {"mujoco": base, "other": evaluate_claims(broken)}, engine_labels={"mujoco": "engine A"}
    )
    assert (
        "| 1 | The impact (first) peak rises with running speed. | **holds** | **does not hold** |"
        in md
    )
    for n in range(1, 7):
        assert f"## Claim {n}:" in md
    assert "| 16 | 2.200 | 2.500 |" in md  # the speed table of claim 1, engine "other"
    assert "### engine A: **holds**" in md


def test_rows_without_identity_columns_are_refused():
    with pytest.raises(KeyError, match="series"):
        evaluate_claims([{"engine": "mujoco", "model": "5dof", "sole": "soft"}])
