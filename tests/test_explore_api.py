"""The explorer's server: its answers equal simulate()'s, bad input gets the CLI's one line,
the files equal `simulate --out`'s, and two sessions hammering it at once each get their runs."""

from __future__ import annotations

import contextlib
import http.client
import json
import subprocess
import sys
import threading
import urllib.parse

import numpy as np
import pytest

pytest.importorskip("starlette")

from grf_mujoco import PARAMETERS, make_params, simulate, simulate_many  # noqa: E402
from grf_mujoco.cli import main as cli_main  # noqa: E402
from grf_mujoco.explore import running  # noqa: E402
from grf_mujoco.explore.state import MAX_RUN_STEPS, MAX_T_MAX_S, MIN_DT_S  # noqa: E402
from grf_mujoco.params import SOLES  # noqa: E402


@pytest.fixture(scope="module")
def server():
    with running() as srv:
        yield srv


def get(server, path: str, *, headers: dict | None = None, conn=None) -> tuple[int, bytes, dict]:
    own = conn is None
    conn = conn or http.client.HTTPConnection(server.host, server.port, timeout=60)
    try:
        conn.request("GET", path, headers=headers or {})
        resp = conn.getresponse()
        return resp.status, resp.read(), dict(resp.getheaders())
    finally:
        if own:
            conn.close()


def get_json(server, path: str, **kw) -> tuple[int, dict]:
    status, body, _ = get(server, path, **kw)
    return status, json.loads(body)


def metrics_of(result) -> dict:
    return json.loads(result.metrics_json())  # NaN -> null, as the server sends them


def assert_is_simulate(run: dict, ref) -> None:
    """The page's run is simulate()'s up to the stance's end, bit for bit, with its metrics."""
    n = len(run["t_s"])
    assert run["t_s"] == ref.t[:n].tolist()
    assert run["grf_bw"] == ref.grf_bw[:n].tolist()
    assert run["grf_x_bw"] == (None if ref.grf_x_bw is None else ref.grf_x_bw[:n].tolist())
    assert run["metrics"] == metrics_of(ref)
    assert ref.t[n - 1] >= ref.metrics.stance_end_t_s  # the whole stance is there
    if run["status"] != "stance_end":  # it ran to simulate()'s end: liftoff or t_max
        assert n == len(ref.t) and run["status"] == str(ref.status)


def test_schema_has_every_parameter_with_unit_range_and_defaults(server):
    status, schema = get_json(server, "/api/schema")
    assert status == 200
    assert [p["name"] for p in schema["parameters"]] == list(PARAMETERS)
    for p in schema["parameters"]:
        info = PARAMETERS[p["name"]]
        assert (p["unit"], tuple(p["plausible"]), p["description"]) == (
            info.unit,
            info.plausible,
            info.description,
        )
    for preset, soles in SOLES.items():
        for sole in soles:
            assert schema["defaults"][preset][sole] == make_params(preset, sole).user_values()
    assert {p["name"] for p in schema["parameters"] if p["group"] == "sole"} == {
        "Ac",
        "a",
        "b",
        "c",
        "d",
        "e",
    }
    assert (schema["work"]["min_dt_s"], schema["work"]["max_t_max_s"]) == (MIN_DT_S, MAX_T_MAX_S)


CASES = [
    ({}, dict()),
    ({"speed": "16", "sole": "hard"}, dict(sole="hard", speed_kmh=16.0)),
    (
        {"ka": "7.03", "kk": "13.86", "speed": "12"},
        dict(speed_kmh=12.0, overrides={"ka": 7.03, "kk": 13.86}),
    ),
    ({"model": "4dof", "preset": "liu_nigg2000"}, dict(preset="liu_nigg2000")),
]


@pytest.mark.parametrize("state, expected", CASES)
def test_run_is_simulate_bit_for_bit(server, state, expected):
    status, run = get_json(server, "/api/run?" + urllib.parse.urlencode(state))
    assert status == 200, run
    model = state.get("model", "5dof")
    ref = simulate(make_params(**expected), model=model, ground="plugin")
    assert_is_simulate(run, ref)
    assert run["state"] == state and run["kind"] == model
    # the animation: the run's own states, sampled every millisecond
    frames = run["frames"]
    pos = ref.mass_positions()
    k = np.searchsorted(ref.t, 0.02)
    assert frames["t_s"][0] == 0.0 and frames["pos"][0] == pos[0].tolist()
    i = int(np.argmin(np.abs(np.asarray(frames["t_s"]) - ref.t[k])))
    # interpolated on the run's own (uneven) samples at the frame's time
    at = frames["t_s"][i]
    expected_pos = [[np.interp(at, ref.t, pos[:, m, c]) for c in range(2)] for m in range(4)]
    np.testing.assert_allclose(frames["pos"][i], expected_pos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        frames["grf_bw"][i], np.interp(at, ref.t, ref.grf_bw), rtol=0, atol=1e-9
    )


def test_body_mass_scales_the_four_masses(server):
    status, run = get_json(server, "/api/run?body_mass=60&sole=hard")
    assert status == 200, run
    base = make_params(sole="hard")
    masses = np.array(run["masses_kg"])
    assert masses.sum() == pytest.approx(60.0, abs=1e-12)
    np.testing.assert_allclose(
        masses / masses.sum(),
        np.array([base.m1, base.m2, base.m3, base.m4]) / base.body_mass,
        rtol=1e-14,
    )
    ref = simulate(
        make_params(sole="hard", overrides=dict(zip(("m1", "m2", "m3", "m4"), masses))),
        ground="plugin",
    )
    assert_is_simulate(run, ref)


def cli_error(capsys, *argv) -> str:
    """The CLI's one-line message for the same mistake (exit 2)."""
    assert cli_main(["simulate", *argv, "--out", "/nonexistent-never-written"]) == 2
    return capsys.readouterr().err.strip().removeprefix("grf-mujoco: error: ")


@pytest.mark.parametrize(
    "query, argv",
    [
        ("ka=abc", ["--set", "ka=abc"]),
        ("ka=100", ["--set", "ka=100"]),
        ("m1=1e400", ["--set", "m1=1e400"]),
        ("sole=medium", ["--sole", "medium"]),
        ("preset=nigg", ["--preset", "nigg"]),
        ("model=4dof&speed=12", ["--model", "4dof", "--speed", "12"]),
    ],
)
def test_bad_value_gets_the_cli_line(server, capsys, query, argv):
    status, body = get_json(server, "/api/run?" + query)
    assert status == 400
    expected = cli_error(capsys, *argv)
    if "4-DOF" in expected:  # the page has no --options: it says "clear it"
        assert body["error"].startswith("speed = 12 km/h: the 4-DOF model has no leg rotation")
    else:
        assert body["error"] == expected


@pytest.mark.parametrize(
    "query, message",
    [
        ("foo=1", "'foo': unknown setting; valid: model preset"),
        ("dt=1e-7", f"dt = 1e-7 s: the explorer takes steps of at least {MIN_DT_S:g} s"),
        ("t_max=5", f"t_max = 5 s: the explorer runs 0 < t_max <= {MAX_T_MAX_S:g} s"),
        (
            "dt=2e-6",
            f"t_max = 0.4 s with dt = 2e-06 s: 2e+05 steps, over the explorer's {MAX_RUN_STEPS}",
        ),
        ("ka=1&ka=2", "ka: given twice ('1' and '2'); give it once"),
        ("ka=" + "1" * 50, "ka = '" + "1" * 40 + "'...: longer than 40 characters"),
        ("unphysical=yes", "unphysical = 'yes': must be 1 or 0"),
        ("body_mass=-3", "body_mass = -3 kg: must be finite and > 0"),
        ("speed=12&v0=3", "speed and v0 both given"),
        ("speed=0", "speed = 0.0 km/h: must be finite and > 0"),
    ],
)
def test_bounds_and_refusals(server, query, message):
    status, body = get_json(server, "/api/run?" + query)
    assert status == 400
    assert body["error"].startswith(message) and "\n" not in body["error"]


def test_unphysical_flag_lets_the_run_through(server):
    assert get_json(server, "/api/run?ka=100")[0] == 400
    status, run = get_json(server, "/api/run?ka=100&unphysical=1")
    assert status == 200
    assert_is_simulate(run, simulate(make_params(ka=100), ground="plugin", allow_unphysical=True))


def test_failed_run_is_one_line_422(server):
    status, body = get_json(server, "/api/run?unphysical=1&m4=1000&a=1000")
    assert status == 422
    # a 1,000 kg body on a sole 1,000x too soft: it sinks through the ground
    assert body["error"].startswith("the run failed: simulation failed at t = ")
    assert "in the ground" in body["error"]
    assert "\n" not in body["error"] and "Traceback" not in body["error"]


def test_long_query_unknown_paths_and_foreign_hosts_are_refused(server):
    status, body = get_json(server, "/api/run?" + "&".join(f"x{i}=1" for i in range(800)))
    assert status == 414 and "over the explorer's 4096" in body["error"]
    for path in (
        "/api/file/grf.png",
        "/api/file/..%2F..%2Fetc%2Fpasswd",
        "/../../etc/passwd",
        "/explorer.py",
        "/static/index.html",
        "/api/file/%2Fetc%2Fpasswd",
    ):
        status, body, _ = get(server, path)
        assert status == 404, path
        assert b"root:" not in body
    status, _, _ = get(server, "/api/schema", headers={"Host": "attacker.example"})
    assert status == 400  # DNS rebinding: another site's name for 127.0.0.1 is not answered


def test_page_loads_nothing_from_elsewhere(server):
    status, html, headers = get(server, "/")
    assert status == 200
    csp = headers["content-security-policy"]
    assert "default-src 'self'" in csp and "connect-src 'self'" in csp
    for name in ("/", "/explorer.js", "/plots.js", "/stage.js", "/explorer.css"):
        text = get(server, name)[1].decode()
        assert "http://" not in text and "https://" not in text, name
    status, js, _ = get(server, "/plotly.min.js")
    assert status == 200 and js.startswith(b"/**\n* plotly.js v")


def test_files_are_what_simulate_out_writes(server, tmp_path, capsys):
    state = {"speed": "16", "sole": "hard", "kk": "6.06"}
    files = {}
    for name in ("grf.csv", "metrics.json", "params.json"):
        status, files[name], headers = get(
            server, f"/api/file/{name}?" + urllib.parse.urlencode(state)
        )
        assert status == 200 and headers["content-disposition"] == f'attachment; filename="{name}"'
    out = tmp_path / "cli"
    assert (
        cli_main(
            [
                "simulate",
                "--speed",
                "16",
                "--sole",
                "hard",
                "--set",
                "kk=6.06",
                "--ground",
                "plugin",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    capsys.readouterr()
    assert files["grf.csv"] == (out / "grf.csv").read_bytes()
    assert files["metrics.json"] == (out / "metrics.json").read_bytes()
    mine, cli = json.loads(files["params.json"]), json.loads((out / "params.json").read_text())
    assert mine.pop("command") == "grf-mujoco simulate --params params.json --out DIR"
    cli.pop("command")
    assert mine == cli
    # and the downloaded params.json reruns the run exactly
    (tmp_path / "params.json").write_bytes(files["params.json"])
    assert (
        cli_main(
            [
                "simulate",
                "--params",
                str(tmp_path / "params.json"),
                "--out",
                str(tmp_path / "rerun"),
            ]
        )
        == 0
    )
    capsys.readouterr()
    assert (tmp_path / "rerun" / "grf.csv").read_bytes() == files["grf.csv"]


def test_two_sessions_at_once_each_get_their_own_runs(server):
    """~100 rapid changes from two keep-alive connections (two tabs) at once, some of them bad."""
    speeds = [8 + 0.5 * i for i in range(25)]
    kas = [5 + 0.75 * i for i in range(25)]
    clean = {
        "a": [{"speed": f"{s:g}"} for s in speeds],
        "b": [{"sole": "hard", "ka": f"{k:g}"} for k in kas],
    }
    expected = {}
    for key, params in (
        ("a", [make_params(speed_kmh=s) for s in speeds]),
        ("b", [make_params(sole="hard", ka=k) for k in kas]),
    ):
        for state, result in zip(clean[key], simulate_many(params, stop="stance")):
            expected[(key, tuple(sorted(state.items())))] = result
    plans = {key: states * 2 for key, states in clean.items()}
    for plan in plans.values():
        for i in range(4, len(plan), 10):
            plan[i] = dict(plan[i], kk="abc")  # a bad value now and then
    answers: dict[str, list] = {"a": [], "b": []}

    def session(key: str) -> None:
        conn = http.client.HTTPConnection(server.host, server.port, timeout=60)
        with contextlib.closing(conn):
            for state in plans[key]:
                answers[key].append(
                    (
                        state,
                        *get_json(server, "/api/run?" + urllib.parse.urlencode(state), conn=conn),
                    )
                )

    threads = [threading.Thread(target=session, args=(k,)) for k in plans]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    for key, plan in plans.items():
        assert len(answers[key]) == len(plan)
        for state, status, body in answers[key]:
            if "kk" in state:
                assert status == 400 and body["error"] == "kk = 'abc' N*m/rad/kg: not a number"
                continue
            assert status == 200 and body["state"] == state
            ref = expected[(key, tuple(sorted(state.items())))]
            assert body["grf_bw"] == ref.grf_bw.tolist() and body["metrics"] == metrics_of(ref)
    assert get_json(server, "/api/schema")[0] == 200  # still up


def test_command_serves_and_refuses_a_taken_port(capsys):
    proc = subprocess.Popen(
        [sys.executable, "-m", "grf_mujoco.cli", "explore", "--port", "0", "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        assert line.startswith("grf-mujoco explore: http://127.0.0.1:"), line + proc.stderr.read()
        url = urllib.parse.urlparse(line.split()[2])
        conn = http.client.HTTPConnection(url.hostname, url.port, timeout=30)
        conn.request("GET", "/api/run?sole=hard")
        assert json.loads(conn.getresponse().read())["metrics"] == metrics_of(
            simulate(make_params(sole="hard"), ground="plugin")
        )
        assert cli_main(["explore", "--port", str(url.port), "--no-browser"]) == 2
        err = capsys.readouterr().err
        assert (
            err.startswith(
                f"grf-mujoco: error: --port = {url.port}: cannot listen on 127.0.0.1:{url.port}"
            )
            and len(err.strip().splitlines()) == 1
        )
        assert cli_main(["explore", "--port", "70000", "--no-browser"]) == 2
        assert "--port = 70000: must be a whole number in 0..65535" in capsys.readouterr().err
    finally:
        proc.terminate()
        proc.wait(timeout=30)
