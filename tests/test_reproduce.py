"""The reproduction on a reduced grid: files, the data behind each plot, the claims report."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from matplotlib.image import imread

from grf_mujoco import demo
from grf_mujoco.cli import main
from grf_mujoco.engine.stance import simulate
from grf_mujoco.errors import ParameterError
from grf_mujoco.params import make_params
from grf_mujoco.reproduction import reproduce, reproduce_stage
from grf_mujoco.study.claims import evaluate_claims
from grf_mujoco.study.measured import stance_ensemble

T_MAX = 0.1  # s: past every impact peak; the figures need curves, not whole stances
SPEEDS = (8.0, 24.0)
KA = (7.03, 11.54)
KK = (8.46, 13.86)
ENGINES = ("mujoco", "printed")
SENSITIVITY_N = 8  # the global check of claim 5: 8 * 6 runs
PNG = b"\x89PNG\r\n\x1a\n"
FIGURES = (
    "reproduce_fig3_mujoco.png",
    "reproduce_fig4_mujoco.png",
    "reproduce_fig3_printed.png",
    "reproduce_fig4_printed.png",
    "reproduce_measured.png",
)


@pytest.fixture(scope="module")
def rep(tmp_path_factory):
    out = tmp_path_factory.mktemp("renders")
    return reproduce(
        out,
        engines=ENGINES,
        speeds=SPEEDS,
        ka_values=KA,
        kk_values=KK,
        t_max=T_MAX,
        workers=1,
        sensitivity_n=SENSITIVITY_N,
    )


def counts(fig, panel):
    """{kind: n} of the curves recorded in a panel, and the same from the axes' lines."""
    recorded: dict[str, int] = {}
    for item in fig.panels[panel]:
        kind = getattr(item, "kind", "marker")
        recorded[kind] = recorded.get(kind, 0) + 1
    drawn: dict[str, int] = {}
    for line in fig.panel_axes[panel].get_lines():
        gid = line.get_gid() or ""
        if gid.startswith(("curve:", "marker:")):
            kind = gid.split(":", 1)[1] if gid.startswith("curve:") else "marker"
            drawn[kind] = drawn.get(kind, 0) + 1
    return recorded, drawn


def test_every_file_written_and_pngs_valid(rep):
    names = {p.name for p in rep.paths}
    assert names == {
        *FIGURES,
        "reproduce_metrics.csv",
        "reproduce_metrics.md",
        "reproduce_claims.md",
        "reproduce_fukuchi2017_mean_sd.csv",
        "reproduce_sensitivity.csv",
        "reproduce_sensitivity.png",
    }
    for path in rep.paths:
        assert path.is_file() and path.stat().st_size > 0
        if path.suffix == ".png":
            assert path.read_bytes()[:8] == PNG
            h, w, _ = imread(path).shape
            assert h > 300 and w > 600


@pytest.mark.parametrize("engine", ENGINES)
def test_figure3_curves(rep, engine):
    fig = rep.figures[f"reproduce_fig3_{engine}.png"]
    assert set(fig.panels) == {f"{s}/{x}" for s in ("soft", "hard") for x in ("ka", "kk", "speed")}
    for sole in ("soft", "hard"):
        for series, n in (("ka", len(KA)), ("kk", len(KK))):
            recorded, drawn = counts(fig, f"{sole}/{series}")
            assert recorded == drawn == {"5dof": n, "4dof": 1}
        recorded, drawn = counts(fig, f"{sole}/speed")
        assert recorded == drawn == {"5dof": len(SPEEDS), "4dof": 1, "measured": 1, "marker": 1}


def test_figure3_plots_the_simulated_numbers(rep):
    fig = rep.figures["reproduce_fig3_mujoco.png"]
    first = fig.panels["hard/ka"][0]
    assert first.label == "5-DOF, ka = 7.03"
    direct = simulate(make_params(sole="hard", overrides={"ka": 7.03}), model="5dof", t_max=T_MAX)
    np.testing.assert_array_equal(first.grf_bw, direct.grf_bw)
    line = next(ln for ln in fig.panel_axes["hard/ka"].get_lines() if ln.get_gid() == "curve:5dof")
    n = len(line.get_ydata())
    np.testing.assert_array_equal(line.get_ydata(), direct.grf_bw[:n])
    measured = next(i for i in fig.panels["soft/speed"] if getattr(i, "kind", "") == "measured")
    ens = stance_ensemble()
    np.testing.assert_allclose(measured.grf_bw, ens.mean_bw)
    np.testing.assert_allclose(measured.sd_bw, ens.sd_bw)
    marker = next(i for i in fig.panels["soft/speed"] if not hasattr(i, "kind"))
    np.testing.assert_array_equal(marker.grf_bw, [2.2, 2.8, 0.0])
    np.testing.assert_array_equal(marker.grf_err_bw, [0.4, 0.3, 0.0])


def test_figure4_curves(rep):
    for sole in ("soft", "hard"):
        recorded, drawn = counts(rep.figures["reproduce_fig4_mujoco.png"], sole)
        assert recorded == drawn == {"5dof": 1, "4dof": 1}
        recorded, drawn = counts(rep.figures["reproduce_fig4_printed.png"], sole)
        assert recorded == drawn == {"5dof": 1, "5dof-consistent": 1, "4dof": 1}
    printed = rep.figures["reproduce_fig4_printed.png"].panels["soft"]
    assert not np.array_equal(printed[0].grf_bw, printed[1].grf_bw)  # the two readings differ


def test_measured_figure_curves(rep):
    fig = rep.figures["reproduce_measured.png"]
    assert set(fig.panels) == {"soft/12.6", "soft/16.2", "hard/12.6", "hard/16.2"}
    for sole in ("soft", "hard"):
        recorded, drawn = counts(fig, f"{sole}/12.6")
        assert recorded == drawn == {"5dof": 2, "4dof": 1, "measured": 1}
        recorded, drawn = counts(fig, f"{sole}/16.2")
        assert recorded == drawn == {"5dof": 2, "4dof": 1, "marker": 1}


def test_metrics_table_has_every_curve(rep):
    path = next(p for p in rep.paths if p.name == "reproduce_metrics.csv")
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == len(rep.cases) + 2  # + Fukuchi medians, Cavanagh & Lafortune
    # 4-DOF per sole; per engine and sole: Table 3, ka, kk, speeds, 2 measured speeds
    assert len(rep.cases) == 2 + 2 * 2 * (1 + len(KA) + len(KK) + len(SPEEDS) + 2)
    assert {r["engine"] for r in rows} == {"mujoco", "printed", "measured"}
    assert all(r["status"] in ("t_max", "liftoff") for r in rows if r["engine"] != "measured")
    md = next(p for p in rep.paths if p.name == "reproduce_metrics.md").read_text()
    assert md.count("\n| ") == len(rows) + 1  # header + one line per row


def test_claims_report_is_computed_from_the_table(rep):
    path = next(p for p in rep.paths if p.name == "reproduce_metrics.csv")
    rows = list(csv.DictReader(path.open()))
    for engine in ENGINES:
        again = evaluate_claims(rows, engine=engine)
        assert [(v.verdict, v.reasons) for v in again] == [
            (v.verdict, v.reasons) for v in rep.verdicts[engine]
        ]
    report = next(p for p in rep.paths if p.name == "reproduce_claims.md").read_text()
    for n in range(1, 7):
        assert f"## Claim {n}:" in report
    for engine in ENGINES:
        for v in rep.verdicts[engine]:
            assert f"**{v.verdict}**" in report
    # every run stopped at t_max = 0.1 s, inside each stance: claim 3 cannot be decided
    assert rep.verdicts["mujoco"][2].verdict == "not testable"
    assert "Comparison with measured running" in report


def test_cli_reduced_run_and_bad_input(tmp_path, capsys):
    out = tmp_path / "r"
    rc = main(
        [
            "reproduce",
            "--out",
            str(out),
            "--engines",
            "mujoco",
            "--soles",
            "hard",
            "--speeds",
            "8,24",
            "--ka",
            "11.54",
            "--kk",
            "8.46",
            "--t-max",
            "0.05",
            "--no-measured",
            "--workers",
            "1",
            "--sensitivity-n",
            "0",
        ]
    )
    assert rc == 0
    assert {p.name for p in out.iterdir()} == {
        "reproduce_fig3_mujoco.png",
        "reproduce_fig4_mujoco.png",
        "reproduce_metrics.csv",
        "reproduce_metrics.md",
        "reproduce_claims.md",
    }
    assert "(1) " in capsys.readouterr().out
    assert main(["reproduce", "--out", str(out), "--speeds", "8,x"]) == 2
    assert "--speeds '8,x'" in capsys.readouterr().err
    assert main(["reproduce", "--out", str(out), "--engines", "warp"]) == 2
    assert "engine = 'warp'" in capsys.readouterr().err


def test_the_claims_report_cites_the_global_check_for_claim_5(rep):
    sa = rep.sensitivity
    assert sa.design.n == SENSITIVITY_N and sa.space.names == ("speed", "a", "ka", "kk")
    assert sa.space.bounds == ((8.0, 24.0), (0.6e6, 1.0e6), (7.03, 18.66), (6.06, 13.86))
    assert sa.setup.model == "5dof" and sa.setup.t_max == T_MAX and sa.setup.sole == "soft"
    report = next(p for p in rep.paths if p.name == "reproduce_claims.md").read_text()
    section = report.split("## Claim 5:")[1].split("## Claim 6:")[0]
    assert "### Global check (Sobol', all four varied at once; 48 runs, N = 8" in section
    impact = sa.metric("impact_peak_bw")
    cells = " | ".join(
        f"{impact.values[p]['ST']:.3f} ± {impact.values[p]['ST_conf']:.3f}" for p in sa.space.names
    )
    assert f"| impact peak (BW) | {cells} |" in section
    top = max(impact.values[p]["ST"] for p in ("ka", "kk"))
    assert (
        f"On the peaks (impact peak (BW)), the largest total index of ka or kk is {top:.3f}"
        in section
    )  # claim 5 is about the peaks; the active peak is cut at 0.1 s
    # the runs stop at 0.1 s, inside the stance: its end is not estimated, and says why
    assert "| stance end (s) | not estimated: missing in 100% of the blocks" in section
    with open(next(p for p in rep.paths if p.name == "reproduce_sensitivity.csv")) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6 * 4
    got = {r["param"]: float(r["ST"]) for r in rows if r["metric"] == "impact_peak_bw"}
    assert got == {p: impact.values[p]["ST"] for p in sa.space.names}


def test_unknown_engine_and_empty_grid_refused(tmp_path):
    with pytest.raises(ParameterError, match="engine = 'warp'"):
        reproduce(tmp_path, engines=["warp"], write=False)
    with pytest.raises(ParameterError, match="speeds: empty"):
        reproduce(tmp_path, speeds=(), write=False)


def test_demo_runs_the_reproduction():
    assert reproduce_stage in demo.DEMO_STAGES


def test_without_salib_the_global_check_is_left_out_with_a_note(monkeypatch, tmp_path):
    from grf_mujoco.sensitivity import paper

    monkeypatch.setattr(paper, "available", lambda: False)
    rep = reproduce(
        tmp_path,
        engines=["mujoco"],
        soles=["hard"],
        speeds=(8.0,),
        ka_values=(11.54,),
        kk_values=(8.46,),
        t_max=0.05,
        measured=False,
        workers=1,
        write=False,
    )
    assert rep.sensitivity is None
    assert any("needs SALib" in n for n in rep.notes)
