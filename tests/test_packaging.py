"""A non-editable install carries the MJCF files and the native plugin.

The wheel is built from a copy of the sources in tmp_path (so no ``build/``
or ``*.egg-info`` lands in the repository), installed with pip into a
directory of its own, and imported from a third directory, where
``model_path`` cannot fall back on the checkout's ``models/``.
"""

import json
import os
import re
import shutil
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

from grf_mujoco.model import KINDS, MODEL_FILES
from grf_mujoco.version import __version__

REPO = Path(__file__).resolve().parents[1]
SOURCES = (
    "setup.py",
    "pyproject.toml",
    "MANIFEST.in",
    "README.md",
    "models",
    "grf_mujoco",
    "grf_mujoco_launch.py",
)

CHECK = """
import json, sys
import mujoco
import grf_mujoco
from grf_mujoco import model_path
from grf_mujoco.model import build_model, params_from_model
from grf_mujoco.params import make_params
out = {"package": grf_mujoco.__file__, "files": {}}
for kind in sys.argv[1:]:
    m = mujoco.MjModel.from_xml_path(str(model_path(kind)))
    out["files"][kind] = [str(model_path(kind)), m.nq, params_from_model(m)[0].k1]
out["plugin_models"] = build_model(make_params(), "5dof", ground="plugin").nplugin
print(json.dumps(out))
"""


def _run(args: list, **kwargs) -> subprocess.CompletedProcess:
    done = subprocess.run(args, capture_output=True, text=True, timeout=240, **kwargs)
    command = " ".join(str(a) for a in args)[:120]
    assert done.returncode == 0, f"{command} failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done


def test_a_wheel_installs_the_models_and_plugin_and_loads_them_elsewhere(tmp_path):
    major = int(version("setuptools").split(".")[0])
    assert major >= 77, "the build needs setuptools>=77: pip install -e '.[test]'"
    src, dist, site, elsewhere = (tmp_path / n for n in ("src", "dist", "site", "elsewhere"))
    src.mkdir()
    ignore = shutil.ignore_patterns("__pycache__", "*.so", "*.egg-info", "build")
    for name in SOURCES + tuple(p.name for p in REPO.glob("LICENSE*")):
        if (REPO / name).is_dir():
            shutil.copytree(REPO / name, src / name, ignore=ignore)
        else:
            shutil.copy2(REPO / name, src / name)
    # pip's scratch goes to tmp_path too, and nothing to a cache
    env = dict(
        os.environ, TMPDIR=str(tmp_path), PIP_NO_CACHE_DIR="1", PIP_DISABLE_PIP_VERSION_CHECK="1"
    )
    _run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(dist),
            str(src),
        ],
        env=env,
    )
    (wheel,) = dist.glob("grf_mujoco-*.whl")
    # the version is read from grf_mujoco/version.py, its one source
    assert wheel.name.startswith(f"grf_mujoco-{__version__}-")
    _run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "-q",
            "--no-deps",
            "--target",
            str(site),
            str(wheel),
        ],
        env=env,
    )
    elsewhere.mkdir()
    env["PYTHONPATH"] = str(site)
    done = _run([sys.executable, "-c", CHECK, *KINDS], cwd=elsewhere, env=env)
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert Path(got["package"]).is_relative_to(site)  # the wheel's copy, not the checkout
    for kind, nq in zip(KINDS, (4, 5)):
        path, model_nq, k1 = got["files"][kind]
        assert Path(path) == site / "grf_mujoco" / "models" / MODEL_FILES[kind]
        assert (model_nq, k1) == (nq, 6000.0)
        assert Path(path).read_text() == (REPO / "models" / MODEL_FILES[kind]).read_text()
    assert got["plugin_models"] == 1
    assert (site / "grf_mujoco" / "models" / "README.md").is_file()
    assert (site / "grf_mujoco" / "py.typed").is_file()  # PEP 561: type checkers read the hints
    assert (site / "grf_mujoco_launch.py").is_file()  # the console script's entry point
    (meta,) = site.glob("grf_mujoco-*.dist-info")
    assert "grf-mujoco = grf_mujoco_launch:main" in (meta / "entry_points.txt").read_text()
    static = REPO / "grf_mujoco" / "explore" / "static"  # the explorer's page
    assert {p.name for p in (site / "grf_mujoco" / "explore" / "static").iterdir()} == {
        p.name for p in static.iterdir()
    }
    assert list(elsewhere.iterdir()) == []


def test_the_citation_and_the_changelog_name_the_packages_version():
    # grf_mujoco/version.py is the one source; CITATION.cff and CHANGELOG.md must follow it
    citation = (REPO / "CITATION.cff").read_text(encoding="utf-8")
    (cited,) = re.findall(r'^version: "([^"]+)"$', citation, re.M)
    changelog = (REPO / "CHANGELOG.md").read_text(encoding="utf-8")
    newest = re.search(r"^## \[([^\]]+)\]", changelog, re.M)
    assert cited == newest.group(1) == __version__
