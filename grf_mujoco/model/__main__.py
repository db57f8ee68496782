"""``python -m grf_mujoco.model``: regenerate the shipped MJCF files in ``models/``."""

from grf_mujoco.model.files import write_models

if __name__ == "__main__":
    for written in write_models():
        print(f"wrote {written}")
