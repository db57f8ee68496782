"""The package's version, its one source.

A leaf module (it imports nothing), so that every stage, ``pyproject.toml``
(``[tool.setuptools.dynamic]``) and the run records read the version without
importing the package root.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
