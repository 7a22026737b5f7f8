"""Redundant arms with all their joints (docs/method.md §11): the 7-joint Franka Panda,
measured on plain-numpy URDF kinematics (the standard library's XML parser and numpy, not
feasplan's URDF parser or AD)."""

from __future__ import annotations

import numpy as np
import pytest
from factories import urdf_chain_numpy, urdf_chart_numpy, urdf_pose_numpy
from paths import ROBOT_DATA

from feasplan import ExitRequest, Reason, make_robot, plan
from feasplan.analysis.corank import ReachKind, lost_directions
from feasplan.analysis.singularity import analyze
from feasplan.analysis.start_state import nearest_singular

PANDA = {"urdf": str(ROBOT_DATA / "panda.urdf"), "task": "pose"}
Q_LOCKED_SINGULAR = np.array([-1.737, 1.339, 0.337, -2.761, 2.662, 1.509, -0.198])
"""Where the Panda with joint 3 locked is singular (σ_min 7e−12) and the real arm is not (0.189)."""

STEP = 1e-5
"""Finite-difference step [rad]."""


@pytest.fixture(scope="module")
def panda():
    return make_robot(PANDA), urdf_chain_numpy(ROBOT_DATA / "panda.urdf")


def _numpy_jacobian(chain, q, R0):
    eye = np.eye(q.size)
    return np.column_stack([(urdf_chart_numpy(chain, q + STEP * e, R0) - urdf_chart_numpy(chain, q - STEP * e, R0))
                            / (2 * STEP) for e in eye])


def _geometric_kappa(chain, q) -> float:
    """κ of the geometric Jacobian [v; ω] by finite differences of the numpy pose."""
    cols = []
    for e in np.eye(q.size):
        (p1, R1), (p0, R0) = urdf_pose_numpy(chain, q + STEP * e), urdf_pose_numpy(chain, q - STEP * e)
        W = (R1 - R0) / (2 * STEP) @ urdf_pose_numpy(chain, q)[1].T
        cols.append(np.concatenate([(p1 - p0) / (2 * STEP), [W[2, 1], W[0, 2], W[1, 0]]]))
    s = np.linalg.svd(np.array(cols).T, compute_uv=False)
    return float(s[0] / s[-1])


@pytest.mark.parametrize("offset", [[0.05, 0, 0], [0, 0, -0.05]])
def test_the_7_joint_panda_plans_line_exits_exactly(panda, offset):
    """From where the locked arm is singular and the real one is not: 5 cm lines with the
    orientation held, 7 joints in the plan, on the line and at the goal to 1e−8 (numpy URDF
    kinematics), within the URDF's speed limits."""
    robot, chain = panda
    goal = {"position": offset, "relative": True}
    res = plan(ExitRequest(robot=robot, q_singular=Q_LOCKED_SINGULAR, goal=goal, limits=robot.limits))
    assert res.status == "ok", res.message
    assert "regular start with a 1-dimensional kernel" in res.message
    sim = res.verification.simulation
    assert sim.q.shape[1] == 7 and res.request.robot.joint_names[-1] == "panda_joint7"
    p0, R0 = urdf_pose_numpy(chain, Q_LOCKED_SINGULAR)
    poses = [urdf_pose_numpy(chain, q) for q in sim.q]
    d = np.array(offset)
    off_line = max(np.linalg.norm(np.cross(p - p0, d / 0.05)) for p, _ in poses)
    assert off_line <= 1e-8 * 0.05 and np.linalg.norm(poses[-1][0] - (p0 + d)) <= 1e-8 * 0.05
    assert max(np.linalg.norm(R - R0) for _, R in poses) <= 1e-8
    assert np.all(np.max(np.abs(sim.qd), axis=0) <= robot.limits.velocity * (1 + 1e-6))
    assert res.verification.passed


def _second(chain, q: np.ndarray, R0: np.ndarray, w: np.ndarray, h: float = 1e-4) -> np.ndarray:
    """``∂²f(w, w)`` of the numpy chart by a central second difference, shape ``(6,)``."""
    return (urdf_chart_numpy(chain, q + h * w, R0) - 2 * urdf_chart_numpy(chain, q, R0)
            + urdf_chart_numpy(chain, q - h * w, R0)) / h**2


def _singular_configurations(robot, count: int) -> list[np.ndarray]:
    """Singular configurations within the joint limits, by Newton's descent of σ_min from
    seeded random starts (feasplan's search; the verdicts below are checked independently)."""
    lo, hi = robot.limits.position_lower, robot.limits.position_upper
    rng = np.random.default_rng(0)
    found: list[np.ndarray] = []
    for _ in range(200):
        q = nearest_singular(robot, lo + (hi - lo) * rng.uniform(0.1, 0.9, size=7), max_distance=3.0)
        if q is not None and np.all(q > lo) and np.all(q < hi):
            found.append(q)
        if len(found) == count:
            break
    return found


def test_exits_from_singular_7_joint_configurations_follow_the_form_on_the_kernel(panda):
    """20 rank-5 configurations of the 7-joint Panda: the one lost direction u and a 2-D
    kernel. A line from rest along ±u is feasible exactly when the form A = V0ᵀS V0 takes that
    sign somewhere (an eigenvalue of that sign) — checked against the form computed
    independently (numpy Jacobian and second differences of the numpy URDF chart); a
    refusal carries λ = the sign that fails."""
    robot, chain = panda
    configurations = _singular_configurations(robot, 20)
    assert len(configurations) == 20
    for q in configurations:
        s = analyze(robot, q)
        assert s.rank == 5 and s.case == "redundant_singular"
        lost = lost_directions(s)
        assert (lost.k, lost.d) == (1, 2)
        R0 = urdf_pose_numpy(chain, q)[1]
        J = _numpy_jacobian(chain, q, R0)
        U, sv, Vt = np.linalg.svd(J)
        u, K = U[:, -1], Vt[5:].T  # the lost direction and the kernel, from numpy
        A = np.array([[u @ (_second(chain, q, R0, K[:, a] + K[:, b]) - _second(chain, q, R0, K[:, a] - K[:, b])) / 4
                       for b in range(2)] for a in range(2)])
        eig = np.linalg.eigvalsh(A)
        for sign in (1.0, -1.0):
            reach = lost.reach(sign * 0.03 * lost.U0[:, 0])
            side = np.sign(u @ lost.U0[:, 0]) * sign  # the sign along numpy's u
            if np.max(side * eig) > 1e-4:
                assert reach.kind is ReachKind.FEASIBLE, reach.message
            elif np.max(side * eig) < -1e-4:
                assert reach.kind is ReachKind.INFEASIBLE and reach.certificate is not None


def test_a_singular_7_joint_exit_is_planned_and_exact(panda):
    """An exit from rest along a feasible side of u at a rank-5 configuration: ok, on the
    line to 1e−8 of the path on the numpy chart, all 7 joints moving."""
    robot, chain = panda
    for q in _singular_configurations(robot, 6):
        s = analyze(robot, q)
        for d in (0.02 * s.U[:, -1], -0.02 * s.U[:, -1]):
            res = plan(ExitRequest(robot=s.robot, q_singular=q, goal=(s.x + d).tolist(), limits=s.robot.limits))
            if res.status != "ok":
                continue
            R0 = urdf_pose_numpy(chain, q)[1]
            xs = np.array([urdf_chart_numpy(chain, qq, R0) for qq in res.verification.simulation.q])
            x0 = urdf_chart_numpy(chain, q, R0)
            unit = d / np.linalg.norm(d)
            off = (xs - x0) - np.outer((xs - x0) @ unit, unit)
            assert np.max(np.linalg.norm(off, axis=1)) <= 1e-8 * 0.02
            assert np.linalg.norm(xs[-1] - (x0 + d)) <= 1e-8 * 0.02
            assert "rank 5" in res.message
            return
    pytest.fail("no exit planned from six singular configurations")


def test_escape_from_a_near_singular_7_joint_state(panda):
    """σ_min ≈ 9e−4 (a rank-5 configuration moved off along ∇σ_min): the escape ends where
    numpy's geometric κ is at most 17 (0.372 s along J e5 on the first such state; the second
    measured runs into panda_joint7's limit, and its refusal names the joint)."""
    robot, chain = panda
    outcomes = []
    for q_star in _singular_configurations(robot, 8):
        _, J, dJ = robot.kinematics(q_star)
        U, sv, Vt = np.linalg.svd(J)
        grad = np.einsum("r,rck,c->k", U[:, -1], dJ, Vt[5])
        q = q_star + 9e-4 * grad / (grad @ grad)
        sigma = np.linalg.svd(robot.jacobian(q), compute_uv=False)[-1]
        if not 5e-4 < sigma < 2e-3:
            continue  # the first-order step overshot: not a state of the kind asked for
        res = plan(ExitRequest(robot=robot, q_singular=q, goal={"escape": {"condition_number": 17}},
                               limits=robot.limits))
        outcomes.append(res.status.value)
        if res.status == "ok":
            assert res.reason is Reason.PLANNED_AND_VERIFIED
            assert _geometric_kappa(chain, res.verification.simulation.q[-1]) <= 17 * (1 + 1e-3)
        else:
            assert "leaves its limits" in res.message, res.message
        break  # the first such state (the second measured runs into panda_joint7's limit)
    assert outcomes and outcomes[0] == "ok", outcomes


def test_a_lock_that_makes_the_arm_singular_says_so():
    """panda_joint3 locked at 0.337: the 6 free joints of Q_LOCKED_SINGULAR are singular for
    the locked arm; the result says the 7-joint arm is not (σ_min 0.189) and how to unlock."""
    locked = make_robot({**PANDA, "lock": {"panda_joint3": float(Q_LOCKED_SINGULAR[2])}})
    q = nearest_singular(locked, np.delete(Q_LOCKED_SINGULAR, 2))  # the published q, rounded: σ_min 1e−4
    s = analyze(locked, q)
    assert s.sigma_min < 1e-8 * s.singular_values[0] and np.linalg.norm(q - np.delete(Q_LOCKED_SINGULAR, 2)) < 1e-2
    res = plan(ExitRequest(robot=locked, q_singular=q, goal={"position": [0, 0, -0.02], "relative": True},
                           limits=locked.limits))
    assert "the arm with all 7 joints is not, σ_min = 0.18" in res.message
    assert "drop lock to plan with every joint" in res.message
