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
