"""Paths ∘ time laws: the chain rule, reversal and the tabulated (toppra) time law."""

from __future__ import annotations

import numpy as np
import pytest

from feasplan import InvalidFormula, InvalidInput
from feasplan.trajectory.bezier import BezierPath
from feasplan.trajectory.paths import SplinePath
from feasplan.trajectory.reference import Trajectory, formula_trajectory
from feasplan.trajectory.time_laws import IdentityTime, ReversedLaw, TabulatedTime


def test_formula_trajectory_derivatives():
    """ξ̇ and ξ̈ of a formula trajectory equal the hand derivatives."""
    tr = formula_trajectory(["2 - t^2", "sin(3*t)"], 1.0)
    r = tr.sample(0.4)
    np.testing.assert_allclose(r.x, [2 - 0.16, np.sin(1.2)])
    np.testing.assert_allclose(r.xd, [-0.8, 3 * np.cos(1.2)])
    np.testing.assert_allclose(r.xdd, [-2.0, -9 * np.sin(1.2)])


def test_chain_rule_with_tabulated_time_law():
    """ξ(t) = P(s(t)): sampled ξ̇, ξ̈ agree with finite differences of ξ(t) inside segments."""
    path = BezierPath(np.random.default_rng(0).normal(size=(6, 2)))
    t = np.array([0.0, 0.3, 0.5, 1.1])
    sd = np.array([0.0, 1.2, 1.5, 0.0])
    dt = np.diff(t)
    s = np.concatenate([[0.0], np.cumsum(dt * (sd[1:] + sd[:-1]) / 2)])
    law = TabulatedTime(t, s / s[-1], sd / s[-1])
    tr = Trajectory(path, law)
    for ti in (0.1, 0.4, 0.8):
        h = 1e-5
        r = tr.sample(ti)
        np.testing.assert_allclose(r.xd, (tr(ti + h) - tr(ti - h)) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(r.xdd, (tr(ti + h) - 2 * tr(ti) + tr(ti - h)) / h**2, atol=1e-3)
    assert law.evaluate(1.1)[0] == pytest.approx(1.0)
    assert law.evaluate(5.0) == law.evaluate(1.1)  # clamped, no extrapolation
    np.testing.assert_allclose(law.breakpoints(), t)


def test_reversal():
    """A reversed time law runs the path backwards with ṡ → −ṡ; breakpoints mirror."""
    law = TabulatedTime(np.array([0.0, 1.0, 3.0]), np.array([0.0, 0.25, 1.0]),
                        np.array([0.0, 0.5, 0.25]))
    rev = ReversedLaw(law)
    for t in (0.0, 0.7, 2.5, 3.0):
        s, sd, sdd = law.evaluate(3.0 - t)
        assert rev.evaluate(t) == (s, -sd, sdd)
    np.testing.assert_allclose(rev.breakpoints(), [0.0, 2.0, 3.0])
    tr = formula_trajectory(["t^2", "t"], 2.0).reversed()
    np.testing.assert_allclose(tr(0.0), [4.0, 2.0])
    np.testing.assert_allclose(tr.sample(0.5).xd, [-3.0, -1.0])


def test_spline_path_interpolates_with_derivatives():
    """A quintic spline through samples of a smooth curve reproduces it and its derivatives."""
    s = np.linspace(0, 1, 60)
    x = np.c_[np.sin(s), s**3]
    sp = SplinePath(s, x)
    xs, d1, d2 = sp.evaluate(0.37)
    np.testing.assert_allclose(xs, [np.sin(0.37), 0.37**3], atol=1e-10)
    np.testing.assert_allclose(d1, [np.cos(0.37), 3 * 0.37**2], atol=1e-8)
    np.testing.assert_allclose(d2, [-np.sin(0.37), 6 * 0.37], atol=1e-6)
    with pytest.raises(InvalidInput):
        SplinePath(s[::-1], x)


@pytest.mark.parametrize("bad", [["2 - t^2"] * 0, "2 - t^2", [None, "0"]])
def test_bad_formulas_rejected(bad):
    with pytest.raises((InvalidInput, InvalidFormula)):
        formula_trajectory(bad, 1.0)


def test_bad_duration():
    with pytest.raises(InvalidInput, match="duration"):
        formula_trajectory(["t", "0"], -1.0)
    assert IdentityTime(2.0).evaluate(3.0) == (2.0, 1.0, 0.0)
