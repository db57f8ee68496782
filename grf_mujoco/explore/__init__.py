"""The explorer: ``grf-mujoco explore``, a local web page that re-simulates on every change.

:mod:`.state` checks what a page asks for (as the CLI checks its options) and
runs it, :mod:`.payload` turns results into what the page draws, :mod:`.app`
is the Starlette app, :mod:`.server` serves it with uvicorn, and ``static/``
holds the page (plain HTML, CSS and JavaScript; the plots are plotly.js from
the installed ``plotly`` package).  Needs the ``explore`` extra; importing
this package alone does not (the command line reads the defaults below).
"""

from importlib import import_module

DEFAULT_HOST = "127.0.0.1"  # this machine only
DEFAULT_PORT = 8765

_LAZY = {
    "create_app": "app",
    "Running": "server",
    "running": "server",
    "serve": "server",
    "RunRequest": "state",
    "parse_state": "state",
    "run": "state",
}

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(f"grf_mujoco.explore.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'grf_mujoco.explore' has no attribute {name!r}")
