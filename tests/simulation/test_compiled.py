"""The compiled verification stepper against the Python law it replaces (the oracle).

The compiled DOP853 stepper (:mod:`feasplan.control.compiled`) must take exactly the steps
the Python loop takes: same nodes, same joint velocities, to round-off; the CVODES lift must
give the Python lift's joint path. Every shipped problem an oracle applies to is planned
with it (the default plan comes from the session's ``shipped_plans``), and every check, the
simulated motion and the joint path are compared.
"""


import numpy as np
import pytest
import yaml
from paths import PROBLEMS

from feasplan.analysis.svd import NEAR_SINGULAR_RTOL
from feasplan.planning import PlanOptions, plan
from feasplan.request.tasks import ApproachRequest
from feasplan.simulation import simulator as simulate_module

ROUND_OFF = 1e-9
"""Agreement required between the two steppers: both take the same fixed steps, so they
differ by accumulated round-off only (~1e-14 measured); 1e-9 [rad] leaves room."""
ARRIVAL_ROUND_OFF = 1e-6
"""Agreement at an arrival at the singularity: there a task error ``ε`` becomes a joint
error ``~√(ε/|a|)``, so round-off ``~1e-15`` in the task becomes ``~1e-7`` [rad] in the
joints (measured 1.6e-8 to 2e-7 between the two steppers)."""
NOTHING_COMPILED = ("ur-home.yaml", "puma560-rank4.yaml", "along-singular-set.yaml")
"""Problem files whose plans take no compiled step, so both runs would be the same run: those
leaving several lost directions (the joint path comes from continuation and the law takes
its kernel part from it; docs/method.md §11) and those along the singular set (the limit
form at every step). :meth:`OpenLoop.compiled_steps` is ``None`` for both (asserted in
tests/planning/test_lost_directions.py and below)."""
JOINT_ERRORS = ("arrival", "final_joint_error", "joint_reference")
"""The checks measured in the joints, which carry that amplification on an approach."""


def _shipped(kind: str) -> list[str]:
    """The shipped problems an oracle applies to, by name, read from the YAML alone (cheap
    at collection): ``"verification"`` — exits and approaches verified by the open loop (the
    closed loop and a track's formula reference never take compiled steps); ``"lift"`` —
    exits and approaches along a line or waypoints (a free path is planned in joint space:
    nothing is lifted; an escape's lines are lifted as the exits', many times over)."""
    names = []
    for path in sorted(PROBLEMS.glob("*.yaml")):
        if path.name in NOTHING_COMPILED:
            continue
        data = yaml.safe_load(path.read_text())
        for item in data.get("problems", [data]):
            if item.get("task") not in ("exit", "approach"):
                continue
            if kind == "verification" and item.get("verify", {}).get("controller", "open_loop") != "open_loop":
                continue
            if kind == "lift" and item.get("path", "line") == "free":
                continue
            if kind == "lift" and "escape" in (item.get("goal") or {}):
                continue  # a search over lines, each lifted like the exits above (13 s of lifts for one check)
            names.append(item["name"])
    return names


@pytest.mark.parametrize("name", _shipped("verification"))
def test_compiled_verification_matches_python_law(name, shipped_plans):
    request_, fast = shipped_plans[name]
    slow = plan(request_, PlanOptions(compiled_verification=False))
    assert fast.status == slow.status, (fast.message, slow.message)
    assert fast.message == slow.message
    if slow.verification is None:
        return
    arrives = isinstance(slow.request, ApproachRequest)
    for a, b in zip(fast.verification.checks, slow.verification.checks):
        assert (a.name, a.passed) == (b.name, b.passed)
        tol = ARRIVAL_ROUND_OFF if arrives and a.name in JOINT_ERRORS else ROUND_OFF
        assert a.value == pytest.approx(b.value, rel=1e-6, abs=tol), a.name
    sa, sb = fast.verification.simulation, slow.verification.simulation
    # up to the first arrival's zone (the end of an approach, or of its first phase before a self-motion)
    arrivals = [c.t for c in slow.timeline.singular_contacts() if c.arrives] if arrives else []
    first = min(arrivals, default=sa.t[-1])
    before = sa.t <= first - simulate_module.SINGULAR_END_ZONE * sa.t[-1] if arrives else np.ones(sa.t.size, bool)
    np.testing.assert_allclose(sa.q[before], sb.q[before], atol=ROUND_OFF, rtol=0)
    np.testing.assert_allclose(sa.q, sb.q, atol=ARRIVAL_ROUND_OFF, rtol=0)


def test_plans_along_the_singular_set_take_no_compiled_step(shipped_plans):
    """Why along-singular-set.yaml is left out above: its open loop has no compiled stepper."""
    from feasplan.control import OpenLoop

    _, res = shipped_plans["ur5-wrist-down-along-the-set"]
    assert res.status == "ok" and res.timeline.pieces[0].along_singular_set
    assert OpenLoop(res.request.robot, along_singular_set=True).compiled_steps() is None


def test_the_oracles_are_tried_where_they_apply():
    """The parametrisations above cover the shipped exits and approaches (a guard against
    a filter that selects nothing)."""
    assert len(_shipped("verification")) >= 20 and len(_shipped("lift")) >= 20


def test_stepper_cache_reuses_per_robot_spec():
    from feasplan.robots import make_robot

    a, b = make_robot("planar2r"), make_robot("planar2r")
    assert a.task_map_key == b.task_map_key
    assert make_robot("ur5").task_map_key != a.task_map_key


LIFT_AGREEMENT = 1e-8
"""Agreement of the CVODES lift with scipy's DOP853 lift [rad]: both integrate at ~1e-11
relative tolerance, and the spline through either is refined to 1e-10; measured ~4e-11."""


@pytest.mark.parametrize("name", _shipped("lift"))
def test_compiled_lift_matches_python_lift(name, shipped_plans):
    request_, fast = shipped_plans[name]
    slow = plan(request_, PlanOptions(compiled_lift=False))
    assert fast.status == slow.status, (fast.message, slow.message)
    if slow.joint_plan is None or slow.joint_plan.path is None:
        return
    grid = np.linspace(0.0, 1.0, 201)
    qa = fast.joint_plan.path.evaluate_many(grid)[0]
    qb = slow.joint_plan.path.evaluate_many(grid)[0]
    np.testing.assert_allclose(qa, qb, atol=LIFT_AGREEMENT, rtol=0)
    assert fast.timing.duration == pytest.approx(slow.timing.duration, rel=1e-6)


def test_an_approach_arrives_under_the_compiled_steps_as_under_the_python_law():
    """PUMA 560 shoulder (a ≈ −0.036), a line approach: the compiled steps' round-off at the
    fold is amplified as √(2ε/|a|). Handing over at σ_n/σ₁ = 1e−6 it arrived 1.4e−6 rad off
    (failed); from NEAR_SINGULAR_RTOL it arrives within the bound as the Python law does."""
    from feasplan import make_robot, plan_approach

    base = make_robot("puma560")
    robot = base.centred_at(base.named_configurations["shoulder"])
    start = [-0.0013722972664150027, 0.701566430067161, -0.16510452540371695, 0.5834563847631333,
             0.7706796610549165, -0.38376368444378556]
    arrivals = {}
    for compiled_steps in (True, False):
        res = plan_approach(robot, "shoulder", start, velocity=[2.0] * 6,
                            options=PlanOptions(compiled_verification=compiled_steps))
        assert res.status == "ok", res.message
        arrivals[compiled_steps] = res.verification.check("arrival").value
    assert arrivals[False] < 1e-8 and arrivals[True] < 2e-7


def test_an_approach_that_runs_near_singular_all_the_way_is_left_to_the_python_law():
    """planar 3R, a free approach from q2 = −0.018 (σ_n/σ₁ ≈ 2e−3 at the start, falling):
    the compiled QR steps drifted 1e−13 in task and the arrival missed by 4.7e−6 rad when only
    the last stretch was watched. From the first node below NEAR_SINGULAR_RTOL the
    Python law takes every step, and the arrival is within the bound."""
    from feasplan import make_robot, plan_approach

    robot = make_robot("planar3r")
    start = [-0.17397830366469946, -0.018345357243584253, -0.24057358115420932]
    sv = np.linalg.svd(robot.jacobian(start), compute_uv=False)
    assert sv[-1] / sv[0] < 10 * NEAR_SINGULAR_RTOL  # near-singular from the start
    res = plan_approach(robot, "stretched", start, velocity=[2.0] * 3, path="free")
    assert res.status == "ok", res.message
    assert res.verification.check("arrival").value < 1e-6
    assert res.verification.simulation.max_task_error < 1e-13  # 3.7e-12 under the compiled steps
