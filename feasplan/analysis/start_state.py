r"""Where an exit starts: exactly singular, near a singularity, or regular.

A robot's encoders never read an exactly singular configuration: a UR5 "at" its wrist
singularity reads ``q5 = 0.001`` and has ``κ = σ₁/σₙ ≈ 6600`` — regular in exact
arithmetic, but so close that resolved-rate control (``J⁻¹ẋ``) asks for huge joint speeds
along ``v_n`` for any task velocity with a component along ``u_n``. :func:`classify_start`
looks at the measured ``q``:

- **singular** — ``σ_n ≤ RANK_RTOL·σ₁``: the paper's setting, planned as before.
- **near-singular** — regular, but a singular configuration ``q*`` lies within
  :data:`NEAR_SINGULAR_DISTANCE` of ``q`` (found by Newton's method on the signed
  ``σ_n``, :func:`nearest_singular`). The plan starts at the measured ``q`` itself — the
  lift integrates ``dq/dσ = J(q)⁻¹ξ'(σ)`` from ``q``, exactly — while the task path is
  shaped by the analysis of ``q*`` (its ``u_n`` and ``a``: a line with a component along
  ``u_n`` leaves with zero path velocity, as from ``q*`` itself), so that the joint
  speeds stay those of the singular plan instead of growing as ``1/σ_n``. Only the
  branch on the side of the singular set where ``q`` lies can be followed. Where ``a = 0``
  at ``q*`` there is no side to shape for: the line is planned as from a regular start.
- **regular** — farther away: a plain line from ``q``.

Nothing moves the robot to ``q*``: the measured start is where the plan starts, and the
result reports how far from singular it was (``σ_n/σ₁``, ``κ``, ``‖q − q*‖``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import Enum

import numpy as np

from ..robots.robot import Robot
from .cases import Case
from .singularity import Singularity, analyze_in_chart
from .svd import FOUND_SINGULAR_RTOL, NEWTON_SIGMA_RTOL, sigma_n_gradient, sigma_ratio, signed_sigma_n

__all__ = ["StartKind", "StartState", "classify_start", "nearest_singular", "NEAR_SINGULAR_DISTANCE", "NEWTON_STEPS"]

NEAR_SINGULAR_DISTANCE = 0.05
"""A singular configuration within this joint distance [rad] (2-norm) of the measured start
makes the start *near-singular* (0.05 rad ≈ 3°: encoder noise and "parked at" poses)."""

NEWTON_STEPS = 30
"""Most Newton steps on ``σ_n(q) = 0`` in :func:`nearest_singular`."""


class StartKind(str, Enum):
    """Where an exit starts (string-valued: ``"near_singular"`` in JSON)."""

    SINGULAR = "singular"
    NEAR_SINGULAR = "near_singular"
    REGULAR = "regular"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class StartState:
    """The measured start of an exit and what is near it.

    Attributes:
        kind: the :class:`StartKind`.
        q: the measured configuration, shape ``(n,)`` [rad].
        sigma_ratio: ``σ_n/σ₁`` of the task Jacobian at ``q``.
        nearest: the nearest singular configuration ``q*`` found (``None`` for a regular
            start with none within :data:`NEAR_SINGULAR_DISTANCE`; ``q`` itself when singular).
        distance: ``‖q − q*‖`` [rad] (0 when singular; ``nan`` when none was found).
        analysis: the analysis that shapes the plan: at ``q`` (singular or regular), or the
            analysis of ``q*`` moved to start at ``q`` (near-singular: its ``q`` and ``x`` are
            the measured ones, its directions and ``a`` those of ``q*``).
    """

    kind: StartKind
    q: np.ndarray
    sigma_ratio: float
    nearest: np.ndarray | None
    distance: float
    analysis: Singularity

    @property
    def condition_number(self) -> float:
        """``κ = σ₁/σ_n`` of the task Jacobian at the measured start (``inf`` if singular)."""
        return float("inf") if self.sigma_ratio == 0 else 1.0 / self.sigma_ratio

    @property
    def side(self) -> float:
        """The sign of the signed ``σ_n`` at the measured start (near-singular), else 0."""
        if self.kind is not StartKind.NEAR_SINGULAR or not self.analysis.is_singular:
            return 0.0
        s = self.analysis
        return float(np.sign(signed_sigma_n(s.robot.jacobian(self.q), s.sign_reference)))

    def describe(self) -> str:
        """One phrase for messages and reports."""
        if self.kind is StartKind.SINGULAR:
            return "singular start"
        if self.kind is StartKind.NEAR_SINGULAR:
            return (f"near-singular start (σ_n/σ₁ = {self.sigma_ratio:.2g}, κ = {self.condition_number:.3g}; "
                    f"the nearest singular configuration is {self.distance:.3g} rad away)")
        return f"regular start (κ = {self.condition_number:.3g})"

    def to_dict(self) -> dict[str, object]:
        """JSON-ready figures."""
        return {"kind": self.kind.value, "q": self.q.tolist(), "sigma_ratio": self.sigma_ratio,
                "condition_number": self.condition_number,
                "nearest_singular": None if self.nearest is None else self.nearest.tolist(),
                "distance": self.distance}


def nearest_singular(robot: Robot, q: object, max_distance: float = NEAR_SINGULAR_DISTANCE) -> np.ndarray | None:
    """A singular configuration near ``q`` by Newton's method on ``σ_n(q) = 0``.

    The step is the minimum-norm one, ``δ = −σ_n ∇σ_n/‖∇σ_n‖²`` with ``∇σ_n = u_nᵀ(∂J/∂q)v_n``
    (the derivative of a simple singular value), so the iterates move along the gradient
    to the closest point of the singular set to first order. Returns ``None`` when none is
    found within ``max_distance`` [rad] of ``q``.
    """
    q0 = robot.check_q(q)
    x = q0.copy()
    for _ in range(NEWTON_STEPS):
        _, jac, djac = robot.kinematics(x)
        U, s, Vt = np.linalg.svd(jac)
        if s[-1] <= NEWTON_SIGMA_RTOL * max(s[0], 1e-300):
            break
        grad = sigma_n_gradient(djac, U[:, -1], Vt[s.size - 1])  # v paired with σ_min
        norm2 = float(grad @ grad)
        if norm2 == 0 or not np.isfinite(norm2):
            return None
        x = x - s[-1] * grad / norm2
        if np.linalg.norm(x - q0) > max_distance:
            return None
    if sigma_ratio(robot.jacobian(x)) > FOUND_SINGULAR_RTOL or np.linalg.norm(x - q0) > max_distance:
        return None
    return x


def classify_start(robot: Robot, q: object) -> StartState:
    """The :class:`StartState` of an exit from the measured configuration ``q`` (the robot's
    chart centred wherever the caller centred it)."""
    q = robot.check_q(q)
    s = analyze_in_chart(robot, q)
    ratio = float(s.singular_values[-1] / s.singular_values[0]) if s.singular_values[0] > 0 else 0.0
    if s.is_singular:
        return StartState(StartKind.SINGULAR, q, ratio, q.copy(), 0.0, s)
    near = nearest_singular(robot, q)
    if near is None:
        return StartState(StartKind.REGULAR, q, ratio, None, float("nan"), s)
    distance = float(np.linalg.norm(q - near))
    if s.redundant:  # the vector form plans from q itself: nothing to shape
        return StartState(StartKind.NEAR_SINGULAR, q, ratio, near, distance, s)
    s_near = analyze_in_chart(robot, near, assume_rank=robot.n_joints - 1)
    if s_near.case is not Case.A_NONZERO:  # a = 0 there: no side to shape for; a plain line from q
        return StartState(StartKind.NEAR_SINGULAR, q, ratio, near, distance, s)
    shaped = replace(s_near, q=q.copy(), x=robot.fk(q))
    return StartState(StartKind.NEAR_SINGULAR, q, ratio, near, distance, shaped)
