import os

# Rendering tests need an off-screen GL; set it before anything imports mujoco.
os.environ.setdefault("MUJOCO_GL", "egl")
