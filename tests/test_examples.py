"""The examples run as standalone scripts (as a reader would run them)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest
from paths import EXAMPLES as EXAMPLES_DIR

EXAMPLES = str(EXAMPLES_DIR)


def run_example(name: str, tmp_path) -> str:
    proc = subprocess.run([sys.executable, os.path.join(EXAMPLES, name), "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_paper_section6(tmp_path):
    """Prints the table (exact open loop, closed loop to ~5e−8) and writes the PNG."""
    out = run_example("paper_section6.py", tmp_path)
    rows = {line[:48].strip(): line[48:].split() for line in out.splitlines() if "," in line[:48]}
    exact = rows["open loop, branch +1, exact start"]
    assert float(exact[0]) < 1e-9
    closed = rows["closed loop k=10 c=50 T=0.2, q(0)=(0,1e-3)"]
    assert float(closed[1]) < 1e-6
    assert float(rows["pseudo-inverse J+ξ̇, exact start"][1]) > 0.5
    assert (tmp_path / "paper_section6.png").stat().st_size > 10_000


def test_teleop_through_singularity(tmp_path):
    """The UR5 session: feasplan's servo gets out along the line and stays on it to 1e−6; MoveIt
    Servo's rule does not move; DLS strays from the line."""
    out = run_example("teleop_through_singularity.py", tmp_path)
    ur5 = out.split("PUMA")[0]
    rows = {line[:24].strip(): line[24:].split() for line in ur5.splitlines() if line.startswith("  ")}
    farthest, off = (float(v) for v in rows["feasplan servo"][:2])
    assert farthest > 0.04 and off < 1e-6
    assert float(rows["MoveIt Servo scaling"][0]) == 0.0
    assert float(rows["DLS λ = 0.01"][1]) > 10 * off
    assert (tmp_path / "teleop_through_singularity.png").stat().st_size > 20_000


@pytest.mark.parametrize("name", sorted(f for f in os.listdir(EXAMPLES)
                                        if f.endswith(".py") and f not in ("paper_section6.py",
                                                                           "teleop_through_singularity.py")))
def test_other_examples(name, tmp_path):
    """Every other example runs to the end (the report screenshot needs Chromium: skipped
    without it, as tests/test_report_html.py's browser tests are)."""
    if name == "report_screenshot.py":
        if shutil.which("chromium") is None:
            pytest.skip("chromium is not on PATH (.ci/run installs it)")
        run_example(name, tmp_path)
        assert (tmp_path / "report-page.png").stat().st_size > 20_000
        return
    run_example(name, tmp_path)
