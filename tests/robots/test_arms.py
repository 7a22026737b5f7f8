"""The shipped 7-joint arms (robot: panda, robot: iiwa14; feasplan/robots/arms.py), checked on
plain-numpy kinematics of their URDFs (the standard library's XML parser and numpy, not
feasplan's parser or AD) and on closed forms of their geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from factories import urdf_chain_numpy, urdf_pose_numpy
from paths import ROBOT_DATA

from feasplan import ApproachRequest, ExitRequest, InvalidInput, Reason, make_robot, plan
from feasplan.robots.arms import PANDA_ELBOW_Q4

STEP = 1e-6
"""Central-difference step [rad] of the geometric Jacobian."""

IIWA_SHOULDER = np.array([0.0, 0.0, 0.36])
"""The iiwa's shoulder centre (axes 1, 2, 3 meet there) [m]: 0.1575 + 0.2025 above the base."""
IIWA_REACH = 0.2045 + 0.2155 + 0.1845 + 0.2155
"""Shoulder → elbow → wrist centre (axes 5, 6, 7 meet there), stretched [m]: 0.82."""
IIWA_FLANGE = 0.081 + 0.045
"""Wrist centre → flange along the flange's z axis [m]."""


@pytest.fixture(scope="module", params=["panda", "iiwa14"])
def arm(request):
    return request.param, make_robot(request.param), urdf_chain_numpy(ROBOT_DATA / f"{request.param}.urdf")


def _geometric_sv(chain, q: np.ndarray) -> np.ndarray:
    """Singular values of the geometric Jacobian [v; ω] (6×7) by central differences."""
    cols = []
    for e in np.eye(q.size):
        (p1, R1), (p0, R0) = urdf_pose_numpy(chain, q + STEP * e), urdf_pose_numpy(chain, q - STEP * e)
        W = (R1 - R0) @ urdf_pose_numpy(chain, q)[1].T / (2 * STEP)
        cols.append(np.concatenate([(p1 - p0) / (2 * STEP), [W[2, 1], W[0, 2], W[1, 0]]]))
    return np.linalg.svd(np.column_stack(cols), compute_uv=False)


def test_the_model_is_its_urdf(arm):
    """FK of the catalog model equals the numpy FK of the packaged URDF at random joint values
    within the limits; 7 joints named after the URDF, the pose task."""
    name, robot, chain = arm
    assert robot.n_joints == 7 and robot.n_task == 6
    assert robot.joint_names == tuple(j["name"] for j in chain if j["type"] != "fixed")
    rng = np.random.default_rng(7)
    lo, hi = robot.limits.position_lower, robot.limits.position_upper
    for q in rng.uniform(lo, hi, size=(5, 7)):
        p, R = robot.tip_pose(q)
        p_ref, R_ref = urdf_pose_numpy(chain, q)
        np.testing.assert_allclose(p, p_ref, atol=1e-13)
        np.testing.assert_allclose(R, R_ref, atol=1e-13)


def test_the_iiwa_stands_1_306_m_tall_at_zero():
    """The sum of the iiwa 14's link offsets along its axis: 1.306 m."""
    p, R = make_robot("iiwa14").tip_pose(np.zeros(7))
    np.testing.assert_allclose(p, [0.0, 0.0, 1.306], atol=1e-12)
    np.testing.assert_allclose(R, np.eye(3), atol=1e-12)


def test_limits_are_the_datasheets():
    panda, iiwa = make_robot("panda"), make_robot("iiwa14")
    np.testing.assert_allclose(panda.limits.velocity, [2.175] * 4 + [2.61] * 3)
    np.testing.assert_allclose(panda.limits.acceleration, [15, 7.5, 10, 12.5, 15, 20, 20])
    np.testing.assert_allclose(np.degrees(iiwa.limits.velocity), [85, 85, 100, 75, 130, 135, 135])
    np.testing.assert_allclose(np.degrees(iiwa.limits.position_upper), [170, 120, 170, 120, 170, 120, 175],
                               rtol=1e-9)
    assert panda.limits.jerk is None and iiwa.limits.jerk is None


@pytest.mark.parametrize(("name", "config", "singular"), [
    ("panda", "elbow", True), ("panda", "ready", False),
    ("iiwa14", "elbow", True), ("iiwa14", "aligned", True), ("iiwa14", "ready", False)])
def test_named_configurations_have_the_rank_the_docs_say(name, config, singular):
    """The singular ones have rank 5 of 6 (σ6/σ1 at finite-difference accuracy, σ5 well
    above), the `ready` ones are regular; all lie within the joint limits."""
    robot = make_robot(name)
    q = robot.named_configurations[config]
    assert np.all(q >= robot.limits.position_lower) and np.all(q <= robot.limits.position_upper)
    s = _geometric_sv(urdf_chain_numpy(ROBOT_DATA / f"{name}.urdf"), q)
    if singular:
        assert s[-1] / s[0] < 1e-8 and s[-2] / s[0] > 0.05, s
    else:
        assert s[-1] / s[0] > 0.05, s


def test_panda_elbow_angle_is_an_isolated_root():
    """σ_min vanishes at the closed-form q4* and grows linearly either side of it."""
    chain = urdf_chain_numpy(ROBOT_DATA / "panda.urdf")
    q = np.array(make_robot("panda").named_configurations["elbow"])
    assert q[3] == pytest.approx(-(math.atan2(0.0825, 0.316) + math.atan2(0.0825, 0.384)), abs=1e-15)
    assert q[3] == PANDA_ELBOW_Q4
    for dq in (1e-3, -1e-3):
        s = _geometric_sv(chain, q + dq * np.eye(7)[3])
        assert 1e-5 < s[-1] < 1e-2, s


def _wrist_centre(p: np.ndarray, R: np.ndarray) -> np.ndarray:
    return p - IIWA_FLANGE * R[:, 2]


@pytest.mark.parametrize(("offset", "status", "reason"), [
    ((-0.0311, 0.0, -0.0390), "ok", Reason.PLANNED_AND_VERIFIED),
    ((0.0311, 0.0, 0.0390), "infeasible", Reason.LOST_CERTIFICATE_FROM_REST),
    ((0.0, 0.05, 0.0), "infeasible", Reason.LOST_CERTIFICATE_IN_IMAGE)])
def test_iiwa_stretched_elbow_against_its_reach(offset, status, reason):
    """From the stretched elbow with the orientation held the wrist centre moves with the
    flange, so a line is possible only while |wrist − shoulder| ≤ 0.82 m (the stretched
    reach): inwards it is (planned, ending on the goal by the numpy FK), outwards and
    sideways (tangent to the reach sphere) every point but the start is beyond it, and the
    planner's certificates (semidefinite forms: zero along the arm angle) refuse both."""
    robot = make_robot("iiwa14")
    chain = urdf_chain_numpy(ROBOT_DATA / "iiwa14.urdf")
    q_s = robot.named_configurations["elbow"]
    p_s, R_s = urdf_pose_numpy(chain, q_s)
    assert np.linalg.norm(_wrist_centre(p_s, R_s) - IIWA_SHOULDER) == pytest.approx(IIWA_REACH, abs=1e-12)
    beyond = [np.linalg.norm(_wrist_centre(p_s + t * np.array(offset), R_s) - IIWA_SHOULDER) > IIWA_REACH
              for t in np.linspace(0.01, 1.0, 50)]
    assert all(beyond) if status == "infeasible" else not any(beyond)
    res = plan(ExitRequest(robot=robot, q_singular="elbow",
                           goal={"position": list(offset), "relative": True}))
    assert res.status == status, res.message
    assert res.reason is reason, res.message
    if status == "ok":
        p, R = urdf_pose_numpy(chain, res.verification.simulation.q[-1])
        np.testing.assert_allclose(p, p_s + np.array(offset), atol=1e-8)
        np.testing.assert_allclose(R, R_s, atol=1e-8)
        assert np.all(np.max(np.abs(res.verification.simulation.qd), axis=0) <= robot.limits.velocity * (1 + 1e-6))


def test_iiwa_aligned_stays_undecided():
    """At `aligned` the form on the kernel vanishes (a ≈ 0 on every kernel direction: the pairs
    of collinear axes turn against each other): second order proves nothing either way, so
    both sides are refused as undecided, not with a certificate."""
    for sign in (1.0, -1.0):
        res = plan(ExitRequest(robot=make_robot("iiwa14"), q_singular="aligned",
                               goal={"position": [0.0, 0.05 * sign, 0.0], "relative": True}))
        assert res.status == "infeasible"
        assert res.reason is Reason.LOST_UNDECIDED_FROM_REST, res.message


def test_a_start_the_chart_cannot_hold_is_refused():
    """iiwa `ready` (flange down) into a singular pose with the flange up is 180° away: the
    chart centred at q_singular cannot hold q_start, and the message names the field."""
    robot = make_robot("iiwa14")
    with pytest.raises(InvalidInput, match=r"q_start: the tool orientation at q_start is 180\.0° from"):
        ApproachRequest(robot=robot, q_singular=[0.0, math.pi / 4, 0.0, 0.0, 0.0, -math.pi / 4, 0.0],
                        q_start="ready")


def test_a_locked_shipped_arm_exports_all_seven_joints():
    robot = make_robot({"model": "panda", "lock": {"panda_joint3": 0.0}})
    assert robot.n_joints == 6
    names, q = robot.every_joint(np.zeros(6))
    assert names == tuple(f"panda_joint{i}" for i in range(1, 8)) and q.shape == (7,)
    assert set(robot.named_configurations) == {"elbow", "ready"}  # both have q3 = 0
