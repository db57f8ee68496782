"""``--model FILE.xml`` is a first-class path: every command that takes --model runs on each
shipped MJCF file and on a user-edited copy (changed masses), and its numbers are the built
model's where the parameters are equal."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from grf_mujoco import simulate
from grf_mujoco.cli import main
from grf_mujoco.cli.model_file import read_file_model
from grf_mujoco.model.read import load_model, params_from_model

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "models").glob("*.xml"))
T_MAX = "0.05"  # s: past the impact peak (~12 ms) and its trough
EDITED_M4 = 60.0  # kg, the shipped 4-DOF's 50.34 (the 5-DOF's hip spring scales with the mass:
# an edit of its masses must change that stiffness too, or the file is refused as inconsistent)


def _edited(tmp_path: Path) -> Path:
    """A user's copy of the shipped 4-DOF file with a heavier upper body."""
    text = (ROOT / "models" / "nigg_liu_4dof.xml").read_text()
    assert text.count('mass="50.34"') == 1
    path = tmp_path / "heavier.xml"
    path.write_text(text.replace('mass="50.34"', f'mass="{EDITED_M4:g}"'))
    return path


@pytest.fixture(params=[*(p.name for p in SHIPPED), "user-edited"])
def model_file(request, tmp_path) -> Path:
    if request.param == "user-edited":
        return _edited(tmp_path)
    return ROOT / "models" / request.param


def _built(path: Path, **kw):
    """The built model of the file's kind with the parameters read back from it."""
    f = read_file_model(str(path))
    params, kind = params_from_model(load_model(path))
    return simulate(
        model=kind,
        params=params,
        dt=f.dt,
        integrator=f.integrator,
        ground=f.ground,
        clamp=f.clamp,
        t_max=float(T_MAX),
        **kw,
    )


def test_the_shipped_files_are_all_in_the_table():
    assert [p.name for p in SHIPPED] == [
        "andrade2015_5dof.xml",
        "andrade2015_5dof_plugin.xml",
        "nigg_liu_4dof.xml",
        "nigg_liu_4dof_plugin.xml",
    ]


def test_the_edited_copy_is_read_with_its_mass(tmp_path):
    base, _ = params_from_model(load_model(ROOT / "models" / "nigg_liu_4dof.xml"))
    edited, kind = params_from_model(load_model(_edited(tmp_path)))
    assert kind == "4dof" and edited.m4 == EDITED_M4 and base.m4 == 50.34
    assert math.isclose(edited.body_mass - base.body_mass, EDITED_M4 - 50.34, rel_tol=1e-12)


def test_simulate_on_the_file_is_the_built_model(model_file, tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["simulate", "--model", str(model_file), "--t-max", T_MAX, "--out", str(out)]) == 0
    got = json.loads((out / "metrics.json").read_text())
    ref = _built(model_file).metrics_record()
    assert got["body_mass_kg"] == ref["body_mass_kg"]
    for key in ("impact_peak_bw", "impact_peak_t_s", "trough_bw", "impulse_bw_s"):
        assert math.isclose(got[key], ref[key], rel_tol=1e-12, abs_tol=1e-14), key


def test_sweep_on_the_file_varies_its_values(model_file, tmp_path):
    own = read_file_model(str(model_file)).overrides["k1"]
    out = tmp_path / "w"
    grid = f"k1={own!r},{own * 1.2!r}"
    argv = ["sweep", "--model", str(model_file), "--grid", grid, "--t-max", T_MAX]
    assert main([*argv, "--workers", "1", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    ref = _built(model_file).metrics_record()
    assert float(rows[0]["body_mass_kg"]) == pytest.approx(ref["body_mass_kg"], rel=1e-9)
    # the file's own k1: the file's run (the CSV's 10 digits); 20 % stiffer: another peak
    assert float(rows[0]["impact_peak_bw"]) == pytest.approx(ref["impact_peak_bw"], rel=1e-9)
    assert float(rows[1]["impact_peak_bw"]) > float(rows[0]["impact_peak_bw"]) * 1.001


def test_sensitivity_on_the_file_is_the_built_model_with_its_values(model_file, tmp_path):
    f = read_file_model(str(model_file))
    study = ["--params", "k1,c1", "--n", "2", "--t-max", T_MAX]
    assert (
        main(["sensitivity", "--model", str(model_file), *study, "--out", str(tmp_path / "a")]) == 0
    )
    sets = [
        x for n, v in f.overrides.items() if n not in ("k1", "c1") for x in ("--set", f"{n}={v!r}")
    ]
    built = ["--model", f.kind, "--dt", repr(f.dt), "--integrator", f.integrator, *sets]
    assert main(["sensitivity", *built, *study, "--out", str(tmp_path / "b")]) == 0
    a = (tmp_path / "a" / "samples.csv").read_text()
    assert a == (tmp_path / "b" / "samples.csv").read_text() and len(a.splitlines()) > 5


def test_export_osim_on_the_file_carries_its_masses(model_file, tmp_path):
    out = tmp_path / "m.osim"
    assert main(["export-osim", "--model", str(model_file), "--out", str(out)]) == 0
    params, _ = params_from_model(load_model(model_file))
    text = out.read_text()
    assert f"<mass>{params.m4:g}</mass>" in text.replace(" ", "") or f"{params.m4:g}" in text


def test_fit_and_validate_name_the_built_kinds_in_one_line(tmp_path, capsys):
    """They fit or compare the built kinds only: a file is refused, naming what they take."""
    path = str(ROOT / "models" / "nigg_liu_4dof.xml")
    data = str(ROOT / "grf_mujoco" / "data" / "fukuchi2017" / "RBDS008runT35_Fy.csv.gz")
    fit = ["fit", "--data", data, "--mass", "69", "--model", path, "--out", str(tmp_path / "f")]
    for argv in (fit, ["validate", "--model", path, "--out", str(tmp_path / "v")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "4dof" in err and "5dof" in err
