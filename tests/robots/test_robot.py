"""The Robot type and robot specs."""

from __future__ import annotations

import numpy as np
import pytest
from factories import fd_jacobian, planar2r_fk_numpy

from feasplan import InvalidInput, InvalidRobotSpec, make_robot
from feasplan.robots import parse_robot_spec


def test_planar2r_fk_and_jacobian():
    """f against numpy, J against finite differences, shapes."""
    robot = make_robot("planar2r:l1=1,l2=0.6")
    rng = np.random.default_rng(2)
    for q in rng.uniform(-3, 3, size=(10, 2)):
        np.testing.assert_allclose(robot.fk(q), planar2r_fk_numpy(q, 1, 0.6), atol=1e-14)
        np.testing.assert_allclose(robot.jacobian(q), fd_jacobian(robot.fk, q), atol=1e-8)
        assert robot.jacobian_derivative(q).shape == (2, 2, 2)
    qs = rng.uniform(-3, 3, size=(7, 2))
    np.testing.assert_allclose(robot.fk_many(qs), [planar2r_fk_numpy(q, 1, 0.6) for q in qs])
    assert robot.n_joints == 2 and robot.joint_names == ("q1", "q2")


@pytest.mark.parametrize("spec,params", [
    ("planar2r", {"l1": 1.0, "l2": 1.0}),
    ("planar2r:l1=2,l2=0.6", {"l1": 2.0, "l2": 0.6}),
    ({"model": "planar2r", "l2": 0.5}, {"l1": 1.0, "l2": 0.5}),
])
def test_specs(spec, params):
    """String, colon and mapping specs build the same model."""
    assert make_robot(spec).params == params


@pytest.mark.parametrize("spec,words", [
    ("planar2x", ["unknown robot model", "planar2r"]),
    ("planar2r:l3=1", ["unknown parameter 'l3'", "l1, l2"]),
    ("planar2r:l1=-1", ["positive length", "-1"]),
    ("planar2r:l1=nan", ["finite"]),
    ("planar2r:l1=inf", ["finite"]),
    ("planar2r:l1=abc", ["must be a number"]),
    ("planar2r:l1", ["key=value"]),
    ({"l1": 1}, ["'model'"]),
    (42, ["robot must be"]),
])
def test_bad_specs(spec, words):
    """Bad specs raise InvalidRobotSpec saying what is allowed."""
    with pytest.raises(InvalidRobotSpec) as err:
        make_robot(spec)
    for w in words:
        assert w in str(err.value)


@pytest.mark.parametrize("q", [3.0, [0.0], [0, 0, 0], [[0, 0]], [np.nan, 0], "0,0"])
def test_bad_configurations(q):
    """casadi would broadcast a scalar silently; feasplan refuses wrong shapes."""
    with pytest.raises(InvalidInput):
        make_robot("planar2r").fk(q)


def test_parse_spec():
    assert parse_robot_spec("planar2r: l1 = 2 , l2=0.5") == ("planar2r", {"l1": 2.0, "l2": 0.5})


def test_robots_are_built_once_per_spec_and_centred_once_per_q(tmp_path):
    """make_robot returns the robot it built for the same spec (the model and its parameters,
    in any order), a new one for another spec or an edited URDF; centred_at returns the robot
    it centred at the same q."""
    import importlib
    import shutil

    from paths import ROBOT_DATA

    from feasplan import make_robot

    cat = importlib.import_module("feasplan.robots.catalog")  # (feasplan.robots.catalog is also a function)

    a = make_robot({"model": "planar2r", "l1": 1.0, "l2": 0.6})
    assert make_robot({"l2": 0.6, "model": "planar2r", "l1": 1.0}) is a
    assert make_robot({"model": "planar2r", "l1": 1.0, "l2": 0.7}) is not a
    ur5 = make_robot("ur5")
    q = ur5.named_configurations["elbow"]
    assert ur5.centred_at(q) is ur5.centred_at(q.copy())
    assert ur5.centred_at(q + 0.1) is not ur5.centred_at(q)
    np.testing.assert_allclose(ur5.centred_at(q).chart_centre, ur5.tip_pose(q)[1], atol=1e-15)
    urdf = tmp_path / "arm.urdf"
    shutil.copy(ROBOT_DATA / "panda.urdf", urdf)
    first = make_robot({"urdf": str(urdf), "task": "pose"})
    assert make_robot({"urdf": str(urdf), "task": "pose"}) is first
    text = urdf.read_text().replace('velocity="2.175"', 'velocity="1.0"', 1)
    urdf.write_text(text)
    import os

    os.utime(urdf, ns=(os.stat(urdf).st_atime_ns, os.stat(urdf).st_mtime_ns + 1_000_000))
    again = make_robot({"urdf": str(urdf), "task": "pose"})
    assert again is not first and again.limits.velocity[0] == 1.0
    assert len(cat._BUILT) <= cat.ROBOT_CACHE_SIZE
