"""The fast path fuzzed: random parameter sets from the whole accepted box.

Every case draws every parameter within ``PARAMETERS[name].plausible`` and
the body mass within ``BODY_MASS_KG`` (uniform, log-uniform over wide ranges,
or an end of the range), either sole's Cole coefficients or random ones, for
both models, and runs through ``simulate_many(..., errors="return")``
(MuJoCo rollout + native plugin).  Each outcome must be a sane result or a
clear error; anything else fails with the case printed, ready to rerun.  A
seeded sample of the sane results is checked against the reference
integrator.  The batch costs ~12-20 s on two loaded cores (the rollout steps
every case to t_max: ~7 us a step).
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass

import numpy as np
import pytest
from grf_checks import peak_room

from grf_mujoco import simulate, simulate_many
from grf_mujoco.engine.accuracy import DEFAULT_TOL_BW
from grf_mujoco.engine.timestep import fastest_rate
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.params import BODY_MASS_KG, PARAMETERS, PRESETS, SOLES, make_params
from grf_mujoco.reference import grf_at
from grf_mujoco.result import StanceResult, Status

SEED = 20150415
N_CASES = 1000
T_MAX = 0.25  # s
DT = 1e-4  # s: the default step
MASSES = ("m1", "m2", "m3", "m4")
COLE = ("Ac", "a", "b", "c", "d", "e")
END_SHARE = 0.1  # of draws at an end of the range (both ends are accepted)
WIDE = 100.0  # a range wider than this factor is also drawn log-uniformly
# sane: measured 64.7-66.6 % over seeds 1, 2, 3 and SEED; the errors, for SEED: dt too
# large for the contact 290, foot through the ground 17, a spring stretched 11, the leg
# fallen 12, the foot lifted at touchdown 4.  Too few sane results would leave the
# checks below untested.
MIN_SANE_SHARE = 0.55
N_REFERENCE = 8


@dataclass(frozen=True)
class Case:
    kind: str
    preset: str
    sole: str
    overrides: dict

    def params(self):
        return make_params(self.preset, self.sole, overrides=self.overrides)

    def __str__(self) -> str:
        return (
            f"simulate(make_params({self.preset!r}, {self.sole!r}, **{self.overrides!r}), "
            f"model={self.kind!r}, t_max={T_MAX}, ground='plugin')"
        )


def _draw(rng: np.random.Generator, name: str) -> float:
    """A value of ``name`` in its plausible range (ends excluded only where its rule is strict)."""
    info = PARAMETERS[name]
    lo, hi = info.plausible
    strict = info.rule in ("positive", "downward")  # 0 is refused there
    if rng.random() < END_SHARE:
        return float(rng.choice([x for x in (lo, hi) if not (strict and x == 0.0)]))
    if hi > 0 and lo >= 0 and rng.random() < 0.5 and (lo == 0 or hi / lo > WIDE):
        low = lo if lo > 0 else hi / WIDE**2
        return float(math.exp(rng.uniform(math.log(low), math.log(hi))))
    value = float(rng.uniform(lo, hi))
    return value if not (strict and value == 0.0) else hi / 2


def _masses(rng: np.random.Generator) -> dict[str, float]:
    """m1..m4, each within its range, their sum within BODY_MASS_KG."""
    while True:
        total = rng.uniform(*BODY_MASS_KG)
        masses = total * rng.dirichlet(np.ones(4))
        ranges = [PARAMETERS[m].plausible for m in MASSES]
        if all(lo <= v <= hi for v, (lo, hi) in zip(masses, ranges)):
            return dict(zip(MASSES, map(float, masses)))


def _case(rng: np.random.Generator) -> Case:
    preset = str(rng.choice(list(PRESETS)))
    sole = str(rng.choice(list(SOLES[preset])))
    kind = str(rng.choice(["4dof", "5dof"]))
    overrides = _masses(rng)
    own_cole = rng.random() < 0.5  # else the sole's
    rotation = "omega0" if rng.random() < 0.5 else "v0"  # v0 sets omega0 = -v0/R3
    for name in PARAMETERS:
        if name in MASSES or (name in COLE and own_cole) or name in ("omega0", "v0"):
            continue
        overrides[name] = _draw(rng, name)
    overrides[rotation] = _draw(rng, rotation)
    return Case(kind, preset, sole, overrides)


def _insane(r: StanceResult) -> list[str]:
    """What is wrong with a result (empty when it is sane)."""
    m, problems = r.metrics, []
    if r.status not in (Status.LIFTOFF, Status.T_MAX):
        problems.append(f"status {r.status}")
    if not (np.all(np.isfinite(r.grf_bw)) and np.all(r.grf_bw >= 0.0)):
        problems.append("GRF not finite or negative")
    if not (r.t[0] == 0.0 and np.all(np.diff(r.t) > 0) and r.t[-1] <= T_MAX + DT):
        problems.append(f"time samples 0..{r.t[-1]} s")
    if not 0.0 < m.stance_end_t_s <= T_MAX + 1e-12:
        problems.append(f"stance end {m.stance_end_t_s} s outside (0, t_max]")
    if (r.status is Status.LIFTOFF) != (m.liftoff_t_s == m.stance_end_t_s):
        problems.append(
            f"status {r.status} but liftoff {m.liftoff_t_s}, stance end {m.stance_end_t_s}"
        )
    if not 0.0 <= m.impulse_bw_s <= m.peak_bw * m.stance_end_t_s + 1e-12:
        problems.append(f"impulse {m.impulse_bw_s} BW*s vs peak x stance end")
    top = r.grf_bw[r.t <= m.stance_end_t_s].max()
    if not top <= m.peak_bw <= top + peak_room(r.t, r.grf_bw, m.stance_end_t_s):
        problems.append(f"peak {m.peak_bw} BW vs the curve's highest sample {top}")
    for name in ("impact_peak", "trough", "active_peak"):
        value, t = getattr(m, f"{name}_bw"), getattr(m, f"{name}_t_s")
        if value is not None and not (0.0 <= value <= m.peak_bw and 0.0 <= t <= m.stance_end_t_s):
            problems.append(f"{name} {value} BW at {t} s vs peak {m.peak_bw}, stance end")
    if m.trough_bw is not None:  # between the peaks, in time and below both
        active, t_active = m.active_peak_bw or math.inf, m.active_peak_t_s or math.inf
        if not (
            m.impact_peak_t_s < m.trough_t_s < t_active
            and m.trough_bw <= min(m.impact_peak_bw, active)
        ):
            problems.append("trough not between the peaks")
    elif m.active_peak_bw is not None:
        problems.append("an active peak without a trough")
    for name in ("loading_rate_bw_s", "max_loading_rate_bw_s"):
        if getattr(m, name) is not None and not getattr(m, name) > 0:
            problems.append(f"{name} = {getattr(m, name)}")
    try:
        json.loads(json.dumps(m.to_dict(), allow_nan=False))
        json.loads(r.metrics_json())
    except ValueError as exc:
        problems.append(f"metrics not JSON without NaN: {exc}")
    return problems


def _unclear(exc: Exception, kind: str) -> list[str]:
    """What is wrong with an error (empty when it is one clear line, with time and state)."""
    text, problems = str(exc), []
    if not text or "\n" in text:
        problems.append(f"not one line: {text!r}")
    if isinstance(exc, SimulationError):
        n_state = 8 if kind == "4dof" else 10
        if not (isinstance(exc.time, float) and 0.0 <= exc.time <= T_MAX + DT):
            problems.append(f"time {exc.time!r}")
        if exc.state is None or np.shape(exc.state) != (n_state,):
            problems.append(f"state {exc.state!r}")
    return problems


def _run_all() -> tuple[list[Case], list]:
    rng = np.random.default_rng(SEED)
    cases = [_case(rng) for _ in range(N_CASES)]
    outcomes: list = [None] * N_CASES
    for kind in ("4dof", "5dof"):
        index = [i for i, c in enumerate(cases) if c.kind == kind]
        batch = simulate_many(
            [cases[i].params() for i in index], model=kind, t_max=T_MAX, errors="return"
        )
        for i, outcome in zip(index, batch):
            outcomes[i] = outcome
    return cases, outcomes


@pytest.fixture(scope="module")
def fuzzed():
    return _run_all()


def _classify(case: Case, outcome) -> tuple[str, list[str]]:
    if isinstance(outcome, StanceResult):
        return "sane", _insane(outcome)
    if isinstance(outcome, (ParameterError, SimulationError)):
        return type(outcome).__name__, _unclear(outcome, case.kind)
    return "other", [f"neither a result nor a clear error: {outcome!r}"]


def test_every_fuzzed_case_is_a_sane_result_or_a_clear_error(fuzzed):
    cases, outcomes = fuzzed
    counts: dict[str, int] = {}
    failures = []
    for case, outcome in zip(cases, outcomes):
        label, problems = _classify(case, outcome)
        counts[label] = counts.get(label, 0) + 1
        if problems:
            failures.append(f"{case}: {'; '.join(problems)}")
    print(f"{N_CASES} fuzzed cases: {counts}")
    assert not failures, f"{len(failures)} bad outcomes, e.g.:\n" + "\n".join(failures[:5])
    assert counts.get("sane", 0) / N_CASES >= MIN_SANE_SHARE, counts
    sane = [o for o in outcomes if isinstance(o, StanceResult)]
    # the checks above saw both models and both endings
    assert {r.kind for r in sane} == {"4dof", "5dof"}
    assert {r.status for r in sane} == {Status.LIFTOFF, Status.T_MAX}


# The reference integrator's explicit DOP853 crawls on the Cole damping's
# |v|^e for small e where the foot rests (measured: > 20 s a case, minutes for
# some, at e = 0.1-0.3; > 10 min for a 4-DOF stance at e = 0.1).  Below
# REFERENCE_MIN_E the exact solution is MuJoCo's own at a uniform step FINE_DT
# (or the contact's stable step, if smaller) instead, on the fast path at an
# explicit dt, not the adaptive steps under test; a case whose fine run's own
# step-doubling estimate exceeds FINE_MAX_BW is drawn again.
REFERENCE_MIN_E = 0.5
FINE_DT = 2e-6  # s
FINE_MAX_BW = DEFAULT_TOL_BW / 30
# |ΔGRF| <= REL_BOUND * peak + ABS_BOUND_BW holds for the sample below (measured worst:
# 0.27 % of its peak, 9.4 BW on a 5,400 BW, 0.6 ms stance); the tolerance itself is
# test_default_numerics_meet_their_tolerance_across_the_box.
REL_BOUND = 1e-2
ABS_BOUND_BW = 1e-3


def _fine_run(r: StanceResult, dt: float) -> StanceResult | None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fine = simulate_many([r.params], model=r.kind, t_max=T_MAX, dt=dt, errors="return")[0]
    ok = isinstance(fine, StanceResult) and fine.error_estimate_bw <= FINE_MAX_BW
    return fine if ok else None


def _exact_at(r: StanceResult, t: np.ndarray) -> np.ndarray | None:
    """The exact vertical GRF (N) of r's equations at times t, NaN where it is not known
    (past the reference's liftoff; where the fine runs at dt and dt/2 interpolate to values
    FINE_MAX_BW apart, near a kink of the GRF); None where no reference runs."""
    if r.params.e >= REFERENCE_MIN_E:
        ref = simulate(r.params, model=r.kind, t_max=T_MAX, engine="reference")
        return np.where(t <= ref.t[-1], grf_at(ref, np.minimum(t, ref.t[-1]))[0], np.nan)
    dt = min(FINE_DT, 0.5 / fastest_rate(r.params, r.kind))
    runs = [_fine_run(r, dt), _fine_run(r, dt / 2)]
    if None in runs:
        return None
    coarse, fine = (np.interp(t, f.t, f.grf_n) for f in runs)
    known = (t <= min(f.t[-1] for f in runs)) & (
        np.abs(coarse - fine) <= FINE_MAX_BW * r.params.body_weight
    )
    return np.where(known, fine, np.nan)


@pytest.fixture(scope="module")
def reference_errors(fuzzed):
    """(case, largest |ΔGRF| in BW over the stance, peak in BW) for a seeded sample of the
    sane results, e over all of its accepted range."""
    cases, outcomes = fuzzed
    sane = [i for i, o in enumerate(outcomes) if isinstance(o, StanceResult)]
    rows, small = [], 0
    for i in np.random.default_rng(SEED + 1).permutation(sane):
        r = outcomes[i]
        is_small = r.params.e < REFERENCE_MIN_E
        if (small if is_small else len(rows) - small) >= N_REFERENCE // 2:
            continue  # half the sample from e < REFERENCE_MIN_E, half from above
        # the claim's stance: to its end and the first sample past it
        keep = np.arange(len(r.t)) <= np.searchsorted(r.t, r.metrics.stance_end_t_s, "right")
        exact = _exact_at(r, r.t[keep])
        if exact is None:
            continue
        ok = np.isfinite(exact)
        if ok.sum() < len(ok) / 2:
            continue  # too little of the stance known to compare
        err = float(np.max(np.abs(r.grf_n[keep][ok] - exact[ok]))) / r.params.body_weight
        rows.append((cases[i], err, r.metrics.peak_bw))
        small += is_small
        if len(rows) == N_REFERENCE:
            break
    print(
        "sampled |dGRF| vs reference (BW, peak BW):",
        ", ".join(f"{e:.2g} ({p:.3g})" for _, e, p in rows),
    )
    assert len(rows) == N_REFERENCE and small == N_REFERENCE // 2
    return rows


def test_a_sample_of_sane_cases_matches_the_reference(reference_errors):
    bad = [
        f"{case}: |dGRF| = {err:.3g} BW, peak {peak:.4g} BW"
        for case, err, peak in reference_errors
        if not err <= REL_BOUND * peak + ABS_BOUND_BW
    ]
    assert not bad, "\n".join(bad)
    assert any(err < 1e-4 for _, err, _ in reference_errors)  # the comparison compares


def test_default_numerics_meet_their_tolerance_across_the_box(reference_errors):
    """Issue 10: the steps the engine picks meet DEFAULT_TOL_BW wherever it returns a result.

    (At the former fixed step, RK4 at 1e-4 s, 11 % of these sane cases were
    beyond 1e-3 BW, the worst 2.7 BW; on other draws up to 1.4e3 BW.)
    """
    worst = max(reference_errors, key=lambda row: row[1])
    assert worst[1] <= DEFAULT_TOL_BW, f"{worst[0]}: |dGRF| = {worst[1]:.3g} BW"


# Found by the fuzz: dampers and touchdown velocities that lift the foot out of
# the ground within its first step.  The run went on with the foot in the air
# and came back as "reached t_max" with a GRF of 0 throughout (stance end 0 s).
LIFTED = dict(c1=3530.38, c2=17732.93, v2=5.9565, v4=6.754)


def test_a_foot_lifted_in_its_first_step_is_an_error_not_a_stance():
    p = make_params("liu_nigg2000", "hard", **LIFTED)
    with pytest.raises(SimulationError, match="rose .* out of the ground in the first step") as one:
        simulate(p, model="4dof", t_max=T_MAX)
    # in its first step (whichever the engine picked), x1 above the ground
    assert 0.0 < one.value.time < 2 * DT and one.value.state[0] > 0.0
    # the exact solution: a touch of 74 us that the samples never see loaded, not a stance
    ref = simulate(p, model="4dof", t_max=T_MAX, engine="reference")
    assert ref.metrics.liftoff_t_s < DT and ref.metrics.peak_bw == 0.0
    batch = simulate_many(
        [make_params(), p, make_params()], model="4dof", t_max=0.05, errors="return"
    )  # in its place, the others unharmed
    assert isinstance(batch[1], SimulationError) and "in the first step" in str(batch[1])
    assert all(isinstance(r, StanceResult) and r.metrics.peak_bw > 1.0 for r in batch[::2])


def test_a_model_mujoco_warns_on_while_compiling_is_that_case_s_error():
    """MuJoCo warns (a Python UserWarning) compiling an absurd mass; the user must get one line."""
    huge = make_params(m2=1e300)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(ParameterError, match=r"m2 = 1e\+300 kg: outside the plausible range"):
            simulate(huge)  # refused before compiling, so MuJoCo is never asked
        batch = simulate_many(
            [huge, make_params()], t_max=0.05, errors="return", allow_unphysical=True
        )
    assert not caught, [str(w.message) for w in caught]
    assert isinstance(batch[0], SimulationError) and isinstance(batch[1], StanceResult)
    text = str(batch[0])
    assert "MuJoCo warned while compiling the model: Inertia matrix" in text and "\n" not in text
    assert batch[0].time == 0.0 and batch[0].state.shape == (10,)
