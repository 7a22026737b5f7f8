r"""The servo's verdict on a command at a singular configuration (Section 3, online).

At a numerically singular ``q`` the command ``ẋ_c`` is judged with ``ẋ = ẋ_ref,k`` (projected on
``Im J0``) and ``ẍ = (ẋ_c − ẋ_ref,k)/dt``, the cycle's acceleration at full scale:

- from rest, a command with a lost part: Proposition 3.1's sign test (Proposition 3.2 at
  ``a = 0``), or at rank ``≤ n − 2`` the witnesses and certificates of the vector form;
- from rest, a command in ``Im J0``: the line ``x0 + dσ``, judged by its velocity ``d``; a
  line that stays on the set (``a = ẋᵀB = C = 0``, the cubic vanishing) is feasible;
- in motion: ``(ẋ, ẍ)`` as they are.

An infeasible lost part ``U0U0ᵀẋ_c`` is dropped; if the rest is infeasible too, all of it
(docs/method.md §13).
"""

from __future__ import annotations

import numpy as np

from ..analysis.cache import analyze_in_chart_cached
from ..analysis.corank import ReachKind, lost_directions
from ..analysis.singularity import VELOCITY_RTOL, Singularity
from ..analysis.third_order import moves_along_singular_set
from ..reasons import Reason, Why
from ..robots.robot import Robot

__all__ = ["SetVerdict"]


class SetVerdict:
    """Section 3's verdicts for one servo, its last one kept (the analyses are the robot's,
    :func:`~feasplan.analysis.cache.analyze_in_chart_cached`).

    Args:
        robot: the servo's robot (its chart).
        dt: the control period [s].
    """

    def __init__(self, robot: Robot, dt: float) -> None:
        self.robot, self.dt = robot, float(dt)
        self._last: tuple[tuple[bytes, bytes, bytes], tuple[np.ndarray, np.ndarray, Why | None]] | None = None

    def feasible_part(self, q: np.ndarray, xd_ref: np.ndarray,
                      twist: np.ndarray) -> tuple[np.ndarray, np.ndarray, Why | None]:
        """The command with what is infeasible at the singular ``q`` removed: ``(followed,
        dropped, why)`` (the module docstring); judged once per ``(q, ẋ_ref, ẋ_c)``."""
        key = (q.tobytes(), xd_ref.tobytes(), twist.tobytes())
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        s = analyze_in_chart_cached(self.robot, q)
        U0 = s.U[:, s.rank:s.x.shape[0]]
        target, why = twist, None
        if U0.shape[1]:
            xd = xd_ref - U0 @ (U0.T @ xd_ref)
            lost = U0 @ (U0.T @ twist)
            why = self._judge(s, xd, twist, lost)
            if why is not None:
                target = twist - lost
                if self._judge(s, xd, target, np.zeros_like(lost)) is not None:
                    target = np.zeros_like(twist)
        result = (target, twist - target, why)
        self._last = (key, result)
        return result

    def _judge(self, s: Singularity, xd: np.ndarray, target: np.ndarray, lost: np.ndarray) -> Why | None:
        """Why the reference from ``ẋ_ref = xd`` towards ``target`` is infeasible at ``s``, or ``None``."""
        size = max(float(np.linalg.norm(target)), 1.0)
        if float(np.linalg.norm(xd)) <= VELOCITY_RTOL * size and float(np.linalg.norm(lost)) <= VELOCITY_RTOL * size:
            norm = float(np.linalg.norm(target))
            if norm == 0.0:
                return None
            xd_j, xdd_j = target / norm, np.zeros_like(target)  # the line x0 + dσ
        else:
            xd_j, xdd_j = xd, (target - xd) / self.dt
        if s.vector_form:
            reach = lost_directions(s).check(xd_j, xdd_j)
            return None if reach.kind is ReachKind.FEASIBLE else reach.why
        verdict = s.check(xd_j, xdd_j)
        if verdict.feasible:
            return None
        if verdict.reason is Reason.THIRD_ORDER_DECIDES and moves_along_singular_set(s, xd_j):
            return None  # a = ẋᵀB = C = 0 and the cubic vanishes: the motion stays on the set (z = 0)
        return verdict.why
