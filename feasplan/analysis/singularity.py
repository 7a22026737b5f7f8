r"""Section 3 of Chevallereau & Rabah: what can move a robot out of a singularity.

At a configuration ``q0`` with SVD ``J0 = U Σ Vᵀ`` (σ₁ ≥ … ≥ σₙ) the analysis finds the
numerical rank, the *degenerate* task directions ``u`` (columns of ``U`` for the zero
singular values) and the joint *null* directions ``v``. For rank ``n − 1`` it computes the
coefficients of eq. 7,

.. math::

    \ddot y_n(0) = a z^2 + (\dot x^T B) z + \dot x^T C \dot x,\qquad
    a = v_n^T \partial L\, v_n,\quad B = J_0^{+T}(\partial L + \partial L^T) v_n,\quad
    C = J_0^{+T} \partial L\, J_0^+,

with ``∂L[i, j] = u_nᵀ ∂J[:, j]/∂q_i`` (from casadi's automatic differentiation), and
the case of Propositions 3.1/3.2.

Sign conventions. Singular vectors are defined up to a common sign; feasplan makes them
canonical by making the entry of largest magnitude of each ``v_i`` positive (ties: the
first) and flipping ``u_i`` with it. Every verdict is invariant under ``u_n → −u_n``;
reported quantities such as ``sign(a)·u_n`` are sign-free. The *branch* ``+1`` is the
larger root ``z`` of eq. 7 in the canonical ``v_n`` (``z = +√(ÿ_n/a)`` from rest); on it
``σ̇_n(0) = (2az + ẋᵀB)/2`` has the sign of ``a``.

Tolerances (relative, so the analysis is unit-free):

- :data:`RANK_RTOL`: ``σ_i ≤ RANK_RTOL · σ₁`` counts as zero.
- :data:`COEFF_RTOL`: ``|a| ≤ COEFF_RTOL · ‖∂J/∂q‖`` counts as ``a = 0``; ``ẋᵀB`` and
  ``ẋᵀCẋ`` are compared with the same relative tolerance against their natural scale.
- :data:`VELOCITY_RTOL`: ``|u_nᵀ ẋ| ≤ VELOCITY_RTOL · max(‖ẋ‖, 1)`` counts as ``ẋ ∈ Im J0``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInput
from ..reasons import Reason, Why
from ..robots.robot import Robot
from ..util.arrays import as_vector, fmt_vec
from .cases import Case
from .svd import NEAR_SINGULAR_RTOL, RANK_RTOL, canonical_svd, sigma_n_gradient

__all__ = ["COEFF_RTOL", "VELOCITY_RTOL", "BOUND_RTOL", "Singularity", "Feasibility", "analyze", "analyze_in_chart"]

SIDE_DOMINANCE = 0.9
"""A side of the singular set is named by one joint (``"q3 > 0"``) when that joint carries
at least this fraction of the set's normal (:meth:`Singularity.side_words`)."""


COEFF_RTOL = 1e-9
"""Relative tolerance under which ``a`` (and ``ẋᵀB``, ``C``) count as zero."""

VELOCITY_RTOL = 1e-9
"""Relative tolerance for ``u_nᵀẋ(0) = 0`` (velocity in the image of ``J0``)."""

BOUND_RTOL = 1e-9
"""Relative tolerance for ``ÿ_n(0)`` sitting exactly on the bound ``ÿ*`` (double root)."""


@dataclass(frozen=True)
class Feasibility:
    """The verdict on a requested initial velocity and acceleration at a singularity.

    Attributes:
        feasible: whether the request can be followed with finite joint velocities and
            Theorem 4.1 applies (``σ̇_n(0) ≠ 0``).
        why: the :class:`~feasplan.reasons.Why` of the verdict (:attr:`reason`, :attr:`message`).
        ydd_n: requested ``ÿ_n(0) = u_nᵀẍ(0)`` [task units/s²] (``nan`` if regular).
        bound: ``ÿ*`` of Proposition 3.1 (``nan`` where it does not apply).
        side: ``">="`` or ``"<="``: the side of ``ÿ*`` that is feasible, or ``""``.
        roots: the roots ``z`` of eq. 7 by branch (``{+1: z₊, −1: z₋}``; one entry for the
            linear case, none if infeasible).
        joint_velocities: ``w(0) = J0⁺ẋ(0) + z v_n`` by branch, each shape ``(n,)`` [rad/s].
    """

    feasible: bool
    why: Why
    ydd_n: float = float("nan")
    bound: float = float("nan")
    side: str = ""
    roots: dict[int, float] = field(default_factory=dict)
    joint_velocities: dict[int, np.ndarray] = field(default_factory=dict)

    @property
    def reason(self) -> Reason:
        """The code of the verdict."""
        return self.why.reason

    @property
    def message(self) -> str:
        """The verdict in one sentence, in the paper's terms."""
        return self.why.message


@dataclass(frozen=True)
class Singularity:
    """The SVD analysis of ``J(q)`` (Section 3 of the paper).

    Attributes:
        robot: the robot.
        q: the configuration, shape ``(n,)``.
        x: its task coordinates ``f(q)``, shape ``(m,)``.
        jacobian: ``J(q)``, shape ``(m, n)``.
        U: left singular vectors (columns), shape ``(m, m)``, canonical signs.
        singular_values: ``σ₁ ≥ … ≥ σₙ``, shape ``(n,)``.
        V: right singular vectors (columns), shape ``(n, n)``.
        tolerance: the absolute rank tolerance ``RANK_RTOL·σ₁``.
        rank: the numerical rank.
        case: the :class:`Case`.
        dL: ``∂L`` for each degenerate direction, shape ``(k, n, n)`` (k = n − rank).
        a: ``a`` for each degenerate direction, shape ``(k,)``.
        B: ``B`` of eq. 7 for ``u_n`` (rank n − 1), shape ``(m,)``; else ``None``.
        C: ``C`` of eq. 7 for ``u_n``, shape ``(m, m)``; else ``None``.
        pinv: ``J0⁺`` (rank-truncated), shape ``(n, m)``.
        a_tolerance: absolute tolerance under which ``a`` counts as zero.
    """

    robot: Robot
    q: np.ndarray
    x: np.ndarray
    jacobian: np.ndarray
    U: np.ndarray
    singular_values: np.ndarray
    V: np.ndarray
    tolerance: float
    rank: int
    case: Case
    dL: np.ndarray
    a: np.ndarray
    B: np.ndarray | None
    C: np.ndarray | None
    pinv: np.ndarray
    a_tolerance: float

    # -- derived quantities --------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return self.q.shape[0]

    @property
    def is_singular(self) -> bool:
        """True when the rank is below ``m`` (``= n`` for a non-redundant arm)."""
        return self.rank < self.x.shape[0]

    @property
    def redundant(self) -> bool:
        """More joints than task coordinates (``n > m``): a kernel of ``n − rank`` even where regular."""
        return self.n > self.x.shape[0]

    @property
    def vector_form(self) -> bool:
        """The paper's eq. 7 (one lost direction, one kernel direction) does not describe this
        configuration: a redundant arm, or rank ``≤ n − 2``; plans and tracks from it use the
        vector form of :mod:`~feasplan.analysis.corank` (docs/method.md §11)."""
        return self.redundant or self.rank <= self.n - 2

    @property
    def sigma_min(self) -> float:
        """The smallest singular value σₙ."""
        return float(self.singular_values[-1])

    @property
    def degenerate_directions(self) -> np.ndarray:
        """Task directions outside ``Im J0``, shape ``(k, m)`` (rows)."""
        return self.U[:, self.rank:].T

    @property
    def null_directions(self) -> np.ndarray:
        """Joint directions spanning ``ker J0``, shape ``(k, n)`` (rows)."""
        return self.V[:, self.rank:].T

    @property
    def u_n(self) -> np.ndarray:
        """The degenerate direction ``u_n``, shape ``(m,)`` (rank n − 1 only)."""
        self._require_corank_one("u_n")
        return self.U[:, -1]

    @property
    def v_n(self) -> np.ndarray:
        """The null direction ``v_n``, shape ``(n,)`` (rank n − 1 only)."""
        self._require_corank_one("v_n")
        return self.V[:, -1]

    @property
    def feasible_acceleration_direction(self) -> np.ndarray | None:
        """``sign(a)·u_n`` for case ``a_nonzero`` (the side an exit from rest may take)."""
        if self.case is not Case.A_NONZERO:
            return None
        return float(np.sign(self.a[0])) * self.u_n

    @property
    def sign_reference(self) -> float:
        """``det U · det V`` of the canonical SVD: the factor that makes
        :func:`signed_sigma_n` near this configuration equal ``u_nᵀ J v_n`` to first order."""
        return float(np.sign(np.linalg.det(self.U) * np.linalg.det(self.V)))

    def branch_side(self, branch: int) -> float:
        """The sign of the signed ``σ_n`` just off the singularity on ``branch`` (``+1`` or
        ``−1``): ``branch·sign(a)`` for case ``a_nonzero``, else 0 (no side is implied)."""
        return float(branch * np.sign(self.a[0])) if self.case is Case.A_NONZERO else 0.0

    def side_words(self, sigma_sign: float, singular_q: np.ndarray | None = None) -> str:
        """The side of the singular set where the signed ``σ_n`` has sign ``sigma_sign``, in
        one joint's words (``"q3 > 0"``), or ``""``.

        To first order the signed ``σ_n`` near ``q`` is ``gᵀ(q' − q)`` with the normal
        ``g_k = u_nᵀ (∂J/∂q_k) v_n`` of the singular set (docs/method.md §3); when one joint
        carries at least :data:`SIDE_DOMINANCE` of ``‖g‖`` the side is that joint's side of
        its value here (the UR5 elbow: ``q3 > 0`` or ``q3 < 0``). ``singular_q`` gives that
        value instead (a near-singular start's analysis sits at the measured ``q``, the
        singular set at its nearest singular configuration).
        """
        if self.rank != self.n - 1 or sigma_sign == 0:
            return ""
        g = sigma_n_gradient(self.robot.kinematics(self.q)[2], self.U[:, -1], self.V[:, -1])
        norm = float(np.linalg.norm(g))
        j = int(np.argmax(np.abs(g)))
        if norm == 0 or abs(g[j]) < SIDE_DOMINANCE * norm:
            return ""
        above = np.sign(g[j]) * np.sign(sigma_sign) > 0
        value = float((self.q if singular_q is None else np.asarray(singular_q, float))[j])
        here = 0.0 if abs(value) < 1e-9 else value  # round-off of a zero
        return f"{self.robot.joint_names[j]} {'>' if above else '<'} {here:.4g}"

    def _require_corank_one(self, what: str) -> None:
        if self.rank != self.n - 1:
            raise InvalidInput(f"{what} is defined for rank n−1 = {self.n - 1}; this "
                               f"configuration has rank {self.rank} (case {self.case})")

    # -- eq. 7 ---------------------------------------------------------------------------
    def eq7(self, xd0: object) -> tuple[float, float, float]:
        """Coefficients ``(a, ẋᵀB, ẋᵀCẋ)`` of eq. 7 for the initial task velocity ``ẋ(0)``."""
        self._require_corank_one("eq. 7")
        xd = as_vector(xd0, self.x.shape[0], "xd0")
        return float(self.a[0]), float(xd @ self.B), float(xd @ self.C @ xd)

    def b_tolerance(self, xd: np.ndarray) -> float:
        """The absolute tolerance under which ``ẋᵀB`` counts as zero for the velocity ``ẋ``:
        ``COEFF_RTOL·‖∂J/∂q‖·‖ẋ‖/σ₁`` (the natural size of ``ẋᵀB``)."""
        return self.a_tolerance * max(float(np.linalg.norm(xd)), 1e-300) / float(self.singular_values[0])

    def eq7_roots(self, xd: np.ndarray, ydd: float) -> dict[int, float]:
        """The roots ``z`` of eq. 7, ``a z² + (ẋᵀB) z + ẋᵀCẋ = ÿ_n``, by branch: ``+1`` the larger.

        ``|a|`` above :attr:`a_tolerance`: the two roots of the quadratic (its discriminant
        taken as 0 where it is negative by round-off: the double root on the bound).
        Otherwise (``a = 0``, Proposition 3.2) eq. 7 is linear: ``z = (ÿ_n − ẋᵀCẋ)/ẋᵀB`` on
        both branches when ``|ẋᵀB|`` is above :meth:`b_tolerance`, else ``z = 0`` (eq. 7 does
        not fix ``z``; the minimum-norm ``w``). The one home of these roots: the analysis
        and the control laws' limit form both take them from here.

        Args:
            xd: ``ẋ(0)`` (or ``P'(s)``) in ``Im J0``, shape ``(m,)``.
            ydd: ``ÿ_n(0) = u_nᵀẍ(0)`` (or ``u_nᵀP''(s)``).
        """
        a, b, c = self.eq7(xd)
        y = float(ydd)
        if abs(a) > self.a_tolerance:
            sq = np.sqrt(max(b * b - 4 * a * (c - y), 0.0))
            z1, z2 = (-b + sq) / (2 * a), (-b - sq) / (2 * a)
            return {1: max(z1, z2), -1: min(z1, z2)}
        z = (y - c) / b if abs(b) > self.b_tolerance(xd) else 0.0
        return {1: z, -1: z}

    def acceleration_bound(self, xd0: object) -> tuple[float, str]:
        """The bound ``ÿ*`` of Proposition 3.1 and its feasible side for ``ẋ(0)``.

        ``ÿ* = ẋᵀCẋ − (ẋᵀB)²/(4a)``; feasible iff ``ÿ_n(0) ≥ ÿ*`` when ``a > 0`` and
        ``ÿ_n(0) ≤ ÿ*`` when ``a < 0``. Only for case ``a_nonzero``.

        Returns:
            ``(ÿ*, ">=" | "<=")`` in task units/s².
        """
        if self.case is not Case.A_NONZERO:
            raise InvalidInput(f"the bound ÿ* exists for case a_nonzero only; this is {self.case}")
        a, b, c = self.eq7(xd0)
        return c - b * b / (4 * a), (">=" if a > 0 else "<=")

    def sigma_rate(self, w0: object) -> float:
        """``σ̇_n(0) = w(0)ᵀ ∂L v_n`` for a joint velocity ``w(0)`` [1/s]."""
        w = as_vector(w0, self.n, "w0")
        return float(w @ self.dL[0] @ self.v_n)

    def check(self, xd0: object, xdd0: object) -> Feasibility:
        """Is the initial ``(ẋ(0), ẍ(0))`` of a trajectory through ``f(q0)`` feasible?

        Implements Section 3: ``ẋ(0)`` must lie in ``Im J0``; then Proposition 3.1 (``a ≠ 0``:
        the side of the bound) or 3.2 (``a = 0``). A request on the bound itself (double
        root, ``σ̇_n(0) = 0``) is reported infeasible: Theorem 4.1 needs ``σ̇_n(0) ≠ 0``.
        """
        m = self.x.shape[0]
        xd = as_vector(xd0, m, "xd0")
        xdd = as_vector(xdd0, m, "xdd0")
        if not self.is_singular:
            w = self.pinv @ xd if self.redundant else np.linalg.solve(self.jacobian, xd)
            return Feasibility(True, Why(Reason.REGULAR_START, {"sigma_min": self.sigma_min,
                                                                "tolerance": self.tolerance}),
                               roots={}, joint_velocities={1: w, -1: w})
        if self.case in (Case.RANK_DEFICIENT, Case.REDUNDANT_SINGULAR):
            return Feasibility(False, self.several_lost_directions())
        u = self.u_n
        off = float(u @ xd)
        if abs(off) > VELOCITY_RTOL * max(np.linalg.norm(xd), 1.0):
            return Feasibility(False, Why(Reason.VELOCITY_NOT_IN_IMAGE, {"xd": fmt_vec(xd), "u_n": fmt_vec(u),
                                                                         "off": off}))
        ydd = float(u @ xdd)
        a, b, c = self.eq7(xd)
        scale = self.a_tolerance / COEFF_RTOL  # ‖∂J/∂q‖: the natural size of a, B·σ₁, C·σ₁²
        if self.case is Case.A_NONZERO:
            bound, side = self.acceleration_bound(xd)
            disc = b * b - 4 * a * (c - ydd)
            ok_side = (ydd >= bound) if a > 0 else (ydd <= bound)
            feasible = fmt_vec(np.sign(a) * u)
            # double root: the discriminant vanishes relative to its own terms (unit-consistent)
            if abs(disc) <= BOUND_RTOL * (b * b + 4 * abs(a) * (abs(c) + abs(ydd))) or (
                    disc == 0.0):
                return Feasibility(False, Why(Reason.ON_THE_BOUND, {"ydd": ydd, "bound": bound,
                                                                    "feasible": feasible}), ydd, bound, side)
            if not ok_side:
                if np.linalg.norm(xd) <= VELOCITY_RTOL:
                    why = Why(Reason.FROM_REST_WRONG_SIDE, {"feasible": feasible, "ydd": ydd})
                else:
                    why = Why(Reason.WRONG_SIDE_OF_BOUND, {"ydd": ydd, "side": side, "bound": bound, "a": a,
                                                           "feasible": feasible})
                return Feasibility(False, why, ydd, bound, side)
            roots = self.eq7_roots(xd, ydd)
            return Feasibility(True, Why(Reason.TWO_BRANCHES, {"ydd": ydd, "side": side, "bound": bound}),
                               ydd, bound, side, roots, self.joint_velocities_of_roots(xd, roots))
        # a = 0 (Proposition 3.2)
        if abs(b) > self.b_tolerance(xd):
            roots = {1: self.eq7_roots(xd, ydd)[1]}
            return Feasibility(True, Why(Reason.ONE_BRANCH, {"b": b}), ydd, roots=roots,
                               joint_velocities=self.joint_velocities_of_roots(xd, roots))
        if abs(ydd - c) > COEFF_RTOL * max(scale * (1 + (np.linalg.norm(xd) / self.singular_values[0]) ** 2),
                                           abs(c)):
            if np.linalg.norm(xd) <= VELOCITY_RTOL:
                why = Why(Reason.A_ZERO_FROM_REST, {"u_n": fmt_vec(u), "ydd": ydd})
            else:
                why = Why(Reason.A_ZERO_IMPOSED, {"c": c, "ydd": ydd})
            return Feasibility(False, why, ydd)
        return Feasibility(False, Why(Reason.THIRD_ORDER_DECIDES, {"c": c}), ydd)

    def several_lost_directions(self) -> Why:
        """Why a trajectory from a configuration of rank ``≤ n − 2`` is not judged by Section 3."""
        return Why(Reason.SEVERAL_LOST_DIRECTIONS, {"rank": self.rank, "n_minus_1": self.n - 1})

    def joint_velocities_of_roots(self, xd: np.ndarray, roots: dict[int, float]) -> dict[int, np.ndarray]:
        """``w(0) = J0⁺ẋ(0) + z v_n`` for each root ``z`` of ``roots`` (by branch), ``(n,)`` [rad/s]."""
        base = self.pinv @ xd
        return {k: base + z * self.v_n for k, z in roots.items()}

    def initial_joint_velocities(self, xd0: object, ydd_n: float) -> dict[int, np.ndarray]:
        """``w(0) = J0⁺ẋ(0) + z v_n`` for each root ``z`` of eq. 7 giving ``ÿ_n(0) = ydd_n``.

        Returns ``{branch: w0}`` with ``w0`` shape ``(n,)`` [rad/s]; empty where no real root.
        """
        verdict = self.check(xd0, float(ydd_n) * self.u_n)  # only u_nᵀẍ(0) enters eq. 7
        return verdict.joint_velocities if verdict.feasible else {}

    # -- reports -------------------------------------------------------------------------
    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary (the keys of ``feasplan analyze --json``)."""
        fad = self.feasible_acceleration_direction
        corank1 = self.rank == self.n - 1
        return {
            "robot": self.robot.name,
            "robot_params": dict(self.robot.params),
            "joint_names": list(self.robot.joint_names),
            "task_names": list(self.robot.task_names),
            "q": self.q.tolist(),
            "x": self.x.tolist(),
            "singular_values": self.singular_values.tolist(),
            "rank": int(self.rank),
            "tolerance": float(self.tolerance),
            "case": self.case.value,
            "case_meaning": self.case.meaning,
            "degenerate_directions": self.degenerate_directions.tolist(),
            "null_directions": self.null_directions.tolist(),
            "a": self.a.tolist(),
            "B": self.B.tolist() if corank1 and self.B is not None else None,
            "C": self.C.tolist() if corank1 and self.C is not None else None,
            "feasible_acceleration_direction": None if fad is None else fad.tolist(),
        }

    def summary(self, extra: Sequence[tuple[str, str]] = ()) -> str:
        """A readable multi-line table (``extra`` rows appended, e.g. the self-motion)."""
        rows = [
            ("robot", repr(self.robot)),
            ("joints (q, v)", ", ".join(self.robot.joint_names)),
            ("task coordinates (x, u)", ", ".join(self.robot.task_names)),
            ("q", fmt_vec(self.q, 6)),
            ("x = f(q)", fmt_vec(self.x, 6)),
            ("singular values", fmt_vec(self.singular_values, 6)),
            ("rank (tolerance)", f"{self.rank} of {self.n} (σ ≤ {self.tolerance:.3g} counts as 0)"),
            ("case", f"{self.case}: {self.case.meaning}"),
        ]
        s = self.singular_values
        if not self.is_singular and s[-1] < NEAR_SINGULAR_RTOL * s[0]:
            rows[-1] = ("case", f"near-singular: κ = {s[0] / s[-1]:.3g} (σ_min/σ₁ = {s[-1] / s[0]:.3g} < "
                                f"{NEAR_SINGULAR_RTOL:g}): J is invertible, but J⁻¹ẋ needs up to κ times the "
                                "joint speed a regular arm needs")
        for i, (u, v) in enumerate(zip(self.degenerate_directions, self.null_directions)):
            tag = "" if self.rank == self.n - 1 else f" #{i + 1}"
            rows.append((f"degenerate direction u{tag}", fmt_vec(u, 6)))
            rows.append((f"null direction v{tag}", fmt_vec(v, 6)))
            rows.append((f"a{tag}", f"{self.a[i]:.6g}"))
        if self.rank == self.n - 1:
            rows.append(("B", fmt_vec(self.B, 6)))
            rows.append(("C", np.array2string(self.C, precision=5, suppress_small=True).replace("\n", "")))
        fad = self.feasible_acceleration_direction
        if fad is not None:
            rows.append(("feasible acceleration", f"sign(a)·u_n = {fmt_vec(fad, 6)} (exit from rest)"))
        rows += list(extra)
        width = max(len(k) for k, _ in rows)
        return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def analyze(robot: Robot, q: object) -> Singularity:
    """Analyse configuration ``q`` of ``robot`` (Section 3), in the convention of the planner
    and the ``feasplan analyze`` command: a robot with an orientation chart is centred at
    ``q`` first (``robot.centred_at(q)``), so ``u_n``, ``a``, ``B`` and ``C`` are those a plan
    from ``q`` uses, with ``φ`` in the axes of the tip orientation at ``q``.

    Args:
        robot: the robot.
        q: joint configuration, shape ``(n,)``, or the name of a named configuration.

    Returns:
        The :class:`Singularity` (its ``robot`` is the centred one).
    """
    q = robot.configuration(q)
    return analyze_in_chart(robot.centred_at(q), q)


def analyze_in_chart(robot: Robot, q: object, assume_rank: int | None = None) -> Singularity:
    """Analyse configuration ``q`` of ``robot`` (Section 3) in the robot's task chart as it
    is (wherever its orientation chart is centred; :func:`analyze` centres it at ``q``).

    Args:
        robot: the robot (its task chart is used as is).
        q: joint configuration, shape ``(n,)``, or the name of a named configuration.
        assume_rank: use this rank instead of the numerical one (the controllers use
            ``n − 1`` at configurations that are singular to within numerical noise).

    Returns:
        The :class:`Singularity` with rank, directions, eq. 7 coefficients and case.
    """
    q = robot.configuration(q)
    x, jac, djac = robot.kinematics(q)
    m, n = jac.shape
    if m > n:
        raise InvalidInput(f"robot {robot.name} has {n} joints and {m} task coordinates; the "
                           "analysis needs at least as many joints as task coordinates")
    U, s, V = canonical_svd(jac)
    tol = RANK_RTOL * max(float(s[0]), np.finfo(float).tiny)
    rank = int(np.sum(s > tol)) if assume_rank is None else int(assume_rank)
    k = m - rank  # lost task directions (a redundant arm's kernel has n − rank > k)
    a_tol = COEFF_RTOL * max(float(np.linalg.norm(djac)), np.finfo(float).tiny)
    # pinv truncated at the numerical rank
    s_inv = np.array([1.0 / si if i < rank else 0.0 for i, si in enumerate(s)])
    pinv = (V[:, :m] * s_inv) @ U.T
    dL = np.zeros((k, n, n))
    a = np.zeros(k)
    for i in range(k):
        u = U[:, rank + i]
        v = V[:, rank + i]
        dL[i] = np.einsum("r,rck->kc", u, djac)  # ∂L[k, c] = uᵀ ∂J[:, c]/∂q_k
        a[i] = v @ dL[i] @ v
    B = C = None
    if k == 0:
        case = Case.REGULAR
    elif m < n:
        case = Case.REDUNDANT_SINGULAR
    elif k > 1:
        case = Case.RANK_DEFICIENT
    else:
        v = V[:, -1]
        B = pinv.T @ (dL[0] + dL[0].T) @ v
        C = pinv.T @ dL[0] @ pinv
        if abs(a[0]) > a_tol:
            case = Case.A_NONZERO
        elif np.linalg.norm(B) > a_tol / s[0]:
            case = Case.A_ZERO_LINEAR
        elif np.linalg.norm(C) > a_tol / s[0] ** 2:
            case = Case.A_ZERO_IMPOSED
        else:
            case = Case.A_ZERO_THIRD_ORDER
    return Singularity(robot, q, x, jac, U, s, V, tol, rank, case, dL, a, B, C, pinv, a_tol)
