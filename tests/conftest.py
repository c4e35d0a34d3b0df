import os

# Offscreen rendering for the simulator tests (no screen on CI).
os.environ.setdefault("MUJOCO_GL", "egl")
