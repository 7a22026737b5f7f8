"""Robots from URDF files (feasplan.robots.urdf): kinematics, limits and every rejection."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import DATA

from feasplan.errors import InvalidRobotSpec
from feasplan.robots import make_robot
from feasplan.robots.urdf import ACCELERATION_PER_VELOCITY, DEFAULT_VELOCITY, load_urdf, parse_urdf

UR5_URDF = str(DATA / "ur5_dh.urdf")
ELBOW_URDF = str(DATA / "elbow3.urdf")
CYLINDRICAL_URDF = str(DATA / "cylindrical.urdf")
FAST = settings(max_examples=25, deadline=None)
PI = math.pi


@functools.cache
def build(spec: tuple):
    """Robots built once per session from a spec given as a tuple of items."""
    return make_robot(dict(spec))


def joint_vectors(n: int, bound: float = PI):
    """Hypothesis strategy: joint vectors of shape (n,) in [-bound, bound]."""
    return st.lists(st.floats(-bound, bound), min_size=n, max_size=n).map(np.array)


def write_urdf(tmp_path: Path, joints: str, links=("a", "b", "c", "d"), name="t.urdf") -> str:
    """Write a URDF with the given links and joint elements; return its path."""
    text = '<robot name="t">' + "".join(f'<link name="{n}"/>' for n in links) + joints + "</robot>"
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def joint(name, kind, parent, child, extra=""):
    """One <joint> element."""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{extra}</joint>')


# -- kinematics --------------------------------------------------------------------------------

@FAST
@given(q=joint_vectors(6), delta=joint_vectors(6, 0.4))
def test_ur5_urdf_matches_catalog_ur5(q, delta):
    """ur5_dh.urdf (base_link → tool0) has the catalog ur5's position, orientation chart and J."""
    urdf = build((("urdf", UR5_URDF), ("base", "base_link"), ("tip", "tool0")))
    q_ref = q + delta
    a, b = urdf.centred_at(q_ref), make_robot("ur5").centred_at(q_ref)
    xa, Ja = a.fk_jacobian(q)
    xb, Jb = b.fk_jacobian(q)
    np.testing.assert_allclose(xa, xb, atol=1e-12)
    np.testing.assert_allclose(Ja, Jb, atol=1e-12)


def test_ur5_urdf_defaults_limits_and_names():
    """Default base is the root (world, fixed identity joint); limits come from <limit>."""
    r = make_robot({"urdf": UR5_URDF, "tip": "tool0"})
    q = np.array([0.3, -1.0, 0.7, 0.2, -0.4, 1.1])
    np.testing.assert_allclose(r.fk(q), make_robot("ur5").fk(q), atol=1e-12)
    assert r.params["base"] == "world" and r.params["task"] == "pose"
    assert r.joint_names[0] == "shoulder_pan_joint" and r.joint_names[-1] == "wrist_3_joint"
    assert r.task_names[3:] == ("φx [rad]", "φy [rad]", "φz [rad]")
    np.testing.assert_allclose(r.limits.velocity, [3.15, 3.15, 3.15, 3.2, 3.2, 3.2])
    np.testing.assert_allclose(r.limits.acceleration, ACCELERATION_PER_VELOCITY * r.limits.velocity)
    assert r.limits.position_upper[2] == pytest.approx(PI)
    assert r.limits.position_lower[0] == pytest.approx(-2 * PI)


@FAST
@given(q=joint_vectors(3))
def test_elbow3_urdf_matches_catalog_elbow3(q):
    """elbow3.urdf (world → tool, continuous yaw, pitch about −y) = catalog elbow3 position."""
    urdf = build((("urdf", ELBOW_URDF), ("tip", "tool")))
    np.testing.assert_allclose(urdf.fk(q), make_robot("elbow3").fk(q), atol=1e-12)


def test_elbow3_urdf_limits_and_off_chain_joints():
    """Continuous joints get ±inf positions; a floating joint off the chain is accepted."""
    r = make_robot({"urdf": ELBOW_URDF, "tip": "tool"})
    assert r.params["task"] == "position" and r.n_task == 3
    assert r.limits.position_lower[0] == -np.inf and r.limits.position_upper[0] == np.inf
    np.testing.assert_allclose(r.limits.position_lower[1:], [-1.5, -2.8])
    np.testing.assert_allclose(r.limits.velocity, [1.5, 1.2, 1.8])
    assert "marker_free" in {j.name for j in parse_urdf(ELBOW_URDF).joints.values()}


@FAST
@given(q=joint_vectors(3, 0.5))
def test_prismatic_chain(q):
    """cylindrical.urdf: tip = Rz(q1) (0.2 + q3, 0, 0.3 + q2); axis (0 0 2) is normalised."""
    r = build((("urdf", CYLINDRICAL_URDF),))
    reach = 0.2 + q[2]
    expected = [reach * math.cos(q[0]), reach * math.sin(q[0]), 0.3 + q[1]]
    np.testing.assert_allclose(r.fk(q), expected, atol=1e-12)


def test_missing_velocity_uses_the_default():
    """A <limit> without velocity gets DEFAULT_VELOCITY; prismatic bounds are kept [m]."""
    r = load_urdf(CYLINDRICAL_URDF)
    np.testing.assert_allclose(r.limits.velocity, [1.0, 0.5, DEFAULT_VELOCITY])
    np.testing.assert_allclose(r.limits.position_lower, [-3, -0.2, 0.0])
    np.testing.assert_allclose(r.limits.position_upper, [3, 0.5, 0.6])


def test_spec_forms_and_reference(tmp_path):
    """`urdf:urdf=…,tip=…` strings work, `reference` centres the chart."""
    r = make_robot(f"urdf:urdf={ELBOW_URDF},tip=tool")
    assert r.n_joints == 3
    q_ref = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    u = make_robot({"urdf": UR5_URDF, "tip": "tool0", "reference": list(q_ref)})
    np.testing.assert_allclose(u.fk(q_ref)[3:], 0.0, atol=1e-15)


# -- rejections ----------------------------------------------------------------------------------

def test_missing_file():
    """A path that does not exist names the path."""
    with pytest.raises(InvalidRobotSpec, match=r"urdf file 'nope/robot.urdf' does not exist"):
        make_robot({"urdf": "nope/robot.urdf"})


def test_missing_urdf_parameter():
    """{model: urdf} without a path says the urdf field is required."""
    with pytest.raises(InvalidRobotSpec, match="urdf is required"):
        make_robot({"model": "urdf", "tip": "x"})


def test_malformed_xml(tmp_path):
    """Malformed XML names the file and the parser's line and column."""
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="x"><link name="a"></robot>')
    with pytest.raises(InvalidRobotSpec, match=r"is not well-formed XML: mismatched tag: line 1"):
        make_robot({"urdf": str(path)})


def test_root_must_be_robot(tmp_path):
    """An XML file whose root is not <robot> is rejected."""
    path = tmp_path / "x.urdf"
    path.write_text("<sdf/>")
    with pytest.raises(InvalidRobotSpec, match=r"root element must be <robot>, got <sdf>"):
        make_robot({"urdf": str(path)})


def test_unknown_links_suggest_a_name():
    """An unknown base or tip link names the field, suggests the closest link and lists them."""
    message = r"tip link 'tool' is not in .*\(did you mean 'tool0'\?\); links: world"
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot({"urdf": UR5_URDF, "tip": "tool"})
    with pytest.raises(InvalidRobotSpec, match=r"base link 'bse_link'.*did you mean 'base_link'"):
        make_robot({"urdf": UR5_URDF, "base": "bse_link", "tip": "tool0"})


def test_tip_required_when_the_tree_branches():
    """Without tip, a tree with several leaves lists them."""
    message = r"tip is required: .* 2 leaf links below 'world': tool0, camera_link"
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot({"urdf": UR5_URDF})


def test_no_serial_path():
    """Links on different branches, or base below tip, have no serial path (with a hint)."""
    message = r"no serial path from base 'camera_link' down to tip 'tool0'"
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot({"urdf": UR5_URDF, "base": "camera_link", "tip": "tool0"})
    with pytest.raises(InvalidRobotSpec, match=r"tip 'base_link' is above base 'tool0': swap them"):
        make_robot({"urdf": UR5_URDF, "base": "tool0", "tip": "base_link"})


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_unsupported_joint_on_the_chain(tmp_path, kind):
    """floating and planar joints between base and tip are rejected by name and type."""
    path = write_urdf(tmp_path, joint("j1", "revolute", "a", "b", '<axis xyz="0 0 1"/>')
                      + joint("j2", kind, "b", "c") + joint("j3", "revolute", "c", "d"))
    message = (rf"joint 'j2' between 'a' and 'd' has type '{kind}'; "
               r"supported on a chain: revolute, continuous, prismatic, fixed")
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot({"urdf": path})


def test_unknown_joint_type(tmp_path):
    """A misspelt joint type names the joint and suggests the type."""
    path = write_urdf(tmp_path, joint("j1", "revolut", "a", "b"), links=("a", "b"))
    message = r"joint 'j1': type 'revolut' \(did you mean 'revolute'\?\) is not"
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot({"urdf": path})


def test_mimic_joint_on_the_chain(tmp_path):
    """Mimic joints on the chain are rejected."""
    path = write_urdf(tmp_path, joint("j1", "revolute", "a", "b")
                      + joint("j2", "revolute", "b", "c")
                      + joint("j3", "revolute", "c", "d", '<mimic joint="j2"/>'))
    message = r"joint 'j3' .* mimics 'j2'; mimic joints are not supported"
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot({"urdf": path})


def test_chains_with_fewer_joints_than_the_task():
    """A chain with fewer joints than its task has coordinates is rejected with what is allowed."""
    with pytest.raises(InvalidRobotSpec, match=r"chain turret → tool: shoulder, elbow\): 2 joints, "
                                               r"fewer than any task has coordinates; allowed: position \(3 or more"):
        make_robot({"urdf": ELBOW_URDF, "base": "turret", "tip": "tool"})
    message = r"task pose has 6 coordinates but the chain has 3 joints"
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot({"urdf": ELBOW_URDF, "tip": "tool", "task": "pose"})
    with pytest.raises(InvalidRobotSpec, match=r"task must be one of position, pose, got 'twist'"):
        make_robot({"urdf": ELBOW_URDF, "tip": "tool", "task": "twist"})


@pytest.mark.parametrize(("joints", "message"), [
    (joint("j1", "revolute", "a", "b", '<limit lower="1" upper="0" velocity="1"/>'),
     r"joint 'j1' <limit>: lower 1.0 > upper 0.0"),
    (joint("j1", "revolute", "a", "b", '<limit lower="x" velocity="1"/>'),
     r"joint 'j1' <limit>: lower='x' is not a number"),
    (joint("j1", "revolute", "a", "b", '<limit velocity="-1"/>'),
     r"velocity must be ≥ 0, got -1.0"),
    (joint("j1", "revolute", "a", "b", '<origin xyz="0 0"/>'),
     r"joint 'j1' <origin>: xyz='0 0' must be 3 finite numbers"),
    (joint("j1", "revolute", "a", "b", '<axis xyz="0 0 0"/>'),
     r"joint 'j1'.*axis must be non-zero"),
    (joint("j1", "revolute", "a", "zz"), r"<child link='zz'> is not a link of the file"),
    (joint("j1", "revolute", "a", "b") + joint("j2", "revolute", "a", "b"),
     r"link 'b' is the child of two joints \('j1', 'j2'\)"),
    (joint("j1", "revolute", "a", "b") + joint("j1", "revolute", "b", "c"),
     r"joint 'j1' is defined twice"),
    (joint("j1", "revolute", "a", "b") + joint("j2", "revolute", "c", "d")
     + joint("j3", "revolute", "d", "c"), r"the joints form a cycle"),
    (joint("j1", "revolute", "a", "b"), r"one tree with one root, found roots: a, c, d"),
])
def test_malformed_kinematics(tmp_path, joints, message):
    """Bad limits, origins, axes, links and non-tree structures are rejected by joint name."""
    with pytest.raises(InvalidRobotSpec, match=message):
        make_robot({"urdf": write_urdf(tmp_path, joints), "tip": "b"})


def test_a_5000_link_urdf_is_checked_in_linear_time(tmp_path):
    """A 5,000-link chain (fixed joints) and the same with a cycle: parsed or refused in well
    under a second each (the link and cycle checks were quadratic: 37–72 s)."""
    import time

    from feasplan.robots.urdf import parse_urdf

    n = 5000
    links = "".join(f'<link name="l{i}"/>' for i in range(n))
    joints = "".join(f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>'
                     for i in range(n - 1))
    (tmp_path / "long.urdf").write_text(f'<robot name="long">{links}{joints}</robot>')
    t0 = time.perf_counter()
    model = parse_urdf(tmp_path / "long.urdf")
    assert len(model.links) == n and time.perf_counter() - t0 < 1.0
    # l0 → … → l4999 plus l4999 → l2500 would give l2500 two parents; a cycle off the root instead:
    cyc = "".join(f'<joint name="c{i}" type="fixed"><parent link="m{i}"/><child link="m{(i + 1) % 3}"/></joint>'
                  for i in range(3))
    (tmp_path / "cycle.urdf").write_text(f'<robot name="c">{links}<link name="m0"/><link name="m1"/>'
                                         f'<link name="m2"/>{joints}{cyc}</robot>')
    t0 = time.perf_counter()
    with pytest.raises(InvalidRobotSpec, match="the joints form a cycle through 'm0'"):
        parse_urdf(tmp_path / "cycle.urdf")
    assert time.perf_counter() - t0 < 1.0
