"""Reports and batches in-process: whole-or-nothing files, columns, exit codes."""

from __future__ import annotations

import csv
import io
import json
import os

import pytest

from feasplan import make_robot, plan_exit
from feasplan.batch.run import exit_code, run_batch
from feasplan.report.summary import SUMMARY_COLUMNS, Summary, result_document, summary_csv, write_atomic
from feasplan.status import Status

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
    task: approach
    q_singular: [0.2, 1.0]
    q_start: [0.5, 1.5]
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
    by_name = {o.name: o for o in result.summaries}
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
    ok = Summary("a", "f", "exit", Status.OK, "ok", "")
    exp = Summary("b", "f", "exit", Status.INFEASIBLE, "infeasible", "")
    bad = Summary("c", "f", "exit", Status.FAILED, "ok", "")
    inv = Summary.failure("d", "f", Status.INVALID, "bad", "ok")
    assert exit_code([ok, exp]) == 0
    assert exit_code([ok, bad]) == 1
    assert exit_code([ok, bad, inv]) == 2


def test_nan_becomes_null():
    """JSON has no NaN: the figures of an infeasible plan are null; the summary row is blank."""
    res = plan_exit(make_robot("planar2r"), [0, 0], [2.5, 0.0], velocity=[2, 2], name="a")
    assert res.status is Status.INFEASIBLE
    doc = result_document(res, "f", "ok")
    assert doc["duration"] is None and doc["verification"] is None and doc["status"] == "infeasible"
    json.dumps(doc, allow_nan=False)
    row = next(csv.DictReader(io.StringIO(summary_csv([Summary.of(res, "f", "ok")]).decode())))
    assert row["duration_s"] == "" and row["status"] == "infeasible" and row["name"] == "a"
