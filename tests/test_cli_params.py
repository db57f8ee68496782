"""``grf-mujoco params`` and the simulate command's habits: input errors before the
output folder's, help texts that say what every ``--set`` name is."""

from __future__ import annotations

import pytest

from grf_mujoco import cli
from grf_mujoco.params import PARAMETERS, PRESETS, make_params

DOCS = __import__("pathlib").Path(__file__).resolve().parents[1] / "docs" / "parameters.md"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_params_lists_every_name_with_its_unit_range_and_each_presets_default(capsys):
    code, out, err = run(capsys, "params")
    assert code == 0 and err == ""
    lines = out.splitlines()
    header = ["name", "unit", "rule", "plausible", *PRESETS, "what"]
    assert lines[0].split() == header
    starts = [lines[0].index(f"{h} ") if h != "what" else lines[0].index(h) for h in header]
    rows = {
        line.split()[0]: [line[a:b].strip() for a, b in zip(starts, [*starts[1:], None])]
        for line in lines[1 : 1 + len(PARAMETERS)]
    }
    assert list(rows) == list(PARAMETERS)
    defaults = {p: make_params(p) for p in PRESETS}
    for name, info in PARAMETERS.items():
        fields = rows[name]
        assert fields[1] == info.unit
        lo, hi = (float(x) for x in fields[3].split(".."))
        assert (lo, hi) == pytest.approx(info.plausible, rel=1e-5)
        for i, preset in enumerate(PRESETS):
            value = defaults[preset].user_values()[name]
            if value is None:  # the speed sets omega0
                assert fields[4 + i] == ""
                continue
            assert float(fields[4 + i]) == pytest.approx(value, rel=1e-5), (name, preset)
        assert fields[2] in ("> 0", ">= 0", "any", "< 0", "in (0, 5]", "within +-80")
        assert fields[-1] == info.description
    # the user-unit defaults are the simulated SI values: theta0 printed in degrees
    theta0_deg = float(rows["theta0"][4])
    assert theta0_deg * PARAMETERS["theta0"].to_si == pytest.approx(
        defaults[next(iter(PRESETS))].theta0
    )


def test_params_markdown_is_docs_parameters_md(capsys):
    code, out, _ = run(capsys, "params", "--markdown")
    assert code == 0 and out == DOCS.read_text()


def test_simulate_help_says_where_the_set_names_are_explained(capsys):
    with pytest.raises(SystemExit) as done:
        cli.main(["simulate", "--help"])
    assert done.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "`grf-mujoco params` lists what each name is" in text
    assert "[--tol BW]" in text  # the synopsis argparse prints carries --tol
    assert "rerun, exactly, the run a params.json records" in text


@pytest.mark.parametrize(
    "args, message",
    [
        (["--model", "4dof", "--speed", "12"], "speed = 12 km/h"),
        (["--dt", "-1"], "dt = -1.0 s"),
        (["--t-max", "0"], "t_max = 0.0 s"),
        (["--tol", "0"], "tol_bw = 0.0 BW"),
        (["--set", "m1=151"], "m1 = 151 kg"),  # implausible, refused before the folder
    ],
)
def test_input_errors_come_before_the_output_folders(tmp_path, capsys, args, message):
    out = tmp_path / "run"
    out.mkdir()
    (out / "grf.csv").write_text("an earlier run's file\n")  # refused without --overwrite
    code, stdout, err = run(capsys, "simulate", *args, "--out", str(out))
    assert code == 2 and stdout == ""
    assert err.startswith("grf-mujoco: error: ") and err.count("\n") == 1
    assert message in err and "--overwrite" not in err, err
    assert (out / "grf.csv").read_text() == "an earlier run's file\n"
    # the same folder with valid inputs: now the folder is the error
    code, _, err = run(capsys, "simulate", "--t-max", "0.01", "--out", str(out))
    assert code == 2 and "--overwrite" in err
