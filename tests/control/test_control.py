"""The SVD controllers and the baselines, simulated (the paper's Sections 4–6)."""

from __future__ import annotations

import numpy as np
import pytest
from factories import planar2r
from solved_problems import section6_joints

from feasplan import analyze
from feasplan.control import ClosedLoop, DampedLeastSquares, OpenLoop, PseudoInverse, limit_velocity
from feasplan.simulation.simulator import simulate
from feasplan.trajectory.reference import formula_trajectory

SECTION6 = ["2 - t^2", "0"]


@pytest.fixture(scope="module")
def robot():
    return planar2r()


@pytest.mark.parametrize("branch", [1, -1])
def test_section6_exact(robot, branch):
    """ξ = (2 − t², 0) from (0, 0): error ≤ 1e−9, w(0) = ±(−1, 2), q = ±(−2, 4)·asin(t/2)."""
    res = simulate(robot, formula_trajectory(SECTION6, 1.0), OpenLoop(robot, branch), [0, 0])
    assert res.success
    assert res.max_task_error <= 1e-9
    np.testing.assert_allclose(res.qd[0], branch * np.array([-1.0, 2.0]), atol=1e-12)
    exact = section6_joints(res.t, branch)
    np.testing.assert_allclose(res.q, exact, atol=1e-8)
    assert res.velocity_jump_at_start < 1e-6  # continuous at the singularity


def test_section6_with_initial_error(robot):
    """q(0) = (0, 1e−3): open loop keeps ~1e−3, closed loop removes it, DLS deviates."""
    tr = formula_trajectory(SECTION6, 1.0)
    kw = dict(initial_error=[0, 1e-3], q_singular=[0, 0])
    ol = simulate(robot, tr, OpenLoop(robot), [0, 0], **kw)
    assert 5e-4 < ol.final_task_error < 2e-3
    cl = simulate(robot, tr, ClosedLoop(robot, [0, 0], k=[10, 10], c=50, T=0.2), [0, 0], **kw)
    assert cl.final_task_error < 1e-6
    dls = simulate(robot, tr, DampedLeastSquares(robot, damping=1e-2), [0, 0], **kw)
    assert dls.max_task_error > 1.5e-3  # more than the initial error: it deviates


def test_baselines_stall_at_the_singularity(robot):
    """From exactly (0, 0), J⁺ξ̇ and DLS have no component along u_n: the robot stays."""
    tr = formula_trajectory(SECTION6, 1.0)
    for ctrl in (PseudoInverse(robot), PseudoInverse(robot, k=10.0), DampedLeastSquares(robot, 1e-2),
                 DampedLeastSquares(robot, 1e-1, k=10.0)):
        res = simulate(robot, tr, ctrl, [0, 0])
        assert np.abs(res.x[:, 0] - 2.0).max() < 1e-9, ctrl.name  # never moved along u_n = e1
        assert res.final_task_error == pytest.approx(1.0, abs=1e-6)


def curved(robot):
    """A non-straight exit with ẋ(0) = (0, 0.5) ∈ Im J and ÿ_n(0) = −2 (feasible)."""
    return formula_trajectory(["2 - t^2 + 0.1*t^3", "0.5*t + 0.2*t^2"], 0.8)


@pytest.mark.parametrize("branch", [1, -1])
def test_curved_exit_with_velocity(robot, branch):
    """Leaving with ẋ(0) ≠ 0 along Im J on both branches, followed to ≤ 1e−8."""
    s = analyze(robot, [0, 0])
    verdict = s.check([0, 0.5], [-2, 0.4])
    assert verdict.feasible
    res = simulate(robot, curved(robot), OpenLoop(robot, branch), [0, 0])
    assert res.success and res.max_task_error <= 1e-8
    np.testing.assert_allclose(res.qd[0], verdict.joint_velocities[branch], atol=1e-10)


@pytest.mark.parametrize("branch", [1, -1])
def test_approach_arrives_with_bounded_continuous_velocity(robot, branch):
    """Section 6 run backwards from q(1) arrives at (0, 0) with w(T) = ∓(−1, 2)."""
    q1 = section6_joints([1.0], branch)[0]
    tr = formula_trajectory(SECTION6, 1.0).reversed()
    res = simulate(robot, tr, OpenLoop(robot), q1, samples=2001)
    assert res.success and res.max_task_error <= 1e-8
    np.testing.assert_allclose(res.q[-1], [0, 0], atol=1e-8)
    np.testing.assert_allclose(res.qd[-1], -branch * np.array([-1.0, 2.0]), atol=1e-6)
    assert np.max(np.abs(np.diff(res.qd, axis=0))) < 1e-2  # no jump on the way in
    assert res.max_joint_speed.max() < 2.4


def test_limit_form_is_the_limit_of_the_ratio(robot):
    """At (0, 0) the eq. 7 root equals lim_{t→0} J(q(t))⁻¹ξ̇(t) along the exact motion."""
    w0 = limit_velocity(robot, np.zeros(2), np.zeros(2), np.array([-2.0, 0]), 1, None)
    for t in (1e-2, 1e-3, 1e-4):
        q = section6_joints([t])[0]
        w = np.linalg.solve(robot.jacobian(q), [-2 * t, 0])
        assert np.linalg.norm(w - w0) < 3 * t


def test_closed_loop_gain_vanishes_along_u_n(robot):
    """K(0) has no gain along u_n(0); K(t ≥ T) = c·T along it."""
    from feasplan.control.closed_loop import gain_matrix

    U0 = analyze(robot, [0, 0]).U
    K0 = gain_matrix(U0, np.array([10.0, 10.0]), 50, 0.2, 0.0)
    assert abs(U0[:, -1] @ K0 @ U0[:, -1]) < 1e-15
    K1 = gain_matrix(U0, np.array([10.0, 10.0]), 50, 0.2, 0.5)
    assert U0[:, -1] @ K1 @ U0[:, -1] == pytest.approx(10.0)
    assert U0[:, 0] @ K1 @ U0[:, 0] == pytest.approx(10.0)


@pytest.mark.parametrize("model,q_name,goal,branch", [
    ("planar2r", "stretched", [1.5, 0.5], 1),
    ("planar2r", "stretched", [1.5, 0.5], -1),
    ("planar2r", "stretched", [1.93105862, -0.07243677], 1),
    ("elbow3", "elbow", None, 1),
])
def test_closed_loop_leaves_on_the_planned_branch(model, q_name, goal, branch):
    """Without an initial error the closed loop must reproduce the open loop: the same side
    of the singular set (the sign of σ_n), the exported joint path to 1e−8 rad. In time, ξ̇
    and u_nᵀξ̈ vanish together at the rest start and the feedback of round-off picked the
    root: the arm left on the other elbow (1.17 rad from the plan on the third case)."""
    from feasplan import make_robot, plan_exit

    robot = make_robot(model)
    s = analyze(robot, q_name)
    if goal is None:
        goal = s.x + 0.1 * np.sign(s.a[0]) * s.u_n + 0.05 * s.U[:, 0]
    plans = {law: plan_exit(robot, q_name, goal, velocity=[2.0] * robot.n_joints, branch=branch, controller=law)
             for law in ("open_loop", "closed_loop")}
    for law, res in plans.items():
        assert res.status == "ok", (law, res.message)
    open_sim, closed_sim = (plans[law].verification.simulation for law in ("open_loop", "closed_loop"))
    k = len(closed_sim.t) // 2
    assert np.sign(closed_sim.sigma_n[k]) == np.sign(open_sim.sigma_n[len(open_sim.t) // 2]) != 0
    assert plans["closed_loop"].verification.check("joint_reference").value < 1e-8


def test_jparse_inverse_is_the_published_formula():
    """J-PARSE's ``J_s⁺ J_p J_p⁺ + J_s⁺ Φ`` built from its parts (numpy pinv of the safety and
    projection Jacobians), against the closed form in the SVD basis; and at σ_n = 0 it sends
    the lost direction to zero."""
    import numpy as np

    from feasplan.control.baselines import jparse_inverse

    rng = np.random.default_rng(3)
    U, s, Vt = np.linalg.svd(rng.normal(size=(6, 6)))
    s[-2:] = [0.05 * s[0], 0.01 * s[0]]
    J = U @ np.diag(s) @ Vt
    gamma = 0.1
    safety = U @ np.diag(np.maximum(s, gamma * s[0])) @ Vt
    keep = s > gamma * s[0]
    proj = U[:, keep] @ np.diag(s[keep]) @ Vt[keep]
    phi = U[:, ~keep] @ np.diag(s[~keep] / (gamma * s[0])) @ U[:, ~keep].T
    expected = np.linalg.pinv(safety) @ proj @ np.linalg.pinv(proj) + np.linalg.pinv(safety) @ phi
    assert np.allclose(jparse_inverse(J, gamma), expected, atol=1e-12)
    s[-1] = 0.0
    singular = U @ np.diag(s) @ Vt
    assert np.linalg.norm(jparse_inverse(singular, gamma) @ U[:, -1]) < 1e-12


@pytest.mark.parametrize("k", [0.0, 3.0])
def test_joint_tracking_stepper_is_its_python_law(k):
    """The joint tracking's numpy stepper takes DOP853's stages exactly as the Python law does,
    with and without feedback (from a start off the path, so that the feedback acts)."""
    import numpy as np

    from feasplan.control import JointTracking
    from feasplan.control.base import StageData
    from feasplan.robots import make_robot
    from feasplan.simulation.dop853 import dop853_tableau
    from feasplan.trajectory.paths import SplinePath
    from feasplan.trajectory.reference import ReferenceSample

    robot = make_robot("planar2r")
    s_knots = np.linspace(0.0, 1.0, 9)
    path = SplinePath(s_knots, np.column_stack([np.sin(2 * s_knots), s_knots**2 - 0.3 * s_knots]))
    law = JointTracking(robot, path, k)
    rk = dop853_tableau()
    ns = rk.N_STAGES
    A, B, C = rk.A[:ns, :ns], rk.B, rk.C[:ns]
    steps = np.full(20, 0.05)
    starts = np.arange(20) * 0.05
    stage_t = (starts[:, None] + C[None, :] * steps[:, None]).ravel()
    s, sd = stage_t / 1.0, np.ones(stage_t.size)  # s(t) = t on [0, 1]
    q0 = np.array([0.01, -0.02])
    q_fast, w_fast = law.compiled_steps()(q0, steps, StageData(s, sd, np.zeros((s.size, 2))), A, B)
    q, K = q0.copy(), np.empty((ns, 2))
    for i, h in enumerate(steps):
        for st in range(ns):
            j = i * ns + st
            ref = ReferenceSample(stage_t[j], s[j], np.zeros(2), np.zeros(2), np.zeros(2), 1.0, 0.0)
            K[st] = law(stage_t[j], q + h * (A[st, :st] @ K[:st]), ref)
        assert np.allclose(w_fast[i], K[0], atol=1e-14, rtol=0)
        q = q + h * (B @ K)
        assert np.allclose(q_fast[i], q, atol=1e-14, rtol=0)
