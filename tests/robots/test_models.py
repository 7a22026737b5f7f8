"""Catalog models, serial chains and the orientation chart (feasplan.robots.models,
feasplan.robots.chains, feasplan.robots.orientation).

Forward kinematics are checked against an independent plain-numpy DH implementation and
scipy's rotation vector; derivatives against central finite differences.
"""

from __future__ import annotations

import functools
import math

import casadi as ca
import numpy as np
import pytest
from factories import PUMA_TABLE, UR5_TABLE, dh_frames
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from feasplan.errors import InvalidInput, InvalidRobotSpec
from feasplan.robots import make_robot
from feasplan.robots.chains import ChainJoint, DHLink, dh_chain, joint_chain
from feasplan.robots.limits import JointLimits
from feasplan.robots.models import UR5_DH
from feasplan.robots.orientation import chart_coordinates, chart_rotation, orientation_chart, task_robot
from feasplan.robots.robot import symbols

FAST = settings(max_examples=25, deadline=None)
PI = math.pi

TABLES = {"ur5": UR5_TABLE, "puma560": PUMA_TABLE}
MODELS = ("planar3r", "elbow3", "puma560", "ur5")


@functools.cache
def robot(name: str):
    """Catalog robots built once per test session."""
    return make_robot(name)


def joint_vectors(n: int, bound: float = PI):
    """Hypothesis strategy: joint vectors of shape (n,) in [-bound, bound]."""
    return st.lists(st.floats(-bound, bound), min_size=n, max_size=n).map(np.array)


# -- independent references ------------------------------------------------------------------

def rotvec_chart(R, R0):
    """Quaternion chart via scipy's rotation vector θk of R0ᵀR: φ = 2 sin(θ/2) k."""
    rv = Rotation.from_matrix(R0.T @ R).as_rotvec()
    theta = np.linalg.norm(rv)
    return np.zeros(3) if theta == 0 else 2 * np.sin(theta / 2) * rv / theta


def angular_jacobian(frames):
    """Angular part of the geometric Jacobian of a revolute chain, (3, n): z axes of T_{i-1}."""
    return np.column_stack([T[:3, 2] for T in frames[:-1]])


def central_jacobian(fun, q, h=1e-6):
    """Central finite differences of fun: (n,) -> array, stacked on a last axis."""
    cols = [(fun(q + h * e) - fun(q - h * e)) / (2 * h) for e in np.eye(q.size)]
    return np.stack(cols, axis=-1)


# -- forward kinematics ---------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ur5", "puma560"])
@FAST
@given(q=joint_vectors(6), delta=joint_vectors(6, 0.4))
def test_dh_models_match_numpy_dh(name, q, delta):
    """ur5/puma560 pose = numpy DH position + 2 sin(θ/2) k of R0ᵀR, R0 = R(q_ref) (scipy)."""
    q_ref = q + delta
    x = robot(name).centred_at(q_ref).fk(q)
    T = dh_frames(q, **TABLES[name])[-1]
    R0 = dh_frames(q_ref, **TABLES[name])[-1][:3, :3]
    np.testing.assert_allclose(x[:3], T[:3, 3], atol=1e-12)
    np.testing.assert_allclose(x[3:], rotvec_chart(T[:3, :3], R0), atol=1e-9)


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_default_chart_centre_is_q_zero(name):
    """Without `reference`, the chart is centred at q = 0: φ(0) = 0."""
    x = robot(name).fk(np.zeros(6))
    T = dh_frames(np.zeros(6), **TABLES[name])[-1]
    np.testing.assert_allclose(x, np.r_[T[:3, 3], 0, 0, 0], atol=1e-15)


@FAST
@given(q=joint_vectors(3))
def test_planar3r_closed_form(q):
    """planar3r: x = Σ l_i cos(q1+…+q_i), y likewise, φ = q1+q2+q3 (l = 1, 0.8, 0.3)."""
    r = make_robot("planar3r:l1=1,l2=0.8,l3=0.3")
    angles = np.cumsum(q)
    lengths = np.array([1.0, 0.8, 0.3])
    expected = [lengths @ np.cos(angles), lengths @ np.sin(angles), angles[-1]]
    np.testing.assert_allclose(r.fk(q), expected, atol=1e-12)


@FAST
@given(q=joint_vectors(3))
def test_elbow3_matches_rotation_composition(q):
    """elbow3 tip = d1 e_z + Rz(q1) [Ry(−q2) l2 e_x + Ry(−q2−q3) l3 e_x] (numpy rotations)."""
    def rz(t):
        return Rotation.from_rotvec([0, 0, t]).as_matrix()

    def ry(t):
        return Rotation.from_rotvec([0, t, 0]).as_matrix()

    ex = np.array([1.0, 0, 0])
    d1, l2, l3 = 0.3, 0.7, 0.4
    tip = np.array([0, 0, d1]) + rz(q[0]) @ (ry(-q[1]) @ (l2 * ex) + ry(-q[1] - q[2]) @ (l3 * ex))
    np.testing.assert_allclose(make_robot("elbow3", d1=d1, l2=l2, l3=l3).fk(q), tip, atol=1e-12)


@FAST
@given(q=joint_vectors(3, 1.0))
def test_dh_model_with_prismatic_joint_matches_numpy(q):
    """The `dh` model with joint_types RPR, offsets and position task = numpy DH."""
    table = dict(d=[0.4, 0.1, 0.05], a=[0.0, 0.3, 0.2], alpha=[PI / 2, -PI / 2, 0.0])
    offset = [0.1, -0.2, 0.3]
    r = make_robot({"model": "dh", **table, "offset": offset, "joint_types": "RPR"})
    T = dh_frames(q, **table, offset=offset, kinds="RPR")[-1]
    np.testing.assert_allclose(r.fk(q), T[:3, 3], atol=1e-12)
    assert r.task_names == ("x [m]", "y [m]", "z [m]")


@FAST
@given(q=joint_vectors(3))
def test_dh_string_spec_equals_elbow3(q):
    """`dh:d=…;…,a=…,alpha=…` (lists separated by ';') describes the elbow3 arm exactly."""
    r = make_robot("dh:d=0.5;0;0,a=0;1;0.8,alpha=1.5707963267948966;0;0")
    np.testing.assert_allclose(r.fk(q), robot("elbow3").fk(q), atol=1e-12)


@FAST
@given(q=joint_vectors(6), delta=joint_vectors(6, 0.4))
def test_dh_model_pose_equals_catalog_ur5(q, delta):
    """The `dh` model given the UR5 table (task pose by default) equals the catalog ur5."""
    r = make_robot({"model": "dh", **UR5_TABLE})
    assert r.n_task == 6
    q_ref = q + delta
    np.testing.assert_allclose(r.centred_at(q_ref).fk(q), robot("ur5").centred_at(q_ref).fk(q),
                               atol=1e-12)


def test_joint_chain_matches_dh_chain():
    """A generic chain with origins (a_i, 0, d_i), rpy (α_i, 0, 0) and z axes = the DH chain."""
    q = symbols(6)
    joints = [ChainJoint("j1", "revolute", axis=(0, 0, 1))]
    for i, link in enumerate(UR5_DH[:-1]):
        joints.append(ChainJoint(f"j{i + 2}", "continuous", (link.a, 0, link.d),
                                 (link.alpha, 0, 0), (0, 0, 1)))
    joints.append(ChainJoint("tool", "fixed", (0, 0, UR5_DH[-1].d)))
    f = ca.Function("f", [q], [joint_chain(q, joints) - dh_chain(q, UR5_DH)])
    for q0 in np.random.default_rng(1).uniform(-PI, PI, (5, 6)):
        assert np.abs(f(q0).full()).max() < 1e-14


def test_chain_inputs_are_checked():
    """Bad joint kinds, zero axes, bad DH kinds and a q of the wrong shape are rejected."""
    with pytest.raises(InvalidInput, match="kind 'spherical'.*allowed: revolute"):
        ChainJoint("j", "spherical")
    with pytest.raises(InvalidInput, match="axis must be non-zero"):
        ChainJoint("j", "revolute", axis=(0, 0, 0))
    with pytest.raises(InvalidInput, match="'R' .*'P'"):
        DHLink(0.0, 0.0, 0.0, kind="X")
    with pytest.raises(InvalidInput, match=r"shape \(6, 1\)"):
        dh_chain(ca.SX.sym("q", 5), UR5_DH)


# -- derivatives ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", MODELS)
@FAST
@given(data=st.data())
def test_jacobian_matches_finite_differences(name, data):
    """robot.jacobian = central differences of robot.fk (chart centred near q)."""
    r = robot(name)
    n = r.n_joints
    q = data.draw(joint_vectors(n))
    r = r.centred_at(q + data.draw(joint_vectors(n, 0.3)))
    np.testing.assert_allclose(r.jacobian(q), central_jacobian(r.fk, q), atol=1e-7)


@pytest.mark.parametrize("name", MODELS)
@FAST
@given(data=st.data())
def test_jacobian_derivative_matches_finite_differences(name, data):
    """∂J/∂q (m, n, n), dJ[r, c, k] = ∂J[r, c]/∂q_k, = central differences of jacobian."""
    r = robot(name)
    n = r.n_joints
    q = data.draw(joint_vectors(n))
    r = r.centred_at(q + data.draw(joint_vectors(n, 0.3)))
    dJ = r.jacobian_derivative(q)
    assert dJ.shape == (r.n_task, n, n)
    np.testing.assert_allclose(dJ, central_jacobian(r.jacobian, q), atol=1e-7)


# -- the orientation chart ------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ur5", "puma560"])
@FAST
@given(q=joint_vectors(6))
def test_chart_at_its_centre(name, q):
    """At q_ref: φ = 0, J finite, and J_φ = R0ᵀ J_ω (J_ω: z axes of the numpy DH frames)."""
    r = robot(name).centred_at(q)
    x, J, dJ = r.kinematics(q)
    np.testing.assert_allclose(x[3:], 0.0, atol=1e-15)
    assert np.all(np.isfinite(J)) and np.all(np.isfinite(dJ))
    frames = dh_frames(q, **TABLES[name])
    R0 = frames[-1][:3, :3]
    np.testing.assert_allclose(J[3:], R0.T @ angular_jacobian(frames), atol=1e-12)


@FAST
@given(q=joint_vectors(6))
def test_charts_agree_to_second_order_at_the_centre(q):
    """Quaternion and skew charts share φ, J and ∂J/∂q at the centre (both θk + O(θ³))."""
    s = symbols(6)
    T = dh_chain(s, UR5_DH)
    limits = JointLimits.uniform(6, 1.0, 1.0)
    names = tuple(f"q{i}" for i in range(6))
    quat = task_robot("a", s, T, task="pose", joint_names=names, limits=limits, reference=q)
    skew = task_robot("b", s, T, task="pose", joint_names=names, limits=limits, reference=q,
                      chart="skew")
    for u, v in zip(quat.kinematics(q), skew.kinematics(q), strict=True):
        np.testing.assert_allclose(u, v, atol=1e-12)


@FAST
@given(phi=st.lists(st.floats(-1.1, 1.1), min_size=3, max_size=3).map(np.array),
       angles=st.lists(st.floats(-PI, PI), min_size=3, max_size=3))
def test_chart_inverse_round_trip(phi, angles):
    """chart_rotation inverts chart_coordinates (|φ| < 2, quaternion chart) about any R0."""
    R0 = Rotation.from_euler("zyx", angles).as_matrix()
    R = chart_rotation(phi, R0)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(chart_coordinates(R, R0), phi, atol=1e-9)
    np.testing.assert_allclose(chart_coordinates(R, R0), rotvec_chart(R, R0), atol=1e-9)


def test_chart_rejects_bad_input():
    """Unknown charts, non-rotations and φ outside the chart raise InvalidInput."""
    R = ca.SX.sym("R", 3, 3)
    with pytest.raises(InvalidInput, match="chart 'logmap'.*allowed: quaternion, skew"):
        orientation_chart(R, np.eye(3), "logmap")
    with pytest.raises(InvalidInput, match="rotation matrix"):
        orientation_chart(R, 2 * np.eye(3))
    with pytest.raises(InvalidInput, match=r"\|φ\| < 1"):
        chart_rotation([1.0, 0.5, 0.0], np.eye(3), "skew")


def test_recentre_keeps_the_model_and_records_the_centre():
    """centred_at(q) keeps limits and named configurations and can be recentred again."""
    r = robot("ur5")
    q1, q2 = r.named_configurations["wrist"], r.named_configurations["elbow"]
    r1 = r.centred_at(q1)
    r2 = r1.centred_at(q2)
    assert r2.params["reference"] == pytest.approx(list(q2))
    assert r2.limits is r.limits and set(r2.named_configurations) == set(r.named_configurations)
    np.testing.assert_allclose(r2.fk(q2)[3:], 0.0, atol=1e-15)
    np.testing.assert_allclose(r2.fk(q2)[:3], r.fk(q2)[:3], atol=1e-15)
    np.testing.assert_allclose(make_robot("ur5:reference=elbow").fk(q2), r2.fk(q2), atol=1e-15)


# -- named singular configurations ---------------------------------------------------------

NAMED = [(name, config) for name in MODELS for config in sorted(robot(name).named_configurations)]


@pytest.mark.parametrize(("name", "config"), NAMED)
def test_named_configurations_have_rank_n_minus_1(name, config):
    """σ_n/σ_1 < 1e-10, σ_{n−1}/σ_1 > 1e-3 (chart centred there); q within the limits."""
    r = robot(name)
    q = r.configuration(config)
    sigma = np.linalg.svd(r.centred_at(q).jacobian(q), compute_uv=False)
    assert sigma[-1] < 1e-10 * sigma[0]
    assert sigma[-2] > 1e-3 * sigma[0]
    assert r.limits.within_position(q)


def test_expected_named_configurations_exist():
    """Every model has the named singularities the planner refers to."""
    assert {"stretched", "folded"} <= set(robot("planar3r").named_configurations)
    assert {"elbow", "shoulder", "folded"} <= set(robot("elbow3").named_configurations)
    for name in ("ur5", "puma560"):
        assert {"wrist", "elbow", "shoulder"} <= set(robot(name).named_configurations)
    assert "folded" not in make_robot("elbow3", l2=0.9, l3=0.9).named_configurations


def test_puma_elbow_is_where_the_wrist_centre_is_farthest_from_the_shoulder():
    """puma560 elbow: q3 = −atan2(d4, a3) ≠ 0 maximises |wrist centre − shoulder point|."""
    q = robot("puma560").named_configurations["elbow"]
    assert q[2] == pytest.approx(-math.atan2(0.4318, 0.0203))

    def reach(q3):
        frames = dh_frames(np.r_[q[:2], q3, q[3:]], **PUMA_TABLE)
        return np.linalg.norm(frames[4][:3, 3] - frames[1][:3, 3])

    assert reach(q[2]) > reach(q[2] + 1e-3) and reach(q[2]) > reach(q[2] - 1e-3)
    assert reach(q[2]) > reach(0.0) + 0.1


def test_shoulder_singularities_are_geometric():
    """elbow3: tip on the z axis; puma560 and ur5: the wrist point in the plane x = 0 (q1 = 0)."""
    elbow3 = robot("elbow3")
    np.testing.assert_allclose(elbow3.fk(elbow3.named_configurations["shoulder"])[:2], 0.0,
                               atol=1e-15)
    q = robot("puma560").named_configurations["shoulder"]
    assert abs(dh_frames(q, **PUMA_TABLE)[4][0, 3]) < 1e-15  # wrist centre
    q = robot("ur5").named_configurations["shoulder"]
    assert abs(dh_frames(q, **UR5_TABLE)[5][0, 3]) < 1e-15  # axes 5 and 6 meet here


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_wrist_singularity_is_a_self_motion_with_a_zero(name):
    """Wrist (q5 = 0): v_n counter-rotates joints 4 and 6, moves the tip by o(ε²) along u_n,
    and a = v_nᵀ ∂L v_n = 0 with ∂L[i, j] = u_nᵀ ∂J[:, j]/∂q_i."""
    r = robot(name)
    q = r.named_configurations["wrist"]
    rc = r.centred_at(q)
    x0, J, dJ = rc.kinematics(q)
    U, _, Vt = np.linalg.svd(J)
    u_n, v_n = U[:, -1], Vt[-1]
    assert abs(v_n[0]) < 1e-12 and abs(v_n[4]) < 1e-12
    assert v_n[3] == pytest.approx(-v_n[5], abs=1e-12) and abs(v_n[3]) > 0.5
    dL = np.einsum("r,rjk->kj", u_n, dJ)  # dL[i, j] = u_nᵀ ∂J[:, j]/∂q_i
    a = v_n @ dL @ v_n
    assert abs(a) < 1e-9 * np.abs(dJ).max()
    eps = 1e-3
    assert abs(u_n @ (rc.fk(q + eps * v_n) - x0)) < 1e-3 * eps**2
    if name == "puma560":  # spherical wrist: the counter-rotation alone is an exact self-motion
        expected = np.array([0, 0, 0, 1, 0, -1]) * np.sign(v_n[3]) / math.sqrt(2)
        np.testing.assert_allclose(v_n, expected, atol=1e-12)
        np.testing.assert_allclose(rc.fk(q + 0.5 * v_n), x0, atol=1e-12)


def test_ur5_elbow_is_not_also_a_wrist_or_shoulder_singularity():
    """ur5 elbow: q3 = 0 while s5 ≠ 0 and a2 c2 + a3 c23 + d5 s234 ≠ 0."""
    q = robot("ur5").named_configurations["elbow"]
    a2, a3, d5 = -0.425, -0.39225, 0.09465
    assert q[2] == 0.0 and abs(math.sin(q[4])) > 0.5
    shoulder = a2 * math.cos(q[1]) + a3 * math.cos(q[1] + q[2]) + d5 * math.sin(sum(q[1:4]))
    assert abs(shoulder) > 0.1


# -- specs -------------------------------------------------------------------------------------

def test_spec_strings_and_mappings():
    """Spec strings and mappings build the models with their parameters and task names."""
    r = make_robot("planar3r:l1=1,l2=0.8,l3=0.3")
    assert r.params == {"l1": 1.0, "l2": 0.8, "l3": 0.3}
    np.testing.assert_allclose(r.fk(np.zeros(3)), [2.1, 0.0, 0.0])
    u = make_robot({"model": "ur5"})
    assert (u.n_joints, u.n_task) == (6, 6)
    assert u.task_names == ("x [m]", "y [m]", "z [m]", "φx [rad]", "φy [rad]", "φz [rad]")
    assert u.limits.velocity == pytest.approx(np.full(6, PI))
    assert make_robot("elbow3:d1=0").params["d1"] == 0.0
    assert make_robot("puma560").limits.position_upper[1] == pytest.approx(225 * PI / 180)
    assert repr(make_robot("ur5")) == "Robot(ur5, n=6)"


@pytest.mark.parametrize(("spec", "message"), [
    ("planar3r:l1=-1", r"l1 must be a positive length \[m\], got -1"),
    ("planar3r:l4=1", r"unknown parameter 'l4'.*allowed: l1, l2, l3"),
    ("elbow3:l2=abc", r"l2 must be a number"),
    ("ur5:reference=wirst",
     r"reference 'wirst' is not a named configuration \(did you mean 'wrist'\?\)"),
    ({"model": "ur5", "reference": [0.0, 1.0]},
     r"reference must be a named configuration or 6 finite"),
    ({"model": "dh", "d": [0, 0, 0], "a": [1, 1, 1]}, r"dh: alpha is required"),
    ({"model": "dh", "d": [0, 0, 0], "a": [1, 1], "alpha": [0, 0, 0]},
     r"a has 2 entries but d has 3"),
    ({"model": "dh", "d": [0, 0, float("nan")], "a": [1, 1, 1], "alpha": [0, 0, 0]},
     r"d must be a non-empty list of finite numbers"),
    ({"model": "dh", "d": "0 x 0", "a": [1, 1, 1], "alpha": [0, 0, 0]},
     r"d must be a list of numbers"),
    ({"model": "dh", "d": [0, 0, 0], "a": [1, 1, 1], "alpha": [0, 0, 0], "joint_types": "RRX"},
     r"joint_types must be a string of 3 letters R \(revolute\) or P"),
    ({"model": "dh", "d": [0] * 3, "a": [1] * 3, "alpha": [0] * 3, "task": "pose"},
     r"task pose has 6 coordinates but the chain has 3 joints"),
    ({"model": "dh", "d": [0] * 3, "a": [1] * 3, "alpha": [0] * 3, "task": "orientation"},
     r"task must be one of position, pose, got 'orientation'"),
])
def test_bad_specs_are_rejected(spec, message):
    """Bad parameters raise InvalidRobotSpec naming the field, the value and what is allowed."""
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot(spec)


def test_the_help_texts_named_configurations_are_the_robots():
    """NAMED_CONFIGURATIONS (what `feasplan plan --help` lists) equals what each built-in model
    builds, so the help cannot drift from the models."""
    from feasplan.robots.catalog import NAMED_CONFIGURATIONS, catalog

    for name in catalog():
        if name in ("dh", "urdf"):
            assert name not in NAMED_CONFIGURATIONS
            continue
        assert tuple(make_robot(name).named_configurations) == NAMED_CONFIGURATIONS[name], name
