"""Section 3 analysis against closed forms and independent computations."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
from factories import fd_jacobian, fd_second_derivative, planar2r, planar2r_fk_numpy, squares_robot
from solved_problems import stretched_2r_a

from feasplan import analyze, make_robot
from feasplan.analysis.svd import RANK_RTOL
from feasplan.reasons import Reason


@pytest.mark.parametrize("l1,l2", [(1, 1), (1, 0.6), (1, 2.5), (0.7, 0.3), (2.0, 1.0)])
@pytest.mark.parametrize("base", [0.0, 0.8, -2.4, np.pi])
def test_stretched_2r_matches_closed_form(l1, l2, base):
    """Full extension: rank 1, u_n radial, v_n ∝ (r, −(1+r)), a closed form, inward side."""
    s = analyze(planar2r(l1, l2), [base, 0.0])
    assert s.rank == 1 and s.case == "a_nonzero"
    radial = np.array([np.cos(base), np.sin(base)])
    assert abs(abs(s.u_n @ radial) - 1) < 1e-12
    r = l2 / l1
    v = np.array([r, -(1 + r)]) / np.hypot(r, 1 + r)
    assert abs(abs(s.v_n @ v) - 1) < 1e-12
    # a's sign follows u_n; |a| and sign(a)·u_n are sign-free
    assert abs(abs(s.a[0]) - abs(stretched_2r_a(l1, l2))) < 1e-12
    np.testing.assert_allclose(s.feasible_acceleration_direction, -radial, atol=1e-12)
    assert s.singular_values[1] <= s.tolerance


@pytest.mark.parametrize("r", [0.3, 0.5, 1.7, 3.0])
def test_folded_unequal_links_exit_outward(r):
    """Folded arm (q2 = π), l1 ≠ l2: the minimal reach, so only outward acceleration.

    Closed form: the folded 2R is the stretched one with l2 → −r, |a| = r|1−r|/((1−r)²+r²).
    """
    s = analyze(planar2r(1.0, r), [0.4, np.pi])
    assert s.case == "a_nonzero"
    assert abs(abs(s.a[0]) - r * abs(1 - r) / ((1 - r) ** 2 + r**2)) < 1e-12
    tip = planar2r_fk_numpy(np.array([0.4, np.pi]), 1.0, r)
    assert s.feasible_acceleration_direction @ tip / np.linalg.norm(tip) == pytest.approx(1.0)


def test_folded_equal_links_is_a_zero_linear():
    """l1 = l2 folded: tip at the base, q1 is a self-motion so a = 0; B ≠ 0 (Prop. 3.2)."""
    s = analyze(planar2r(1.0, 1.0), [0.3, np.pi])
    assert s.case == "a_zero_linear"
    np.testing.assert_allclose(abs(s.v_n), [1, 0], atol=1e-12)
    assert abs(s.a[0]) <= s.a_tolerance
    assert s.feasible_acceleration_direction is None
    # from rest no acceleration along u_n
    v = s.check([0, 0], s.u_n * -1.0)
    assert not v.feasible and v.reason is Reason.A_ZERO_FROM_REST and "a = 0 (Proposition 3.2)" in v.message
    # with a velocity along B, eq. 7 is linear and any ÿ_n is reached
    xd = s.pinv.T @ s.pinv @ s.B  # a velocity in Im J with ẋᵀB ≠ 0
    xd = xd - (s.u_n @ xd) * s.u_n
    ver = s.check(xd, 0.7 * s.u_n)
    assert ver.feasible and len(ver.roots) == 1
    w = ver.joint_velocities[1]
    np.testing.assert_allclose(s.jacobian @ w, xd, atol=1e-12)
    assert w @ s.dL[0] @ w == pytest.approx(0.7, abs=1e-10)


def test_regular_configuration():
    """A bent elbow is regular; σ_min is reported against the tolerance."""
    s = analyze(planar2r(), [0.2, 1.0])
    assert s.case == "regular" and s.rank == 2 and s.feasible_acceleration_direction is None
    assert s.sigma_min > s.tolerance == pytest.approx(RANK_RTOL * s.singular_values[0])
    ver = s.check([0.1, 0.2], [0, 0])
    assert ver.feasible
    np.testing.assert_allclose(s.jacobian @ ver.joint_velocities[1], [0.1, 0.2], atol=1e-12)


def test_rank_deficient_by_two_is_a_status():
    """rank n−2 is reported, not crashed on."""
    s = analyze(squares_robot(), [0.0, 0.0])
    assert s.rank == 0 and s.case == "rank_deficient_by_more_than_one"
    assert s.degenerate_directions.shape == (2, 2) and len(s.a) == 2
    assert not s.check([0, 0], [1, 0]).feasible
    d = s.to_dict()
    assert d["feasible_acceleration_direction"] is None and len(d["a"]) == 2


@pytest.mark.parametrize("q", [[0.0, 0.0], [0.7, 0.0], [1.0, np.pi], [0.3, 1.1]])
def test_dL_against_finite_differences(q):
    """∂L[i, j] = u_nᵀ ∂J[:, j]/∂q_i equals central differences of J."""
    robot = planar2r(1.0, 0.6)
    q = np.asarray(q)
    s = analyze(robot, q)
    u = s.U[:, -1]
    dj = fd_jacobian(robot.jacobian, q)  # (m, n, n): dj[r, c, k] = ∂J[r,c]/∂q_k
    np.testing.assert_allclose(robot.jacobian_derivative(q), dj, atol=1e-8)
    if s.is_singular:
        np.testing.assert_allclose(s.dL[0], np.einsum("r,rck->kc", u, dj), atol=1e-8)
    np.testing.assert_allclose(robot.jacobian(q), fd_jacobian(robot.fk, q), atol=1e-8)


def _flip_u(s):
    """The same analysis with u_n → −u_n (everything linear in u_n flips)."""
    U = s.U.copy()
    U[:, -1] *= -1
    return dataclasses.replace(s, U=U, dL=-s.dL, a=-s.a, B=-s.B, C=-s.C)


@pytest.mark.parametrize("l2", [0.6, 1.0])
def test_verdicts_invariant_under_sign_flip(l2):
    """sign(a)·u_n and every feasibility verdict are unchanged by u_n → −u_n."""
    s = analyze(planar2r(1.0, l2), [0.5, 0.0])
    f = _flip_u(s)
    np.testing.assert_allclose(s.feasible_acceleration_direction, f.feasible_acceleration_direction)
    rng = np.random.default_rng(0)
    for _ in range(40):
        xd = rng.normal(size=2)
        xd -= (xd @ s.u_n) * s.u_n
        xdd = rng.normal(size=2) * 3
        v1, v2 = s.check(xd, xdd), f.check(xd, xdd)
        assert v1.feasible == v2.feasible
        if v1.feasible:
            got = sorted(map(tuple, np.round(list(v1.joint_velocities.values()), 10)))
            ref = sorted(map(tuple, np.round(list(v2.joint_velocities.values()), 10)))
            np.testing.assert_allclose(got, ref, atol=1e-9)


def test_roots_reproduce_requested_acceleration():
    """Each branch's w(0) gives J0 w = ẋ and ÿ_n(0) = d²/dt² u_nᵀ f(q0 + t w) (finite diff.)."""
    robot = planar2r(1.0, 0.6)
    s = analyze(robot, [0.3, 0.0])
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(30):
        xd = rng.normal(size=2)
        xd -= (xd @ s.u_n) * s.u_n
        bound, side = s.acceleration_bound(xd)
        ydd = bound + (-1 if side == "<=" else 1) * rng.uniform(0.1, 3)
        ver = s.check(xd, ydd * s.u_n + rng.normal() * s.U[:, 0])
        assert ver.feasible and set(ver.joint_velocities) == {1, -1}
        assert ver.roots[1] > ver.roots[-1]
        for branch, w in ver.joint_velocities.items():
            np.testing.assert_allclose(s.jacobian @ w, xd, atol=1e-12)
            y = lambda t, w=w: s.u_n @ robot.fk(s.q + t * w)  # noqa: E731
            assert fd_second_derivative(y) == pytest.approx(ydd, rel=1e-5, abs=1e-5)
            # the branch sign: σ̇_n(0) has the sign of branch·a
            assert np.sign(s.sigma_rate(w)) == branch * np.sign(s.a[0])
            checked += 1
    assert checked == 60


def test_wrong_side_and_not_in_image_are_explained():
    """Requests that break Section 3 are refused with the reason in the paper's terms."""
    s = analyze(planar2r(), [0.0, 0.0])
    out = s.check([0, 0], [+1.0, 0])  # outward from full reach
    assert not out.feasible and "sign(a)·u_n" in out.message
    assert not s.check([0.1, 0], [-1, 0]).feasible  # velocity along u_n
    assert s.check([0.1, 0], [-1, 0]).reason is Reason.VELOCITY_NOT_IN_IMAGE
    assert "not in Im J" in s.check([0.1, 0], [-1, 0]).message
    xd = np.array([0, 1.0])
    bound, side = s.acceleration_bound(xd)
    assert side == "<="
    assert not s.check(xd, [bound + 0.1, 0]).feasible
    assert s.check(xd, [bound + 0.1, 0]).reason is Reason.WRONG_SIDE_OF_BOUND
    assert "wrong side of the bound" in s.check(xd, [bound + 0.1, 0]).message
    assert not s.check(xd, [bound, 0]).feasible  # on the bound: double root
    assert s.check(xd, [bound, 0]).reason is Reason.ON_THE_BOUND and "double root" in s.check(xd, [bound, 0]).message
    assert s.check(xd, [bound - 0.1, 0]).feasible


def test_section6_initial_velocities():
    """Paper's Section 6: ξ = (2 − t², 0) gives ÿ_n = −2, z² = 5, w(0) = ±(−1, 2)."""
    s = analyze(planar2r(), [0.0, 0.0])
    ws = s.initial_joint_velocities([0, 0], -2.0 * (s.u_n @ [1, 0]))
    np.testing.assert_allclose(ws[1], [-1, 2], atol=1e-12)
    np.testing.assert_allclose(ws[-1], [1, -2], atol=1e-12)
    assert s.initial_joint_velocities([0, 0], 2.0 * (s.u_n @ [1, 0])) == {}


@pytest.mark.parametrize("model", ["planar2r", "planar3r", "elbow3", "puma560", "ur5"])
def test_the_side_of_the_singular_set_in_one_joints_words(model):
    """side_words(±1) names a joint and an inequality; moving that joint 1e−4 rad that way
    from q_s gives the signed σ_n that sign (an independent SVD), at every named
    configuration where one joint carries the normal."""
    from feasplan.analysis.svd import signed_sigma_n

    robot = make_robot(model)
    for name, q_s in robot.named_configurations.items():
        s = analyze(robot, name)
        for sign in (1, -1):
            words = s.side_words(sign)
            if not words:
                continue
            joint, op, value = words.split()
            j = robot.joint_names.index(joint)
            assert float(value) == pytest.approx(q_s[j], rel=1e-3, abs=1e-9)  # printed to 4 digits
            q = np.array(q_s, float)
            q[j] += 1e-4 if op == ">" else -1e-4
            assert np.sign(signed_sigma_n(robot.jacobian(q), s.sign_reference)) == sign, (name, words)


def test_a_plan_names_the_side_it_leaves_to():
    """UR5 elbow (q3 = 0 stretched): each branch's message names a q3 side, the two differ,
    and the planned motion ends on the side it names."""
    from feasplan.io.loader import load_problems
    from feasplan.planning import plan

    item = next(p for p in load_problems(["problems/ur5-elbow.yaml"]) if p.name == "ur5-elbow-exit")
    sides = {}
    for branch in (1, -1):
        res = plan(item.request.replace(branch=branch))
        assert res.status == "ok", res.message
        found = re.search(r"\(the elbow_joint ([<>]) 0 side\)", res.message)
        assert found, res.message
        sides[branch] = found.group(1)
        q3_end = res.joint_reference()["q"][-1][2]
        assert (q3_end > 0) == (found.group(1) == ">")
    assert sides[1] != sides[-1]
