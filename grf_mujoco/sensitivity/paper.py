"""The global answer beside the paper's one-at-a-time curves (``reproduce``, claim 5).

A small Sobol' analysis of the 5-DOF model (MuJoCo, the consistent
mechanics) over the paper's factors at their tested ranges: running speed
8-24 km/h, the sole's stiffness a, ka and kk (:data:`PAPER_PARAMS`);
first-order and total indices only (N·(d+2) runs: 384 at the default N =
64), so that ``reproduce`` stays affordable.  :class:`GlobalCheck` is the
reproduction's section that runs it (:class:`grf_mujoco.study.reproduce.Section`):
the sensitivity stage reaches the study, never the other way.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass

from grf_mujoco.io import tables
from grf_mujoco.io.outputs import Content
from grf_mujoco.params import DEFAULT_PRESET, DEFAULT_SOLE
from grf_mujoco.plots import save_png
from grf_mujoco.sensitivity.analysis import DEFAULT_SEED
from grf_mujoco.sensitivity.answer import MATTERS, NEGLIGIBLE, STIFFNESS, influences
from grf_mujoco.sensitivity.evaluate import METRICS, SENSITIVITY_T_MAX, ModelSetup
from grf_mujoco.sensitivity.heatmap import heatmap_figure
from grf_mujoco.sensitivity.pipeline import SensitivityResult, model_evaluator, run_sensitivity
from grf_mujoco.sensitivity.report import index_columns, index_rows
from grf_mujoco.sensitivity.space import SPEED, model_space
from grf_mujoco.study.paper_cases import engine_t_max
from grf_mujoco.study.reproduce import SectionOutput, SectionSetup

PAPER_PARAMS = (SPEED, "a", "ka", "kk")
PEAKS = ("impact_peak_bw", "active_peak_bw")  # what claim 5 is about
DEFAULT_PAPER_N = 64
SENSITIVITY_FILES = ("reproduce_sensitivity.csv", "reproduce_sensitivity.png")


def available() -> bool:
    """SALib is installed (the ``sensitivity`` extra)."""
    return importlib.util.find_spec("SALib") is not None


def paper_sensitivity(
    *,
    n: int = DEFAULT_PAPER_N,
    preset: str = DEFAULT_PRESET,
    sole: str = DEFAULT_SOLE,
    t_max: float = SENSITIVITY_T_MAX,
    dt: float | None = None,
    seed: int = DEFAULT_SEED,
    executor: Executor | None = None,
    progress: bool | None = None,
) -> SensitivityResult:
    """The Sobol' indices of the 5-DOF model over :data:`PAPER_PARAMS` (default ranges)."""
    setup = ModelSetup(model="5dof", preset=preset, sole=sole, t_max=t_max, dt=dt)
    space = model_space(PAPER_PARAMS, model="5dof", preset=preset, sole=sole)
    evaluate = model_evaluator(setup, space=space, executor=executor, progress=progress)
    return run_sensitivity(space, evaluate, n=n, seed=seed, second_order=False, setup=setup)


@dataclass(frozen=True)
class GlobalCheck:
    """The global check of claim 5 as a section of the reproduction.

    ``n``: Sobol' base points (N·6 runs of the 5-DOF model, the study's first
    sole; t_max: the study's for mujoco, else
    :data:`~grf_mujoco.sensitivity.evaluate.SENSITIVITY_T_MAX`, since stances in
    its ranges outlast the curves' 0.4 s); 0 or None leaves it out.
    """

    n: int | None = DEFAULT_PAPER_N
    files: tuple[str, ...] = SENSITIVITY_FILES

    def __call__(self, setup: SectionSetup, notes: list[str]) -> SectionOutput | None:
        if not self.n:
            return None
        if not available():
            notes.append(
                "the global sensitivity check of claim 5 needs SALib "
                "(pip install grf_mujoco[sensitivity]); left out"
            )
            return None
        end = SENSITIVITY_T_MAX if setup.t_max is None else engine_t_max(setup.t_max, "mujoco")
        result = paper_sensitivity(
            n=self.n,
            t_max=end,
            preset=setup.preset,
            sole=setup.sole,
            dt=setup.dt,
            executor=setup.executor,
            progress=setup.progress,
        )
        fig = heatmap_figure(result)
        files: dict[str, Content] = {
            self.files[0]: tables.csv_text(index_columns("sobol"), index_rows(result)),
            self.files[1]: lambda p: save_png(fig, p),
        }
        return SectionOutput(files, {5: claim5_lines(result, files=self.files)}, result)


def claim5_lines(result: SensitivityResult, *, files: Sequence[str] = ()) -> list[str]:
    """Markdown for the claims report: the global check of claim 5, with its numbers."""
    d, s = result.design, result.setup
    assert s is not None  # the global check runs the model (a setup), not a test function
    ranges = ", ".join(
        f"{n} {lo:g}-{hi:g} {u}"
        for n, (lo, hi), u in zip(result.space.names, result.space.bounds, result.space.units)
    )
    lines = [
        f"### Global check (Sobol', all four varied at once; {result.outputs.Y.shape[0]} "
        f"runs, N = {d.n}, seed {d.seed})",
        "",
        f"The 5-DOF model (MuJoCo), {s.sole} sole, t_max {s.t_max:g} s, uniform over "
        f"{ranges}. Total index ST ± 95 % interval per metric; a parameter "
        "matters above ST = 0.05 (grf_mujoco.sensitivity.answer)"
        + (f"; {', '.join(files)}" if files else "")
        + ".",
        "",
        "| metric | " + " | ".join(result.space.names) + " |",
        "|---|" + "---|" * len(result.space.names),
    ]
    for m in result.indices:
        label = METRICS.get(m.metric, m.metric)
        if not m.estimated:
            lines.append(f"| {label} | not estimated: {m.reason} |" + " |" * (d.X.shape[1] - 1))
            continue
        cells = [f"{m.values[p]['ST']:.3f} ± {m.values[p]['ST_conf']:.3f}" for p in m.values]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines + _claim5_sentences(result)


def _claim5_sentences(result: SensitivityResult) -> list[str]:
    """Claim 5 is about the peaks: the verdict on them, then what else ka and kk drive."""
    rows = influences(result.indices, result.space.names)
    peaks = [r for r in rows if r.metric in PEAKS]
    stiff = [r for r in peaks if r.param in STIFFNESS]
    other = [r for r in peaks if r.param not in STIFFNESS]
    if not stiff or not other:
        return ["", "No peak could be estimated: the global check says nothing on claim 5."]
    top_s, top_o = max(stiff, key=lambda r: r.value), max(other, key=lambda r: r.value)
    verdicts = {r.verdict for r in stiff}
    agree = (
        "agrees with"
        if verdicts == {NEGLIGIBLE}
        else "does not bear out"
        if MATTERS in verdicts
        else "neither confirms nor refutes (an interval straddles the threshold)"
    )
    peaks_done = sorted({METRICS[r.metric] for r in peaks})
    out = [
        "",
        f"On the peaks ({', '.join(peaks_done)}), the largest total index of ka or kk is "
        f"{top_s.value:.3f} ({top_s.param} on {METRICS[top_s.metric]}), against "
        f"{top_o.value:.3f} for speed or sole ({top_o.param} on {METRICS[top_o.metric]}): "
        f"this {agree} the one-at-a-time finding that ka and kk change the peaks little.",
    ]
    beyond = [
        r for r in rows if r.param in STIFFNESS and r.metric not in PEAKS and r.verdict == MATTERS
    ]
    if beyond:
        out.append(
            "Beyond the peaks (not claim 5), ka and kk do matter: "
            + ", ".join(
                f"{r.param} on {METRICS[r.metric]} ST {r.value:.3f} ± {r.conf:.3f} (S1 "
                f"{result.metric(r.metric).values[r.param]['S1']:.3f})"
                for r in beyond
            )
            + "; S1 is the share alone, ST − S1 the share through interactions."
        )
    return out
