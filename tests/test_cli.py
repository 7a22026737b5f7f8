"""The ``feasplan`` command on temporary problem files: in-process through ``main(argv)``
(what the console script calls), and a few real subprocess runs (the console entry point,
worker processes, exit codes as the shell sees them)."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import textwrap

import pytest
from paths import ROOT as ROOT_DIR

from feasplan.cli import main

ROOT = str(ROOT_DIR)
GOOD_EXIT = """
name: good-exit
robot: planar2r
task: exit
q_singular: [0.0, 0.0]
goal: [1.2, 0.6]
branch: 1
limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20]}
"""


def feasplan(*args: str, cwd: str | None = None) -> subprocess.CompletedProcess:
    """The real command in a subprocess."""
    return subprocess.run([sys.executable, "-m", "feasplan", *args], capture_output=True, text=True,
                          timeout=600, cwd=cwd, env={**os.environ, "MPLBACKEND": "Agg"})


@pytest.fixture
def run(capsys, monkeypatch):
    """``run(*args, cwd=None)`` → CompletedProcess-like result of ``main(argv)`` in this process."""
    def call(*args: str, cwd: str | None = None) -> subprocess.CompletedProcess:
        if cwd:
            monkeypatch.chdir(cwd)
        try:
            code = main(list(args))
        except SystemExit as exc:  # argparse
            code = exc.code
        out = capsys.readouterr()
        return subprocess.CompletedProcess(list(args), code, out.out, out.err)

    return call


def write(folder, name: str, text: str) -> str:
    path = os.path.join(str(folder), name)
    with open(path, "w") as fh:
        fh.write(textwrap.dedent(text))
    return path


def test_analyze_json(run):
    """analyze --json prints one object with the documented keys."""
    proc = run("analyze", "--robot", "planar2r:l1=1,l2=0.6", "--q", "0", "0", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    for key in ("singular_values", "rank", "tolerance", "case", "degenerate_directions",
                "null_directions", "a", "feasible_acceleration_direction"):
        assert key in data
    assert data["case"] == "a_nonzero" and data["rank"] == 1
    assert data["feasible_acceleration_direction"] == pytest.approx([-1.0, 0.0])


@pytest.mark.parametrize("args,words", [
    (["analyze", "--robot", "planar2x", "--q", "0", "0"], "unknown robot model"),
    (["analyze", "--robot", "planar2r", "--q", "0"], "needs 2"),
    (["analyze", "--robot", "planar2r", "--q", "a", "b"], "not a number"),
    (["analyze", "--robot", "planar2r:l1=-2", "--q", "0", "0"], "positive"),
    (["analyze", "--bogus"], "unrecognized"),
    (["plan", "does-not-exist.yaml"], "does-not-exist.yaml"),
])
def test_bad_arguments_one_line_exit_2(run, args, words):
    """User mistakes: exit code 2, one line on stderr naming the problem, no traceback."""
    proc = run(*args)
    assert proc.returncode == 2
    assert words in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_bad_arguments_in_a_real_process():
    """The console entry point itself: a user mistake is exit code 2 and one line, no traceback."""
    proc = feasplan("analyze", "--robot", "planar2x", "--q", "0", "0")
    assert proc.returncode == 2 and "unknown robot model" in proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_analyze_problem_file(run, tmp_path):
    """analyze FILE.yaml analyses each problem's q_singular."""
    path = write(tmp_path, "p.yaml", GOOD_EXIT)
    proc = run("analyze", path, "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data[0]["name"] == "good-exit" and data[0]["case"] == "a_nonzero"


BAD = {
    "malformed.yaml": ("name: x\nrobot: [planar2r\n", "malformed YAML"),
    "robot.yaml": (GOOD_EXIT.replace("good-exit", "bad-robot").replace("robot: planar2r", "robot: planr2r"),
                   "unknown robot model"),
    "key.yaml": (GOOD_EXIT.replace("good-exit", "bad-key").replace("goal:", "gaol:"), "did you mean 'goal'"),
    "length.yaml": (GOOD_EXIT.replace("good-exit", "bad-length").replace("[1.2, 0.6]", "[1.2, 0.6, 0]"),
                    "goal"),
    "nan.yaml": (GOOD_EXIT.replace("good-exit", "bad-nan").replace("[1.2, 0.6]", "[.nan, 0.6]"), "goal"),
    "inf.yaml": (GOOD_EXIT.replace("good-exit", "bad-inf").replace("[2.0, 2.0]", "[.inf, 2.0]"),
                 "joint_velocity"),
    "negative.yaml": (GOOD_EXIT.replace("good-exit", "bad-negative").replace("[2.0, 2.0]", "[-2.0, 2.0]"),
                      "joint_velocity"),
    "regular.yaml": ("name: bad-regular\nrobot: planar2r\ntask: approach\nq_singular: [0.2, 1.0]\n"
                     "q_start: [0.5, 1.5]\nlimits: {joint_velocity: [2.0, 2.0]}\n", "σ_min"),
    "formula.yaml": ("""
        name: bad-formula
        robot: planar2r
        task: track
        q_singular: [0, 0]
        trajectory: {x: ["__import__('os').system('touch PWNED')", "0"], duration: 1}
        """, "__import__"),
    "duplicate.yaml": (GOOD_EXIT, "duplicate"),
}


def test_bad_input_suite(run, tmp_path):
    """Every bad problem gets a clear one-line message and an invalid JSON; the good one
    beside them is still planned and written; exit code 2; nothing executed."""
    probs = tmp_path / "probs"
    probs.mkdir()
    write(probs, "a-good.yaml", GOOD_EXIT)
    for name, (text, _) in BAD.items():
        write(probs, name, text)
    out = tmp_path / "out"
    proc = run("plan", str(probs), "--out", str(out), "--workers", "1", cwd=str(tmp_path))
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    errors = proc.stderr.strip().splitlines()
    for name, (_, words) in BAD.items():
        assert any(words in line and name in line for line in errors), (name, errors)
    good = json.loads((out / "good-exit.json").read_text())
    assert good["status"] == "ok" and good["verification"]["passed"]
    assert not (tmp_path / "PWNED").exists()
    statuses = [json.loads(p.read_text())["status"] for p in out.glob("*.json")]
    assert statuses.count("invalid") == len(BAD) and statuses.count("ok") == 1
    with open(out / "summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(BAD) + 1


def test_unwritable_out(run, tmp_path):
    """--out that cannot be written: one line, exit 2."""
    path = write(tmp_path, "p.yaml", GOOD_EXIT)
    blocker = write(tmp_path, "file", "x")
    proc = run("plan", path, "--out", os.path.join(blocker, "sub"))
    assert proc.returncode == 2 and "not a writable folder" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_plan_outputs_and_workers_agree(run, tmp_path):
    """JSON with the documented keys, CSV, PNG with --plots (drawn by a worker process);
    --workers 2 == --workers 1."""
    probs = tmp_path / "probs"
    probs.mkdir()
    write(probs, "one.yaml", GOOD_EXIT)
    write(probs, "two.yaml", """
        problems:
          - name: approach
            robot: planar2r
            task: approach
            q_singular: [0, 0]
            q_start: [0.4, 1.2]
            limits: {joint_velocity: [2, 2]}
          - name: infeasible
            robot: planar2r
            task: exit
            q_singular: [0, 0]
            goal: [2.5, 0]
            limits: {joint_velocity: [2, 2]}
        """)
    results = {}
    for workers in ("1", "2"):
        out = tmp_path / f"out{workers}"
        plan = feasplan if workers == "2" else run  # worker processes: a real process
        plots = ("--plots",) if workers == "2" else ()  # PNGs drawn in the worker processes
        proc = plan("plan", str(probs), "--out", str(out), "--workers", workers, *plots)
        assert proc.returncode == 1, proc.stderr  # one problem is (unexpectedly) infeasible
        results[workers] = {p.stem: json.loads(p.read_text()) for p in out.glob("*.json")}
    one = results["1"]
    assert set(one) == {"good-exit", "approach", "infeasible"}
    doc = one["good-exit"]
    for key in ("name", "task", "status", "message", "analysis", "duration", "trajectory",
                "verification", "timing"):
        assert key in doc
    for key in ("t", "q", "qd", "x", "xd"):
        assert len(doc["trajectory"][key]) == len(doc["trajectory"]["t"])
    for key in ("controller", "max_task_error", "final_task_error", "max_joint_velocity_ratio", "passed"):
        assert key in doc["verification"]
    assert one["infeasible"]["status"] == "infeasible" and "sign(a)·u_n" in one["infeasible"]["message"]
    assert (tmp_path / "out2" / "good-exit.png").stat().st_size > 5000
    for name, doc1 in one.items():
        doc2 = results["2"][name]
        assert doc1["status"] == doc2["status"]
        assert doc1["duration"] == doc2["duration"]
        if doc1["verification"]:
            assert doc1["verification"]["max_task_error"] == doc2["verification"]["max_task_error"]


def test_shipped_problems_are_a_regression_suite(shipped_run):
    """`feasplan plan problems/` (the README's main job): every problem as expected."""
    assert shipped_run.returncode == 0, shipped_run.stdout[-3000:] + shipped_run.stderr[-3000:]
    assert "all as expected" in shipped_run.stdout


def test_analyze_reports_the_self_motion(run):
    """At an a = 0 singularity analyze says whether q_s lies on a self-motion, which joints it
    moves and where the lost direction u_n lies in Im J; the JSON carries the same."""
    proc = run("analyze", "--robot", "puma560", "--q", "wrist")
    assert proc.returncode == 0, proc.stderr
    assert "self-motion joints" in proc.stdout and "wrist_rotation, flange" in proc.stdout
    assert proc.stdout.count("u_n in Im J") == 2
    proc = run("analyze", "--robot", "puma560", "--q", "wrist", "--json")
    doc = json.loads(proc.stdout)["self_motion"]
    assert doc["exists"] and doc["joints"] == ["wrist_rotation", "flange"]
    assert sorted(round(abs(p["q"][3]), 9) for p in doc["lost_direction_feasible_at"]) == [1.570796327] * 2
    proc = run("analyze", "--robot", "planar2r", "--q", "0", "0", "--json")
    assert "self_motion" not in json.loads(proc.stdout)  # a ≠ 0: nothing to trace


def test_analyze_several_lost_directions_and_a_direction(run):
    """At the UR5 home (rank 3) analyze --json adds the corank, the kernel and the forms
    A_i; with --direction, the verdict on the line: its branches, or the certificate."""
    home = ["0", "-1.5707963267948966", "0", "-1.5707963267948966", "0", "0"]
    proc = run("analyze", "--robot", "ur5", "--q", *home, "--direction", "0", "0", "-0.05", "0", "0", "0", "--json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["rank"] == 3 and doc["corank"] == 3 and doc["kernel_dimension"] == 3
    assert len(doc["quadratic_forms"]) == 3 and len(doc["quadratic_forms"][0]) == 3
    verdict = doc["direction_verdict"]
    assert verdict["verdict"] == "feasible" and sorted(verdict["branches"]) == ["-1", "1"]
    proc = run("analyze", "--robot", "ur5", "--q", *home, "--direction", "0", "0.05", "0", "0", "0", "0", "--json")
    verdict = json.loads(proc.stdout)["direction_verdict"]
    assert verdict["verdict"] == "infeasible" and verdict["reason"] == "lost_certificate_from_rest"
    assert len(verdict["certificate"]) == 3 and verdict["margin"] > 0
    proc = run("analyze", "--robot", "ur5", "--q", *home, "--direction", "0", "0.05", "0")
    assert proc.returncode == 2 and "--direction" in proc.stderr and "6" in proc.stderr
    text = run("analyze", "--robot", "ur5", "--q", *home).stdout
    assert "k = 3, d = 3" in text and "A1 = V0ᵀS1V0" in text


def test_version(run):
    from feasplan import __version__

    proc = run("--version")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"feasplan {__version__}"


def test_analyze_labels_its_vectors_and_says_near_singular(run):
    """UR5 at q5 = 0.002 (κ ≈ 1.2e4): `analyze` names the joints and task coordinates, says
    near-singular (not "every trajectory can be followed") with the nearest singular
    configuration 0.002 rad away; the JSON carries the same; the plan's help lists the models'
    named configurations."""
    q = ["0", "-0.785", "-1.57", "0", "0.002", "0"]
    proc = run("analyze", "--robot", "ur5", "--q", *q)
    assert proc.returncode == 0, proc.stderr
    assert "shoulder_pan_joint, shoulder_lift_joint" in proc.stdout and "x [m], y [m], z [m], φx [rad]" in proc.stdout
    assert "near-singular: κ = 1.18e+04" in proc.stdout and "every trajectory can be followed" not in proc.stdout
    doc = json.loads(run("analyze", "--robot", "ur5", "--q", *q, "--json").stdout)
    assert doc["joint_names"][0] == "shoulder_pan_joint" and doc["task_names"][3] == "φx [rad]"
    near = doc["near_singular"]
    assert near["distance"] == pytest.approx(0.002, rel=1e-3) and near["condition_number"] > 1e4
    regular = json.loads(run("analyze", "--robot", "ur5", "--q", "0", "-0.785", "-1.57", "0", "1", "0",
                             "--json").stdout)
    assert "near_singular" not in regular
    help_text = run("plan", "--help").stdout
    assert "panda      elbow, ready" in help_text and "ur5        wrist, elbow, shoulder" in help_text
