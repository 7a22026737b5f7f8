"""Several lost directions at once (docs/method.md §11): the UR5 at its upright home (rank 3)
and the PUMA 560 at its rank-4 wrist point. Every witness and certificate is checked on
plain-numpy kinematics (standard DH, the chart ``φ = 2 sin(θ/2)·k``) by finite differences —
not with feasplan's AD."""

from __future__ import annotations

import numpy as np
import pytest
from factories import PUMA_TABLE, UR5_TABLE, dh_pose_numpy, pose_chart_numpy
from scipy.optimize import least_squares

from feasplan import make_robot
from feasplan.analysis.corank import ReachKind, lost_directions
from feasplan.analysis.singularity import analyze

HOME = np.array([0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0])
"""The UR5's upright home: elbow stretched, wrist aligned, the wrist over the base axis."""

STEP = 1e-4
"""Finite-difference step [rad]: second differences err by ~STEP² and ~1e−16/STEP²."""


class Numpy:
    """The arm's chart, Jacobian, lost space and kernel from numpy alone at ``q0``."""

    def __init__(self, table: dict, q0: np.ndarray) -> None:
        self.table, self.q0 = table, np.asarray(q0, float)
        self.R0 = dh_pose_numpy(table, q0)[1]
        eye = np.eye(q0.size)
        self.J = np.column_stack([(self.x(q0 + STEP * e) - self.x(q0 - STEP * e)) / (2 * STEP) for e in eye])
        U, s, Vt = np.linalg.svd(self.J)
        rank = int(np.sum(s > 1e-6 * s[0]))
        self.rank, self.lost, self.kernel = rank, U[:, rank:], Vt[rank:].T

    def x(self, q: np.ndarray) -> np.ndarray:
        return pose_chart_numpy(self.table, q, self.R0)

    def second(self, w: np.ndarray) -> np.ndarray:
        """``∂²f(w, w)`` by a central second difference, shape ``(m,)``."""
        return (self.x(self.q0 + STEP * w) - 2 * self.x(self.q0) + self.x(self.q0 - STEP * w)) / STEP**2

    def hessian(self, ell: np.ndarray) -> np.ndarray:
        """The Hessian of ``ℓᵀf`` by polarisation of second differences, shape ``(n, n)``."""
        n = self.q0.size
        eye = np.eye(n)
        H = np.zeros((n, n))
        for i in range(n):
            for j in range(n):
                H[i, j] = ell @ (self.second(eye[i] + eye[j]) - self.second(eye[i] - eye[j])) / 4
        return H


@pytest.fixture(scope="module")
def home():
    return lost_directions(analyze(make_robot("ur5"), HOME)), Numpy(UR5_TABLE, HOME)


def test_the_home_has_three_lost_directions_and_their_forms(home):
    """Rank 3 (σ4…σ6 below round-off); U0 spans what numpy's Jacobian cannot produce; the
    forms are Q(z) = U0ᵀ∂²f(V0z, V0z) of the independent kinematics."""
    lost, ref = home
    assert lost.analysis.rank == 3 == ref.rank and lost.k == lost.d == 3
    assert np.allclose(lost.forms, np.transpose(lost.forms, (0, 2, 1)))
    assert np.linalg.norm(ref.J.T @ lost.U0) < 1e-7  # U0 ⟂ Im J
    assert np.linalg.norm(ref.J @ lost.V0) < 1e-7  # V0 ⊂ ker J
    rng = np.random.default_rng(3)
    for z in rng.normal(size=(5, 3)):
        assert np.allclose(np.einsum("kij,i,j->k", lost.forms, z, z), lost.U0.T @ ref.second(lost.V0 @ z),
                           atol=1e-6 * (z @ z))


def test_straight_down_has_witnesses_that_keep_two_directions_lost(home):
    """5 cm down: its lost part from rest is reached, w(0) = V0z with ∂²f(w, w) = 2d on the
    lost space (numpy); both branches bend the elbow and keep q1 = q5 = 0, so only one lost
    direction grows: the motion stays at rank 4."""
    lost, ref = home
    d = np.array([0, 0, -0.05, 0, 0, 0])
    reach = lost.reach(d)
    assert reach.kind is ReachKind.FEASIBLE and reach.from_rest, reach.message
    assert sorted(reach.joint_velocities) == [-1, 1]
    P0 = ref.lost @ ref.lost.T
    for w in reach.joint_velocities.values():
        assert np.linalg.norm(ref.J @ w) < 1e-7
        assert np.allclose(P0 @ ref.second(w), P0 @ (2 * d), atol=1e-6)
        assert lost.growing(w) == 1
        assert abs(w[0]) < 1e-6 and abs(w[4]) < 1e-6 and abs(w[2]) > 0.5
    assert np.allclose(reach.joint_velocities[1], -reach.joint_velocities[-1], atol=1e-4)  # a family: ~1e-5 apart


@pytest.mark.parametrize("name, d", [("up", [0, 0, 0.05, 0, 0, 0]), ("in", [0, 0.05, 0, 0, 0, 0]),
                                     ("out", [0, -0.05, 0, 0, 0, 0])])
def test_refusals_from_rest_carry_a_certificate_that_numpy_confirms(home, name, d):
    """ℓ = U0λ is outside Im J (numpy), ℓᵀ∂²f(w, w) ≥ 0 for every kernel velocity w (the
    numpy Hessian of ℓᵀf on the numpy kernel is positive definite), and the line needs
    ℓᵀd < 0: no motion from rest follows it."""
    lost, ref = home
    d = np.array(d, float)
    reach = lost.reach(d)
    assert reach.kind is ReachKind.INFEASIBLE, reach.message
    assert reach.why.reason.value == "lost_certificate_from_rest"
    ell = reach.lost_direction
    assert np.linalg.norm(ell) == pytest.approx(1.0) and np.linalg.norm(ref.J.T @ ell) < 1e-7
    M = ref.kernel.T @ ref.hessian(ell) @ ref.kernel
    assert np.linalg.eigvalsh(M)[0] > 0.5 * reach.margin > 0
    assert ell @ d < 0
    assert "ℓ = U0λ" in reach.message and "needs ℓᵀẍ(0) < 0" in reach.message


def test_along_base_x_is_refused_and_the_pose_is_out_of_reach(home):
    """5 cm along base x with the orientation held lies in Im J, yet every joint velocity
    producing it makes ℓᵀẍ > 0 (numpy: the minimum over the kernel of the convex ℓᵀ∂²f(β + Kz)
    is positive) — and least squares on the numpy chart from 30 starts misses the pose by
    ~0.54·δ² (1.36 mm at 5 cm): there is no such pose near the home."""
    lost, ref = home
    d = np.array([0.05, 0, 0, 0, 0, 0])
    reach = lost.reach(d)
    assert reach.kind is ReachKind.INFEASIBLE and reach.why.reason.value == "lost_certificate_in_image"
    H = ref.hessian(reach.lost_direction)
    K = ref.kernel
    beta = np.linalg.lstsq(ref.J, d / 0.05, rcond=1e-6)[0]
    M, b = K.T @ H @ K, K.T @ H @ beta
    assert np.linalg.eigvalsh(M)[0] > 0
    assert beta @ H @ beta - b @ np.linalg.solve(M, b) > 0.5 * reach.why.details["value"] > 0
    rng = np.random.default_rng(0)
    target = ref.x(HOME) + d
    best = min(np.linalg.norm(least_squares(lambda q: ref.x(q) - target, HOME + rng.normal(scale=0.3 * (k > 0), size=6),
                                            xtol=1e-15, ftol=1e-15, gtol=1e-15).fun) for k in range(30))
    assert best > 1e-3


def test_a_tool_spin_is_joint_six_alone(home):
    """A spin about the tool axis lies in Im J; its only kernel velocity is joint 6 alone,
    which keeps all three directions lost (the motion stays at rank 3)."""
    lost, ref = home
    d = np.array([0, 0, 0, 0, 0, 0.3])
    reach = lost.reach(d)
    assert reach.kind is ReachKind.FEASIBLE and not reach.from_rest
    (w,) = reach.joint_velocities.values()
    assert np.allclose(w / np.linalg.norm(w), np.eye(6)[5], atol=1e-6)
    assert np.allclose(ref.J @ w, d, atol=1e-7) and lost.growing(w) == 0


def test_the_puma_rank_4_wrist_reaches_a_half_plane_and_certifies_the_rest():
    """The PUMA 560 with its elbow at the singular angle and q5 = q4 = 0: two lost
    directions; the second-order exits from rest cover a closed half-plane of them (the
    forms vanish on one kernel direction), so every direction is decided (k = 2: Dines) —
    a witness numpy confirms, or one semidefinite certificate λ* for the whole other side."""
    robot = make_robot("puma560")
    q = robot.configuration("elbow").copy()
    q[3] = q[4] = 0.0
    lost = lost_directions(analyze(robot, q))
    ref = Numpy(PUMA_TABLE, q)
    assert lost.analysis.rank == 4 == ref.rank and lost.k == 2
    certificates = []
    for angle in np.linspace(0, 2 * np.pi, 16, endpoint=False):
        c0 = np.array([np.cos(angle), np.sin(angle)])
        d = 0.05 * lost.U0 @ c0
        reach = lost.reach(d)
        assert reach.kind is not ReachKind.UNDECIDED
        if reach.feasible:
            P0 = ref.lost @ ref.lost.T
            for w in reach.joint_velocities.values():
                assert np.allclose(P0 @ ref.second(w), P0 @ (2 * d), atol=1e-6)
        else:
            ell = reach.lost_direction
            M = ref.kernel.T @ ref.hessian(ell) @ ref.kernel
            assert np.linalg.eigvalsh(M)[0] > -1e-6 and ell @ d < 0
            certificates.append(reach.certificate)
    assert 0 < len(certificates) < 16
    assert np.allclose(certificates, certificates[0], atol=1e-4)  # one λ*: the image is a half-plane
