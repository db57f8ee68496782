"""The fast path: one compiled model written case by case, rolled out in chunks to the stance end.

Why stopping once the stance's end is certain cannot change a metric
(grf_mujoco/engine/stop.py refers here).  ``compute_metrics`` without
liftoff ends the stance at the deep minimum i: the first prominent minimum
(prominence >= P = PROMINENCE_BW) at or after 80 ms, after the first
prominent maximum, below half the GRF's peak before it.  Let the curve so
far (the prefix) have such an i and a later sample c with
y[c] >= y[i] + M, M >= P.  An extremum's prominence is its height above the
higher of two bases, each the lowest (for a maximum) value between it and
the nearest higher sample on that side, or the curve's end; adding samples
can only lengthen an unterminated interval, so bases only fall and
prominences only grow.  (1) i stays prominent.  (2) A minimum j < i whose
right interval is unterminated has y >= y[j] up to now, so y[c] >= y[j] + M
lies in it: its right base is already >= y[j] + P and its fate rests on the
left, which is past.  (3) A maximum k < i whose right interval is
unterminated has y[k] >= y[c] >= y[i] + M with y[i] inside it: likewise
final.  (4) The 80 ms rule, the half-peak rule and local-extremum tests
before c use past samples only.  So every extremum before i, i itself and
every value up to i are those of any longer run, and so are all metrics,
which read nothing after i.  The first such c does not depend on how the
run was chunked.  The tests below check this on synthetic curves, every
prefix, and on random stances against runs to t_max.
"""

from collections import Counter

import mujoco
import numpy as np
import pytest

from grf_mujoco import simulate
from grf_mujoco.engine.batch import simulate_many
from grf_mujoco.engine.fast import Template, writable
from grf_mujoco.engine.flight import Case, Job, run_cases
from grf_mujoco.engine.loop import prepare_model, run_stance
from grf_mujoco.engine.schedule import Schedule
from grf_mujoco.engine.stop import STOP_MARGIN_BW, Progress, certain_stance_end, chunk_events
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.metrics import compute_metrics
from grf_mujoco.model.build import rollout_spec
from grf_mujoco.params import PARAMETERS, make_params
from grf_mujoco.result import Status

SCALED = (
    "m1",
    "m2",
    "m3",
    "m4",
    "I_shank",
    "R2",
    "R3",
    "k1",
    "k2",
    "k3",
    "k4",
    "k5",
    "c1",
    "c2",
    "c4",
    "ka",
    "kk",
    "Ac",
    "a",
    "c",
)


def plausible(rng: np.random.Generator):
    """A runner near a preset: each parameter x0.6..1.6 of it, exponents +-0.25, 5-30 km/h."""
    while True:
        base = make_params(
            rng.choice(["andrade2015", "liu_nigg2000"]),
            rng.choice(["soft", "hard"]),
            speed_kmh=rng.uniform(5.0, 30.0),
        )
        values = {k: v for k, v in base.user_values().items() if v is not None}
        for name in SCALED:
            values[name] *= float(np.exp(rng.uniform(np.log(0.6), np.log(1.6))))
        for name in ("b", "d", "e"):
            values[name] += float(rng.uniform(-0.25, 0.25))
        for name in ("v2", "v3", "v4"):
            values[name] += float(rng.uniform(-0.5, 0.5))
        values["theta0"] += float(rng.uniform(-10.0, 10.0))
        values = {k: float(np.clip(v, *PARAMETERS[k].plausible)) for k, v in values.items()}
        try:
            return make_params(base.preset, base.sole, **values)
        except ParameterError:
            continue


def wide(rng: np.random.Generator):
    """Anything a running human might be (the box of test_reliability)."""
    return make_params(
        m1=rng.uniform(1, 20),
        m2=rng.uniform(1, 20),
        m3=rng.uniform(5, 40),
        m4=rng.uniform(15, 150),
        **{k: rng.uniform(0, 4e4) for k in ("k1", "k2", "k3", "k4", "k5")},
        **{k: rng.uniform(0, 3e3) for k in ("c1", "c2", "c4")},
        a=10 ** rng.uniform(5, 6.5),
        b=rng.uniform(1, 2),
        d=rng.uniform(0.5, 1.2),
        e=rng.uniform(0.5, 1.5),
        v1=rng.uniform(-3, -0.1),
        **{k: rng.uniform(-3, 0.5) for k in ("v2", "v3", "v4")},
        theta0=rng.uniform(-40, 40),
        omega0=rng.uniform(-400, 100),
        ka=rng.uniform(0, 30),
        sole=str(rng.choice(["soft", "hard"])),
    )


def _same(a, b):
    for name in ("t", "q", "qd", "grf_n", "grf_x_n"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.metrics == b.metrics and a.status == b.status


def _mjb(m: mujoco.MjModel) -> bytes:
    buffer = np.zeros(mujoco.mj_sizeModel(m), dtype=np.uint8)
    mujoco.mj_saveModel(m, None, buffer)
    return buffer.tobytes()


# ---- one compile, each case written -----------------------------------------------------------
@pytest.mark.parametrize("kind", ["4dof", "5dof"])
def test_a_written_model_is_byte_for_byte_a_compiled_one(kind):
    rng = np.random.default_rng(7)
    cases = [plausible(rng) for _ in range(8)] + [wide(rng) for _ in range(8)]
    cases.append(make_params(R4=0.0, k1=0.0, c2=0.0, ka=0.0, kk=0.0, c=0.0))
    for dt, integrator, clamp in ((1e-4, "RK4", True), (3e-4, "Euler", False)):
        template = Template(kind, dt=dt, integrator=integrator, clamp=clamp)
        m = template.copy()
        for p in cases:  # each written over the one before
            assert template.write(m, p)
            fresh = rollout_spec(p, kind, dt=dt, integrator=integrator, clamp=clamp).compile()
            assert _mjb(m) == _mjb(fresh)


def test_a_case_the_compiler_refuses_is_reported_in_its_place():
    tiny = make_params(I_shank=1e-9)  # the leg holds I_shank less its point masses' 3e-8 kg*m^2
    assert not writable(tiny, "5dof") and writable(make_params(), "5dof")
    good = [make_params(), make_params(sole="hard")]
    out = simulate_many(
        [good[0], tiny, good[1]], model="5dof", t_max=0.05, errors="return", allow_unphysical=True
    )
    assert isinstance(out[1], ParameterError) and "\n" not in str(out[1])
    assert "mass and inertia of moving bodies must be larger than mjMINVAL" in str(out[1])
    for p, got in zip(good, (out[0], out[2])):
        _same(got, simulate(p, t_max=0.05, ground="plugin"))


# ---- the same steps as simulate() -------------------------------------------------------------
@pytest.mark.parametrize("kind", ["4dof", "5dof"])
@pytest.mark.parametrize(
    "integrator, clamp", [("RK4", False), ("Euler", True), ("implicitfast", True)]
)
# an expected AccuracyWarning: Euler/implicitfast at 1e-4 s miss 1e-4 BW: compared step for step
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_the_fast_path_is_the_stepping_loop_at_the_same_steps(kind, integrator, clamp):
    """simulate_many against prepare_model + run_stance (one mj_step at a time from Python):
    with the plugin bit for bit, with the Python callback ground to 1e-12 BW."""
    rng = np.random.default_rng(3)
    params = [make_params(sole="hard", speed_kmh=24.0), plausible(rng)]
    numerics = dict(dt=1e-4, integrator=integrator, clamp=clamp)
    got = simulate_many(params, model=kind, t_max=0.25, nthread=2, **numerics)
    for p, r in zip(params, got):
        _same(r, run_stance(prepare_model(p, kind, ground="plugin", **numerics), t_max=0.25))
        callback = run_stance(prepare_model(p, kind, ground="callback", **numerics), t_max=0.25)
        np.testing.assert_array_equal(r.t, callback.t)
        np.testing.assert_allclose(r.grf_bw, callback.grf_bw, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
def test_results_do_not_depend_on_the_chunks_threads_or_slots(kind, monkeypatch):
    rng = np.random.default_rng(5)
    params = [wide(rng) for _ in range(5)] + [plausible(rng), make_params(speed_kmh=24.0)]
    cases = list(enumerate(params))
    template = Template(kind, dt=1e-4, integrator="RK4", clamp=True)
    statuses = set()
    for stop in ("liftoff", "stance"):
        base = run_cases(
            template,
            [Job(Case(i, p), Schedule.uniform(1e-4)) for i, p in cases],
            t_max=0.3,
            stop=stop,
            nthread=2,
        )
        monkeypatch.setattr("grf_mujoco.engine.flight.SLOTS_PER_LANE", 1)  # slots reused
        chunked = Schedule(1e-4, 1e-4, 1.0, 7)
        other = run_cases(
            template, [Job(Case(i, p), chunked) for i, p in cases], t_max=0.3, stop=stop, nthread=1
        )
        monkeypatch.undo()
        assert sorted(base) == sorted(other) == [i for i, _ in cases]
        for i in base:
            _same(other[i], base[i])
        statuses |= {r.status for r in base.values()}
    expected = {Status.T_MAX, Status.STANCE_END} | ({Status.LIFTOFF} if kind == "5dof" else set())
    assert statuses >= expected


# ---- each case stops when its stance is over --------------------------------------------------
def _curves(rng: np.random.Generator, n: int):
    """GRF-like curves: impact, active peak, dip, bounce; quantized so plateaus and ties occur."""
    t = np.arange(400) * 1e-3
    for _ in range(n):
        y = np.zeros_like(t)
        for _ in range(rng.integers(2, 6)):
            centre, width = rng.uniform(0.0, 0.4), rng.uniform(0.005, 0.08)
            y += rng.uniform(0.2, 2.5) * np.exp(-0.5 * ((t - centre) / width) ** 2)
        y *= np.clip(t / 0.01, 0.0, 1.0)
        yield t, np.round(y, int(rng.integers(1, 4)))


def test_a_certain_stance_end_is_final_on_every_prefix():
    rng = np.random.default_rng(1)
    checked = 0
    for t, y in _curves(rng, 60):
        full = compute_metrics(t, y, body_mass_kg=70.0, liftoff_t_s=None)
        first = None
        for n in range(2, len(t) + 1):
            c = certain_stance_end(t[:n], y[:n])
            if c is not None:
                first = c if first is None else first
                assert c == first  # every longer prefix names the same first certain sample
        if first is None:
            continue
        checked += 1
        assert y[first] >= y[int(round(full.stance_end_t_s / 1e-3))] + STOP_MARGIN_BW
        assert (
            compute_metrics(t[: first + 1], y[: first + 1], body_mass_kg=70.0, liftoff_t_s=None)
            == full
        )
    assert checked >= 20  # the property was tested, not skipped


@pytest.mark.parametrize("kind", ["4dof", "5dof"])
# an expected AccuracyWarning: dt = 1e-4 s on wide sets misses 1e-4 BW: the stop is tested
@pytest.mark.filterwarnings("ignore::grf_mujoco.errors.AccuracyWarning")
def test_stopping_at_the_stance_end_keeps_the_metrics_of_a_run_to_t_max(kind):
    rng = np.random.default_rng(11)
    params = [plausible(rng) for _ in range(20)] + [wide(rng) for _ in range(20)]

    # at one uniform step: the chunking and the stop are the only differences (with the
    # engine's own steps, a longer run may be refined for its longer curve)
    def run(stop):
        return simulate_many(
            params, model=kind, stop=stop, errors="return", allow_unphysical=True, dt=1e-4
        )

    fast, lift, full = run("stance"), run("liftoff"), run("t_max")
    seen = Counter()
    for f, lo, u in zip(fast, lift, full):
        if isinstance(f, Exception):  # failed before its stance ended: as the liftoff run
            assert str(f) == str(lo)
            continue
        seen[f.status] += 1
        if isinstance(lo, SimulationError):  # failed after the stance's end: not reached
            assert f.status is Status.STANCE_END and lo.time > f.t[-1]
            continue
        n = len(f.t)
        for name in ("t", "q", "qd", "grf_n", "grf_x_n"):
            if getattr(f, name) is not None:
                np.testing.assert_array_equal(getattr(f, name), getattr(lo, name)[:n])
        if f.status is Status.STANCE_END:
            assert len(lo.t) > n and f.metrics == u.metrics
            if lo.status is Status.LIFTOFF:  # the documented difference: liftoff after the wave
                seen["liftoff after the stance wave"] += 1
                assert lo.metrics.liftoff_t_s > f.metrics.stance_end_t_s
            else:
                assert f.metrics == lo.metrics
        else:
            _same(f, lo)
    assert seen[Status.STANCE_END] >= 5 and seen["liftoff after the stance wave"] <= 3, seen


# ---- a bad case is reported in its place ------------------------------------------------------
@pytest.mark.parametrize("where", [0, 2])
def test_a_bad_case_anywhere_is_reported_and_the_others_returned(where):
    good = [make_params(sole=s, speed_kmh=v) for s, v in (("soft", 10.0), ("hard", 24.0))]
    sinking = make_params(a=2000.0, c=10.0)  # the foot sinks 15 cm
    implausible = make_params(m4=400.0)
    for bad, error in ((sinking, SimulationError), (implausible, ParameterError)):
        params = list(good)
        params.insert(where, bad)
        out = simulate_many(params, model="5dof", stop="stance", errors="return")
        assert isinstance(out[where], error) and "\n" not in str(out[where])
        rest = [r for i, r in enumerate(out) if i != where]
        for p, r in zip(good, rest):
            _same(r, simulate_many([p], model="5dof", stop="stance")[0])
            ref = simulate(p, ground="plugin")
            np.testing.assert_array_equal(r.q, ref.q[: len(r.q)])
    with pytest.raises(SimulationError, match=r"the foot is 15.\d cm in the ground"):
        simulate_many([good[0], sinking], model="5dof", stop="stance")


def _chunk(x1: list[float], times: list[float]) -> np.ndarray:
    """A 4-DOF chunk: time, x1 as given, the rest still."""
    states = np.zeros((len(x1), 9))
    states[:, 0], states[:, 1] = times, x1
    return states


@pytest.mark.parametrize(
    "reset_at, expected",
    [(1, ("warned", 1)), (3, ("warned", 3)), (5, ("warned", 5)), (6, ("liftoff", 5))],
)
def test_a_reset_before_the_end_makes_the_case_rerun_alone(reset_at, expected):
    """MuJoCo resets a data it warns on (x1 to 0, time to dt): no false liftoff, no lost warning."""
    dt = 1e-4
    x1 = [-0.001, -0.002, -0.001, -0.0005, 0.0001, 0.0002, 0.0003]  # liftoff at row 4: sample 5
    times = [dt * (i + 1) for i in range(len(x1))]
    x1[reset_at:] = [0.0] * (len(x1) - reset_at)  # the reset state, repeated by rollout
    times[reset_at:] = [dt] * (len(x1) - reset_at)
    states = _chunk(x1, times)
    run = Progress(
        make_params(),
        "4dof",
        np.zeros(9),
        t_max=0.01,
        stop="liftoff",
        schedule=Schedule.uniform(dt),
        clamp=True,
    )
    events = chunk_events(states[None], np.zeros((1, 9)), "4dof", liftoff=True)
    end = run.extend(states, None, *(int(e[0]) for e in events))
    assert (end.how, end.sample) == expected  # warned: the sample before the stalled time


def test_bad_stop_arguments_are_named():
    with pytest.raises(
        ParameterError, match="stop = 'sometimes': unknown; valid: liftoff, t_max, stance"
    ):
        simulate_many([make_params()], stop="sometimes")
    with pytest.raises(ParameterError, match="dt = -1"):
        simulate_many([make_params()], dt=-1.0, errors="return")
