"""Twists in the base frame: ``(v, ω)`` as the rate of the task coordinates ``(p, φ)``.

The chart ``φ(R0ᵀR)`` of a pose task (:mod:`feasplan.robots.orientation`) changes at
``φ̇ = ∂φ/∂R : Ṙ`` with ``Ṙ = [ω]×R`` for an angular velocity ``ω`` in the base frame;
casadi's AD gives it (``jtimes``), built once per robot chart.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..robots.orientation import orientation_chart
from ..robots.robot import Robot

__all__ = ["chart_rate"]


def _rate_function(robot: Robot) -> ca.Function | None:
    """``(R (3, 3), ω (3,)) → φ̇ (3,)`` for ``robot``'s chart, kept on the robot; ``None`` for
    tasks without an orientation chart (there the two frames are the same)."""
    if "_chart_rate" not in robot.__dict__:
        function = None
        if robot.tip is not None and robot.chart is not None and robot.n_task == 6:
            R = ca.SX.sym("R", 3, 3)
            omega = ca.SX.sym("omega", 3)
            phi = orientation_chart(R, robot.chart_centre, robot.chart)
            dR = ca.mtimes(ca.skew(omega), R)  # Ṙ = [ω]× R, ω in the base frame
            function = ca.Function("chart_rate", [R, omega], [ca.jtimes(phi, ca.vec(R), ca.vec(dR))])
        robot.__dict__["_chart_rate"] = function
    return robot.__dict__["_chart_rate"]


def chart_rate(robot: Robot, q: np.ndarray, twist: np.ndarray) -> np.ndarray:
    """A base-frame twist ``(v [m/s], ω [rad/s])`` at ``q`` as the chart rate ``(v, φ̇)``
    (unchanged for a task without an orientation chart)."""
    rate = _rate_function(robot)
    if rate is None:
        return twist
    _, R = robot.tip(q)
    phi_dot = np.asarray(rate(R, twist[3:]), float).ravel()
    return np.concatenate([twist[:3], phi_dot])
