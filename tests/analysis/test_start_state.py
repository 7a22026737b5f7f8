"""Exits from measured (near-singular, regular) configurations, and escape goals."""

import numpy as np
import pytest

from feasplan import InvalidInput, make_robot
from feasplan.analysis.start_state import classify_start, nearest_singular
from feasplan.planning import plan, plan_exit
from feasplan.request.goals import EscapeGoal
from feasplan.request.tasks import ExitRequest
from feasplan.robots.models import planar2r

V2 = [1.5, 1.5]


def _fd_geometric_kappa(robot, q, h=1e-7):
    """κ of the geometric Jacobian by finite differences of the tip pose (independent of AD)."""
    p, R = robot.tip_pose(q)
    cols = []
    for i in range(q.size):
        dq = np.zeros(q.size)
        dq[i] = h
        p2, R2 = robot.tip_pose(q + dq)
        W = (R2 - R) / h @ R.T
        cols.append(np.concatenate([(p2 - p) / h, 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0],
                                                                   W[1, 0] - W[0, 1]])]))
    s = np.linalg.svd(np.array(cols).T, compute_uv=False)
    return s[0] / s[-1]


def test_nearest_singular_of_the_2r_is_the_stretched_arm():
    """σ_n of the planar 2R depends on q2 only (σ₁σ₂ = |det J| = l1 l2 |sin q2|): Newton on
    σ_n lands on q2 = 0 with q1 unchanged."""
    robot = planar2r(1.0, 0.6)
    q = nearest_singular(robot, [0.3, 0.02])
    np.testing.assert_allclose(q, [0.3, 0.0], atol=1e-9)
    assert nearest_singular(robot, [0.3, 0.5]) is None  # 0.5 rad away: beyond the distance


def test_classify_start():
    """Singular, near-singular (with the nearest configuration and κ) and regular starts."""
    robot = planar2r(1.0, 0.6)
    assert classify_start(robot, [0.0, 0.0]).kind == "singular"
    near = classify_start(robot, [0.0, 0.01])
    assert near.kind == "near_singular" and near.distance == pytest.approx(0.01, rel=1e-6)
    J = robot.jacobian([0.0, 0.01])
    s = np.linalg.svd(J, compute_uv=False)
    assert near.condition_number == pytest.approx(s[0] / s[1], rel=1e-9)
    assert near.analysis.case == "a_nonzero" and np.allclose(near.analysis.q, [0.0, 0.01])
    assert near.side != 0
    assert classify_start(robot, [0.2, 1.0]).kind == "regular"


def test_near_singular_2r_exit_starts_exactly_at_the_measured_configuration():
    """From q2 = 0.01 (κ ≈ 280) the exit starts at the measured q itself, follows the line
    exactly, and takes about as long as the exit from the exact singularity (the path is
    shaped by its analysis); the branch on the other side is refused with the reason."""
    robot = planar2r(1.0, 0.6)
    q = np.array([0.0, 0.01])
    goal = [1.2, 0.6]
    res = plan_exit(robot, q, goal, velocity=V2)
    assert res.status == "ok", res.message
    sim = res.verification.simulation
    np.testing.assert_allclose(sim.q[0], q, atol=0)
    assert sim.max_task_error < 1e-9
    np.testing.assert_allclose(robot.fk(sim.q[-1]), goal, atol=1e-9)
    exact = plan_exit(robot, [0.0, 0.0], goal, velocity=V2)
    assert exact.status == "ok"
    assert res.duration == pytest.approx(exact.duration, rel=0.05)
    side = res.branch
    other = plan_exit(robot, q, goal, velocity=V2, branch=-side)
    assert other.status == "infeasible" and "side of the singular set" in other.message


def test_regular_start_is_a_plain_line():
    robot = planar2r(1.0, 0.6)
    res = plan_exit(robot, [0.2, 1.0], [1.0, 0.3], velocity=V2)
    assert res.status == "ok", res.message
    assert res.request.start_state.kind == "regular"
    np.testing.assert_allclose(robot.fk(res.verification.simulation.q[-1]), [1.0, 0.3], atol=1e-9)


def test_ur5_exit_from_a_measured_wrist_configuration():
    """The UR5 with the wrist 0.001 rad from aligned (κ ≈ 2.4e4): the exit plans and
    verifies from the measured q; the report says how near the singularity it started."""
    ur5 = make_robot("ur5")
    q = ur5.named_configurations["wrist"].copy()
    q[4] += 0.001
    x = ur5.centred_at(q).fk(q)
    res = plan_exit(ur5, q, x + np.array([0.02, 0.02, 0.0, 0.0, 0.0, 0.0]), velocity=[2.0] * 6)
    assert res.status == "ok", res.message
    st = res.request.start_state
    assert st.kind == "near_singular" and st.distance == pytest.approx(0.001, rel=0.05)
    assert "near-singular" in st.describe()
    np.testing.assert_allclose(res.verification.simulation.q[0], q, atol=0)


@pytest.mark.parametrize("where", ["elbow", "wrist"])
def test_escape_ends_at_rest_where_servo_takes_over(where):
    """goal: escape κ ≤ 17 from the UR5 elbow (a ≠ 0) and wrist (a = 0, through the
    self-motion): ok, at rest, exact, and κ at the end — recomputed independently by finite
    differences of the tip pose — is at most 17 but not far below (the fastest escape
    stops as soon as it may)."""
    ur5 = make_robot("ur5")
    limits = ur5.limits.replace(velocity=np.full(6, 2.0))
    res = plan(ExitRequest(robot=ur5, q_singular=where, goal={"escape": {"condition_number": 17}}, limits=limits))
    assert res.status == "ok", res.message
    sim = res.verification.simulation
    assert res.verification.check("escape_condition_number").passed
    kappa = _fd_geometric_kappa(ur5, sim.q[-1])
    assert 16.0 < kappa <= 17.0 + 1e-3
    assert np.linalg.norm(sim.qd[-1]) < 1e-6  # at rest
    assert sim.max_task_error < 1e-8
    assert res.request.escape is not None and "escape from κ" in res.message


def test_the_escape_is_the_fastest_of_the_lines_searched():
    """PUMA 560 wrist (a = 0), v = 2, a = 15: the escape searches u_n (through the self-motion)
    and ±J e5 (the joint that restores the rank) and keeps the fastest, which is no slower
    than each line planned alone with its direction given, and within the issue's bound
    (0.23 s; through the self-motion alone it takes 1.44 s). κ at the end is recomputed by
    finite differences of the tip pose."""
    robot = make_robot("puma560")
    q = robot.named_configurations["wrist"]
    limits = robot.limits.replace(velocity=np.full(6, 2.0), acceleration=np.full(6, 15.0))
    res = plan(ExitRequest(robot=robot, q_singular="wrist", goal={"escape": {"condition_number": 17}},
                           limits=limits))
    assert res.status == "ok", res.message
    assert "the fastest of 3 directions tried" in res.message and res.duration <= 0.23
    centred = res.request.robot
    for d in (centred.jacobian(q)[:, 4], -centred.jacobian(q)[:, 4]):
        alone = plan(ExitRequest(robot=centred, q_singular=q, goal=EscapeGoal(17, direction=d), limits=limits))
        assert alone.status == "ok" and res.duration <= alone.duration * (1 + 1e-9)
    assert 16.0 < _fd_geometric_kappa(robot, res.verification.simulation.q[-1]) <= 17.0 + 1e-3


def test_escape_goal_validation():
    ur5 = make_robot("ur5")
    limits = ur5.limits.replace(velocity=np.full(6, 2.0))
    with pytest.raises(InvalidInput, match="condition_number"):
        ExitRequest(robot=ur5, q_singular="elbow", goal={"escape": {"condition_number": 0.5}}, limits=limits)
    with pytest.raises(InvalidInput, match="direction"):
        ExitRequest(robot=ur5, q_singular="elbow", goal=EscapeGoal(17, direction=[0, 0, 0, 0, 0, 0]), limits=limits)
    with pytest.raises(InvalidInput, match="direction"):
        ExitRequest(robot=ur5, q_singular="elbow", goal=EscapeGoal(17, direction=[1, 0]), limits=limits)



def test_a_near_wrist_exit_that_needs_a_flip_goes_through_the_nearest_singular_configuration():
    """UR5 measured at q5 = 0.001, the tool to turn 0.2 rad about y: from there the wrist would
    flip over a path a few mrad long (the direct lift fails). The plan moves the joints to the
    nearest singular configuration q* first, then plans from q*; the whole motion is verified
    from the measured q and ends on the goal pose."""
    from feasplan import make_robot, plan_exit

    robot = make_robot("ur5")
    measured = np.array([0.0, -0.785398, -1.570796, 0.0, 0.001, 0.0])
    centred = robot.centred_at(measured)
    goal = centred.fk(measured) + np.array([0, 0, 0, 0, 0.2, 0])
    res = plan_exit(centred, measured, goal, velocity=[2.0] * 6)
    assert res.status == "ok", res.message
    kinds = [p["kind"] for p in res.phases]
    assert kinds[0] == "joint_move" and kinds[-1] == "exit"
    move = res.phases[0]
    np.testing.assert_allclose(move["q_start"], measured, atol=1e-12)
    assert abs(move["q_end"][4]) < 1e-9 and np.linalg.norm(np.subtract(move["q_end"], measured)) < 2e-3
    sim = res.verification.simulation
    np.testing.assert_allclose(sim.q[0], measured, atol=1e-12)
    p_end, R_end = robot.tip_pose(res.joint_reference()["q"][-1])  # the goal pose, independently
    p_goal = centred.tip_pose(measured)[0] + goal[:3] - centred.fk(measured)[:3]
    np.testing.assert_allclose(p_end, p_goal, atol=1e-8)
    R0 = centred.tip_pose(measured)[1]
    angle = np.arccos(np.clip((np.trace(R0.T @ R_end) - 1) / 2, -1, 1))
    assert angle == pytest.approx(0.2, abs=2e-3)  # 0.2 rad about y, in the chart at q* (≈ at q)


def test_the_image_path_derivatives_against_finite_differences():
    """ImagePath P = f(Q(σ)): P' = J Q' and P'' = J Q'' + ∂J[Q', Q'], against central
    differences of f along a curved joint path."""
    from feasplan import make_robot
    from feasplan.planning.strategies.via_nearest import ImagePath
    from feasplan.trajectory.bezier import BezierPath

    robot = make_robot("ur5")
    curve = BezierPath(np.array([[0.0, -0.8, -1.5, 0.1, 0.3, 0.0], [0.2, -0.6, -1.2, 0.0, 0.5, 0.3],
                                 [0.1, -0.9, -1.0, 0.4, 0.2, -0.2]]))
    path, h = ImagePath(robot, curve), 1e-4
    for s in (0.2, 0.5, 0.8):
        x, d1, d2 = path.evaluate(s)
        f = [robot.fk(curve.evaluate(s + k * h)[0]) for k in (-1, 0, 1)]
        np.testing.assert_allclose(x, f[1], atol=1e-14)
        np.testing.assert_allclose(d1, (f[2] - f[0]) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(d2, (f[2] - 2 * f[1] + f[0]) / h**2, atol=1e-5)
