"""FastCall gives exactly what casadi's own call gives, dense or sparse."""

import casadi as ca
import numpy as np
import pytest

from feasplan.robots import make_robot
from feasplan.util.fastcall import FastCall


def test_fastcall_matches_casadi():
    x = ca.SX.sym("x", 3)
    f = ca.Function("f", [x], [ca.vertcat(x[0] * x[1], 0, ca.sin(x[2])),
                               ca.jacobian(ca.vertcat(x[0] * x[1], x[2] ** 2), x)])
    fast = FastCall(f)
    v = np.array([0.3, -1.2, 0.7])
    for got, ref in zip(fast(v), f(v)):
        np.testing.assert_array_equal(got, ref.full())


def test_robot_fast_jacobian_matches():
    for spec in ("planar2r", "ur5", "puma560", "elbow3"):
        robot = make_robot(spec)
        q = np.random.default_rng(1).normal(size=robot.n_joints)
        np.testing.assert_allclose(robot.jacobian_unchecked(q), robot.jacobian(q), atol=0)
        x, jac = robot.fk_jacobian_unchecked(q)
        np.testing.assert_allclose(x, robot.fk(q), atol=0)
        np.testing.assert_allclose(jac, robot.jacobian(q), atol=0)
        jac_d, det, sq = robot.jacobian_det_unchecked(q)
        np.testing.assert_allclose(jac_d, robot.jacobian(q), atol=0)
        assert det == pytest.approx(np.linalg.det(jac_d), rel=1e-9, abs=1e-15)
        assert sq == pytest.approx(np.sum(jac_d**2), rel=1e-12)
