"""examples/tutorial.ipynb runs clean top to bottom in a plain kernel, and what it prints
is what the library gives."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

# every test here draws through OpenGL off-screen (tests/conftest.py: skipped without it)
pytestmark = pytest.mark.system("egl")

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

from grf_mujoco import make_params, simulate, simulate_many  # noqa: E402
from grf_mujoco.params import PAPER_SPEEDS_KMH  # noqa: E402
from grf_mujoco.reference import grf_at  # noqa: E402

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "tutorial.ipynb"


def text_of(cell) -> str:
    return "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")


def cell_with(nb, snippet: str):
    (cell,) = [c for c in nb.cells if c.cell_type == "code" and snippet in c.source]
    return cell


def test_the_notebook_is_kept_without_outputs():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None  # outputs come from the run


# appended to the run (not to the file): the GL backend mujoco chose at its import in the
# kernel, and the one the videos rendered with
GL_PROBE = (
    "from grf_mujoco.video.gl import gl_backend, mujoco_gl\n"
    "print(f'mujoco_gl={mujoco_gl()!r} rendered_with={gl_backend()!r}')"
)


def plain_kernel_env() -> dict[str, str]:
    """A plain Jupyter kernel's environment on a headless machine: no MUJOCO_GL (which
    this process may have set) and no display, so the notebook's `import mujoco` before
    `import grf_mujoco` leaves mujoco on its default, GLFW."""
    drop = ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")
    return {k: v for k, v in os.environ.items() if k not in drop}


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(GL_PROBE))
    where = tmp_path_factory.mktemp("tutorial")
    nbclient.NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(where)}}
    ).execute(env=plain_kernel_env())
    return nb, where


def test_the_kernel_imported_mujoco_first_without_a_backend_and_still_rendered(executed):
    nb, _ = executed
    probe = text_of(nb.cells[-1]).strip()
    assert re.fullmatch(r"mujoco_gl='' rendered_with='(egl|osmesa)'", probe), probe
    first = next(c for c in nb.cells if c.cell_type == "code").source
    assert first.index("import mujoco") < first.index("import grf_mujoco")


def test_every_cell_runs_clean(executed):
    nb, where = executed
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert [o for o in cell.outputs if o.output_type == "error"] == [], cell.source[:60]
            assert not any(
                o.get("name") == "stderr" and "Traceback" in o.get("text", "") for o in cell.outputs
            )
    assert list(where.iterdir()) == []  # it writes no file


def test_the_stance_and_its_reading_are_the_librarys(executed):
    nb, _ = executed
    result = simulate(make_params("andrade2015", "soft", speed_kmh=12))
    assert text_of(cell_with(nb, "result = simulate(params)")).strip() == result.summary()
    m = result.metrics
    reading = text_of(cell_with(nb, "mass_positions()"))
    assert f"impact peak {m.impact_peak_bw:.3f} BW at {m.impact_peak_t_s * 1e3:.1f} ms" in reading
    figures = [
        o for o in cell_with(nb, "mass_positions()").outputs if "image/png" in o.get("data", {})
    ]
    assert len(figures) == 1
    same = text_of(cell_with(nb, "from_file = simulate(model=path)"))
    assert same.strip() == "largest difference file vs preset: 0.0 BW"
    mjcf = text_of(cell_with(nb, "mujoco.MjModel.from_xml_path"))
    assert "joints: ['x1', 'theta', 'r2', 'r3', 'r4']" in mjcf and "'cole_b': 1.56" in mjcf


def test_the_cross_check_and_the_sweep_are_the_librarys(executed):
    nb, _ = executed
    params = make_params("andrade2015", "soft", speed_kmh=12)
    result, ref = simulate(params), simulate(params, engine="reference")
    exact, _ = grf_at(ref, result.t)
    diff = np.abs(result.grf_n - exact).max() / params.body_weight
    assert diff <= result.error_estimate_bw <= 1e-4
    assert f"largest |MuJoCo - reference| = {diff:.2e} BW" in text_of(
        cell_with(nb, 'engine="reference"')
    )
    lines = text_of(cell_with(nb, "simulate_many(")).strip().splitlines()
    cases = [(s, v) for s in ("soft", "hard") for v in PAPER_SPEEDS_KMH]
    runs = simulate_many([make_params(sole=s, speed_kmh=v) for s, v in cases])
    assert len(lines) == 1 + len(cases)
    for line, (sole, speed), run in zip(lines[1:], cases, runs):
        fields = line.split()
        assert (fields[0], float(fields[1])) == (sole, speed)
        assert fields[2] == (
            "none" if run.metrics.impact_peak_bw is None else f"{run.metrics.impact_peak_bw:.3f}"
        )


def test_the_video_is_shown_inline(executed):
    nb, where = executed
    cell = cell_with(nb, "mediapy.show_video")
    html = "".join(o.get("data", {}).get("text/html", "") for o in cell.outputs)
    assert "<video" in html and "data:video/mp4;base64," in html
    assert text_of(cell).startswith("15 frames of 480x270 px at 12 fps")  # 0.12 s x 10 x 12 fps + 1


def test_the_fit_is_the_librarys_and_reruns(executed):
    """Section 7: the shipped trial fitted well below the issue's 0.10 BW, and rerun exactly."""
    nb, _ = executed
    text = text_of(cell_with(nb, "grf_mujoco.fit(shipped_trial()")).strip().splitlines()
    match = re.fullmatch(
        r"(\d+) steps; RMSE against their mean: fit ([\d.]+) BW, preset "
        r"([\d.]+) BW \(\d+ stances in \d+ s\)",
        text[0],
    )
    assert match, text
    assert int(match[1]) == 81 and float(match[2]) < 0.10 and float(match[3]) > 5 * float(match[2])
    assert text[1] == "the fitted stance rerun: True"
