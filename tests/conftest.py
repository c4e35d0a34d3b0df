import importlib.util
import os

import pytest

# Offscreen rendering for the simulator tests (no screen on CI).
os.environ.setdefault("MUJOCO_GL", "egl")

# What each optional extra brings: under CI=true a missing one fails the run instead of skipping its tests.
EXTRAS = {
    "sim": ("mujoco", "cv2", "skimage", "scipy", "networkx", "imageio", "imageio_ffmpeg", "matplotlib"),
    "test": ("pytest", "hypothesis"),
    "cluster": ("ray",),
}
STRICT = os.environ.get("CI", "").lower() == "true"


def pytest_configure(config: pytest.Config) -> None:
    if not STRICT:
        return
    missing = [(extra, m) for extra, modules in EXTRAS.items() for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        names = sorted({extra for extra, _ in missing})
        raise pytest.UsageError(
            f"CI=true: the {', '.join(names)} extra is missing ({', '.join(m for _, m in missing)} not importable): "
            f'pip install ".[{",".join(["sim", "test", "cluster"])}]"'
        )


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    """Under CI=true a skipped test is a failed one: nothing passes by not running."""
    outcome = yield
    report = outcome.get_result()
    if STRICT and report.skipped and not hasattr(report, "wasxfail"):
        report.outcome = "failed"
        report.longrepr = f"skipped under CI=true: {report.longrepr}"
