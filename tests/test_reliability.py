"""Bad input, failures during a run, threads, and outputs that are never half written."""

import json
import math
import threading

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from grf_mujoco import simulate
from grf_mujoco.cli import main
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.params import PARAMETERS, make_params
from grf_mujoco.result import Status

# one or more bad values for each rule of params.PARAMETERS
BAD_BY_RULE = {
    "positive": [0.0, -1.0, math.nan, math.inf],
    "nonnegative": [-1.0, math.nan],
    "exponent": [0.0, -0.5, 6.0],
    "downward": [0.0, 0.5],
    "angle": [85.0, -90.0, math.inf],
    "any": [math.nan, -math.inf],
}
CASES = [(name, value) for name, info in PARAMETERS.items() for value in BAD_BY_RULE[info.rule]]


@pytest.mark.parametrize("name, value", CASES, ids=[f"{n}={v}" for n, v in CASES])
def test_every_parameter_rejects_its_bad_values(name, value, tmp_path, capsys):
    unit = PARAMETERS[name].unit
    with pytest.raises(ParameterError) as info:
        make_params(**{name: value})
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"{name} = {value} {unit}: ")
    out = tmp_path / "out"
    assert main(["simulate", "--set", f"{name}={value}", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"grf-mujoco: error: {name} = ")
    assert unit in err and "Traceback" not in err
    assert not out.exists()  # nothing half written


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--set", "k1=abc"], "k1 = 'abc' N/m: not a number"),
        (["--set", "k9=1"], "'k9': unknown parameter; valid: m1"),
        (["--set", "k1"], "expected NAME=VALUE"),
        (["--preset", "x"], "preset = 'x': unknown; valid: andrade2015, liu_nigg2000"),
        (["--sole", "x"], "sole = 'x': unknown; valid: soft, hard"),
        (["--model", "6dof"], "no such file (or use 4dof / 5dof)"),
        (["--speed", "-3"], "speed = -3.0 km/h: must be finite and > 0"),
        (["--dt", "0"], "dt = 0.0 s: must be finite and > 0"),
        (["--t-max", "nan"], "t_max = nan s: must be finite and > 0"),
        (["--t-max", "1000", "--dt", "1e-5"], "exceed 5000000"),
    ],
)
def test_bad_options_exit_2_with_one_line(args, fragment, tmp_path, capsys):
    assert main(["simulate", *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1


def test_mjcf_input_errors_name_what_is_missing(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body")
    with pytest.raises(ParameterError, match="malformed MJCF: XML parse error"):
        simulate(model=bad)
    nofoot = tmp_path / "nofoot.xml"
    nofoot.write_text(
        '<mujoco><worldbody><body name="x"><joint name="x1" type="slide"/>'
        '<geom size=".1"/></body></worldbody></mujoco>'
    )
    with pytest.raises(ParameterError, match="joints must be exactly x1, r2, r3, r4"):
        simulate(model=nofoot)
    from grf_mujoco.model import mjcf_string

    text = mjcf_string(make_params(), "4dof")
    for old, new, missing in (
        ('name="foot"', 'name="heel"', "no body named 'foot'"),
        ('name="cole_b"', 'name="cole_B"', "numeric 'cole_b'"),
        ('name="touchdown"', 'name="td"', "keyframe named 'touchdown'"),
    ):
        path = tmp_path / f"{missing[:6]}.xml"
        path.write_text(text.replace(old, new))
        with pytest.raises(ParameterError, match=missing):
            simulate(model=path)


def test_a_too_large_dt_is_refused_before_running():
    with pytest.raises(SimulationError, match=r"dt = 0.005 s is too large .* use dt <= ") as info:
        simulate(make_params(), dt=0.005)
    assert info.value.time == 0.0 and len(info.value.state) == 10


def test_a_run_that_sinks_through_the_ground_raises_with_time_and_state():
    with pytest.raises(
        SimulationError, match=r"at t = 0\.0\d+ s: the foot is 15\.\d cm in the ground"
    ) as info:
        simulate(make_params(a=2000.0, c=10.0))
    assert 0.0 < info.value.time < 0.4 and np.all(np.isfinite(info.value.state))
    assert "Cole coefficients" in str(info.value)


def test_a_failed_run_leaves_the_previous_output_intact(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["simulate", "--model", "4dof", "--t-max", "0.05", "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    code = main(["simulate", "--set", "a=2000", "--set", "c=10", "--overwrite", "--out", str(out)])
    assert code == 1
    assert "simulation failed at t = " in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # no temp dirs either


def test_a_failure_while_writing_leaves_no_partial_files(tmp_path, monkeypatch, capsys):
    from grf_mujoco import plots

    out = tmp_path / "o"

    def broken(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(plots.Figure, "savefig", broken)
    assert main(["simulate", "--model", "4dof", "--t-max", "0.05", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "could not write grf.png (disk full)" in err
    assert list(tmp_path.iterdir()) == []  # no output folder, no staging folder


def test_two_soles_in_two_threads_each_get_their_own_force():
    serial = {s: simulate(make_params(sole=s), t_max=0.15) for s in ("soft", "hard")}
    results, errors = {}, []

    def run(sole):
        try:
            results[sole] = simulate(make_params(sole=sole), t_max=0.15)
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(s,)) for s in ("soft", "hard", "soft", "hard")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for sole in ("soft", "hard"):
        np.testing.assert_array_equal(results[sole].grf_n, serial[sole].grf_n)
    assert serial["hard"].metrics.impact_peak_bw - serial["soft"].metrics.impact_peak_bw > 0.3


finite = dict(allow_nan=False, allow_infinity=False)


MIN_SUCCESS_SHARE = 0.6  # measured 37 of 40 (0.92): most random physical sets are runnable


def _check_sane(r, t_max: float, dt: float) -> None:
    # every step of dt from touchdown, to t_max or to the first sample after liftoff
    np.testing.assert_allclose(r.t, dt * np.arange(len(r.t)), rtol=0, atol=1e-12)
    steps = round(t_max / dt)
    assert len(r.t) - 1 == steps if r.status == Status.T_MAX else 0 < len(r.t) - 1 <= steps
    assert np.all(np.isfinite(r.grf_bw)) and np.all(r.grf_bw >= 0.0)
    m = r.metrics
    assert 0.0 < m.stance_end_t_s <= t_max + 1e-12
    assert 0.0 <= m.impulse_bw_s <= m.peak_bw * m.stance_end_t_s + 1e-12
    for value in (m.impact_peak_bw, m.active_peak_bw, m.trough_bw):
        assert value is None or 0.0 <= value <= m.peak_bw + 1e-12
    if m.trough_bw is not None:
        assert m.trough_bw <= m.impact_peak_bw and m.trough_t_s > m.impact_peak_t_s
    json.dumps(m.to_dict(), allow_nan=False)  # no NaN sneaks into metrics.json


# an expected AccuracyWarning: dt = 2e-4 s on random sets can miss 1e-4 BW
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_any_physical_parameter_set_gives_a_sane_result_or_a_clear_error():
    """Each random set gives sane finite metrics or a one-line SimulationError, and most run.

    The share matters: a test that passed when every example raised would not
    test the results at all.
    """
    outcomes: list[str] = []

    @settings(
        max_examples=40,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow],
    )
    @given(
        kind=st.sampled_from(["4dof", "5dof"]),
        # the accepted box (params.PARAMETERS[...].plausible; body mass 22..230 kg)
        masses=st.tuples(
            st.floats(1.0, 20.0, **finite),
            st.floats(1.0, 20.0, **finite),
            st.floats(5.0, 40.0, **finite),
            st.floats(15.0, 150.0, **finite),
        ),
        ks=st.tuples(*[st.floats(0.0, 4e4, **finite)] * 5),
        cs=st.tuples(*[st.floats(0.0, 3e3, **finite)] * 3),
        a=st.floats(1e5, 3e6, **finite),
        b=st.floats(1.0, 2.0, **finite),
        d=st.floats(0.5, 1.2, **finite),
        e=st.floats(0.5, 1.5, **finite),
        v=st.tuples(st.floats(-3.0, -0.1, **finite), *[st.floats(-3.0, 0.5, **finite)] * 3),
        theta0=st.floats(-40.0, 40.0, **finite),
        omega0=st.floats(-400.0, 100.0, **finite),
        kak=st.floats(0.0, 30.0, **finite),
    )
    def one(kind, masses, ks, cs, a, b, d, e, v, theta0, omega0, kak):
        overrides = dict(zip(("m1", "m2", "m3", "m4"), masses)) | dict(
            zip(("k1", "k2", "k3", "k4", "k5"), ks)
        )
        overrides |= dict(zip(("c1", "c2", "c4"), cs)) | dict(zip(("v1", "v2", "v3", "v4"), v))
        overrides |= dict(a=a, b=b, d=d, e=e, theta0=theta0, omega0=omega0, ka=kak, kk=kak / 2)
        try:
            r = simulate(make_params(**overrides), model=kind, t_max=0.3, dt=2e-4)
        except SimulationError as exc:
            assert str(exc).count("\n") == 0 and exc.time is not None
            outcomes.append("error")
            return
        _check_sane(r, 0.3, 2e-4)
        outcomes.append("ok")

    one()
    share = outcomes.count("ok") / len(outcomes)
    print(f"{outcomes.count('ok')} of {len(outcomes)} random parameter sets ran")
    assert share >= MIN_SUCCESS_SHARE, f"only {share:.0%} of the random sets ran"


def test_a_non_finite_force_mid_run_is_caught_not_returned(monkeypatch):
    """A NaN reaching MuJoCo makes it warn (and reset the state): we raise instead."""
    from grf_mujoco.engine import callback
    from grf_mujoco.ground import cole_force

    def poisoned(x1, xdot1, *coeffs, clamp=True):
        return math.nan if x1 < -0.008 else cole_force(x1, xdot1, *coeffs, clamp=clamp)

    monkeypatch.setattr(callback, "cole_force", poisoned)
    with pytest.raises(
        SimulationError,
        match=r"at t = 0\.0\d+ s: (MuJoCo warned: mjWARN_BADQACC|the state is not finite)",
    ) as info:
        simulate(make_params(), model="4dof", ground="callback")  # the Python force, poisoned
    assert 0.0 < info.value.time < 0.05


def test_a_spring_stretched_beyond_anything_physical_is_caught():
    # no springs or dampers in the body: the upper body falls through the foot
    soft = dict(k1=0.0, k2=0.0, k3=0.0, k4=0.0, c1=0.0, c2=0.0, c4=0.0)
    with pytest.raises(SimulationError, match=r"a spring is stretched beyond 1 m") as info:
        simulate(make_params(**soft), model="4dof", t_max=1.0)
    assert 0.2 < info.value.time < 1.0


def test_an_unusable_mujoco_gl_breaks_only_rendering(tmp_path):
    """MUJOCO_GL=bogus makes `import mujoco` raise: simulation still works, render says why."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, MUJOCO_GL="bogus")
    base = [sys.executable, "-m", "grf_mujoco.cli"]
    sim = subprocess.run(
        base + ["simulate", "--model", "4dof", "--t-max", "0.05", "--out", str(tmp_path / "s")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert sim.returncode == 0, sim.stderr
    assert json.loads((tmp_path / "s" / "metrics.json").read_text())[
        "body_mass_kg"
    ] == pytest.approx(75.07)
    ren = subprocess.run(
        base + ["render", "--t-max", "0.05", "--out", str(tmp_path / "v.mp4")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert ren.returncode == 2
    assert ren.stderr.count("\n") == 1 and "MUJOCO_GL = bogus: mujoco cannot use it" in ren.stderr
    assert "Traceback" not in ren.stderr and not (tmp_path / "v.mp4").exists()


def test_plugin_and_callback_runs_in_threads_do_not_disturb_each_other():
    """Installing the Python callback while a plugin run steps raced in MuJoCo.

    (MuJoCo's 'py_mjcb_passive is null'.)
    """
    soft, hard = make_params(sole="soft"), make_params(sole="hard")
    ref = {
        "plugin": simulate(soft, t_max=0.1, ground="plugin"),
        "callback": simulate(hard, t_max=0.1, ground="callback"),
    }
    out, errors = {}, []

    def run(ground, params):
        try:
            for i in range(3):
                out[ground, i] = simulate(params, t_max=0.1, ground=ground)
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=run, args=a) for a in (("plugin", soft), ("callback", hard))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for (ground, _), res in out.items():
        np.testing.assert_array_equal(res.grf_n, ref[ground].grf_n)
    assert len(out) == 6
