"""The suite's own environment (tests/conftest.py, pyproject's pytest table): a missing
system package skips its tests with the reason, or fails them under
GRF_MUJOCO_REQUIRE_SYSTEM=1; a stray AccuracyWarning fails its test; a run leaves
nothing in the temp folder."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

SAMPLE = """
import pytest
from grf_mujoco import simulate
from grf_mujoco.errors import AccuracyWarning


@pytest.mark.system("chromium", "xvfb")
def test_needs_a_browser_and_a_display():
    pass


def test_writes_in_tmp_path(tmp_path):
    (tmp_path / "x.txt").write_text("x")


def test_an_expected_warning():
    with pytest.warns(AccuracyWarning, match="exceeds"):
        simulate(model="4dof", integrator="Euler", dt=1e-4, t_max=0.05)


def test_a_stray_warning():
    simulate(model="4dof", integrator="Euler", dt=1e-4, t_max=0.05)
"""


def run_sample(tmp_path: Path, **env: str) -> tuple[subprocess.CompletedProcess, Path]:
    """pytest on SAMPLE with the project's conftest and pytest table, PATH without
    chromium or Xvfb, and a temp folder of its own (TMPDIR)."""
    suite = tmp_path / "suite"
    suite.mkdir()
    shutil.copy(ROOT / "tests" / "conftest.py", suite / "conftest.py")
    (suite / "test_sample.py").write_text(SAMPLE)
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir()
    bare = tmp_path / "bin"  # an empty PATH: no chromium, no Xvfb
    bare.mkdir()
    # a plain run: not CI's GRF_MUJOCO_REQUIRE_SYSTEM=1, unless a test passes it in env
    inherited = {k: v for k, v in os.environ.items() if k != "GRF_MUJOCO_REQUIRE_SYSTEM"}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-c",
            str(ROOT / "pyproject.toml"),
            "--rootdir",
            str(suite),
            "-rsf",
            str(suite),
        ],
        env={**inherited, "PATH": str(bare), "TMPDIR": str(tmpdir), "COLUMNS": "300", **env},
        cwd=suite,
        capture_output=True,
        text=True,
        timeout=300,
    )
    return proc, tmpdir


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    return run_sample(tmp_path_factory.mktemp("plain"))


def test_a_missing_system_package_skips_with_what_it_adds_and_how_to_install_it(plain):
    proc, _ = plain
    out = " ".join(proc.stdout.split())
    assert "SKIPPED [1]" in out and "needs chromium (a headless browser" in out, out
    assert "apt-get install -y --no-install-recommends chromium" in out
    assert "xvfb (a virtual X display for MuJoCo's viewer" in out
    assert "GRF_MUJOCO_REQUIRE_SYSTEM=1 makes this a failure" in out


def test_a_stray_accuracy_warning_fails_and_an_asserted_one_passes(plain):
    proc, _ = plain
    assert proc.returncode == 1
    assert "FAILED test_sample.py::test_a_stray_warning - grf_mujoco.errors.AccuracyWarning" in (
        proc.stdout
    )
    assert "2 passed" in proc.stdout and "1 failed" in proc.stdout, proc.stdout


def test_the_run_leaves_nothing_in_the_temp_folder(plain):
    proc, tmpdir = plain
    assert "passed" in proc.stdout
    assert sorted(p.name for p in tmpdir.iterdir()) == []  # no pytest-of-<user>, no hypothesis


def test_require_system_turns_the_skip_into_a_failure(tmp_path):
    proc, _ = run_sample(tmp_path, GRF_MUJOCO_REQUIRE_SYSTEM="1")
    out = " ".join(proc.stdout.split())
    assert "ERROR at setup of test_needs_a_browser_and_a_display" in out, out
    assert "GRF_MUJOCO_REQUIRE_SYSTEM=1: required here" in out
    assert "SKIPPED" not in out and "1 failed, 2 passed, 1 error" in out
    assert proc.returncode == 1
