import os
import shutil
import tempfile

from hypothesis import configuration, settings

# Rendering tests need an off-screen GL; set it before anything imports mujoco.
os.environ.setdefault("MUJOCO_GL", "egl")

# A test run leaves nothing in the checkout: no example database (the
# property tests are derandomized) and Hypothesis's own cache in a temporary
# folder, removed at the end of the session.
settings.register_profile("grf_mujoco", database=None)
settings.load_profile("grf_mujoco")
_HYPOTHESIS_HOME = tempfile.mkdtemp(prefix="grf-hypothesis-")
configuration.set_hypothesis_home_dir(_HYPOTHESIS_HOME)


def pytest_sessionfinish(session, exitstatus):
    shutil.rmtree(_HYPOTHESIS_HOME, ignore_errors=True)
