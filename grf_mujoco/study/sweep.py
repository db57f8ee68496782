"""Parameter sweeps: many stances, one table.

A sweep is a list of :class:`CaseSpec` (usually the Cartesian product of a
grid, :func:`grid_cases`), run on any :class:`concurrent.futures.Executor`
by :func:`run_cases`, and collected in a :class:`SweepTable` with one row
per case: a column per grid parameter, then the metrics under the names
``metrics.json`` uses, then the run's status.

Workers receive a :class:`CaseSpec` (plain strings, floats and tuples, so
it pickles for any executor) and rebuild the :class:`~grf_mujoco.params.Params`
themselves with :func:`~grf_mujoco.params.make_params`; a case is therefore
the same run wherever it executes, and the table does not depend on the
executor (a test checks serial, process-pool and Dask runs against each other).

Executors:

* default: a :class:`~concurrent.futures.ProcessPoolExecutor` with one
  worker per core (``workers=1`` runs in this process);
* any other :class:`~concurrent.futures.Executor`, e.g. a Dask cluster's::

      from distributed import Client, LocalCluster
      from grf_mujoco.study.sweep import run_sweep

      with LocalCluster(n_workers=4, threads_per_worker=1) as cluster, \\
              Client(cluster) as client:
          table = run_sweep({"speed": [8, 12, 16, 20, 24], "sole": ["soft", "hard"]},
                            executor=client.get_executor())
      table.write("sweep_out")

  (``pip install grf_mujoco[distributed]``; on the command line,
  ``grf-mujoco sweep --scheduler tcp://HOST:8786 ...``).  An executor you pass
  is used as is and not shut down.

Command line: ``grf-mujoco sweep [simulate's options] --grid NAME=V1,V2,...
[--grid ...] --out DIR`` writes ``DIR/sweep.csv``, ``DIR/sweep.json`` (the
grid, the fixed options, the units) and ``DIR/sweep.parquet`` when pyarrow
is importable.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import itertools
import json
import math
import multiprocessing
import os
import sys
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence, TextIO

import numpy as np

from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.metrics import Metrics
from grf_mujoco.model import KINDS
from grf_mujoco.params import (
    DEFAULT_PRESET,
    DEFAULT_SOLE,
    PARAMETERS,
    PRESETS,
    SOLES,
    Params,
    make_params,
    parse_assignment,
)
from grf_mujoco.engine.stance import DEFAULT_T_MAX

#: metric column names, in the order of ``metrics.json``
METRIC_NAMES: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Metrics))
#: grid names taking text values, and where their valid values come from
CHOICE_NAMES: tuple[str, ...] = ("sole", "model", "preset", "engine")
#: every name a grid may vary: the --set names, the speed (km/h) and the choices
GRID_NAMES: tuple[str, ...] = ("speed", *CHOICE_NAMES, *PARAMETERS)
STATUS_COLUMNS = ("status", "error")


def _engines() -> tuple[str, ...]:
    # read at call time: other engines register themselves in stance.ENGINES
    from grf_mujoco.engine import stance

    return tuple(stance.ENGINES)


def _choices(name: str) -> tuple[str, ...]:
    if name == "sole":
        return tuple(dict.fromkeys(s for soles in SOLES.values() for s in soles))
    if name == "model":
        return tuple(KINDS)
    if name == "preset":
        return tuple(PRESETS)
    return _engines()


def grid_unit(name: str) -> str:
    """The unit a grid column is written in (as for ``--set``; speed in km/h)."""
    if name == "speed":
        return "km/h"
    if name in CHOICE_NAMES:
        return ""
    return PARAMETERS[name].unit


# ---- one case ----------------------------------------------------------------


@dataclass(frozen=True)
class CaseSpec:
    """One run, described in user units so that it pickles and rebuilds anywhere.

    ``overrides`` holds (name, value) pairs in the units of
    :data:`~grf_mujoco.params.PARAMETERS` (theta0 in deg, omega0 in deg/s,
    ka/kk in N·m/rad/kg, ...), sorted by name; ``speed_kmh`` is the running
    speed.  The rest are :func:`~grf_mujoco.engine.stance.simulate`'s arguments.
    """

    preset: str = DEFAULT_PRESET
    sole: str = DEFAULT_SOLE
    model: str = "5dof"
    speed_kmh: float | None = None
    overrides: tuple[tuple[str, float], ...] = ()
    engine: str = "mujoco"
    dt: float | None = None
    t_max: float = DEFAULT_T_MAX
    integrator: str | None = None
    clamp: bool | None = None
    ground: str | None = None

    def params(self) -> Params:
        """The validated :class:`Params` (raises ParameterError naming a bad value)."""
        if self.model not in KINDS:
            raise ParameterError(
                f"model = {self.model!r}: a sweep case needs one of {', '.join(KINDS)} "
                "(an MJCF file fixes its own parameters)"
            )
        return make_params(self.preset, self.sole, speed_kmh=self.speed_kmh,
                           overrides=dict(self.overrides))

    def with_value(self, name: str, value: Any) -> "CaseSpec":
        """A copy with one grid value set (``speed`` in km/h, others as for --set)."""
        if name == "speed":
            return dataclasses.replace(self, speed_kmh=float(value))
        if name in CHOICE_NAMES:
            return dataclasses.replace(self, **{name: str(value)})
        if name not in PARAMETERS:
            raise ParameterError(f"{name!r}: not a sweep name; valid: {' '.join(GRID_NAMES)}")
        over = dict(self.overrides)
        over[name] = float(value)
        return dataclasses.replace(self, overrides=tuple(sorted(over.items())))

    def value(self, name: str) -> Any:
        """The value of a grid name in this case (None where the preset's applies)."""
        if name == "speed":
            return self.speed_kmh
        if name in CHOICE_NAMES:
            return getattr(self, name)
        return dict(self.overrides).get(name)

    def simulate_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`grf_mujoco.engine.stance.simulate` (Params rebuilt)."""
        kwargs: dict[str, Any] = dict(params=self.params(), model=self.model, dt=self.dt,
                                      t_max=self.t_max, integrator=self.integrator,
                                      clamp=self.clamp)
        if self.engine != "mujoco":
            kwargs["engine"] = self.engine  # only engines other than the default need it
        if self.ground is not None:
            kwargs["ground"] = self.ground
        return kwargs

    def label(self) -> str:
        over = " ".join(f"{k}={v:g}" for k, v in self.overrides)
        speed = "" if self.speed_kmh is None else f" speed={self.speed_kmh:g}"
        return (f"{self.model} {self.preset} {self.sole} {self.engine}{speed}"
                + (f" {over}" if over else ""))


@dataclass(frozen=True, eq=False)
class CaseOutcome:
    """What a worker sends back for one case.

    Attributes:
      spec: the case.
      metrics: ``Metrics.to_dict()`` of the run, None when it failed.
      status: ``"liftoff"``, ``"t_max"`` (no liftoff before t_max) or ``"failed"``.
      error: the failure's message (one line), else None.
      seconds: wall time of the run in the worker.
      t, grf_bw, grf_x_bw: the curves, shape (n,), when asked for (else None;
        grf_x_bw also None for the 4-DOF model).
    """

    spec: CaseSpec
    metrics: dict[str, float | None] | None
    status: str
    error: str | None
    seconds: float
    t: np.ndarray | None = None
    grf_bw: np.ndarray | None = None
    grf_x_bw: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return self.metrics is not None


def run_case(spec: CaseSpec, keep_curves: bool = False) -> CaseOutcome:
    """Run one case (in a worker): rebuild Params, simulate, return the outcome.

    A failed run (SimulationError) comes back as ``status="failed"`` with its
    message, so that one case does not sink a sweep.  Bad input
    (ParameterError, e.g. a time step too large for the contact) propagates
    with the case named: it is the user's to fix, and exits with code 2.
    """
    from grf_mujoco.engine.stance import simulate

    start = time.perf_counter()
    try:
        res = simulate(**spec.simulate_kwargs())
    except ParameterError as exc:
        raise ParameterError(f"sweep case {spec.label()}: {exc}") from None
    except SimulationError as exc:
        message = " ".join(str(exc).split())
        return CaseOutcome(spec, None, "failed", f"{type(exc).__name__}: {message}",
                           time.perf_counter() - start)
    metrics = {k: _clean(v) for k, v in res.metrics_dict().items()}
    curves = {}
    if keep_curves:
        curves = dict(t=np.asarray(res.t, dtype=float), grf_bw=np.asarray(res.grf_bw, dtype=float),
                      grf_x_bw=None if res.grf_x_bw is None else np.asarray(res.grf_x_bw, dtype=float))
    return CaseOutcome(spec, metrics, "liftoff" if res.liftoff else "t_max", None,
                       time.perf_counter() - start, **curves)


def _clean(v: Any) -> Any:
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


# ---- the grid ------------------------------------------------------------------


def check_grid(grid: Mapping[str, Sequence[Any]]) -> dict[str, tuple[Any, ...]]:
    """Validate the grid's names and value types; returns name -> values."""
    out: dict[str, tuple[Any, ...]] = {}
    if not grid:
        raise ParameterError("grid: empty; give at least one NAME=V1,V2,...")
    for name, values in grid.items():
        if name not in GRID_NAMES:
            raise ParameterError(f"grid {name!r}: unknown name; valid: {' '.join(GRID_NAMES)}")
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
            raise ParameterError(f"grid {name} = {values!r}: expected a list of values")
        values = tuple(values)
        if not values:
            raise ParameterError(f"grid {name}: no values")
        if name in CHOICE_NAMES:
            valid = _choices(name)
            for v in values:
                if v not in valid:
                    raise ParameterError(f"grid {name} = {v!r}: unknown; valid: {', '.join(valid)}")
        else:
            for v in values:
                if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                        or not math.isfinite(v):
                    raise ParameterError(
                        f"grid {name} = {v!r} {grid_unit(name)}: must be a finite number".rstrip()
                    )
            values = tuple(float(v) for v in values)
        out[name] = values
    return out


def grid_cases(grid: Mapping[str, Sequence[Any]], *, base: CaseSpec | None = None) -> list[CaseSpec]:
    """The Cartesian product of ``grid`` on top of ``base``, last name varying fastest.

    Grid values replace the base's (an override of the same name, its speed,
    sole, model, preset or engine).  Every case's Params are built here, so a
    bad combination fails before anything runs, with the case named.
    """
    grid = check_grid(grid)
    base = CaseSpec() if base is None else base
    names = list(grid)
    cases = []
    for combo in itertools.product(*(grid[n] for n in names)):
        spec = base
        for name, value in zip(names, combo):
            spec = spec.with_value(name, value)
        validate_case(spec, what=", ".join(f"{n}={_fmt(v)}" for n, v in zip(names, combo)))
        cases.append(spec)
    return cases


def validate_case(spec: CaseSpec, *, what: str | None = None) -> None:
    """Raise ParameterError (naming the case) if ``spec`` cannot be built."""
    try:
        spec.params()
        if spec.engine not in _engines():
            raise ParameterError(f"engine = {spec.engine!r}: unknown; valid: {', '.join(_engines())}")
    except ParameterError as exc:
        raise ParameterError(f"sweep case {what or spec.label()}: {exc}") from None


def _fmt(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def parse_grid(texts: Sequence[str]) -> dict[str, tuple[Any, ...]]:
    """Parse CLI ``--grid NAME=V1,V2,...`` entries (one line of error naming a bad one)."""
    grid: dict[str, tuple[Any, ...]] = {}
    for text in texts:
        name, sep, rest = text.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError(f"--grid {text!r}: expected NAME=V1,V2,...")
        if name not in GRID_NAMES:
            raise ParameterError(f"--grid {text!r}: unknown name {name!r}; valid: {' '.join(GRID_NAMES)}")
        if name in grid:
            raise ParameterError(f"--grid {text!r}: {name} is already on the grid; give its values once")
        items = [v.strip() for v in rest.split(",")]
        if not rest.strip() or any(not v for v in items):
            raise ParameterError(f"--grid {text!r}: empty value; expected {name}=V1,V2,...")
        if name in CHOICE_NAMES:
            values: tuple[Any, ...] = tuple(items)
        else:
            parsed = []
            for v in items:
                try:
                    parsed.append(float(v))
                except ValueError:
                    raise ParameterError(
                        f"--grid {text!r}: {name} = {v!r} {grid_unit(name)}: not a number"
                    ) from None
            values = tuple(parsed)
        try:
            grid.update(check_grid({name: values}))
        except ParameterError as exc:
            raise ParameterError(f"--grid {text!r}: {exc}") from None
    return grid


# ---- running -------------------------------------------------------------------


class Progress:
    """A one-line progress bar on a stream (stderr by default), no dependencies.

    ``enabled=None`` (auto) draws only on a terminal, and only once the run
    has taken ``delay_s``: short sweeps stay silent, long ones show progress.
    """

    def __init__(self, total: int, *, enabled: bool | None = None, stream: TextIO | None = None,
                 label: str = "sweep", delay_s: float = 1.0, width: int = 28) -> None:
        self.total = total
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
            self.delay_s = delay_s
        else:
            self.delay_s = 0.0
        self.enabled = enabled and total > 0
        self.label = label
        self.width = width
        self.start = time.perf_counter()
        self._last = -math.inf
        self._drawn = False

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        elapsed = now - self.start
        # redraw at most ten times a second, except for the last case
        if elapsed < self.delay_s or (now - self._last < 0.1 and done < self.total):
            return
        self._last = now
        filled = int(self.width * done / self.total)
        bar = "#" * filled + "-" * (self.width - filled)
        left = f", ~{elapsed / done * (self.total - done):.0f} s left" if 0 < done < self.total else ""
        self.stream.write(f"\r{self.label} [{bar}] {done}/{self.total} cases, {elapsed:.1f} s{left}")
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()


def default_executor(workers: int) -> ProcessPoolExecutor:
    """A process pool of ``workers`` processes, started with ``spawn``.

    ``spawn``, not ``fork``: the parent may hold threads (a Dask client, a GUI,
    MuJoCo's own), and forking a process with threads can deadlock a child.
    """
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))


def run_cases(
    cases: Sequence[CaseSpec],
    *,
    executor: Executor | None = None,
    workers: int | None = None,
    keep_curves: bool = False,
    progress: bool | None = None,
    stream: TextIO | None = None,
) -> list[CaseOutcome]:
    """Run ``cases``; returns one outcome per case, in the order given.

    Identical cases are run once.  With no ``executor``, a process pool of
    ``workers`` (default: the number of cores) is started and shut down
    here; ``workers=1`` runs the cases in this process.  ``progress``: True
    always draws a bar on ``stream`` (stderr), False never, None on a
    terminal for runs over a second.
    """
    for spec in cases:
        if not isinstance(spec, CaseSpec):
            raise ParameterError(f"cases: {spec!r} is not a CaseSpec")
    unique = list(dict.fromkeys(cases))
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ParameterError(f"workers = {workers!r}: must be an integer >= 1")
    bar = Progress(len(unique), enabled=progress, stream=stream)
    done: dict[CaseSpec, CaseOutcome] = {}
    try:
        if executor is None and (workers == 1 or len(unique) <= 1):
            for spec in unique:
                done[spec] = run_case(spec, keep_curves)
                bar.update(len(done))
        else:
            own = executor is None
            pool = default_executor(min(workers or os.cpu_count() or 1, len(unique))) if own else executor
            try:
                futures: dict[Future, CaseSpec] = {pool.submit(run_case, s, keep_curves): s for s in unique}
                try:
                    for fut in as_completed(futures):
                        done[futures[fut]] = fut.result()
                        bar.update(len(done))
                except BaseException:
                    for fut in futures:
                        fut.cancel()
                    raise
            finally:
                if own:
                    pool.shutdown(wait=True, cancel_futures=True)
    finally:
        bar.close()
    return [done[spec] for spec in cases]


# ---- the table -------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SweepTable:
    """The outcome of a sweep: one row per case.

    Attributes:
      grid: name -> values, in grid order (the table's first columns).
      base: the options every case shares unless the grid sets them.
      outcomes: one per case, in Cartesian-product order.
      seconds: wall time of the whole sweep.
    """

    grid: dict[str, tuple[Any, ...]]
    base: CaseSpec
    outcomes: tuple[CaseOutcome, ...]
    seconds: float = 0.0

    @property
    def columns(self) -> list[str]:
        return ["case", *self.grid, *METRIC_NAMES, *STATUS_COLUMNS]

    @property
    def n_failed(self) -> int:
        return sum(not o.ok for o in self.outcomes)

    def rows(self) -> list[dict[str, Any]]:
        """One dict per case with :attr:`columns` as keys (None where undefined)."""
        rows = []
        for i, o in enumerate(self.outcomes):
            row: dict[str, Any] = {"case": i}
            row.update({name: o.spec.value(name) for name in self.grid})
            row.update({name: (o.metrics or {}).get(name) for name in METRIC_NAMES})
            row.update(status=o.status, error=o.error)
            rows.append(row)
        return rows

    def csv_text(self) -> str:
        """The table as CSV: floats round-trip exactly, undefined values empty."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.columns)
        for row in self.rows():
            writer.writerow(_cell(row[c]) for c in self.columns)
        return buf.getvalue()

    def metadata(self) -> dict[str, Any]:
        from grf_mujoco import __version__

        return {
            "grf_mujoco": __version__,
            "grid": {k: list(v) for k, v in self.grid.items()},
            "units": {k: grid_unit(k) for k in self.grid},
            "base": dataclasses.asdict(self.base),
            "cases": len(self.outcomes),
            "failed": self.n_failed,
            "seconds": round(self.seconds, 3),
            "metrics": list(METRIC_NAMES),
            "notes": "grid values in the units of --set (speed in km/h); empty cells: "
                     "the metric is undefined for that curve (null in metrics.json)",
        }

    def write_parquet(self, path: Path) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        rows = self.rows()
        cols = {}
        for c in self.columns:
            values = [r[c] for r in rows]
            kind = pa.string() if c in CHOICE_NAMES or c in STATUS_COLUMNS else (
                pa.int64() if c == "case" else pa.float64())
            cols[c] = pa.array(values, type=kind)
        pq.write_table(pa.table(cols), path)

    def files(self) -> dict[str, Any]:
        """File name -> content for :func:`~grf_mujoco.io.outputs.write_files`."""
        files: dict[str, Any] = {
            "sweep.csv": self.csv_text(),
            "sweep.json": json.dumps(self.metadata(), indent=2) + "\n",
        }
        if have_pyarrow():
            files["sweep.parquet"] = self.write_parquet
        return files

    def write(self, out_dir: Path, *, overwrite: bool = False) -> list[Path]:
        """Write sweep.csv, sweep.json (and sweep.parquet) atomically into ``out_dir``."""
        from grf_mujoco.io.outputs import write_files

        return write_files(Path(out_dir), self.files(), overwrite=overwrite)


def have_pyarrow() -> bool:
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def run_sweep(
    grid: Mapping[str, Sequence[Any]],
    *,
    base: CaseSpec | None = None,
    executor: Executor | None = None,
    workers: int | None = None,
    keep_curves: bool = False,
    progress: bool | None = None,
    stream: TextIO | None = None,
) -> SweepTable:
    """Run the Cartesian product of ``grid`` over ``base`` (see :func:`grid_cases`).

    Args:
      grid: name -> values; names from :data:`GRID_NAMES` (``speed`` in
        km/h, the others in the units of ``--set``, ``sole``/``model``/
        ``preset``/``engine`` as text).
      base: the shared options (default :class:`CaseSpec()`: the default
        preset, soft sole, 5-DOF model, MuJoCo engine).
      executor, workers, keep_curves, progress, stream: as for :func:`run_cases`.
    """
    base = CaseSpec() if base is None else base
    checked = check_grid(grid)
    cases = grid_cases(checked, base=base)
    start = time.perf_counter()
    outcomes = run_cases(cases, executor=executor, workers=workers, keep_curves=keep_curves,
                         progress=progress, stream=stream)
    return SweepTable(checked, base, tuple(outcomes), time.perf_counter() - start)


# ---- command line ------------------------------------------------------------------

_SWEEP_FILES = ("sweep.csv", "sweep.json", "sweep.parquet")


def base_from_args(args: argparse.Namespace, grid: Mapping[str, Any]) -> CaseSpec:
    """The shared :class:`CaseSpec` of ``simulate``'s options, checked against the grid."""
    if args.model not in KINDS:
        raise ParameterError(
            f"--model = {args.model!r}: a sweep needs {' or '.join(KINDS)} "
            "(an MJCF file fixes its own parameters)"
        )
    overrides = dict(parse_assignment(text) for text in args.set)
    clash = sorted(set(overrides) & set(grid))
    if clash:
        raise ParameterError(f"--set {clash[0]} and --grid {clash[0]} both given: give it once")
    if args.speed is not None and "speed" in grid:
        raise ParameterError("--speed and --grid speed both given: give it once")
    return CaseSpec(
        preset=args.preset, sole=args.sole, model=args.model, speed_kmh=args.speed,
        overrides=tuple(sorted(overrides.items())), engine=args.engine or "mujoco",
        dt=args.dt, t_max=args.t_max, integrator=args.integrator,
        clamp=False if args.no_clamp else None, ground=getattr(args, "ground", None),
    )


def _dask_executor(address: str) -> tuple[Executor, Callable[[], None]]:
    try:
        from distributed import Client
    except ImportError:
        raise ParameterError(
            f"--scheduler = {address!r}: needs the distributed package "
            "(pip install grf_mujoco[distributed])"
        ) from None
    try:
        client = Client(address, timeout=10)
    except (OSError, TimeoutError) as exc:
        raise ParameterError(f"--scheduler = {address!r}: cannot connect ({exc})") from None
    return client.get_executor(), client.close


def _cmd_sweep(args: argparse.Namespace) -> int:
    grid = parse_grid(args.grid)
    base = base_from_args(args, grid)
    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers = {args.workers}: must be >= 1")
    from grf_mujoco.io.outputs import check_out_dir

    check_out_dir(args.out, _SWEEP_FILES, overwrite=args.overwrite)  # refuse before working
    cases = grid_cases(grid, base=base)
    executor, close = (None, lambda: None)
    if args.scheduler:
        executor, close = _dask_executor(args.scheduler)
    try:
        start = time.perf_counter()
        outcomes = run_cases(cases, executor=executor, workers=args.workers, progress=args.progress)
        table = SweepTable(grid, base, tuple(outcomes), time.perf_counter() - start)
    finally:
        close()
    written = table.write(args.out, overwrite=args.overwrite)
    print(f"{len(cases)} cases in {table.seconds:.1f} s; wrote {', '.join(str(p) for p in written)}")
    if table.n_failed:
        first = next(o for o in table.outcomes if not o.ok)
        print(f"grf-mujoco: {table.n_failed} of {len(cases)} cases failed (see the error column); "
              f"first: {first.spec.label()}: {first.error}", file=sys.stderr)
        return 1
    return 0


def add_parser(sub) -> None:
    from grf_mujoco.cli import add_simulate_options

    p = sub.add_parser(
        "sweep", help="run a grid of cases; write sweep.csv (and .parquet) with their metrics",
        description="Run the Cartesian product of the --grid values (the other options fixed) "
                    "and write one row per case to DIR/sweep.csv: the grid values, the metrics "
                    "(metrics.json names; empty = undefined) and the run's status.",
    )
    add_simulate_options(p)
    p.add_argument("--engine", default=None, help="simulation engine (default mujoco)")
    p.add_argument("--grid", action="append", required=True, metavar="NAME=V1,V2,...",
                   help="values of one parameter (repeatable; the product is swept). NAME: "
                        "speed (km/h), sole, model, preset, engine, or any --set name (its unit); "
                        "grid values replace --sole/--model/--preset")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    p.add_argument("--overwrite", action="store_true", help="replace existing outputs in --out")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes (default: one per core; 1 runs in this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a Dask distributed cluster at ADDRESS (e.g. tcp://host:8786)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr (default: on a terminal, for runs over 1 s)")
    p.set_defaults(func=_cmd_sweep)
