"""The engine reaches the other engines by name (stance.OTHER_ENGINES), never by import."""

from __future__ import annotations

import ast
import pathlib

import pytest

from grf_mujoco import simulate
from grf_mujoco.engine import stance
from grf_mujoco.errors import ParameterError
from grf_mujoco.params import make_params

ENGINE_DIR = pathlib.Path(stance.__file__).parent


def test_no_module_of_the_engine_imports_another_engine():
    for path in ENGINE_DIR.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = (
                [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else []
            )
            for name in names:
                assert not name.startswith(("grf_mujoco.opensim", "grf_mujoco.reference")), path


def test_an_engine_is_found_by_its_name(monkeypatch):
    """ "reference" runs the function its entry names; a name added by register_engine reaches
    its function (here the reference's, which refuses a name it does not know: it was called)."""
    p = make_params()
    got = simulate(p, model="4dof", t_max=0.05, engine="reference")
    assert got.engine == "reference" and got.reference is not None
    monkeypatch.setattr(stance, "OTHER_ENGINES", dict(stance.OTHER_ENGINES))
    stance.register_engine("again", "grf_mujoco.reference:simulate_engine")
    with pytest.raises(ParameterError, match="engine = 'again': not a reference engine"):
        simulate(p, model="4dof", t_max=0.05, engine="again")
    with pytest.raises(ParameterError, match="engine = 'nowhere': unknown"):
        simulate(p, engine="nowhere")
    with pytest.raises(ValueError, match="'module:function'"):
        stance.register_engine("bad", "no_colon")
