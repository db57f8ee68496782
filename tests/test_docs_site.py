"""The API reference site builds warning-free, and the docstrings' examples are true.

The site is built as the README says (``sphinx-build -W``), into tmp_path; the
examples run as doctests, module by module, each module required to hold some.
"""

import doctest
import importlib
import inspect
import os
import pydoc
import subprocess
import sys
from pathlib import Path

import pytest

import grf_mujoco

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"

# the modules whose public docstrings carry examples (each must hold at least one)
DOCTESTED = (
    "grf_mujoco",
    "grf_mujoco.ground",
    "grf_mujoco.params.core",
    "grf_mujoco.model.files",
    "grf_mujoco.engine.stance",
)


@pytest.mark.parametrize("name", DOCTESTED)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    flags = doctest.NORMALIZE_WHITESPACE
    tests = [t for t in doctest.DocTestFinder().find(module, name) if t.examples]
    assert tests, f"{name}: no docstring examples"
    runner = doctest.DocTestRunner(optionflags=flags)
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0 and result.attempted >= 2


def test_callable_packages_show_their_functions_signatures():
    # help(grf_mujoco.fit) showed (*args, **kwargs): the package's __call__
    from grf_mujoco.fit.solve import fit
    from grf_mujoco.predict.core import predict

    assert inspect.signature(grf_mujoco.fit) == inspect.signature(fit)
    assert inspect.signature(grf_mujoco.predict) == inspect.signature(predict)
    assert "mass_kg" in inspect.signature(grf_mujoco.fit).parameters
    assert {"fit", "predict"} <= set(dir(grf_mujoco))
    text = pydoc.render_doc(grf_mujoco.fit, renderer=pydoc.plaintext)
    assert "(*args, **kwargs)" not in text.split("__init__")[0] and "mass_kg" in text


def test_the_site_builds_without_warnings(tmp_path):
    out = tmp_path / "html"
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    done = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-q", "-b", "html", str(DOCS), str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    # every docs/*.md page is on the site
    for page in DOCS.glob("*.md"):
        assert (out / f"{page.stem}.html").is_file(), page.name
    # real signatures, from the functions themselves
    engine = (out / "api" / "engine.html").read_text(encoding="utf-8")
    assert "tol_bw" in engine and "simulate_many" in engine
    fit_page = (out / "api" / "fit.html").read_text(encoding="utf-8")
    assert "mass_kg" in fit_page
    assert list(tmp_path.iterdir()) == [out]
