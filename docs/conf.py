"""Sphinx configuration: the API reference from the docstrings, and the docs/*.md pages.

Build: ``sphinx-build -W -b html docs docs/_build/html`` (warnings are errors).
"""

import os
import runpy
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the checkout's package, whether or not it is installed
sys.path.insert(0, str(ROOT))
# importing grf_mujoco imports mujoco, which picks its GL backend then; the docs render nothing
os.environ.setdefault("MUJOCO_GL", "disable")
# the version's one source, read without importing the package
__version__ = runpy.run_path(str(ROOT / "grf_mujoco" / "version.py"))["__version__"]

project = "grf_mujoco"
author = "grf_mujoco contributors"
copyright = "grf_mujoco contributors, Apache-2.0"  # noqa: A001 - Sphinx's name
version = release = __version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "myst_parser",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
root_doc = "index"

# autodoc: signatures as written, type hints in the description, members in source order
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}
# optional extras: their modules are documented from the source without importing them
autodoc_mock_imports = ["opensim", "SALib", "distributed", "pyarrow", "starlette", "uvicorn"]
napoleon_google_docstring = True
napoleon_numpy_docstring = False

# the Markdown pages link to each other's headings (outputs.md#metric-columns)
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

# a synopsis line ("[simulate's options]") in a bash block is not bash; Pygments then falls
# back to plain text, which is what it should show
suppress_warnings = ["misc.highlighting_failure"]

html_theme = "alabaster"
html_title = f"grf_mujoco {__version__}"
