import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "examples", "python"))

DEFAULT_INI = os.path.join(SOURCE, "scenarios", "urban_canyon", "default.ini")
# A short run: 0.1 s = 10 steps, no CRLB (keeps the tests quick).
SHORT = {"run.duration_s": 0.1, "metrics.crlb": False}


@pytest.fixture
def cosim_exe():
    exe = os.environ.get("COSIM")
    if not exe or not os.path.exists(exe):
        pytest.fail("COSIM (the cosim executable) is not set; run through ctest")
    return exe
