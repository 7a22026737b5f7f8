"""The code passes the project's ruff rules (pyproject.toml: E, F, W, B, I)."""

import os
import shutil
import subprocess
import sys

import pytest
from paths import ROOT as ROOT_DIR

ROOT = str(ROOT_DIR)


def test_ruff_clean():
    ruff = shutil.which("ruff") or os.path.join(os.path.dirname(sys.executable), "ruff")
    if not os.path.exists(ruff):
        pytest.skip("ruff is not installed (pip install -e '.[test]')")
    proc = subprocess.run([ruff, "check", "feasplan", "tests", "examples"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:]
