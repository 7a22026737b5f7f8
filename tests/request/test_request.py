"""Requests (feasplan.request.tasks) and the one pipeline: plan(request) → PlanResult, for all tasks."""

from __future__ import annotations

import json

import numpy as np
import pytest
from factories import planar2r
from solved_problems import section6_track

from feasplan import (
    ApproachRequest,
    ExitRequest,
    Gains,
    InvalidInput,
    NotSingular,
    PlanResult,
    Status,
    VerifySettings,
    plan,
    plan_exit,
)
from feasplan.io.problem import problem_from_mapping
from feasplan.reasons import Reason, Why
from feasplan.request.settings import limits_from


@pytest.fixture(scope="module")
def robot():
    return planar2r()


def test_exit_needs_a_speed_limit(robot):
    """Without joint_velocity an exit of a robot that has no speed limit of its own is
    refused before any planning, naming the field (plan_exit takes the robot's otherwise)."""
    from feasplan import ExitRequest

    with pytest.raises(InvalidInput) as info:
        ExitRequest(robot=robot, q_singular=[0, 0], goal=[1.2, 0.6], limits=robot.limits.replace(velocity=None))
    assert info.value.field == "limits.joint_velocity"
    assert str(info.value).startswith("limits.joint_velocity: is required for task exit")


@pytest.mark.parametrize("kwargs, field, words", [
    (dict(branch=2), "branch", "must be +1, -1 or null, got 2"),
    (dict(branch=True), "branch", "got True"),
    (dict(q_singular=[0.2, 1.0], path="free"), "path", "is planned from a singular start only"),
    (dict(q_singular="strechted"), "q_singular", "did you mean 'stretched'"),
    (dict(goal=[2.0, 0.0]), "goal", "is the singular pose f(q_singular) itself"),
    (dict(goal=[1.2]), "goal", "has 1 entry, needs 2"),
    (dict(path="lien"), "path", "unknown path kind 'lien' (did you mean 'line'?)"),
    (dict(path={"waypoints": [[1, 2, 3]]}), "path.waypoints[0]", "has 3 entries, needs 2"),
    (dict(verify=VerifySettings(initial_error=[0, 0, 1])), "verify.initial_error", "needs 2"),
    (dict(verify=VerifySettings("closed_loop", gains=Gains(k=[1, 2, 3]))), "verify.gains.k", "needs 2"),
])
def test_every_value_is_checked_once_against_the_robot(robot, kwargs, field, words):
    """The constructor checks what a problem file would have checked; the error names the
    field path a problem file uses."""
    args = dict(robot=robot, q_singular=[0, 0], goal=[1.2, 0.6], limits=limits_from(robot, [2, 2]))
    args.update(kwargs)
    with pytest.raises(InvalidInput) as info:
        ExitRequest(**args)
    assert info.value.field == field and words in str(info.value), str(info.value)
    if field == "q_singular" and "singular" in words:
        assert isinstance(info.value, NotSingular)


@pytest.mark.parametrize("make, words", [
    (lambda: VerifySettings(gains=Gains()), "verify.gains: is only used by controller closed_loop"),
    (lambda: VerifySettings("closedloop"), "unknown controller 'closedloop' (did you mean 'closed_loop'?)"),
    (lambda: VerifySettings(tolerance=-1), "verify.tolerance: must be positive"),
    (lambda: Gains(c=-1), "verify.gains.c: must not be negative"),
    (lambda: Gains(T=0), "verify.gains.T: must be positive"),
])
def test_settings_check_themselves(make, words):
    with pytest.raises(InvalidInput, match=words.replace("(", r"\(").replace(")", r"\)").replace("?", r"\?")):
        make()


def test_approach_start_must_be_regular(robot):
    with pytest.raises(InvalidInput) as info:
        ApproachRequest(robot=robot, q_singular=[0, 0], q_start="folded", limits=limits_from(robot, [2, 2]))
    assert info.value.field == "q_start" and "'folded' = [0, 3.142] is singular" in str(info.value)


def test_track_goes_through_the_same_verification(robot):
    """The paper's Section 6 as a TrackRequest: planned by plan() like an exit, checked by
    the same checks; the simulated joints follow the exact motion q2 = 4 asin(t/2),
    q1 = −2 asin(t/2) (docs/method.md §5)."""
    solved = section6_track(1)
    res = plan(solved.request)
    assert isinstance(res, PlanResult) and res.status is Status.OK, res.message
    assert [c.name for c in res.checks] == ["integration", "task_error", "joint_position", "continuity",
                                            "joint_acceleration"]
    sim = res.verification.simulation
    assert np.max(np.abs(sim.q - solved.answer["joints"](sim.t))) < 1e-9
    np.testing.assert_allclose(sim.qd[0], solved.answer["w0"], atol=1e-12)
    assert res.duration == 1.0 and res.path_plan is None and res.timing is None
    exit_res = plan_exit(robot, [0, 0], [1.2, 0.6], velocity=[2, 2], branch=1)
    assert exit_res.status is Status.OK
    units = {c.name: c.unit for c in exit_res.checks}
    assert {c.name: c.unit for c in res.checks}.items() <= units.items()
    assert units["joint_velocity"] == "×limit" and units["task_error"] == "m"


def test_track_checks_speed_only_when_limited(robot):
    """With a speed limit the track's joint speeds are checked too: the Section 6 motion
    peaks at |q̇2| = 2/√(1 − 1/4) ≈ 2.309 rad/s at t = 1, over a 2.2 limit."""
    res = plan(section6_track(1, limits=limits_from(robot, [2.2, 2.2])).request)
    assert res.status is Status.FAILED
    check = res.verification.check("joint_velocity")
    assert not check.passed and check.value == pytest.approx(2 / np.sqrt(0.75) / 2.2, rel=1e-6)
    assert res.message.startswith("branch +1: verification failed: joint q2 would need 1.05 × its velocity limit")


def test_open_loop_keeps_an_initial_error(robot):
    """The final task error is checked with an initial error, and the message says why the
    open loop fails it (docs/method.md §5)."""
    res = plan(section6_track(1, verify={"initial_error": [0, 1e-3]}).request)
    assert res.status is Status.FAILED
    assert res.verification.failed_check.name == "final_task_error"
    assert "(the open loop keeps an initial error; closed_loop removes it)" in res.message


def test_a_result_is_ok_exactly_when_verified(robot):
    """PlanResult refuses to be built 'ok' without a passed verification."""
    req = ExitRequest(robot=robot, q_singular=[0, 0], goal=[1.2, 0.6], limits=limits_from(robot, [2, 2]))
    with pytest.raises(ValueError, match="ok exactly when its verification passed"):
        PlanResult(req, Status.OK, Why(Reason.VERIFIED))
    res = plan(req)
    assert res.ok and res.verification.passed and res.request is req
    with pytest.raises(TypeError):
        res.timings["total"] = 0.0  # read-only


def test_request_round_trips_through_a_problem_mapping(robot):
    """to_dict() is a problem mapping that rebuilds an equal request, defaults filled in."""
    req = ApproachRequest(robot=robot, q_singular="stretched", q_start=[0.4, 1.2], name="a",
                          path={"waypoints": [[1.6, 0.4]]}, limits=limits_from(robot, [2, 2], None, [200, 200]),
                          verify=VerifySettings("closed_loop", None, Gains(k=5), 1e-5), branch=-1)
    d = json.loads(json.dumps(req.to_dict()))
    assert d["verify"]["gains"] == {"k": [5.0, 5.0], "c": 50.0, "T": 0.2}
    assert d["limits"] == {"joint_velocity": [2.0, 2.0], "joint_acceleration": [20.0, 20.0],
                           "joint_jerk": [200.0, 200.0],
                           "joint_position": {"lower": [-2 * np.pi] * 2, "upper": [2 * np.pi] * 2}}
    again, _ = problem_from_mapping(d, name="x", source="memory")
    assert again.to_dict() == d and isinstance(again, ApproachRequest)


def test_status_is_a_string_in_json():
    assert json.dumps([Status.OK, Status.INFEASIBLE]) == '["ok", "infeasible"]'
    assert f"{Status.FAILED}" == "failed" and Status("invalid") is Status.INVALID
