"""The CLI contract: files, keys, columns, exit codes, no tracebacks."""

import csv
import json
import math
import subprocess
import sys

import pytest
from grf_checks import peak_room

from grf_mujoco.cli import main

METRIC_KEYS = {
    "body_mass_kg",
    "impact_peak_bw",
    "impact_peak_t_s",
    "trough_bw",
    "trough_t_s",
    "active_peak_bw",
    "active_peak_t_s",
    "loading_rate_bw_s",
    "max_loading_rate_bw_s",
    "liftoff_t_s",
    "stance_end_t_s",
    "impulse_bw_s",
}
PNG = b"\x89PNG\r\n\x1a\n"


def test_simulate_writes_the_three_files_with_the_documented_keys(tmp_path, capsys):
    out = tmp_path / "run"
    assert (
        main(
            [
                "simulate",
                "--model",
                "4dof",
                "--sole",
                "hard",
                "--set",
                "k1=7000",
                "--t-max",
                "0.25",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    metrics = json.loads((out / "metrics.json").read_text())
    assert METRIC_KEYS <= set(metrics)
    assert metrics["body_mass_kg"] == pytest.approx(75.07)
    assert metrics["liftoff_t_s"] is None
    assert 1.5 < metrics["impact_peak_bw"] < 3.0
    with open(out / "grf.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {"t_s", "grf_n", "grf_bw"} <= set(rows[0])
    assert float(rows[-1]["t_s"]) == pytest.approx(0.25, abs=1e-12)  # steps landing on t_max
    assert metrics["error_estimate_bw"] <= metrics["tol_bw"] == 1e-4
    t, grf = ([float(r[name]) for r in rows] for name in ("t_s", "grf_bw"))
    top = max(grf)  # the vertex refines the highest sample; the CSV rounds at 1e-8
    assert top * (1 - 1e-8) <= metrics["peak_bw"] <= top * (1 + 1e-8) + peak_room(t, grf, 1.0)
    assert float(rows[100]["grf_n"]) == pytest.approx(
        float(rows[100]["grf_bw"]) * 75.07 * 9.81, rel=1e-7
    )
    assert (out / "grf.png").read_bytes()[:8] == PNG
    printed = capsys.readouterr().out
    assert "impact peak" in printed and f"{metrics['impact_peak_bw']:.3f} BW" in printed


def test_speed_and_overrides_reach_the_simulation(tmp_path):
    main(["simulate", "--speed", "24", "--out", str(tmp_path / "a")])
    m = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert m["liftoff_t_s"] is not None and m["stance_end_t_s"] == m["liftoff_t_s"]
    with open(tmp_path / "a" / "grf.csv") as fh:
        header = next(csv.reader(fh))
    assert {"grf_x_n", "grf_x_bw", "theta_rad"} <= set(header)


def test_existing_outputs_need_overwrite(tmp_path, capsys):
    out = tmp_path / "o"
    args = ["simulate", "--model", "4dof", "--t-max", "0.05", "--out", str(out)]
    assert main(args) == 0
    before = (out / "metrics.json").read_text()
    assert main(args[:-2] + ["--set", "k1=9000", "--out", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert (out / "metrics.json").read_text() == before
    assert main(args + ["--overwrite", "--set", "c1=100"]) == 0
    assert (out / "metrics.json").read_text() != before


def test_a_bad_value_exits_2_with_one_line_and_no_traceback(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "grf_mujoco.cli",
            "simulate",
            "--set",
            "k1=-5",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "grf-mujoco: error: k1 = -5.0 N/m: must be >= 0"
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_params_json_reruns_the_run_exactly(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert (
        main(
            [
                "simulate",
                "--sole",
                "hard",
                "--speed",
                "14",
                "--set",
                "ka=9",
                "--set",
                "theta0=12",
                "--t-max",
                "0.15",
                "--out",
                str(a),
            ]
        )
        == 0
    )
    record = json.loads((a / "params.json").read_text())
    assert record["settings"] == {
        "model": "5dof",
        "engine": "mujoco",
        "dt": None,
        "t_max": 0.15,
        "integrator": "RK4",
        "clamp": True,
        "ground": "plugin",
        "stop_at_liftoff": True,
        "tol_bw": 1e-4,
    }
    assert record["changed_from_preset"]["ka"] == 9.0
    assert record["params"]["theta0"] == pytest.approx(12.0)
    assert record["params_si"]["v0"] == pytest.approx(14 / 3.6)
    assert main(["simulate", "--params", str(a / "params.json"), "--out", str(b)]) == 0
    assert (a / "grf.csv").read_bytes() == (b / "grf.csv").read_bytes()
    assert (a / "metrics.json").read_text() == (b / "metrics.json").read_text()


def test_params_with_other_run_options_is_refused(tmp_path, capsys):
    a = tmp_path / "a"
    assert main(["simulate", "--model", "4dof", "--t-max", "0.05", "--out", str(a)]) == 0
    assert (
        main(
            [
                "simulate",
                "--params",
                str(a / "params.json"),
                "--dt",
                "5e-5",
                "--out",
                str(tmp_path / "b"),
            ]
        )
        == 2
    )
    assert "drop --dt" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()


@pytest.mark.parametrize(
    "extra, named",
    [
        (["--speed", "12"], "speed = 12 km/h"),
        (["--set", "omega0=-200"], "omega0 = -200 deg/s"),
        (["--set", "theta0=10"], "theta0 = 10 deg"),
        (["--set", "v0=3"], "v0 = 3 m/s"),
    ],
)
def test_leg_rotation_inputs_on_the_4dof_model_are_refused(tmp_path, capsys, extra, named):
    assert main(["simulate", "--model", "4dof", *extra, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"grf-mujoco: error: {named}: the 4-DOF model has no leg rotation")
    assert len(err.splitlines()) == 1 and not (tmp_path / "o").exists()


def test_plot_legend_and_title_say_what_was_run():
    from grf_mujoco import make_params, simulate
    from grf_mujoco.plots import grf_figure

    r = simulate(make_params(sole="hard", speed_kmh=14, ka=9.0), model="5dof", t_max=0.05)
    fig = grf_figure([r])
    ax = fig.axes[0]
    legend = ax.get_legend().get_texts()[0].get_text()
    assert legend == "5dof, hard sole; ka=9, 14 km/h"
    assert (
        ax.get_title()
        == "Vertical GRF, 5-DOF (Andrade et al. 2015)\n(mujoco RK4, steps for 0.0001 BW)"
    )
    assert "propulsive, then braking" in fig.axes[1].get_title()


def test_a_run_that_would_write_a_huge_csv_says_so_before_writing(tmp_path, capsys, monkeypatch):
    from grf_mujoco.cli import simulate as cli_simulate

    kwargs = dict(model="5dof", dt=1e-5, t_max=40.0)
    note = cli_simulate.size_note(kwargs)  # 4e6 samples x 15 columns x 15 bytes
    assert note.startswith("note: grf.csv may reach 900.0 MB (4e+06 samples of dt = 1e-05 s")
    assert cli_simulate.size_note(dict(kwargs, t_max=1000.0)) is None  # refused: > MAX_STEPS
    assert cli_simulate.size_note(dict(kwargs, t_max=math.nan)) is None  # refused: not finite
    assert cli_simulate.size_note(dict(model="5dof", dt=None, t_max=0.4)) is None  # 0.9 MB
    monkeypatch.setattr("grf_mujoco.io.outputs.SIZE_NOTE_BYTES", 1e5)
    assert (
        main(["simulate", "--model", "4dof", "--t-max", "0.1", "--out", str(tmp_path / "o")]) == 0
    )
    err = capsys.readouterr().err  # 1001 samples x 15 x 15 bytes, before the writing
    assert err.startswith("note: grf.csv may reach 0.2 MB (1e+03 samples of dt = 0.0001 s")
    # a run that fails is its one line: no note about a file it will never write
    assert main(["simulate", "--t-max", "100", "--out", str(tmp_path / "p")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "t_max = 100 s" in err and not (tmp_path / "p").exists()


def test_a_long_stance_shows_a_progress_bar_when_asked(capsys):
    from grf_mujoco import make_params, simulate

    r = simulate(
        make_params(),
        model="4dof",
        t_max=0.25,
        stop_at_liftoff=False,
        progress=True,
        ground="callback",
        dt=1e-4,
    )  # the stepping loop: the fast path takes ms
    err = capsys.readouterr().err
    assert "stance" in err and "2500/2500 steps" in err and len(r.t) == 2501
    simulate(make_params(), model="4dof", t_max=0.05)  # the API is silent by default
    assert capsys.readouterr().err == ""
