"""Builds the native Cole ground-force plugin against the pinned MuJoCo wheel.

The plugin is a plain shared library that ``mujoco.mj_loadPluginLibrary``
loads (it is never imported).  It links to ``libmujoco.so.4.0.1`` by its
soname, which the already-imported ``mujoco`` package has loaded, so no
rpath into the (temporary) build environment is needed.
"""

import importlib.util
import os

from setuptools import Extension, setup

_spec = importlib.util.find_spec("mujoco")
if _spec is None or _spec.origin is None:
    raise RuntimeError("building grf_mujoco needs the mujoco wheel (see [build-system] requires)")
_MJ = os.path.dirname(_spec.origin)

setup(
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
    ]
)
