"""Motions along the singular set (docs/method.md §7): the UR5 at its wrist singularity
(q5 = 0) moving its tool so that the arm stays singular — q̇ = J⁺ẋ with z = 0 — planned and
verified, measured with plain-numpy kinematics (not feasplan's)."""

from __future__ import annotations

import numpy as np
import pytest
from factories import ur5_pose_numpy
from scipy.spatial.transform import Rotation

from feasplan import ExitRequest, Reason, make_robot, plan
from feasplan.analysis.third_order import moves_along_singular_set
from feasplan.request import limits_from

Q_WRIST = np.array([0.5, -1.2, 1.8, -2.0, 0.0, 0.3])
"""The issue's general UR5 wrist configuration (q5 = 0, the wrist axes aligned)."""

GOALS = {
    "down 5 cm": {"position": [0.0, 0.0, -0.05], "relative": True},
    "spin 0.3 rad about the tool axis": {"rotvec": [0.0, 0.0, 0.3], "relative": True, "frame": "tool"},
}


@pytest.fixture(scope="module")
def robot():
    base = make_robot("ur5")
    return base.centred_at(Q_WRIST)


@pytest.mark.parametrize("path", ["line", "free"])
@pytest.mark.parametrize("what", GOALS)
def test_ur5_wrist_motions_stay_on_the_singular_set(robot, what, path):
    """ok and verified; every simulated configuration keeps q5 = 0 (singular all the way);
    the motion ends on the goal pose and stays on the straight line, both measured with
    numpy DH kinematics, to 1e−9 of the path size; the joint speeds within the limits. A free
    path is planned as that line (the free optimisation asks the path to leave the set)."""
    limits = limits_from(robot, [3.0] * 6, [20.0] * 6)
    request = ExitRequest(robot=robot, q_singular=Q_WRIST, goal=GOALS[what], limits=limits, path=path)
    res = plan(request)
    assert res.status == "ok", res.message
    assert res.path_plan.along_singular_set and "along the singular set" in res.message
    assert res.message.startswith("path: free, as the straight line") == (path == "free")
    assert res.reason is Reason.PLANNED_AND_VERIFIED
    sim = res.verification.simulation
    assert np.max(np.abs(sim.q[:, 4])) < 1e-9
    p0, R0 = ur5_pose_numpy(Q_WRIST)
    poses = [ur5_pose_numpy(q) for q in sim.q]
    goal = GOALS[what]
    if "position" in goal:
        dp = np.array(goal["position"])
        size = float(np.linalg.norm(dp))
        off_line = [np.linalg.norm(np.cross(p - p0, dp / size)) for p, _ in poses]
        assert max(off_line) <= 1e-9 * size
        assert np.linalg.norm(poses[-1][0] - (p0 + dp)) <= 1e-9 * size
        assert max(np.linalg.norm(R - R0) for _, R in poses) <= 1e-9
    else:
        R_goal = R0 @ Rotation.from_rotvec(goal["rotvec"]).as_matrix()
        assert np.linalg.norm(poses[-1][1] - R_goal) <= 1e-9 * 0.3
        assert max(np.linalg.norm(p - p0) for p, _ in poses) <= 1e-9
        axes = [Rotation.from_matrix(R0.T @ R).as_rotvec() for _, R in poses]
        assert max(np.linalg.norm(a[:2]) for a in axes) <= 1e-9  # a spin about the tool z axis only
    assert res.verification.check("joint_velocity").passed
    assert res.verification.check("joint_reference").value < 1e-9  # compared all along: z = 0 both ways


def test_the_spin_takes_no_longer_than_joint_6_alone(robot):
    """Joint 6 alone would spin the tool 0.3 rad rest to rest in 2·√(θ/a₆) (v₆ = 3 is not
    reached): 0.245 s with a₆ = 20. The planned spin is no slower."""
    limits = limits_from(robot, [3.0] * 6, [20.0] * 6)
    res = plan(ExitRequest(robot=robot, q_singular=Q_WRIST, goal=GOALS["spin 0.3 rad about the tool axis"],
                           limits=limits))
    assert res.status == "ok", res.message
    assert res.duration <= 2 * np.sqrt(0.3 / 20.0) * (1 + 1e-3)


def test_a_motion_off_the_set_is_not_taken_for_one(robot):
    """The along-the-set test is exact: a tool rotation about another axis has a component
    along the lost direction u_n or breaks the third order, and is not along the set."""
    from feasplan import analyze

    s = analyze(robot, Q_WRIST)
    assert moves_along_singular_set(s, np.r_[0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    assert not moves_along_singular_set(s, s.u_n)
    assert not moves_along_singular_set(s, np.zeros(6))
