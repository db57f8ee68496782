"""``python -m grf_mujoco.model [DIRECTORY]``: regenerate the shipped MJCF files.

DIRECTORY defaults to :data:`~grf_mujoco.model.files.MODELS_DIR` (``models/``
in a checkout).
"""

import sys
from pathlib import Path

from grf_mujoco.model.files import MODELS_DIR, write_models

if __name__ == "__main__":
    if len(sys.argv) > 2 or sys.argv[1:2] in (["-h"], ["--help"]):
        sys.exit("usage: python -m grf_mujoco.model [DIRECTORY]")
    directory = Path(sys.argv[1]) if len(sys.argv) == 2 else MODELS_DIR
    if not directory.is_dir():
        sys.exit(f"python -m grf_mujoco.model: {directory}: no such directory")
    for written in write_models(directory):
        print(f"wrote {written}")
