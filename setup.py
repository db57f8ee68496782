"""Builds the native Cole ground-force plugin against the pinned MuJoCo wheel,
and puts the shipped MJCF files into the package of a (non-editable) build.

The plugin is a plain shared library that ``mujoco.mj_loadPluginLibrary``
loads (it is never imported).  It links to ``libmujoco.so.4.0.1`` by its
soname, which the already-imported ``mujoco`` package has loaded, so no
rpath into the (temporary) build environment is needed.

The MJCF files live at the top of the repository, ``models/``, where users
look for them; a wheel carries a copy as ``grf_mujoco/models/``, which
``grf_mujoco.model.model_path`` finds (an editable install reads ``models/``).
"""

import importlib.util
import os
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_py import build_py

_spec = importlib.util.find_spec("mujoco")
if _spec is None or _spec.origin is None:
    raise RuntimeError("building grf_mujoco needs the mujoco wheel (see [build-system] requires)")
_MJ = os.path.dirname(_spec.origin)
_MODELS = Path(__file__).resolve().parent / "models"


class BuildPyWithModels(build_py):
    """build_py, plus models/*.xml and models/README.md into grf_mujoco/models/."""

    def _model_files(self) -> list[Path]:
        files = sorted(_MODELS.glob("*.xml"))
        if not files or not (_MODELS / "README.md").is_file():
            # a wheel without them would install, and model_path() would fail later
            raise RuntimeError(f"building grf_mujoco needs the MJCF files in {_MODELS}")
        return [*files, _MODELS / "README.md"]

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return  # the editable package reads models/ in the checkout
        target = Path(self.build_lib) / "grf_mujoco" / "models"
        self.mkpath(str(target))
        for path in self._model_files():
            self.copy_file(str(path), str(target / path.name))

    def get_outputs(self, include_bytecode: bool = True) -> list[str]:
        outputs = super().get_outputs(include_bytecode)
        if getattr(self, "editable_mode", False):
            return outputs
        target = Path(self.build_lib) / "grf_mujoco" / "models"
        return outputs + [str(target / path.name) for path in self._model_files()]


setup(
    cmdclass={"build_py": BuildPyWithModels},
    ext_modules=[
        Extension(
            "grf_mujoco.engine.plugin._cole",
            sources=["grf_mujoco/engine/plugin/cole_plugin.c"],
            include_dirs=[os.path.join(_MJ, "include")],
            library_dirs=[_MJ],
            extra_compile_args=["-O2", "-std=c11"],
            extra_link_args=["-l:libmujoco.so.4.0.1"],
            libraries=["m"],
        )
    ],
)
