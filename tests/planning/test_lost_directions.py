"""Plans from several lost directions at once (docs/method.md §11): the shipped UR5 upright
home (rank 3) and PUMA 560 rank-4 wrist problems, measured on plain-numpy DH kinematics
(not feasplan's): every simulated configuration on the planned line, the pose held, the
singular set kept where the plan says so, the joint limits."""

from __future__ import annotations

import numpy as np
import pytest
from factories import PUMA_TABLE, UR5_TABLE, dh_frames, dh_pose_numpy, pose_chart_numpy
from scipy.spatial.transform import Rotation

from feasplan import ExitRequest, Reason, TrackRequest, make_robot, plan
from feasplan.control import OpenLoop
from feasplan.request import limits_from
from feasplan.trajectory.reference import formula_trajectory

HOME = np.array([0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0])
LINE_RTOL = 1e-9
"""The simulated tip stays within this of the line, relative to the path size."""


def geometric_kappa(table: dict, q: np.ndarray) -> float:
    """``σ₁/σ_min`` of the geometric Jacobian ``[z × (p − o); z]`` from numpy DH frames."""
    frames = dh_frames(np.asarray(q, float), **table)
    tip = frames[-1][:3, 3]
    cols = [np.concatenate([np.cross(T[:3, 2], tip - T[:3, 3]), T[:3, 2]]) for T in frames[:-1]]
    s = np.linalg.svd(np.array(cols).T, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def chart_path(table: dict, result) -> tuple[np.ndarray, np.ndarray]:
    """The simulated motion in numpy chart coordinates (centred at q_s), and its start."""
    R0 = dh_pose_numpy(table, result.request.q_singular)[1]
    xs = np.array([pose_chart_numpy(table, q, R0) for q in result.verification.simulation.q])
    return xs, pose_chart_numpy(table, result.request.q_singular, R0)


def assert_on_the_line(table: dict, result, goal_offset: np.ndarray | None = None) -> None:
    """Every simulated configuration on the straight chart line from (or, approaching, to)
    ``f(q_s)``; an exit ends at ``f(q_s) + goal_offset``."""
    xs, x0 = chart_path(table, result)
    far = xs[np.argmax(np.linalg.norm(xs - x0, axis=1))]
    size = float(np.linalg.norm(far - x0))
    unit = (far - x0) / size
    off = (xs - x0) - np.outer((xs - x0) @ unit, unit)
    assert np.max(np.linalg.norm(off, axis=1)) <= LINE_RTOL * size
    if goal_offset is not None:
        assert np.linalg.norm(xs[-1] - (x0 + goal_offset)) <= LINE_RTOL * size


def assert_within_limits(result, v: float) -> None:
    sim = result.verification.simulation
    assert np.max(np.abs(sim.qd)) <= v * (1 + 1e-6)
    assert result.verification.check("joint_velocity").passed and result.verification.check("joint_acceleration").passed


@pytest.fixture(scope="module")
def home(shipped_plans):
    return {name: result for name, (_, result) in shipped_plans.items()
            if name.startswith(("ur5-home", "puma560-rank4"))}


def test_home_down_is_exact_and_keeps_the_wrist_and_shoulder_singular(home):
    """5 cm down from the UR5 home: ok, verified, on the line and at the goal with the
    orientation held (numpy), q1 = q5 = 0 all the way (the arm stays at rank 4), within the
    limits; both elbow branches take the same time (the plan keeps +1)."""
    res = home["ur5-home-down"]
    assert res.status == "ok", res.message
    assert res.reason is Reason.PLANNED_AND_VERIFIED and "rank 4 all the way" in res.message
    assert_on_the_line(UR5_TABLE, res, np.r_[0, 0, -0.05, 0, 0, 0])
    q = res.verification.simulation.q
    assert np.max(np.abs(q[:, [0, 4]])) < 1e-9
    assert abs(q[-1, 2]) > 0.5  # the elbow bent
    assert_within_limits(res, 3.0)
    assert res.branch == 1 and "branch -1: planned, longer (not verified)" in res.alternatives[0]
    assert OpenLoop(res.request.robot, kernel_path=res.joint_plan.path).compiled_steps() is None


def test_home_tool_spin_is_joint_six_alone_at_its_own_optimum(home):
    """A 0.3 rad spin about the tool axis: only q6 moves, in 2·√(0.3/20) s (bang-bang at
    a₆ = 20 without reaching v₆ = 3); the tip stays put and turns by 0.3 rad about its z axis
    (numpy); the arm stays at rank 3."""
    res = home["ur5-home-tool-spin"]
    assert res.status == "ok", res.message
    assert res.duration == pytest.approx(2 * np.sqrt(0.3 / 20), rel=1e-3)
    q = res.verification.simulation.q
    assert np.max(np.ptp(q[:, :5], axis=0)) < 1e-9 and q[-1, 5] == pytest.approx(0.3, abs=1e-9)
    p0, R0 = dh_pose_numpy(UR5_TABLE, HOME)
    p1, R1 = dh_pose_numpy(UR5_TABLE, q[-1])
    assert np.linalg.norm(p1 - p0) < 1e-9
    assert np.allclose(Rotation.from_matrix(R0.T @ R1).as_rotvec(), [0, 0, 0.3], atol=1e-9)


@pytest.mark.parametrize("name, code", [("ur5-home-along-x", "lost_certificate_in_image"),
                                        ("ur5-home-in", "lost_certificate_from_rest"),
                                        ("puma560-rank4-up", "lost_certificate_from_rest")])
def test_refusals_say_the_certificate_and_a_next_step(home, name, code):
    """Refused with the certificate in words (its lost direction ℓ, λ and the margin; the
    numbers are checked against numpy in tests/analysis/test_corank.py) and a next step."""
    res = home[name]
    assert res.status == "infeasible"
    assert res.reason.value == code
    assert "ℓ = U0λ" in res.message and "; next: " in res.message and "(not handled)" not in res.message


def test_home_escape_reaches_kappa_17_along_a_line_and_the_approach_returns(home):
    """The escape ends at rest where numpy's geometric κ is 17 (the target), on a straight
    chart line from the home; the approach from there arrives at the home exactly, along
    the same line, in the same time."""
    esc, back = home["ur5-home-escape"], home["ur5-home-approach"]
    assert esc.status == "ok", esc.message
    assert "every lost direction restored" in esc.message
    end = esc.verification.simulation.q[-1]
    assert geometric_kappa(UR5_TABLE, end) == pytest.approx(17, rel=2e-3)
    assert esc.verification.check("escape_condition_number").passed
    assert_on_the_line(UR5_TABLE, esc)
    assert_within_limits(esc, 3.0)
    assert back.status == "ok", back.message
    sim = back.verification.simulation
    assert np.linalg.norm(sim.q[-1] - HOME) < 1e-6 and np.linalg.norm(sim.qd[-1]) < 1e-6
    assert_on_the_line(UR5_TABLE, back)
    assert back.duration == pytest.approx(esc.duration, rel=1e-6)


def test_puma_rank_4_down_and_spin(home):
    """Down from the PUMA's rank-4 point restores both lost directions; the tool spin moves
    joints 4 and 6 together and keeps the wrist aligned (q5 = 0, rank 5 all the way)."""
    down, spin = home["puma560-rank4-down"], home["puma560-rank4-tool-spin"]
    assert down.status == "ok" and spin.status == "ok", (down.message, spin.message)
    assert_on_the_line(PUMA_TABLE, down, np.r_[0, 0, -0.05, 0, 0, 0])
    assert "every lost direction restored" in down.message and "rank 5 all the way" in spin.message
    q = spin.verification.simulation.q
    assert np.max(np.abs(q[:, 4])) < 1e-9 and np.ptp(q[:, 3]) > 0.1 and np.ptp(q[:, 5]) > 0.1
    assert_within_limits(spin, 2.0)


def test_what_is_not_planned_from_several_lost_directions_says_so():
    """A free path, the closed loop and a branch that is not among the witnesses: refused with
    what to do instead."""
    robot = make_robot("ur5")
    down = {"position": [0.0, 0.0, -0.05], "relative": True}
    base = ExitRequest(robot=robot, q_singular=HOME, goal=down, limits=limits_from(robot, [3.0] * 6, [20.0] * 6))
    res = plan(base.replace(path="free"))
    assert res.status == "infeasible" and res.reason is Reason.LOST_LINES_ONLY
    assert res.message.endswith("; next: path: line")
    res = plan(base.replace(verify={"controller": "closed_loop"}))
    assert res.status == "infeasible" and res.reason is Reason.LOST_CLOSED_LOOP
    spin = base.replace(goal={"rotvec": [0.0, 0.0, 0.3], "relative": True, "frame": "tool"}, branch=-1)
    res = plan(spin)  # its one witness is joint 6 alone: branch +1
    assert res.status == "infeasible" and res.reason is Reason.LOST_NO_SUCH_BRANCH and "(+1)" in res.message


def _down_track(robot, q, speed: str) -> TrackRequest:
    """A track straight down from ``q``: ``z(t) = z0 − {speed}`` (the other coordinates held)."""
    from feasplan.analysis.singularity import analyze

    s = analyze(robot, q)
    formulas = [repr(float(v)) for v in s.x]
    formulas[2] = f"{float(s.x[2])!r} - {speed}"
    return TrackRequest(robot=s.robot, q_singular=q, trajectory=formula_trajectory(formulas, 0.5))


def test_tracks_from_several_lost_directions():
    """The PUMA 560's rank-4 point, a track down from rest (z = z0 − 0.2t²): Section 3's
    vector form finds its witnesses, and the open loop follows it from the witness on (numpy
    chart to 1e−12 of the path). From the UR5 home the same track keeps two directions lost
    (refused, with the exit as the next step); one that starts with a velocity along a lost
    direction is refused at once."""
    puma = make_robot("puma560")
    q = puma.configuration("elbow").copy()
    q[3] = q[4] = 0.0
    res = plan(_down_track(puma, q, "0.2*t^2"))
    assert res.status == "ok", res.message
    assert res.reason is Reason.TRACK_VERIFIED and "F(z) = U0ᵀẍ(0)" in res.message
    sim = res.verification.simulation
    xs, _ = chart_path(PUMA_TABLE, res)
    assert np.max(np.linalg.norm(xs - sim.xi, axis=1)) <= 1e-12 * 0.05
    assert np.ptp(sim.q[:, 2]) > 0.1  # the elbow bends
    res = plan(_down_track(make_robot("ur5"), HOME, "0.2*t^2"))
    assert res.status == "infeasible" and res.reason is Reason.LOST_TRACK_ALONG_SET
    assert res.message.endswith("; next: an exit or an approach along a line (its joint path is found by continuation)")
    res = plan(_down_track(make_robot("ur5"), HOME, "0.1*t"))
    assert res.status == "infeasible" and res.why.details["cause"].reason is Reason.LOST_TRACK_VELOCITY_OUT_OF_IMAGE
