"""The fast path for many stances: one compile, each case written in, rolled out in chunks.

A compile costs about a millisecond, and ``simulate``'s model with its
scenery 200 kB; a batch needs neither per case.  :class:`Template` compiles
:func:`~grf_mujoco.model.build.rollout_spec` once per kind and numerics
(dt, integrator, clamp) and writes each case's masses, inertias, lever
arms, springs, dampers, Cole numerics, gravity and touchdown state into a
copy, by name, then lets ``mj_setConst`` derive what the compiler derives
from them (subtree masses, inverse weights, the joint-space inertia at
qpos0); a test checks a written model byte for byte against a fresh
compile (``mj_saveModel``).  The native plugin reads its Cole coefficients
from those numerics, so the sole written is the sole felt.

:func:`run_cases` splits the cases into one lane per thread; each lane
keeps :data:`SLOTS_PER_LANE` models in flight and rolls them out on its own
thread, a chunk of each case's schedule per call (``rollout`` releases the
GIL, so one lane's Python runs while another's steps run in C; measured on
1,000 5-DOF cases, 2 cores: 810 stances/s, against 745 for one pool of 2 threads):
after each chunk, a case whose stance is over (:mod:`grf_mujoco.engine.stop`)
gives up its model to the next case.  Every state is the one ``simulate()`` computes
at the same step (``tests/test_fast.py`` compares them bit for bit); the
horizontal GRF comes from the foot's force sensor, recorded by rollout.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import os
import threading
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import mujoco
import numpy as np
from mujoco import rollout

from grf_mujoco.engine.numerics import DEFAULT_DT, integrator_name
from grf_mujoco.engine.schedule import Schedule, check_steps
from grf_mujoco.engine.stop import End, Progress, StanceWatch, chunk_events
from grf_mujoco.engine.timestep import check_time_step
from grf_mujoco.errors import SimulationError
from grf_mujoco.ground import cole_force
from grf_mujoco.limits import check_foot_entered_ground, check_state
from grf_mujoco.mjstate import compiling, exclusive
from grf_mujoco.model.build import (
    FOOT_FORCE_SENSOR,
    inertials,
    joint_springs,
    numerics,
    offsets,
    rollout_spec,
)
from grf_mujoco.params import Params, make_params, touchdown_positions, touchdown_velocities
from grf_mujoco.result import StanceResult, Status, assemble_result

FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS  # what rollout records: time, qpos, qvel
#: MuJoCo's compiler refuses a moving body's mass or inertia below mjMINVAL
#: (1e-15); a case with one below this is compiled, not written, so that it
#: fails (or runs) exactly as a compile makes it
MIN_WRITABLE = 1e-12
SLOTS_PER_LANE = 256  # models in flight per lane: few rollout calls, each a long one


class Curve(NamedTuple):
    """What a check run of the error estimate keeps: its sample times (s) and GRF (BW), (n,)."""

    t: np.ndarray
    grf_bw: np.ndarray


class Image(NamedTuple):
    """A case's numbers as its written model holds them (:meth:`Template.image`), SI units."""

    writable: bool  # every moving mass and inertia at least MIN_WRITABLE
    mass: np.ndarray  # kg, by moving body
    inertia: np.ndarray  # kg·m², (nbody, 3)
    offsets: np.ndarray  # m: R2, R3, R4
    stiffness: np.ndarray  # by sprung joint
    damping: np.ndarray
    k3: float
    numerics: np.ndarray  # the <custom> numerics
    qpos: np.ndarray  # touchdown, (nq,)
    qvel: np.ndarray  # (nv,)
    gravity: np.ndarray  # m/s², (3,)


Outcome = StanceResult | Curve | SimulationError | None  # None: run the case alone (run_cases)
Case = tuple[int, Params, Schedule]  # a case's index in the batch, parameters and steps


class Template:
    """A batch's compiled model, and where in it each parameter goes.

    Compiled from the default parameters: the structure does not depend on
    them, and a case's own numbers, written in, might make MuJoCo warn.

    Args:
      kind: ``"4dof"`` or ``"5dof"``.
    """

    def __init__(self, kind: str, *, dt: float, integrator: str, clamp: bool) -> None:
        params = make_params()
        spec = rollout_spec(params, kind, dt=dt, integrator=integrator, clamp=clamp)
        with compiling():
            self.model = spec.compile()
        m = self.model
        self.kind, self.clamp, self.dt = kind, clamp, float(m.opt.timestep)
        self.integrator = integrator_name(m)
        self._body = {name: m.body(name).id for name in inertials(params, kind)}
        self._joint = {
            name: (m.joint(name).id, int(m.joint(name).dofadr[0]))
            for name in joint_springs(params, kind)
        }
        self._k3 = m.tendon("k3").id
        self._numeric = {
            name: int(m.numeric_adr[m.numeric(name).id]) for name in numerics(params, clamp)
        }
        self._body_ids = np.array(list(self._body.values()))
        self._offset_ids = np.array([self._body[name] for name in offsets(params)])
        self._joint_ids = np.array([joint for joint, _ in self._joint.values()])
        self._dof_ids = np.array([dof for _, dof in self._joint.values()])
        self._numeric_adr = np.array(list(self._numeric.values()))
        self._key = m.key("touchdown").id
        self._sensor = int(m.sensor(FOOT_FORCE_SENSOR).adr[0]) if kind == "5dof" else None
        self._local = threading.local()  # each lane's workspace (see _data)
        self.nstate = mujoco.mj_stateSize(m, FULL)
        self._slots: dict[int, list[mujoco.MjModel]] = {}

    def copy(self) -> mujoco.MjModel:
        return copy.copy(self.model)

    def slots(self, n: int, lane: int = 0) -> list[mujoco.MjModel]:
        """n copies to write a lane's cases into, kept for the next batch (a written model
        holds nothing of the case before it); used under the engine lock only (run_cases)."""
        models = self._slots.setdefault(lane, [])
        while len(models) < n:
            models.append(self.copy())
        return models[:n]

    @property
    def _data(self) -> mujoco.MjData:
        """This thread's workspace, for mj_setConst and single evaluations."""
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = mujoco.MjData(self.model)
        return data

    def image(self, p: Params) -> Image:
        """The numbers a written model of ``p`` holds, once for all of a case's runs."""
        inertial = inertials(p, self.kind)
        springs = joint_springs(p, self.kind)
        return Image(
            writable=_all_writable(inertial.values()),
            mass=np.array([inertial[name].mass for name in self._body]),
            inertia=np.array([inertial[name].inertia for name in self._body]),
            offsets=np.array(list(offsets(p).values())),
            stiffness=np.array([springs[name][0] for name in self._joint]),
            damping=np.array([springs[name][1] for name in self._joint]),
            k3=p.k3,
            numerics=np.array(list(numerics(p, self.clamp).values())),
            qpos=touchdown_positions(p, self.kind),
            qvel=touchdown_velocities(p, self.kind),
            gravity=np.array([0.0, 0.0, -p.g]),
        )

    def write(self, m: mujoco.MjModel, p: Params | Image) -> bool:
        """Make ``m`` (a :meth:`copy`) the model a compile of ``p`` gives; False if MuJoCo warned.

        A compile of ``p`` would then warn too (the same mj_setConst), and
        only a compile reports it as ``simulate()`` does: run such a case alone.
        """
        image = p if isinstance(p, Image) else self.image(p)
        m.body_mass[self._body_ids] = image.mass
        m.body_inertia[self._body_ids] = image.inertia
        m.body_pos[self._offset_ids, 2] = image.offsets
        m.jnt_stiffness[self._joint_ids] = image.stiffness
        m.dof_damping[self._dof_ids] = image.damping
        m.tendon_stiffness[self._k3] = image.k3
        m.numeric_data[self._numeric_adr] = image.numerics
        m.key_qpos[self._key] = image.qpos
        m.key_qvel[self._key] = image.qvel
        m.opt.gravity[:] = image.gravity
        counts = self._data.warning.number  # a view: one array for every warning
        counts[:] = 0
        mujoco.mj_setConst(m, self._data)
        # the compiler's mean of the diagonal of M at qpos0, summed in its order
        total = 0.0
        for value in m.dof_M0.tolist():
            total += value
        m.stat.meaninertia = total / m.nv
        return not counts.any()

    def initial_state(self, m: mujoco.MjModel) -> np.ndarray:
        """The touchdown state of ``m`` (its keyframe), as rollout takes it, (nstate,)."""
        d = self._data
        mujoco.mj_resetDataKeyframe(m, d, self._key)
        state = np.empty(self.nstate)
        mujoco.mj_getState(m, d, state, FULL)
        return state

    def foot_force_x(self, m: mujoco.MjModel, state: np.ndarray) -> float:
        """The horizontal GRF (N) at one state: the sensor, evaluated as rollout does."""
        d = self._data
        mujoco.mj_setState(m, d, state, FULL)
        mujoco.mj_forward(m, d)
        return float(d.sensordata[self._sensor])

    def horizontal_grf(self, m: mujoco.MjModel, run: Progress, end: int) -> np.ndarray | None:
        """The horizontal GRF of samples 0..end (N), (end + 1,); None for the 4-DOF model."""
        if self._sensor is None:
            return None
        recorded = run.sensors(end)[:, self._sensor]
        if len(recorded) == end + 1:
            return recorded.copy()
        # the last sample's sensor is computed only by the step after it
        return np.append(recorded, self.foot_force_x(m, run.states(end)[-1]))


@functools.cache
def template_for(kind: str, integrator: str, clamp: bool) -> Template:
    """The one Template of a kind and numerics in this process (each case sets its own steps).

    Shared: every use of its workspace is under the engine lock (run_cases).
    """
    return Template(kind, dt=DEFAULT_DT, integrator=integrator, clamp=clamp)


def writable(p: Params, kind: str) -> bool:
    """Whether a written model of ``p`` equals a compiled one (else run it alone: MIN_WRITABLE)."""
    return _all_writable(inertials(p, kind).values())


def _all_writable(inertial) -> bool:
    return all(min(mass, *inertia) >= MIN_WRITABLE for mass, inertia in inertial)


def run_cases(
    template: Template,
    cases: Sequence[Case],
    *,
    t_max: float,
    stop: str,
    nthread: int | None = None,
    curves_only: bool = False,
    images: dict[int, Image] | None = None,
    ends: dict[int, float] | None = None,
    enough: dict[int, tuple[np.ndarray, float]] | None = None,
) -> dict[int, Outcome]:
    """Each case's outcome, by its index: its result, its SimulationError, or None to run alone.

    None: MuJoCo warned while running it or while deriving its model's
    constants, or its model cannot be written (:func:`writable`): the caller
    runs it through ``simulate()``, which reports it in its own words.

    Args:
      cases: (index, params, schedule), all for ``template``'s kind and
        integrator, every schedule with the same steps per chunk (at least 2,
        so that a warning at the first step shows as a stalled time).
      t_max: the end of a run without liftoff (s).
      stop: "liftoff", "t_max" or "stance" (:data:`~grf_mujoco.engine.stop.STOPS`).
      nthread: lanes, each rolled out on its own thread (default: one per CPU).
      curves_only: each result a :class:`Curve` (the runs of an error estimate
        need no metrics), checked as a result is.
      images: each case's :meth:`Template.image` by index, where the caller
        has it; the images computed here are added (the runs of one case share them).
      ends: by index, a time (s) a case runs to instead of t_max: to its
        first sample past it (the check runs of an error estimate, which
        must reach the end of the stance they check).
      enough: by index, (target, margin): a check run's comparison, the GRF
        (BW) at its samples (n,) and a difference (BW); the run ends, its
        Curve cut short, once its GRF differs from the target by the margin
        at one of them (what the estimate asks of it is then known).
    """
    nthread = max(1, nthread or os.cpu_count() or 1)
    chunks = {schedule.chunk for _, _, schedule in cases}
    if len(chunks) > 1:
        raise ValueError(f"schedules with {sorted(chunks)} steps per chunk in one call")
    chunk = chunks.pop() if chunks else 2
    lanes = [list(cases[i::nthread]) for i in range(min(nthread, len(cases)))]
    fly = functools.partial(
        _fly,
        template,
        t_max=t_max,
        stop=stop,
        chunk=chunk,
        curves_only=curves_only,
        images={} if images is None else images,
        ends=ends or {},
        enough=enough or {},
    )
    outcomes: dict[int, Outcome] = {}
    # in the lock's quiet log: a warning of mj_setConst writes no MUJOCO_LOG.TXT
    with exclusive():
        if len(lanes) <= 1:
            return fly(0, lanes[0] if lanes else [])
        with ThreadPoolExecutor(len(lanes)) as pool:
            for part in pool.map(fly, range(len(lanes)), lanes):
                outcomes.update(part)
    return outcomes


def _fly(
    template: Template,
    lane: int,
    cases: Sequence[Case],
    *,
    t_max: float,
    stop: str,
    chunk: int,
    curves_only: bool,
    images: dict[int, Image],
    ends: dict[int, float],
    enough: dict[int, tuple[np.ndarray, float]],
) -> dict[int, Outcome]:
    """One lane of run_cases: its cases rolled out on this thread, chunk after chunk.

    Each lane rolls out on its own thread (rollout releases the GIL), so one
    lane's bookkeeping in Python runs while the others' steps run in C.
    """
    data = [mujoco.MjData(template.model)]
    with rollout.Rollout(nthread=0) as pool:
        flight = _Flight(
            template,
            cases,
            min(len(cases), SLOTS_PER_LANE),
            lane=lane,
            t_max=t_max,
            stop=stop,
            curves_only=curves_only,
            images=images,
            ends=ends,
            enough=enough,
        )
        while flight.active:
            slots = np.array(sorted(flight.active))
            for j in slots.tolist():
                flight.set_step(j)
            states, sensors = pool.rollout(
                [flight.models[j] for j in slots], data, flight.current[slots], nstep=chunk
            )
            flight.advance(slots, states, sensors)
    return flight.outcomes


class _Flight:
    """The models in flight: slot j runs one case at a time, then takes the next one."""

    def __init__(
        self,
        template: Template,
        cases: Sequence[Case],
        nslot: int,
        *,
        lane: int,
        t_max: float,
        stop: str,
        curves_only: bool,
        images: dict[int, Image],
        ends: dict[int, float],
        enough: dict[int, tuple[np.ndarray, float]],
    ) -> None:
        self.template, self.t_max, self.stop = template, t_max, stop
        self.curves_only, self.images = curves_only, images
        self.ends, self.enough = ends, enough
        self.gap, self.seen = np.zeros(nslot), np.zeros(nslot, dtype=int)  # for enough
        self.pending = iter(cases)
        self.models = template.slots(nslot, lane)
        self.current = np.empty((nslot, template.nstate))
        self.t0 = np.zeros(nslot)  # each slot's touchdown time (the keyframe's)
        self.runs: list[tuple[int, Progress] | None] = [None] * nslot
        self.active: set[int] = set()
        self.watch = StanceWatch(nslot, template.clamp)
        self.outcomes: dict[int, Outcome] = {}
        for j in range(nslot):
            self._start(j)

    def set_step(self, j: int) -> None:
        """Slot j's model steps as its case's schedule says for its next chunk."""
        run = self.runs[j][1]
        self.models[j].opt.timestep = run.schedule.step(run.k)

    def _start(self, j: int) -> None:
        """Slot j takes the next case it can run; each one it cannot gets its outcome.

        In simulate()'s order: the model (a case MuJoCo warns on, or whose
        model cannot be written, is run alone), then the time step.
        """
        self.runs[j] = None
        self.active.discard(j)
        t = self.template
        for index, p, schedule in self.pending:
            image = self.images.get(index)
            if image is None:  # kept for the case's other runs (each lane writes its own keys)
                image = self.images[index] = t.image(p)
            if not (image.writable and t.write(self.models[j], image)):
                self.outcomes[index] = None
                continue
            try:
                if schedule.is_uniform:  # a schedule's own steps are stable by construction
                    check_time_step(p, schedule.first_s, t.kind)
                n_steps = check_steps(schedule, self.t_max, p, t.kind)
                if index in self.ends:  # to the first sample past its end
                    n_steps = min(n_steps, schedule.steps_to(self.ends[index]) + 1)
            except SimulationError as exc:
                self.outcomes[index] = exc
                continue
            break
        else:
            return
        self.current[j] = t.initial_state(self.models[j])
        self.t0[j] = self.current[j, 0]
        self.watch.start(j, p)
        self.gap[j], self.seen[j] = 0.0, 0
        self.runs[j] = (
            index,
            Progress(
                p,
                t.kind,
                self.current[j].copy(),
                t_max=self.t_max,
                stop=self.stop,
                schedule=schedule,
                clamp=t.clamp,
                n_steps=n_steps,
            ),
        )
        self.active.add(j)

    def advance(self, slots: np.ndarray, states: np.ndarray, sensors: np.ndarray) -> None:
        """Record a chunk, states (na, k, nstate); each case that ended gives its slot up."""
        k = states.shape[1]
        events = chunk_events(
            states, self.current[slots], self.template.kind, liftoff=self.stop != "t_max"
        )
        maybe = np.zeros(len(slots), dtype=bool)
        if self.stop == "stance":
            maybe = self.watch.update(slots, states, states[:, :, 0] - self.t0[slots, None])
        quiet = ((events.stall == k) & (events.liftoff == k) & (events.bad == k) & ~maybe).tolist()
        self.current[slots] = states[:, -1]
        has_sensors = sensors.shape[-1] > 0
        for row, j in enumerate(slots.tolist()):
            index, run = self.runs[j]
            chunk_sensors = sensors[row] if has_sensors else None
            if quiet[row] and run.n + k < run.n_steps:  # the common case: nothing happened
                run.append(states[row], chunk_sensors)
                end = self._enough(j, index, run)
            else:
                end = run.extend(
                    states[row],
                    chunk_sensors,
                    int(events.stall[row]),
                    int(events.liftoff[row]),
                    int(events.bad[row]),
                    maybe_stance_end=bool(maybe[row]),
                )
                end = end or self._enough(j, index, run)
            if end is None:
                continue
            self.outcomes[index] = _outcome(
                self.template, self.models[j], run, end, self.curves_only
            )
            self._start(j)

    def _enough(self, j: int, index: int, run: Progress) -> End | None:
        """An end once a check run differs from its target by run_cases' ``enough`` margin."""
        if index not in self.enough:
            return None
        target, margin = self.enough[index]
        start, upto = self.seen[j], min(run.n + 1, len(target))  # the samples not yet compared
        if upto > start:
            recorded = run.states(run.n)[start:upto]
            grf = (
                cole_force(
                    recorded[:, 1], recorded[:, 1 + run.nq], *run.params.cole, clamp=run.clamp
                )
                / run.params.body_weight
            )
            self.gap[j] = max(self.gap[j], float(np.max(np.abs(grf - target[start:upto]))))
            self.seen[j] = upto
        return End("enough", run.n) if self.gap[j] >= margin else None


def _outcome(
    t: Template, m: mujoco.MjModel, run: Progress, end: End, curves_only: bool = False
) -> Outcome:
    """The result (or error) of a case that ended; None when MuJoCo warned on it."""
    if end.how == "warned":
        return None
    states = run.states(end.sample)
    times = run.times(states)
    nq = m.nq
    q, qd = states[:, 1 : 1 + nq].copy(), states[:, 1 + nq : 1 + 2 * nq].copy()
    uniform = run.schedule.is_uniform
    try:
        if end.how == "unphysical":
            check_state(q[-1], qd[-1], times[-1], t.kind)
            raise AssertionError("unphysical_rows and check_state disagree")  # pragma: no cover
        check_foot_entered_ground(q, qd, times[min(1, len(times) - 1)])  # as result_of
        if curves_only:
            grf = cole_force(q[:, 0], qd[:, 0], *run.params.cole, clamp=t.clamp)
            return Curve(times, grf / run.params.body_weight)
        result = assemble_result(
            run.params,
            t.kind,
            q,
            qd,
            times,
            end.liftoff_t,
            engine="mujoco",
            integrator=t.integrator,
            dt=run.schedule.first_s if uniform else None,
            clamp=t.clamp,
            grf_x_n=t.horizontal_grf(m, run, end.sample),
            ground="plugin",
        )
    except SimulationError as exc:
        return exc
    if end.how == "stance_end":
        result = dataclasses.replace(
            result, status=Status.STANCE_END, message=Status.STANCE_END.message
        )
    return result
