# pytest configuration: make the compiled kernels (build/py) and the fdem package (py/) importable.
# FDEM_BUILD_DIR overrides the build directory (default: <repo>/build).
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("FDEM_BUILD_DIR", os.path.join(REPO, "build"))
for path in (os.path.join(BUILD, "py"), os.path.join(REPO, "py")):
    if path not in sys.path:
        sys.path.insert(0, path)

import pytest
from hypothesis import settings

# CI (CI=true, .ci/run): every run draws the same examples (seeded from each test), so a submission's
# result does not depend on the draw; elsewhere hypothesis explores anew on every run, and what it
# finds is kept in its local database.
settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI") == "true":
    settings.load_profile("ci")


@pytest.fixture
def scene():
    """A fresh YADE scene (O.reset()), single-threaded unless a test says otherwise.
    Needs the tests to run under `scripts/yade-fdem --python -m pytest`."""
    yade = pytest.importorskip("yade", reason="YADE tests need scripts/yade-fdem --python -m pytest")
    yade.O.reset()
    yield yade.O
    yade.O.reset()
