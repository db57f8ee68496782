"""The speed trends against measured running: the section's numbers are the rows' numbers."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from grf_mujoco.params import DEFAULT_PRESET, PAPER_SPEEDS_KMH, make_params
from grf_mujoco.study import paper_report as report
from grf_mujoco.study.claims import trends as tr
from grf_mujoco.study.claims.trends_report import trends_markdown
from grf_mujoco.study.paper_cases import CL_SPEED_KMH, SOLES, make_case
from grf_mujoco.study.sweep import run_cases

KMH = 1 / 3.6
RENDERS = Path(__file__).resolve().parents[1] / "renders"


@pytest.fixture(scope="module")
def default_rows():
    """The default 5-DOF speed series (MuJoCo, both soles, t_max 0.4 s) and the 16.2 km/h runs."""
    cases = [
        make_case(
            "mujoco", "5dof", s, "speed", preset=DEFAULT_PRESET, t_max=0.4, dt=None, speed_kmh=v
        )
        for s in SOLES
        for v in PAPER_SPEEDS_KMH
    ]
    cases += [
        make_case(
            "mujoco",
            "5dof",
            s,
            "compare",
            preset=DEFAULT_PRESET,
            t_max=0.4,
            dt=None,
            speed_kmh=CL_SPEED_KMH,
        )
        for s in SOLES
    ]
    outcomes = run_cases([c.spec for c in cases], workers=1, progress=False)
    return [report.case_row(c, o) for c, o in zip(cases, outcomes)]


def series(rows, sole, engine="mujoco"):
    return sorted(
        (r for r in rows if r["engine"] == engine and r["sole"] == sole and r["series"] == "speed"),
        key=lambda r: float(r["speed_kmh"]),
    )


def section(rows, engines=("mujoco",)):
    leg = make_params(DEFAULT_PRESET)
    return "\n".join(trends_markdown(rows, engines, r3=leg.R3, g=leg.g, preset=DEFAULT_PRESET))


def test_default_series_active_peak_moves_against_the_measured_trend(default_rows):
    for sole in SOLES:
        s = series(default_rows, sole)
        first, last = s[0]["active_peak_bw"], s[-1]["active_peak_bw"]
        falls = first is not None and (last is None or last < first)
        assert falls, (
            f"{sole}: the model's active peak does not fall over the default speed "
            f"series ({first} -> {last} BW): the section's verdict must follow the "
            "numbers, and this test with it"
        )
        t = tr.trend(default_rows, "mujoco", sole, tr.BY_METRIC["active_peak_bw"])
        assert t.sign == -1 and t.verdict == tr.AGAINST
    text = section(default_rows)
    for sole in SOLES:
        assert f"| {sole} | active peak (BW) |" in text
        line = next(ln for ln in text.splitlines() if ln.startswith(f"| {sole} | active peak"))
        assert line.endswith(f"**{tr.AGAINST}** |")
    assert "so the active peak falls with speed" in text


def test_the_section_s_changes_are_the_rows_changes(default_rows):
    """Each landmark's change per m/s and verdict, recomputed here from the rows."""
    text = section(default_rows)
    units = {
        "impact_peak_bw": ("BW", 1, 3),
        "loading_rate_bw_s": ("BW/s", 1, 1),
        "active_peak_bw": ("BW", 1, 3),
        "stance_end_t_s": ("ms", 1e3, 1),
    }
    measured = {
        "impact_peak_bw": 1,
        "loading_rate_bw_s": 1,
        "active_peak_bw": 1,
        "stance_end_t_s": -1,
    }
    for sole in SOLES:
        s = series(default_rows, sole)
        for metric, (unit, scale, digits) in units.items():
            pts = [(float(r["speed_kmh"]) * KMH, r[metric]) for r in s if r[metric] is not None]
            (va, xa), (vb, xb) = pts[0], pts[-1]
            assert va == pytest.approx(8 * KMH)  # every landmark is there at the lowest speed
            change = (xb - xa) / (vb - va) * scale
            gone = s[-1][metric] is None
            sign = -1 if gone else (xb > xa) - (xb < xa)
            verdict = tr.MEASURED_WAY if sign == measured[metric] else tr.AGAINST
            line = next(
                ln
                for ln in text.splitlines()
                if ln.startswith(f"| {sole} | {tr.BY_METRIC[metric].label} (")
            )
            assert f"{change:+.{digits}f} {unit} per m/s" in line
            assert f"**{verdict}**" in line
            if gone:
                vanish = next(float(r["speed_kmh"]) for r in s if r[metric] is None)
                assert f"vanishes at {vanish * KMH:.2f} m/s ({vanish:g} km/h)" in line
            t = tr.trend(default_rows, "mujoco", sole, tr.BY_METRIC[metric])
            assert t.change_per_ms * scale == pytest.approx(change)


def test_at_4_5_m_s_interpolated_between_neighbours(default_rows):
    text = section(default_rows)
    for sole in SOLES:
        s = series(default_rows, sole)
        assert all(float(r["speed_kmh"]) != CL_SPEED_KMH for r in s)  # the series lacks it
        a = next(r for r in s if float(r["speed_kmh"]) == 16.0)
        b = next(r for r in s if float(r["speed_kmh"]) == 20.0)
        w = (CL_SPEED_KMH - 16.0) / 4.0
        imp = a["impact_peak_bw"] + w * (b["impact_peak_bw"] - a["impact_peak_bw"])
        z = (imp - 2.2) / 0.4
        line = next(
            ln
            for ln in text.splitlines()
            if ln.startswith(f"| {sole} | impact peak (BW)") and "interpolated" in ln
        )
        assert f"| {imp:.3f} | interpolated linearly between 16 and 20 km/h |" in line
        assert line.endswith(f"| {'yes' if abs(imp - 2.2) <= 0.4 else 'no'} | {z:+.1f} |")
        st = (a["stance_end_t_s"] + w * (b["stance_end_t_s"] - a["stance_end_t_s"])) * 1e3
        line = next(ln for ln in text.splitlines() if ln.startswith(f"| {sole} | stance / contact"))
        assert f"| {st:.1f} | interpolated" in line
        assert line.endswith(f"| {(st - 188) / 16:+.1f} |")
        # the interpolation is close to the run at 16.2 km/h itself
        direct = next(r for r in default_rows if r["sole"] == sole and r["series"] == "compare")
        assert imp == pytest.approx(direct["impact_peak_bw"], abs=0.005)
        # an active peak missing at a neighbour is not interpolated
        if a["active_peak_bw"] is None or b["active_peak_bw"] is None:
            line = next(
                ln
                for ln in text.splitlines()
                if ln.startswith(f"| {sole} | active peak (BW) | 2.8 ± 0.3")
            )
            assert "| none | none at" in line and "not interpolated" in line


def test_the_why_paragraph_s_numbers(default_rows):
    text = section(default_rows)
    why = next(ln for ln in text.splitlines() if ln.startswith("Why:"))
    leg = make_params(DEFAULT_PRESET)
    assert leg.R3 == 0.85 and leg.g == 9.81
    s = series(default_rows, "soft")
    for r in s:  # the rows' ω0 is −v0/R3
        v = float(r["speed_kmh"]) * KMH
        assert r["omega0_deg_s"] == pytest.approx(-math.degrees(v / leg.R3))
    accels = ", ".join(f"{(float(r['speed_kmh']) * KMH) ** 2 / leg.R3:.2f}" for r in s)
    assert f"v0²/R3 = {accels} m/s²" in why
    assert "above √(g·R3) = 2.89 m/s (10.4 km/h), i.e. from 12 km/h up" in why
    assert "`grf_mujoco.fit.touchdown`" in why and "aerial time" in why


def test_constructed_rows_flip_the_verdicts():
    def rows(active, stance=(0.30, 0.25), impact=(2.0, 2.2), lr=(100.0, 150.0), cut=False):
        out = []
        for i, v in enumerate((8.0, 24.0)):
            out.append(
                {
                    "engine": "mujoco",
                    "model": "5dof",
                    "sole": "soft",
                    "series": "speed",
                    "speed_kmh": v,
                    "omega0_deg_s": -v * KMH / 0.85 * 180 / math.pi,
                    "t_max_s": 0.4,
                    "impact_peak_bw": impact[i],
                    "impact_peak_t_s": 0.01,
                    "active_peak_bw": active[i],
                    "loading_rate_bw_s": lr[i],
                    "stance_end_t_s": 0.4 if cut and i else stance[i],
                    "liftoff_t_s": None,
                }
            )
        return out

    def verdict(rs, metric):
        return tr.trend(rs, "mujoco", "soft", tr.BY_METRIC[metric]).verdict

    assert verdict(rows((2.3, 2.6)), "active_peak_bw") == tr.MEASURED_WAY
    assert verdict(rows((2.6, 2.3)), "active_peak_bw") == tr.AGAINST
    assert verdict(rows((2.6, None)), "active_peak_bw") == tr.AGAINST  # vanished = fallen
    assert verdict(rows((None, 2.6)), "active_peak_bw") == tr.NOT_COMPARABLE
    assert verdict(rows((2.6, 2.6)), "active_peak_bw") == tr.AGAINST  # no change
    assert verdict(rows((2.3, 2.6)), "stance_end_t_s") == tr.MEASURED_WAY
    assert verdict(rows((2.3, 2.6), stance=(0.25, 0.30)), "stance_end_t_s") == tr.AGAINST
    assert verdict(rows((2.3, 2.6), cut=True), "stance_end_t_s") == tr.AGAINST  # ≥ t_max
    assert verdict(rows((2.3, 2.6), impact=(2.2, 2.0)), "impact_peak_bw") == tr.AGAINST
    assert verdict(rows((2.3, 2.6), lr=(150.0, 100.0)), "loading_rate_bw_s") == tr.AGAINST
    one = rows((2.3, 2.6))[:1]
    assert verdict(one, "impact_peak_bw") == tr.NOT_COMPARABLE
    # a series that does not reach 16.2 km/h is not extrapolated
    got = tr.at_speed(rows((2.3, 2.6))[:1], "impact_peak_bw", CL_SPEED_KMH)
    assert got.value is None and "outside the series" in got.how
    text = section(rows((2.3, 2.6)))
    assert "active peak does not fall" in text  # the text follows the numbers
    assert "so the active peak falls" not in text


def test_the_committed_report_holds_the_section_of_its_own_table():
    """renders/reproduce_claims.md carries the section made from renders/reproduce_metrics.csv."""
    csv_path, md_path = RENDERS / "reproduce_metrics.csv", RENDERS / "reproduce_claims.md"
    if not (csv_path.exists() and md_path.exists()):
        pytest.skip("no renders/ in this checkout")
    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    from grf_mujoco.study.paper_cases import ENGINE_LABELS

    engines = [e for e in ("mujoco", "printed") if any(r["engine"] == e for r in rows)]
    leg = make_params(DEFAULT_PRESET)
    want = "\n".join(
        trends_markdown(
            rows, engines, r3=leg.R3, g=leg.g, engine_labels=ENGINE_LABELS, preset=DEFAULT_PRESET
        )
    )
    assert want.strip() in md_path.read_text()


def test_a_peak_missing_from_a_cut_off_run_is_not_read_as_fallen():
    rows = [
        {
            "engine": "mujoco",
            "model": "5dof",
            "sole": "hard",
            "series": "speed",
            "speed_kmh": v,
            "omega0_deg_s": -v * KMH / 0.85 * 180 / math.pi,
            "t_max_s": 0.1,
            "impact_peak_bw": 2.6 + 0.1 * i,
            "loading_rate_bw_s": 400.0 + i,
            "active_peak_bw": 2.5 if i == 0 else None,
            "stance_end_t_s": 0.1,
            "liftoff_t_s": None,
        }
        for i, v in enumerate((8.0, 24.0))
    ]
    t = tr.trend(rows, "mujoco", "hard", tr.BY_METRIC["active_peak_bw"])
    assert t.verdict == tr.NOT_COMPARABLE and "stops at t_max" in t.note
    assert (
        tr.trend(rows, "mujoco", "hard", tr.BY_METRIC["stance_end_t_s"]).verdict
        == tr.NOT_COMPARABLE
    )
    assert "cannot tell whether the active peak falls" in section(rows)
