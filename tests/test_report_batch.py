"""Reports and batches in-process: whole-or-nothing files, columns, exit codes."""

from __future__ import annotations

import csv
import io
import json
import os

import pytest

from feasplan.batch import exit_code, run_batch
from feasplan.report import SUMMARY_COLUMNS, outcome_to_dict, summary_csv, write_atomic
from feasplan.solve import Outcome

PROBLEM = """
problems:
  - name: radial
    robot: planar2r
    task: exit
    q_singular: [0, 0]
    goal: [1.0, 0.0]
    branch: 1
    limits: {joint_velocity: [1.5, 1.5], joint_acceleration: [10, 10]}
  - name: outward
    robot: planar2r
    task: exit
    q_singular: [0, 0]
    goal: [2.5, 0.0]
    limits: {joint_velocity: [1.5, 1.5]}
    expect: infeasible
  - name: broken
    robot: planar2r
    task: exit
    q_singular: [0.2, 1.0]
    goal: [1.0, 0.0]
    limits: {joint_velocity: [1.5, 1.5]}
"""


def test_atomic_write_leaves_nothing_on_failure(tmp_path, monkeypatch):
    """A write that fails before it is complete leaves the old file and no temporary one."""
    target = tmp_path / "x.json"
    target.write_text("old")

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        write_atomic(str(target), b"new")
    monkeypatch.undo()
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


def test_run_batch_in_process(tmp_path):
    """ok, infeasible-as-expected and invalid side by side; exit code 2; JSON is strict."""
    path = tmp_path / "p.yaml"
    path.write_text(PROBLEM)
    seen = []
    result = run_batch([str(path)], out_dir=str(tmp_path / "out"), workers=1,
                       progress=lambda done, total, o: seen.append((done, total, o.status)))
    by_name = {o.name: o for o in result.outcomes}
    assert by_name["radial"].status == "ok"
    assert by_name["outward"].status == "infeasible" and by_name["outward"].as_expected
    assert by_name["broken"].status == "invalid" and "σ_min" in by_name["broken"].message
    assert result.exit_code == 2 and [d for d, _, _ in seen] == [1, 2, 3]
    for name in ("radial", "outward", "broken"):
        doc = json.loads((tmp_path / "out" / f"{name}.json").read_text())  # strict JSON
        assert doc["name"] == name
    rows = list(csv.DictReader(io.StringIO((tmp_path / "out" / "summary.csv").read_text())))
    assert [r["name"] for r in rows] == ["radial", "outward", "broken"]
    assert tuple(rows[0]) == SUMMARY_COLUMNS


def test_exit_codes():
    ok = Outcome("a", "f", "exit", "ok", "")
    exp = Outcome("b", "f", "exit", "infeasible", "", expect="infeasible")
    bad = Outcome("c", "f", "exit", "failed", "")
    inv = Outcome("d", "f", None, "invalid", "")
    assert exit_code([ok, exp]) == 0
    assert exit_code([ok, bad]) == 1
    assert exit_code([ok, bad, inv]) == 2


def test_nan_becomes_null():
    """JSON has no NaN: missing figures are null."""
    doc = outcome_to_dict(Outcome("a", "f", "exit", "infeasible", "why"))
    assert doc["duration"] is None
    json.dumps(doc, allow_nan=False)
    assert b"name" in summary_csv([Outcome("a", "f", "exit", "ok", "")])
    assert os.sep not in doc["name"]
