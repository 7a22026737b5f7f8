"""Shared fixtures: the shipped problems planned once per test run."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"


@dataclass(frozen=True)
class ShippedRun:
    """``feasplan plan problems/ --out DIR --workers 2``, run once: its folder and output."""

    out: Path
    returncode: int
    stdout: str
    stderr: str


@pytest.fixture(scope="session")
def shipped_run(tmp_path_factory) -> ShippedRun:
    """The README's main job on the shipped problems, once per test run (a real subprocess,
    two worker processes)."""
    out = tmp_path_factory.mktemp("shipped")
    proc = subprocess.run([sys.executable, "-m", "feasplan", "plan", str(PROBLEMS), "--out", str(out),
                           "--workers", "2"], capture_output=True, text=True, timeout=600)
    return ShippedRun(out, proc.returncode, proc.stdout, proc.stderr)


@pytest.fixture(scope="session")
def shipped_plans():
    """Every valid shipped problem planned in this process with the default options, by
    name: ``(request, result)``."""
    from feasplan.io.loader import load_problems
    from feasplan.planning import plan

    return {p.name: (p.request, plan(p.request)) for p in load_problems([PROBLEMS]) if p.ok}


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist's ``--dist loadgroup`` (pyproject.toml): every test that uses a
    session fixture of the shipped problems runs on one worker, so each fixture is computed
    once per run rather than once per worker; every other test keeps its file's group (the
    ``loadfile`` behaviour: a file's module fixtures are built once)."""
    for item in items:
        names = getattr(item, "fixturenames", ())
        group = next((f for f in ("shipped_plans", "shipped_run") if f in names), item.nodeid.split("::")[0])
        item.add_marker(pytest.mark.xdist_group(group))
