"""A problem's files are one set (issue: stale and unverified exports), through the real
``feasplan plan`` command: a rerun removes what its new result does not write, results of
problems no longer in the batch go, a plan that failed its verification is not exported
unless asked, and then under a name that says so."""

from __future__ import annotations

import csv
import io
import json

from feasplan.cli import main

EXIT = """problems:
  - name: exit
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: {goal}
    branch: 1
    limits: {{joint_velocity: [1.5, 1.5], joint_acceleration: [10, 10]}}
{more}"""

SECOND = """  - name: second
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [1.0, 0.0]
    branch: 1
    limits: {joint_velocity: [1.5, 1.5], joint_acceleration: [10, 10]}
"""


def _plan(capsys, problem_file, out, *extra: str) -> int:
    code = main(["plan", str(problem_file), "--out", str(out), "--quiet", *extra])
    capsys.readouterr()
    return code


def _summary(out) -> list[dict]:
    return list(csv.DictReader(io.StringIO((out / "summary.csv").read_text())))


def _problem_files(out) -> set[str]:
    return {p.name for p in out.iterdir() if p.name not in ("summary.csv", ".feasplan.lock")}


def test_a_rerun_that_turns_infeasible_leaves_no_stale_export(tmp_path, capsys):
    """ok with --rate 500 --export csv,joint_trajectory, then the goal edited out of reach and
    the same command again: the JSON says infeasible and nothing else of the problem is left."""
    src, out = tmp_path / "p.yaml", tmp_path / "out"
    src.write_text(EXIT.format(goal="[1.2, 0.6]", more=""))
    _plan(capsys, src, out, "--rate", "500", "--export", "csv,joint_trajectory")
    assert json.loads((out / "exit.json").read_text())["status"] == "ok"
    assert _problem_files(out) == {"exit.json", "exit.csv", "exit.joint_trajectory.json"}
    src.write_text(EXIT.format(goal="[3.0, 0.0]", more=""))  # outwards from the stretched arm
    _plan(capsys, src, out, "--rate", "500", "--export", "csv,joint_trajectory")
    assert json.loads((out / "exit.json").read_text())["status"] == "infeasible"
    assert _problem_files(out) == {"exit.json"}
    assert [row["name"] for row in _summary(out)] == ["exit"]


def test_a_rerun_without_export_removes_the_old_exports(tmp_path, capsys):
    src, out = tmp_path / "p.yaml", tmp_path / "out"
    src.write_text(EXIT.format(goal="[1.2, 0.6]", more=""))
    _plan(capsys, src, out, "--export", "csv")
    assert "exit.csv" in _problem_files(out)
    _plan(capsys, src, out)
    assert _problem_files(out) == {"exit.json"}


def test_results_of_problems_removed_from_the_file_go(tmp_path, capsys):
    """Two problems, then one: the other's JSON and exports are removed and summary.csv
    lists exactly the results on disk; a JSON that is not a feasplan result stays."""
    src, out = tmp_path / "p.yaml", tmp_path / "out"
    src.write_text(EXIT.format(goal="[1.2, 0.6]", more=SECOND))
    _plan(capsys, src, out, "--export", "csv")
    assert {"exit.json", "second.json", "second.csv"} <= _problem_files(out)
    (out / "notes.json").write_text('{"mine": true}')
    src.write_text(EXIT.format(goal="[1.2, 0.6]", more=""))
    _plan(capsys, src, out, "--export", "csv")
    assert _problem_files(out) == {"exit.json", "exit.csv", "notes.json"}
    on_disk = {p.stem for p in out.glob("*.json") if p.name != "notes.json"}
    assert {row["name"] for row in _summary(out)} == on_disk == {"exit"}


def test_a_failed_plan_is_exported_only_when_asked_and_says_so(tmp_path, capsys):
    """A verification tolerance no simulation meets (1e-300 of the path size) makes the plan
    `failed`: no export by default; with --export-unverified, exit.unverified.csv (parsed
    back: the header and one row a sample); a verified rerun replaces it with exit.csv."""
    src, out = tmp_path / "p.yaml", tmp_path / "out"
    src.write_text(EXIT.format(goal="[1.2, 0.6]", more="").replace(
        "    branch: 1\n", "    branch: 1\n    verify: {tolerance: 1.0e-300}\n"))
    _plan(capsys, src, out, "--rate", "100", "--export", "csv,joint_trajectory")
    doc = json.loads((out / "exit.json").read_text())
    assert doc["status"] == "failed", doc["message"]
    assert _problem_files(out) == {"exit.json"}
    _plan(capsys, src, out, "--rate", "100", "--export", "csv,joint_trajectory", "--export-unverified")
    assert _problem_files(out) == {"exit.json", "exit.unverified.csv", "exit.unverified.joint_trajectory.json"}
    rows = list(csv.reader(io.StringIO((out / "exit.unverified.csv").read_text())))
    assert rows[0][0] == "t [s]" and len(rows) > 10
    src.write_text(EXIT.format(goal="[1.2, 0.6]", more=""))
    _plan(capsys, src, out, "--rate", "100", "--export", "csv,joint_trajectory", "--export-unverified")
    assert _problem_files(out) == {"exit.json", "exit.csv", "exit.joint_trajectory.json"}
