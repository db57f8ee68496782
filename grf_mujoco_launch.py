"""The ``grf-mujoco`` command's entry point.

Ctrl-C while Python is still importing the package (mujoco's import alone
takes about a quarter of a second) is the command's one line and exit 130,
as it is later: the console script imports this small module first, and it
imports the package inside its handler.  ``grf_mujoco.cli.main`` handles
everything after the import.
"""

from __future__ import annotations

import sys

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    try:
        from grf_mujoco.cli import main as cli_main
    except KeyboardInterrupt:
        print("grf-mujoco: interrupted", file=sys.stderr)
        return 130  # 128 + SIGINT, as a shell reports it
    return cli_main(argv)


if __name__ == "__main__":
    sys.exit(main())
