import os

from hypothesis import settings

# Rendering tests need an off-screen GL; set it before anything imports mujoco.
os.environ.setdefault("MUJOCO_GL", "egl")

# No example database: the property tests are derandomized, and a test run
# must leave nothing behind in the checkout (.hypothesis/).
settings.register_profile("grf_mujoco", database=None)
settings.load_profile("grf_mujoco")
