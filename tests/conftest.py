"""Test-wide setup: rendering is headless (EGL) unless the machine has a display."""

import os

# before anything imports mujoco, which picks its GL backend at import
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")
