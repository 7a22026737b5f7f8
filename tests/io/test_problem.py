"""Problem files (feasplan.io.problem, feasplan.io.loader): the schema, its defaults, the loader
and every rejection."""

from __future__ import annotations

import json
import math
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest
from paths import DATA

from feasplan.analysis.singularity import analyze
from feasplan.errors import InvalidProblem
from feasplan.io.loader import LoadedProblem, load_problems
from feasplan.io.problem import problem_from_mapping
from feasplan.io.schema import field_help, json_schema, problem_keys
from feasplan.request.base import Request
from feasplan.request.defaults import DEFAULT_GAIN_C, DEFAULT_GAIN_K, DEFAULT_GAIN_T, DEFAULT_TOLERANCE
from feasplan.request.settings import Law, PathKind
from feasplan.request.tasks import ApproachRequest, ExitRequest, TrackRequest

TRACK = """\
name: paper-section6
robot: {model: planar2r, l1: 1.0, l2: 1.0}
task: track
q_singular: [0.0, 0.0]
trajectory:
  x: ["2 - t^2", "0"]
  duration: 1.0
"""

EXIT = """\
name: exit-a
robot: planar2r
task: exit
q_singular: [0.0, 0.0]
goal: [1.2, 0.6]
branch: 1
limits:
  joint_velocity: [2.0, 2.0]
"""

APPROACH = """\
name: approach-a
robot: "planar2r:l1=1,l2=1"
task: approach
q_singular: [0.0, 0.0]
q_start: [0.4, 1.2]
path: {waypoints: [[1.6, 0.4], [1.8, 0.2]]}
branch: -1
limits:
  joint_velocity: [2.0, 2.0]
  joint_acceleration: [10, 12]
  joint_jerk: [200, 200]
verify:
  controller: closed_loop
  initial_error: [0.0, 1.0e-3]
  gains: {k: [10, 20], c: 40, T: 0.3}
  tolerance: 1e-5
"""


def write(folder: Path, name: str, text: str) -> str:
    """Write ``text`` (dedented) to ``folder/name`` and return the path as a str."""
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return str(path)


def load_one(tmp_path: Path, text: str, name: str = "p.yaml") -> LoadedProblem:
    """Load a file holding exactly one problem."""
    items = load_problems([write(tmp_path, name, text)])
    assert len(items) == 1
    return items[0]


def valid(tmp_path: Path, text: str, name: str = "p.yaml") -> Request:
    """Load one problem that must be valid; its request."""
    item = load_one(tmp_path, text, name)
    assert item.error is None, item.error
    return item.request


def error(tmp_path: Path, text: str, name: str = "p.yaml") -> str:
    """Load one problem that must be invalid; return its message (checked to be one line
    naming the file)."""
    item = load_one(tmp_path, text, name)
    assert item.request is None and item.error
    assert "\n" not in item.error and "Traceback" not in item.error
    assert name in item.error
    return item.error


def with_lines(base: str, *replace: tuple[str, str | None], add: str = "") -> str:
    """``base`` with top-level lines starting with a key replaced (None: dropped), plus ``add``."""
    lines = base.splitlines()
    for key, new in replace:
        idx = [i for i, line in enumerate(lines) if line.startswith(key + ":")]
        assert idx, key
        i = idx[0]
        j = i + 1
        while j < len(lines) and lines[j].startswith(" "):
            j += 1
        lines[i:j] = [] if new is None else [new]
    return "\n".join(lines) + "\n" + add


# -- valid problems ---------------------------------------------------------------------

def test_track_paper_section6(tmp_path):
    """The paper's Section 6 track loads with its trajectory and every default applied."""
    p = valid(tmp_path, TRACK)
    assert isinstance(p, TrackRequest) and p.name == "paper-section6"
    assert p.robot.name == "planar2r" and p.robot.n_joints == 2
    assert p.robot.spec == {"model": "planar2r", "l1": 1.0, "l2": 1.0}
    np.testing.assert_array_equal(p.q_singular, [0.0, 0.0])
    assert p.trajectory.path.formulas == ("2 - t^2", "0") and p.trajectory.duration == 1.0
    np.testing.assert_allclose(p.trajectory(0.0), [2.0, 0.0])
    np.testing.assert_allclose(p.trajectory(0.5), [1.75, 0.0])
    _, xd, xdd = p.trajectory.sample_many(np.array([0.3]))
    np.testing.assert_allclose(xd[0], [-0.6, 0.0])
    np.testing.assert_allclose(xdd[0], [-2.0, 0.0])
    assert p.branch is None
    # defaults
    assert p.limits.velocity is None and p.limits.jerk is None
    np.testing.assert_array_equal(p.limits.acceleration, p.robot.limits.acceleration)
    v = p.verify
    assert v.controller is Law.OPEN_LOOP and v.initial_error is None and v.gains is None
    np.testing.assert_array_equal(p.gains_k, [DEFAULT_GAIN_K] * 2)
    g = v.effective_gains
    assert (g.c, g.T, v.tolerance) == (DEFAULT_GAIN_C, DEFAULT_GAIN_T, DEFAULT_TOLERANCE)
    assert (DEFAULT_GAIN_K, DEFAULT_GAIN_C, DEFAULT_GAIN_T) == (10, 50, 0.2)
    assert DEFAULT_TOLERANCE == 1e-6
    assert p.analysis.is_singular and analyze(p.robot, p.q_singular).is_singular


def test_exit_problem(tmp_path):
    """An exit with a goal, velocity limits and a branch; path defaults to line."""
    p = valid(tmp_path, EXIT)
    assert isinstance(p, ExitRequest) and p.robot.spec == {"model": "planar2r"}
    np.testing.assert_array_equal(p.goal, [1.2, 0.6])
    assert p.path.kind is PathKind.LINE and p.path.waypoints is None and p.branch == 1
    np.testing.assert_array_equal(p.limits.velocity, [2.0, 2.0])
    np.testing.assert_array_equal(p.limits.acceleration, [20.0, 20.0])


def test_approach_problem_with_everything(tmp_path):
    """An approach with waypoints, all limits and closed-loop verification settings."""
    p = valid(tmp_path, APPROACH)
    assert isinstance(p, ApproachRequest) and p.branch == -1
    np.testing.assert_array_equal(p.q_start, [0.4, 1.2])
    assert p.path.kind is PathKind.WAYPOINTS and p.path.waypoints.shape == (2, 2)
    np.testing.assert_array_equal(p.path.waypoints, [[1.6, 0.4], [1.8, 0.2]])
    np.testing.assert_array_equal(p.limits.acceleration, [10, 12])
    np.testing.assert_array_equal(p.limits.jerk, [200, 200])
    v = p.verify
    assert v.controller is Law.CLOSED_LOOP and (v.gains.c, v.gains.T) == (40, 0.3)
    np.testing.assert_array_equal(p.gains_k, [10, 20])
    np.testing.assert_array_equal(v.initial_error, [0.0, 1e-3])
    assert v.tolerance == 1e-5  # "1e-5" without a dot is a number, as in YAML 1.2
    assert not analyze(p.robot, p.q_start).is_singular
    np.testing.assert_array_equal(p.limits.velocity, [2.0, 2.0])


@pytest.mark.parametrize("name, q, x", [("stretched", [0.0, 0.0], '["2 - t^2", "0"]'),
                                        ("folded", [0.0, math.pi], '["t^2", "0"]')])
def test_named_q_singular(tmp_path, name, q, x):
    """q_singular may be a named configuration of the robot."""
    p = valid(tmp_path, with_lines(TRACK, ("q_singular", f"q_singular: {name}"),
                                   ("trajectory", f"trajectory: {{x: {x}, duration: 1}}")))
    np.testing.assert_allclose(p.q_singular, q)
    assert analyze(p.robot, p.q_singular).is_singular


def test_gain_k_scalar_is_broadcast(tmp_path):
    """verify.gains.k may be one number for every joint; unspecified gains keep defaults."""
    p = valid(tmp_path, TRACK + "verify: {controller: closed_loop, gains: {k: 5}}\n")
    np.testing.assert_array_equal(p.gains_k, [5.0, 5.0])
    assert (p.verify.gains.c, p.verify.gains.T) == (DEFAULT_GAIN_C, DEFAULT_GAIN_T)


def test_ur5_is_centred_at_q_singular(tmp_path):
    """A 6-DOF robot is recentred at q_singular, so the named elbow singularity is singular
    in its chart and f(q_singular) has orientation coordinates 0."""
    p = valid(tmp_path, """\
        robot: ur5
        task: exit
        q_singular: elbow
        goal: [0.3, 0.1, 0.5, 0.0, 0.0, 0.0]
        path: free
        limits: {joint_velocity: [1, 1, 1, 1, 1, 1]}
        """)
    assert p.robot.n_joints == 6 and p.path.kind is PathKind.FREE
    np.testing.assert_allclose(p.q_singular, p.robot.named_configurations["elbow"])
    np.testing.assert_allclose(p.robot.params["reference"], p.q_singular)
    assert analyze(p.robot, p.q_singular).is_singular
    np.testing.assert_allclose(p.robot.fk(p.q_singular)[3:], 0.0, atol=1e-12)


def test_urdf_path_is_relative_to_the_problem_file(tmp_path, monkeypatch):
    """A relative urdf: path is resolved against the problem file's folder."""
    (tmp_path / "sub").mkdir()
    shutil.copy(DATA / "elbow3.urdf", tmp_path / "sub" / "elbow3.urdf")
    write(tmp_path, "sub/p.yaml", """\
        robot: {urdf: elbow3.urdf, tip: tool}
        task: exit
        q_singular: [0, 0, 0]
        goal: [1.5, 0.0, 0.6]
        limits: {joint_velocity: [1, 1, 1]}
        """)
    monkeypatch.chdir(tmp_path)
    (item,) = load_problems(["sub/p.yaml"])
    assert item.error is None, item.error
    assert Path(item.request.robot.spec["urdf"]).resolve() == (tmp_path / "sub/elbow3.urdf")
    assert item.request.robot.n_joints == 3


def test_to_dict_is_json_and_round_trips(tmp_path):
    """Request.to_dict() is JSON-ready and is itself a valid problem giving the same request."""
    for text in (TRACK, EXIT, APPROACH):
        p = valid(tmp_path, text)
        d = json.loads(json.dumps(p.to_dict()))
        assert set(d) <= set(problem_keys())
        q, expect = problem_from_mapping(d, name="x", source="echo")
        assert q.to_dict() == d and expect == "ok"
        assert (q.name, q.task, q.branch) == (p.name, p.task, p.branch)
        np.testing.assert_array_equal(q.q_singular, p.q_singular)


def test_requests_are_frozen(tmp_path):
    """Requests are frozen: fields cannot be set and arrays cannot be written."""
    p = valid(tmp_path, EXIT)
    with pytest.raises(ValueError):
        p.goal[0] = 3.0
    with pytest.raises(AttributeError):
        p.name = "other"  # type: ignore[misc]


def test_list_file_names_and_sources(tmp_path):
    """A problems: list gives one item per entry; unnamed ones are stem-1, stem-2…."""
    body = textwrap.indent(TRACK.replace("name: paper-section6\n", ""), "    ")
    text = "problems:\n  - " + body.lstrip() + "  - " + textwrap.indent(EXIT, "    ").lstrip()
    text += "  - " + body.lstrip()
    path = write(tmp_path, "batch.yaml", text)
    items = load_problems([path])
    assert [i.name for i in items] == ["batch-1", "exit-a", "batch-3"]
    assert [i.source for i in items] == [f"{path}#1", f"{path}#2", f"{path}#3"]
    assert all(i.ok for i in items)
    assert items[1].request.name == "exit-a"


def test_folder_is_sorted_yaml_files(tmp_path):
    """A folder means its *.yaml and *.yml files, sorted; other files are ignored and a
    file given twice is loaded once."""
    folder = tmp_path / "set"
    write(folder, "b.yml", EXIT)
    write(folder, "a.yaml", TRACK)
    write(folder, "notes.txt", "not a problem")
    write(folder, "c.yaml", APPROACH)
    items = load_problems([str(folder), str(folder / "a.yaml")])
    assert [i.name for i in items] == ["paper-section6", "exit-a", "approach-a"]
    assert all(i.ok for i in items)
    assert len(load_problems(str(folder))) == 3  # one path as a str is accepted


def test_missing_path_and_empty_folder_raise(tmp_path):
    """Only a missing path or finding nothing at all raises."""
    with pytest.raises(InvalidProblem, match="does not exist"):
        load_problems([str(tmp_path / "nope.yaml")])
    (tmp_path / "empty").mkdir()
    with pytest.raises(InvalidProblem, match="no problem files"):
        load_problems([str(tmp_path / "empty")])
    with pytest.raises(InvalidProblem):
        load_problems([])


def test_problem_from_mapping_raises_with_field():
    """problem_from_mapping raises InvalidProblem carrying the field path."""
    data = {"robot": "planar2r", "task": "exit", "q_singular": [0, 0], "goal": [1.2, 0.6],
            "limits": {"joint_velocity": [2, -1]}}
    with pytest.raises(InvalidProblem) as info:
        problem_from_mapping(data, name="m", source="memory")
    assert info.value.field == "limits.joint_velocity"
    assert str(info.value).startswith("problem 'm' (memory): limits.joint_velocity:")


def test_field_help_covers_every_key_of_the_schema():
    """Every key of every section has a help line (the CLI lists them), and the JSON Schema
    names the same keys."""
    help_ = field_help()
    assert all(help_.values())
    schema = json_schema()
    for name, model in schema["$defs"].items():
        for key in model.get("properties", {}):
            prefix = {"LimitsModel": "limits.", "VerifyModel": "verify.", "GainsModel": "verify.gains.",
                      "TrajectoryModel": "trajectory.", "WaypointsModel": "path.", "EscapeGoalModel": "goal.",
                      "EscapeModel": "goal.escape.", "PoseGoalModel": "goal.",
                      "PositionLimitsModel": "limits.joint_position.", "SelfMotionModel": "self_motion."}.get(name, "")
            assert prefix + key in help_, (name, key)


# -- rejections -------------------------------------------------------------------------

BAD = [
    # (id, text, expected substrings)
    ("unknown-robot", with_lines(TRACK, ("robot", "robot: planar2")),
     ["robot:", "'planar2'", "did you mean 'planar2r'"]),
    ("unknown-robot-param", with_lines(TRACK, ("robot", "robot: {model: planar2r, l3: 1}")),
     ["robot: planar2r: unknown parameter 'l3'", "allowed: l1, l2"]),
    ("robot-bad-value", with_lines(TRACK, ("robot", "robot: {model: planar2r, l1: -1}")),
     ["robot:", "l1", "positive"]),
    ("unknown-top-key", with_lines(EXIT, ("goal", "gaol: [1.2, 0.6]")),
     ["unknown key 'gaol' (did you mean 'goal'?)", "allowed: name, robot, task"]),
    ("unknown-limits-key", with_lines(EXIT, ("limits", "limits: {joint_velocty: [2, 2]}")),
     ["limits: unknown key 'joint_velocty' (did you mean 'joint_velocity'?)"]),
    ("unknown-verify-key", TRACK + "verify: {controler: open_loop}\n",
     ["verify: unknown key 'controler' (did you mean 'controller'?)"]),
    ("unknown-gains-key", TRACK + "verify: {controller: closed_loop, gains: {kk: 1}}\n",
     ["verify.gains: unknown key 'kk'", "allowed: k, c, T"]),
    ("unknown-trajectory-key",
     with_lines(TRACK, ("trajectory", 'trajectory: {x: ["2 - t^2", "0"], duraton: 1}')),
     ["trajectory: unknown key 'duraton' (did you mean 'duration'?)"]),
    ("missing-task", with_lines(TRACK, ("task", None)), ["task: is required", "track, exit"]),
    ("unknown-task", with_lines(TRACK, ("task", "task: trak")),
     ["task: unknown task 'trak' (did you mean 'track'?)"]),
    ("missing-trajectory", with_lines(TRACK, ("trajectory", None)),
     ["trajectory: is required for task track"]),
    ("missing-goal", with_lines(EXIT, ("goal", None)), ["goal: is required for task exit"]),
    ("missing-q-start", with_lines(APPROACH, ("q_start", None)),
     ["q_start: is required for task approach"]),
    ("goal-in-track", TRACK + "goal: [1, 0]\n", ["goal is only used by task exit"]),
    ("trajectory-in-exit", EXIT + 'trajectory: {x: ["0", "0"], duration: 1}\n',
     ["trajectory is only used by task track"]),
    ("path-in-track", TRACK + "path: line\n", ["path is only used by tasks exit and approach"]),
    ("q-start-in-exit", EXIT + "q_start: [0.4, 1.2]\n", ["q_start is only used by task approach"]),
    ("q-singular-length", with_lines(TRACK, ("q_singular", "q_singular: [0, 0, 0]")),
     ["q_singular: has 3 entries, needs 2", "got [0, 0, 0]", "allowed: 2 finite numbers"]),
    ("goal-length", with_lines(EXIT, ("goal", "goal: [1.2, 0.6, 0]")),
     ["goal: has 3 entries, needs 2", "x [m], y [m]"]),
    ("limits-length", with_lines(EXIT, ("limits", "limits: {joint_velocity: [2]}")),
     ["limits.joint_velocity: has 1 entry, needs 2"]),
    ("initial-error-length", TRACK + "verify: {initial_error: [0, 0, 1]}\n",
     ["verify.initial_error: has 3 entries, needs 2"]),
    ("gains-k-length", TRACK + "verify: {controller: closed_loop, gains: {k: [1, 2, 3]}}\n",
     ["verify.gains.k: has 3 entries, needs 2", "one number"]),
    ("trajectory-length", with_lines(TRACK, ("trajectory", 'trajectory: {x: ["2 - t^2"], '
                                                           'duration: 1}')),
     ["trajectory.x: has 1 entry, needs 2"]),
    ("waypoint-length", with_lines(APPROACH, ("path", "path: {waypoints: [[1.6, 0.4, 0]]}")),
     ["path.waypoints[0]: has 3 entries, needs 2"]),
    ("goal-nan", with_lines(EXIT, ("goal", "goal: [.nan, 0.6]")),
     ["goal: entry 1 is not finite", "got [nan, 0.6]"]),
    ("limit-inf", with_lines(EXIT, ("limits", "limits: {joint_velocity: [2, .inf]}")),
     ["limits.joint_velocity: entry 2 is not finite", "inf"]),
    ("q-singular-neg-inf", with_lines(TRACK, ("q_singular", "q_singular: [-.inf, 0]")),
     ["q_singular: entry 1 is not finite"]),
    ("duration-nan", with_lines(TRACK, ("trajectory", 'trajectory: {x: ["2 - t^2", "0"], '
                                                      "duration: .nan}")),
     ["trajectory.duration: must be finite"]),
    ("formula-number-inf", with_lines(TRACK, ("trajectory", 'trajectory: {x: ["2 - t^2", .inf],'
                                                            " duration: 1}")),
     ["trajectory.x[1]: must be finite"]),
    ("tolerance-nan", TRACK + "verify: {tolerance: .nan}\n", ["verify.tolerance: must be finite"]),
    ("bool-not-number", with_lines(EXIT, ("goal", "goal: [true, 0.6]")),
     ["goal: entry 1 is not a number", "got [True, 0.6]"]),
    ("string-not-vector", with_lines(EXIT, ("goal", "goal: far")),
     ["goal: must be a list of numbers", "got 'far'"]),
    ("negative-limit", with_lines(EXIT, ("limits", "limits: {joint_velocity: [-1, 2]}")),
     ["limits.joint_velocity: entry 1 is not positive", "got [-1, 2]",
      "allowed: 2 positive finite numbers (q1, q2) or one for all [rad/s]"]),
    ("zero-acceleration", EXIT.replace("  joint_velocity: [2.0, 2.0]\n",
                                       "  joint_velocity: [2.0, 2.0]\n"
                                       "  joint_acceleration: [0, 2]\n"),
     ["limits.joint_acceleration: entry 1 is not positive"]),
    ("not-singular", with_lines(APPROACH, ("q_singular", "q_singular: [0.2, 1.0]")),
     ["q_singular: [0.2, 1] is not singular: σ_min = 0.426 > tolerance 1.97e-08",
      "named: folded, stretched"]),
    ("unknown-named", with_lines(EXIT, ("q_singular", "q_singular: strechted")),
     ["q_singular: planar2r has no named configuration 'strechted'",
      "did you mean 'stretched'?"]),
    ("outside-position-limits", with_lines(EXIT, ("q_singular", "q_singular: [7.0, 0.0]")),
     ["q_singular: [7, 0] is outside the joint position limits"]),
    ("q-start-singular", with_lines(APPROACH, ("q_start", "q_start: [0.3, 0.0]")),
     ["q_start: [0.3, 0] is singular: σ_min = ", " ≤ tolerance 2.2", "a regular configuration"]),
    ("q-start-named-singular", with_lines(APPROACH, ("q_start", "q_start: folded")),
     ["q_start: 'folded' = [0, 3.142] is singular"]),
    ("injected-formula",
     with_lines(TRACK, ("trajectory", "trajectory: {x: [\"__import__('os').system('x')\", "
                                      '"0"], duration: 1}')),
     ["trajectory.x[0]: formula", "unknown name '__import__' at column 1", "allowed: t, pi"]),
    ("formula-not-string", with_lines(TRACK, ("trajectory", 'trajectory: {x: [[1], "0"], '
                                                            "duration: 1}")),
     ["trajectory.x[0]: must be a formula (a string) or a number"]),
    ("formula-not-finite", with_lines(TRACK, ("trajectory", 'trajectory: {x: ["2 - t^2", '
                                                            '"sqrt(t)"], duration: 1}')),
     ["trajectory.x[1]: its velocity is not finite at t = 0 s", "'sqrt(t)'"]),
    ("formula-outside-domain", with_lines(TRACK, ("trajectory", 'trajectory: {x: ["2 - t^2", '
                                                                '"log(1 - t)"], duration: 2}')),
     ["trajectory.x[1]: its value is not finite at t = 1 s"]),
    ("trajectory-wrong-start", with_lines(TRACK, ("trajectory", 'trajectory: {x: ["1.9 - t^2", '
                                                                '"0"], duration: 1}')),
     ["trajectory.x: starts at [1.9, 0] (t = 0), not at the singular pose", "[2, 0]"]),
    ("duration-zero", with_lines(TRACK, ("trajectory", 'trajectory: {x: ["2 - t^2", "0"], '
                                                       "duration: 0}")),
     ["trajectory.duration: must be positive", "got 0", "allowed: a positive number [s]"]),
    ("duration-missing", with_lines(TRACK, ("trajectory", 'trajectory: {x: ["2 - t^2", "0"]}')),
     ["trajectory.duration: is required"]),
    ("goal-at-start", with_lines(EXIT, ("goal", "goal: [2.0, 0.0]")),
     ["goal: is the singular pose f(q_singular) itself"]),
    ("branch-two", with_lines(EXIT, ("branch", "branch: 2")),
     ["branch: must be +1, -1 or null", "got 2", "allowed: 1, -1 or null"]),
    ("branch-zero", with_lines(EXIT, ("branch", "branch: 0")), ["branch: must be +1, -1 or null"]),
    ("branch-bool", with_lines(EXIT, ("branch", "branch: true")), ["branch:", "got True"]),
    ("branch-word", with_lines(EXIT, ("branch", "branch: up")), ["branch:", "got 'up'"]),
    ("tolerance-negative", TRACK + "verify: {tolerance: -1.0e-6}\n",
     ["verify.tolerance: must be positive"]),
    ("gains-open-loop", TRACK + "verify: {gains: {k: 1}}\n",
     ["verify.gains: is only used by controller closed_loop"]),
    ("gains-negative-c", TRACK + "verify: {controller: closed_loop, gains: {c: -1}}\n",
     ["verify.gains.c: must not be negative"]),
    ("unknown-controller", TRACK + "verify: {controller: closedloop}\n",
     ["verify.controller: unknown controller 'closedloop' (did you mean 'closed_loop'?)"]),
    ("path-kind", with_lines(APPROACH, ("path", "path: lien")),
     ["path: unknown path kind 'lien' (did you mean 'line'?)"]),
    ("path-waypoints-word", with_lines(APPROACH, ("path", "path: waypoints")),
     ["path: 'waypoints' needs the points"]),
    ("path-empty-waypoints", with_lines(APPROACH, ("path", "path: {waypoints: []}")),
     ["path.waypoints: must be a non-empty list"]),
    ("bad-name", with_lines(EXIT, ("name", "name: a/b")), ["name: must be a non-empty string"]),
    ("number-name", with_lines(EXIT, ("name", "name: 42")), ["name:", "got 42"]),
    ("limits-not-mapping", with_lines(EXIT, ("limits", "limits: [2, 2]")),
     ["limits: must be a mapping", "allowed: a mapping with keys joint_velocity, joint_acceleration"]),
]


@pytest.mark.parametrize("text, expected", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_problem(tmp_path, text, expected):
    """Each bad input is one line naming the problem, the file, the field and what is allowed."""
    msg = error(tmp_path, text)
    assert msg.startswith("problem '")
    for part in expected:
        assert part in msg, f"{part!r} not in {msg!r}"


def test_not_singular_message_has_sigma_and_tolerance(tmp_path):
    """The σ_min of a regular q_singular is reported against the rank tolerance."""
    msg = error(tmp_path, with_lines(TRACK, ("q_singular", "q_singular: [0.2, 1.0]")))
    sigma = float(msg.split("σ_min = ")[1].split()[0])
    s = analyze(valid(tmp_path, TRACK, "ok.yaml").robot, [0.2, 1.0])
    assert sigma == pytest.approx(s.sigma_min, rel=1e-2) and not s.is_singular


@pytest.mark.parametrize("text, expected", [
    ("task: track\n robot: [\n", "malformed YAML at line 2"),
    ("a: [1, 2\n", "malformed YAML at line"),
    ("task: exit\ntask: track\n", "duplicate key 'task'"),
    ("", "the file is empty"),
    ("- 1\n- 2\n", "expected a mapping"),
    ("problems: {a: 1}\n", "problems must be a non-empty list"),
    ("problems: []\n", "problems must be a non-empty list"),
    ("problems: [{task: track}]\nrobot: planar2r\n", "unknown top-level key 'robot'"),
    ("a: " + "9" * 5000 + "\n", "unreadable YAML"),
    ("a: " + "[" * 3000 + "]" * 3000 + "\n", "YAML"),  # libyaml: "nesting depth"; Python: "unreadable"
])
def test_bad_file(tmp_path, text, expected):
    """File-level problems give one error item naming the file (and the line for YAML)."""
    (item,) = load_problems([write(tmp_path, "f.yaml", text)])
    assert not item.ok and item.name == "f" and expected in item.error
    assert item.error.startswith(str(tmp_path / "f.yaml")) and "\n" not in item.error


def test_unsafe_yaml_tag_is_not_executed(tmp_path, monkeypatch):
    """A python/object tag is refused by the safe loader, never run."""
    monkeypatch.chdir(tmp_path)
    marker = tmp_path / "pwned"
    path = write(tmp_path, "evil.yaml",
                 f'!!python/object/apply:os.system ["touch {marker}"]\n')
    (item,) = load_problems([path])
    assert not marker.exists()
    assert "malformed YAML at line 1" in item.error and "tag" in item.error


def test_bad_problem_next_to_good_one(tmp_path):
    """In a list, a bad problem is an error item and the good ones still load."""
    good = textwrap.indent(EXIT, "    ").lstrip()
    bad = textwrap.indent(with_lines(TRACK, ("q_singular", "q_singular: [0.2, 1.0]")),
                          "    ").lstrip()
    path = write(tmp_path, "mix.yaml", f"problems:\n  - {bad}  - {good}  - not a mapping\n")
    items = load_problems([path])
    assert [i.ok for i in items] == [False, True, False]
    assert items[1].request.name == "exit-a"
    assert "is not singular" in items[0].error and items[0].name == "paper-section6"
    assert items[2].name == "mix-3" and "a problem must be a mapping" in items[2].error


def test_duplicate_names_across_files(tmp_path):
    """A name used twice in a batch: the later problem is invalid and names the first file."""
    a = write(tmp_path, "a.yaml", EXIT)
    b = write(tmp_path, "b.yaml", EXIT.replace("goal: [1.2, 0.6]", "goal: [1.0, 0.5]"))
    items = load_problems([a, b])
    assert items[0].ok and not items[1].ok
    assert f"duplicate problem name 'exit-a' (also in {a})" in items[1].error
    assert items[1].error.startswith(f"problem 'exit-a' ({b})")


def test_default_name_collision_in_folder(tmp_path):
    """Default names come from file stems, so p.yaml and p.yml collide."""
    write(tmp_path, "p.yaml", TRACK.replace("name: paper-section6\n", ""))
    write(tmp_path, "p.yml", TRACK.replace("name: paper-section6\n", ""))
    items = load_problems([str(tmp_path)])
    assert [i.ok for i in items] == [True, False] and "duplicate problem name 'p'" in items[1].error


def test_anchors_and_merge_keys(tmp_path):
    """YAML anchors and merge keys work; an alias explosion is rejected without expanding."""
    bomb = "".join(f"  - &x{i + 1} [{', '.join([f'*x{i}'] * 10)}]\n" for i in range(7))
    text = ("problems:\n"
            "  - &base {name: m1, robot: planar2r, task: exit, q_singular: [0, 0],\n"
            "           goal: [1.2, 0.6], limits: {joint_velocity: [2, 2]}}\n"
            "  - {<<: *base, name: m2, goal: [1.0, 0.5]}\n"
            "  - &x0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + bomb +
            "  - {<<: *base, name: m3, goal: *x7}\n")
    items = load_problems([write(tmp_path, "m.yaml", text)])
    assert [i.ok for i in items[:2]] == [True, True]
    np.testing.assert_array_equal(items[1].request.goal, [1.0, 0.5])
    assert "expands to more than 200,000 values" in items[-1].error and len(items[-1].error) < 400


@pytest.mark.parametrize(("text", "words"), [
    # the frame's value is what is wrong, not the escape form's keys
    ("robot: ur5\ntask: exit\nq_singular: elbow\ngoal: {position: [-0.05, 0, 0], relative: true, frame: tcp}\n",
     "goal.frame: unknown value 'tcp'; allowed: base | tool"),
    ("robot: UR5\ntask: exit\nq_singular: elbow\ngoal: {position: [-0.05, 0, 0], relative: true}\n",
     "unknown robot model 'UR5' (did you mean 'ur5'?)"),
    ("robot: pandaa\ntask: exit\nq_singular: elbow\ngoal: {position: [-0.05, 0, 0], relative: true}\n",
     "(did you mean 'panda'?)"),
    # an approach into a near-singular q: its own σ_min, and the nearest singular configuration
    ("robot: ur5\ntask: approach\nq_singular: [0, -0.785, -1.57, 0, 0.002, 0]\n"
     "q_start: [0.3, -0.6, -1.2, 0.2, 0.5, 0.1]\n",
     "σ_min = 0.000175 > tolerance"),
    ("robot: ur5\ntask: approach\nq_singular: [0, -0.785, -1.57, 0, 0.002, 0]\n"
     "q_start: [0.3, -0.6, -1.2, 0.2, 0.5, 0.1]\n",
     "the nearest singular configuration is q* = [0, -0.785024, -1.57001, 6.66353e-07, 0, 0], 0.002 rad away"),
])
def test_messages_point_at_what_is_wrong(tmp_path, text, words):
    assert words in error(tmp_path, text)
