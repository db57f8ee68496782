"""The CLI contract: files, keys, columns, exit codes, no tracebacks."""

import csv
import json
import subprocess
import sys

import pytest

from grf_mujoco.cli import main

METRIC_KEYS = {
    "body_mass_kg", "impact_peak_bw", "impact_peak_t_s", "trough_bw", "trough_t_s",
    "active_peak_bw", "active_peak_t_s", "loading_rate_bw_s", "max_loading_rate_bw_s",
    "liftoff_t_s", "stance_end_t_s", "impulse_bw_s",
}
PNG = b"\x89PNG\r\n\x1a\n"


def test_simulate_writes_the_three_files_with_the_documented_keys(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--model", "4dof", "--sole", "hard", "--set", "k1=7000",
                 "--t-max", "0.25", "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert METRIC_KEYS <= set(metrics)
    assert metrics["body_mass_kg"] == pytest.approx(75.07)
    assert metrics["liftoff_t_s"] is None
    assert 1.5 < metrics["impact_peak_bw"] < 3.0
    with open(out / "grf.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {"t_s", "grf_n", "grf_bw"} <= set(rows[0])
    assert len(rows) == 2501 and float(rows[-1]["t_s"]) == pytest.approx(0.25)
    peak = max(float(r["grf_bw"]) for r in rows)
    assert peak == pytest.approx(metrics["peak_bw"], rel=1e-8)
    assert float(rows[100]["grf_n"]) == pytest.approx(float(rows[100]["grf_bw"]) * 75.07 * 9.81, rel=1e-7)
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
        [sys.executable, "-m", "grf_mujoco.cli", "simulate", "--set", "k1=-5", "--out", str(tmp_path)],
        capture_output=True, text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "grf-mujoco: error: k1 = -5.0 N/m: must be >= 0"
    assert "Traceback" not in proc.stderr and proc.stdout == ""
