"""Sweeps: grid parsing, case building, executors giving the same table, the CLI."""

from __future__ import annotations

import csv
import io
import json
import pickle
from concurrent.futures import ThreadPoolExecutor

import dask
import distributed  # the test extra installs it (and pyarrow): these tests must run
import pyarrow.parquet as pq
import pytest

from grf_mujoco.cli import main
from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW
from grf_mujoco.errors import ParameterError
from grf_mujoco.params import make_params
from grf_mujoco.result import Status
from grf_mujoco.study import sweep
from grf_mujoco.study.cases import METRIC_NAMES, CaseSpec, grid_cases, parse_grid
from grf_mujoco.study.pool import progress_bar
from grf_mujoco.study.sweep import SweepTable, run_cases, run_sweep

T_MAX = 0.03  # s: the impact peak (~10 ms) is in; keeps every case ~10 ms
GRID = {"sole": ("soft", "hard"), "speed": (8.0, 24.0), "ka": (7.03, 18.66)}
BASE = CaseSpec(model="5dof", t_max=T_MAX)


@pytest.fixture(scope="module")
def serial_table():
    return run_sweep(GRID, base=BASE, workers=1)


def test_grid_product_order_and_columns(serial_table):
    rows = serial_table.rows()
    assert len(rows) == 8
    assert [(r["sole"], r["speed"], r["ka"]) for r in rows[:3]] == [
        ("soft", 8.0, 7.03),
        ("soft", 8.0, 18.66),
        ("soft", 24.0, 7.03),
    ]
    assert serial_table.columns == ["case", "sole", "speed", "ka", *METRIC_NAMES, "status", "error"]
    assert all(r["status"] is Status.T_MAX and r["error"] is None for r in rows)
    # the grid reached the runs: speed raises the 5-DOF impact peak, the hard sole too
    by = {(r["sole"], r["speed"], r["ka"]): r["impact_peak_bw"] for r in rows}
    assert by[("soft", 24.0, 7.03)] > by[("soft", 8.0, 7.03)]
    assert by[("hard", 8.0, 7.03)] > by[("soft", 8.0, 7.03)]


def test_case_spec_pickles_and_rebuilds_params():
    spec = grid_cases({"ka": [7.03], "theta0": [10.0]}, base=CaseSpec(sole="hard", speed_kmh=12.0))[
        0
    ]
    again = pickle.loads(pickle.dumps(spec))
    assert again == spec and hash(again) == hash(spec)
    assert again.params() == make_params(
        "andrade2015", "hard", speed_kmh=12.0, overrides={"ka": 7.03, "theta0": 10.0}
    )


def test_grid_values_replace_the_base():
    base = CaseSpec(sole="soft", overrides=(("ka", 1.0), ("kk", 2.0)))
    (spec,) = grid_cases({"ka": [5.0], "sole": ["hard"]}, base=base)
    assert spec.sole == "hard" and dict(spec.overrides) == {"ka": 5.0, "kk": 2.0}


def test_same_table_serial_process_pool_threads(serial_table):
    pool = run_sweep(GRID, base=BASE, workers=2)
    assert pool.csv_text() == serial_table.csv_text()
    with ThreadPoolExecutor(max_workers=2) as ex:
        threads = run_sweep(GRID, base=BASE, executor=ex)
    assert threads.csv_text() == serial_table.csv_text()


def test_same_table_on_a_dask_local_cluster(serial_table, tmp_path):
    scratch = tmp_path / "dask"  # the workers' scratch space, not ./dask-scratch-space
    with (
        dask.config.set({"temporary-directory": str(scratch)}),
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            local_directory=str(scratch),
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        table = run_sweep(GRID, base=BASE, executor=client.get_executor())
        assert table.csv_text() == serial_table.csv_text()
        # the CLI's --scheduler reaches the same cluster
        rc = main(
            [
                "sweep",
                "--model",
                "5dof",
                "--t-max",
                str(T_MAX),
                "--grid",
                "sole=soft,hard",
                "--grid",
                "speed=8,24",
                "--grid",
                "ka=7.03,18.66",
                "--out",
                str(tmp_path),
                "--tol",
                str(DEFAULT_TOL_BW),
                "--scheduler",
                cluster.scheduler_address,
            ]
        )
    assert rc == 0
    assert scratch.is_dir()  # the scratch went where it was told
    assert (tmp_path / "sweep.csv").read_text() == serial_table.csv_text()


def test_identical_cases_run_once_and_keep_their_order():
    a, b = CaseSpec(model="4dof", t_max=T_MAX), CaseSpec(model="4dof", sole="hard", t_max=T_MAX)
    out = run_cases([a, b, a], workers=1, keep_curves=True)
    assert [o.spec for o in out] == [a, b, a]
    assert out[0] is out[2]
    assert out[0].t.shape == out[0].grf_bw.shape and out[0].grf_x_bw is None


def test_failed_case_is_a_row_not_a_crash():
    # a sole this soft (the softest plausible a, no damping) lets the foot sink 15 cm:
    # a SimulationError in the worker
    base = CaseSpec(model="4dof", t_max=0.2, overrides=(("c", 0.0),))
    table = run_sweep({"a": [0.6e6, 1e3]}, base=base, workers=1)
    ok, bad = table.rows()
    assert ok["status"] is Status.T_MAX and ok["impact_peak_bw"] is not None
    assert bad["status"] is Status.FAILED and bad["impact_peak_bw"] is None
    assert bad["error"].startswith("SimulationError:") and "\n" not in bad["error"]
    assert table.n_failed == 1


@pytest.mark.parametrize(
    "entry, words",
    [
        ("ka", "expected NAME=V1,V2"),
        ("foo=1,2", "unknown name 'foo'"),
        ("ka=1,x", "ka = 'x' N*m/rad/kg: not a number"),
        ("k1=1,1e-400", "k1 = 1e-400 N/m: underflows to 0 in double precision"),
        ("k1=1e400", "k1 = 1e400 N/m: overflows double precision"),
        ("ka=1,,2", "empty value"),
        ("sole=soft,rubber", "sole = 'rubber': unknown"),
        ("model=4dof,9dof", "model = '9dof'"),
        ("speed=nan", "must be a finite number"),
    ],
)
def test_bad_grid_entries_are_named(entry, words):
    with pytest.raises(ParameterError) as exc:
        parse_grid([entry])
    msg = str(exc.value)
    assert f"--grid {entry!r}" in msg and words in msg and "\n" not in msg


def test_duplicate_grid_name_refused():
    with pytest.raises(ParameterError, match="already on the grid"):
        parse_grid(["ka=1", "ka=2"])


def test_bad_value_in_a_case_names_the_case():
    with pytest.raises(
        ParameterError, match=r"sweep case ka=-1: ka = -1.0 N\*m/rad/kg: must be >= 0"
    ):
        grid_cases({"ka": [1.0, -1.0]})
    with pytest.raises(ParameterError, match="speed and v0 both given"):
        grid_cases({"speed": [8.0]}, base=CaseSpec(overrides=(("v0", 3.0),)))


def test_progress_bar_on_request_and_silent_otherwise():
    cases = [CaseSpec(model="4dof", t_max=T_MAX), CaseSpec(model="4dof", sole="hard", t_max=T_MAX)]
    shown = io.StringIO()
    run_cases(cases, workers=1, progress=True, stream=shown)
    assert "2/2 cases" in shown.getvalue() and shown.getvalue().endswith("\n")
    quiet = io.StringIO()  # not a terminal: auto mode stays silent
    run_cases(cases, workers=1, progress=None, stream=quiet)
    assert quiet.getvalue() == ""
    stream = io.StringIO()
    bar = progress_bar(4, enabled=True, stream=stream)
    bar.update(1)
    bar.refresh()
    assert "1/4" in stream.getvalue() and "left" in stream.getvalue()
    bar.close()


def test_cli_writes_csv_json_parquet(tmp_path):
    out = tmp_path / "sw"
    rc = main(
        [
            "sweep",
            "--model",
            "4dof",
            "--t-max",
            str(T_MAX),
            "--grid",
            "sole=soft,hard",
            "--grid",
            "k1=5000,7000",
            "--set",
            "c1=250",
            "--out",
            str(out),
            "--workers",
            "1",
        ]
    )
    assert rc == 0
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert [(r["sole"], r["k1"]) for r in rows] == [
        ("soft", "5000.0"),
        ("soft", "7000.0"),
        ("hard", "5000.0"),
        ("hard", "7000.0"),
    ]
    assert rows[0]["min_grf_x_bw"] == ""  # undefined for 4-DOF: an empty cell
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["grid"] == {"sole": ["soft", "hard"], "k1": [5000.0, 7000.0]}
    assert meta["units"]["k1"] == "N/m" and meta["base"]["overrides"] == [["c1", 250.0]]
    assert meta["statuses"] == {"liftoff": 0, "t_max": 4, "stance_end": 0, "failed": 0}
    assert [r["status"] for r in rows] == ["t_max"] * 4
    table = pq.read_table(out / "sweep.parquet").to_pylist()
    assert [r["impact_peak_bw"] for r in table] == [float(r["impact_peak_bw"]) for r in rows]
    assert table[0]["min_grf_x_bw"] is None
    # the same command again refuses to overwrite
    assert main(["sweep", "--model", "4dof", "--grid", "sole=soft", "--out", str(out)]) == 2


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--grid", "ka=1,x"], "--grid 'ka=1,x'"),
        (["--grid", "ka=1", "--set", "ka=2"], "--set ka and --grid ka both given"),
        (["--grid", "speed=8", "--speed", "12"], "--speed and --grid speed both given"),
        (["--grid", "ka=1", "--model", "models/x.xml"], "no such file (or use 4dof / 5dof)"),
        (["--grid", "ka=-3"], "sweep case ka=-3"),  # a value no case can take: the grid's error
        (["--grid", "speed=8,12", "--set", "m1=-1"], "m1 = -1.0 kg"),  # every case: before any
    ],
)
def test_cli_bad_input_exit_2_one_line(argv, words, tmp_path, capsys):
    rc = main(["sweep", *argv, "--out", str(tmp_path / "o"), "--workers", "1"])
    err = capsys.readouterr().err
    assert rc == 2 and words in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_cli_every_case_failed_writes_its_rows_and_exits_1(tmp_path, capsys):
    argv = [
        "sweep",
        "--model",
        "4dof",
        "--t-max",
        "0.2",
        "--set",
        "c=0",
        "--grid",
        "a=1e3",
        "--workers",
        "1",
    ]
    assert main([*argv, "--out", str(tmp_path / "a")]) == 1  # nothing asked for was computed
    assert "1 of 1 cases failed (every case)" in capsys.readouterr().err
    assert "failed" in (tmp_path / "a" / "sweep.csv").read_text()
    assert main([*argv, "--out", str(tmp_path / "b"), "--fail-on-error"]) == 1
    assert (tmp_path / "b" / "sweep.csv").read_text() == (tmp_path / "a" / "sweep.csv").read_text()


def _rows(out):
    return list(csv.DictReader((out / "sweep.csv").open()))


def test_bad_input_found_in_a_worker_is_that_cases_row(tmp_path, capsys):
    # the printed engine refuses --ground only inside simulate(), in the worker
    argv = [
        "sweep",
        "--model",
        "5dof",
        "--t-max",
        str(T_MAX),
        "--grid",
        "engine=printed,mujoco",
        "--ground",
        "plugin",
        "--workers",
        "2",
    ]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "1 of 2 cases failed" in err
    assert "first: 5dof andrade2015 soft printed: ParameterError: ground = 'plugin'" in err
    bad, good = _rows(tmp_path / "o")
    assert (bad["status"], good["status"]) == ("failed", "t_max")
    assert (
        bad["error"].startswith("ParameterError: ground = 'plugin'") and bad["impact_peak_bw"] == ""
    )
    assert float(good["impact_peak_bw"]) > 1.0
    meta = json.loads((tmp_path / "o" / "sweep.json").read_text())
    assert meta["failed"] == 1
    assert meta["statuses"] == {"liftoff": 0, "t_max": 1, "stance_end": 0, "failed": 1}
    # asked to, the same sweep exits 1, after writing every row
    assert main([*argv, "--out", str(tmp_path / "p"), "--fail-on-error"]) == 1
    assert (tmp_path / "p" / "sweep.csv").read_text() == (tmp_path / "o" / "sweep.csv").read_text()


def test_unphysical_cases_are_rows_unless_allowed(tmp_path, capsys):
    # 60 km/h is beyond a runner's 45 km/h (v0 <= 12.5 m/s); on a pool, in the middle of the grid
    argv = [
        "sweep",
        "--model",
        "5dof",
        "--t-max",
        str(T_MAX),
        "--grid",
        "speed=12,60,16",
        "--workers",
        "2",
    ]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 0
    rows = _rows(tmp_path / "o")
    assert [r["status"] for r in rows] == ["t_max", "failed", "t_max"]
    assert rows[1]["error"] == (
        "ParameterError: v0 = 16.6667 m/s: outside the plausible range "
        "0..12.5 m/s (allow_unphysical=True / --allow-unphysical runs it anyway)"
    )
    assert main([*argv, "--allow-unphysical", "--out", str(tmp_path / "p")]) == 0
    allowed = _rows(tmp_path / "p")
    assert [r["status"] for r in allowed] == ["t_max"] * 3
    assert float(allowed[1]["impact_peak_bw"]) > float(
        allowed[2]["impact_peak_bw"]
    )  # faster: higher
    assert [allowed[i] for i in (0, 2)] == [rows[i] for i in (0, 2)]  # the good rows are the same
    assert (
        json.loads((tmp_path / "p" / "sweep.json").read_text())["base"]["allow_unphysical"] is True
    )
    spec = CaseSpec(allow_unphysical=True)
    assert spec.simulate_kwargs()["allow_unphysical"] is True
    assert "allow_unphysical" not in CaseSpec().simulate_kwargs()


def test_any_error_of_a_case_is_its_row(monkeypatch):
    from grf_mujoco.engine import stance

    def broken(**kwargs):
        raise ZeroDivisionError("a bug\nover two lines")

    monkeypatch.setattr(stance, "simulate", broken)
    monkeypatch.setattr("grf_mujoco.study.batched.simulate_many", broken)  # the batch too
    (out,) = run_cases([CaseSpec(model="4dof", t_max=T_MAX)], workers=1)
    assert out.status is Status.FAILED and out.error == "ZeroDivisionError: a bug over two lines"


def _synthetic_table(grid, seed=0):
    # full-precision metrics, as real runs give: the estimate is sized for them
    import numpy as np

    from grf_mujoco.study.cases import CaseOutcome

    rng = np.random.default_rng(seed)
    cases = grid_cases(grid)
    outcomes = tuple(
        CaseOutcome(
            c,
            {m: float(rng.normal() * 10.0 ** rng.integers(-3, 4)) for m in METRIC_NAMES},
            Status.LIFTOFF,
            None,
            0.0,
        )
        for c in cases
    )
    return SweepTable({k: tuple(v) for k, v in grid.items()}, CaseSpec(), outcomes)


def test_the_size_estimate_is_close_to_the_files_written(tmp_path):
    grid = {
        "sole": ("soft", "hard"),
        "speed": tuple(8.0 + 0.25 * i for i in range(40)),
        "ka": tuple(5.0 + 0.125 * i for i in range(30)),
    }
    assert sweep.n_cases(grid) == 2400
    table = _synthetic_table(grid)
    table.write(tmp_path / "o")
    for name, estimate in sweep.output_bytes(grid).items():
        size = (tmp_path / "o" / name).stat().st_size
        assert 0.8 * size < estimate < 1.25 * size, (name, size, estimate)
    assert "sweep.parquet" not in sweep.output_bytes(grid, parquet=False)
    # the curves: t, grf_bw and grf_x_bw, float64, one sample per step plus touchdown
    assert sweep.curve_bytes([CaseSpec(t_max=0.03), CaseSpec(t_max=0.01, dt=5e-5)]) == 3 * 8 * (
        301 + 201
    )
    assert sweep.human_bytes(2.5e9) == "2.5 GB" and sweep.human_bytes(3.4e5) == "340 kB"


def test_a_large_sweep_gets_a_size_note_before_the_work(tmp_path, monkeypatch, capsys):
    import grf_mujoco.cli.sweep as cli_sweep

    seen = []

    def spy(cases, **kwargs):
        seen.append(capsys.readouterr().err)  # what was printed before any case ran
        return run_cases(cases, **kwargs)

    monkeypatch.setattr(cli_sweep, "run_cases", spy)
    monkeypatch.setattr(sweep, "SIZE_NOTE_BYTES", 1000.0)
    argv = [
        "sweep",
        "--model",
        "4dof",
        "--t-max",
        str(T_MAX),
        "--grid",
        "sole=soft,hard",
        "--workers",
        "1",
    ]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 0
    sizes = sweep.output_bytes({"sole": ["soft", "hard"]})
    assert seen == [
        f"grf-mujoco: note: 2 cases: the outputs will take about "
        f"{sweep.human_bytes(sum(sizes.values()))} (sweep.csv "
        f"{sweep.human_bytes(sizes['sweep.csv'])}, sweep.json 1 kB, sweep.parquet "
        f"{sweep.human_bytes(sizes['sweep.parquet'])})\n"
    ]
    monkeypatch.setattr(sweep, "SIZE_NOTE_BYTES", 100e6)
    assert main([*argv, "--out", str(tmp_path / "p")]) == 0
    assert seen[-1] == ""  # small: no note
    shown = io.StringIO()
    monkeypatch.setattr(sweep, "SIZE_NOTE_BYTES", 1000.0)
    run_cases([CaseSpec(model="4dof", t_max=T_MAX)], workers=1, keep_curves=True, stream=shown)
    assert shown.getvalue() == "note: keeping the curves of 1 cases takes up to 7 kB of memory\n"


def test_a_sweep_larger_than_the_free_space_is_refused_before_the_work(
    tmp_path, monkeypatch, capsys
):
    import collections
    import shutil

    usage = collections.namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(10**9, 10**9 - 5000, 5000))
    rc = main(
        [
            "sweep",
            "--model",
            "4dof",
            "--grid",
            "sole=soft,hard",
            "--workers",
            "1",
            "--out",
            str(tmp_path / "o"),
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "the outputs need about 0 MB, 0 MB are free" in err
    assert list(tmp_path.iterdir()) == []
