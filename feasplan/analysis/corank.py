r"""Several lost directions at once: the second order at a configuration of rank ``r ≤ n − 2``
(docs/method.md §11).

At ``q0`` with ``J0 = U Σ Vᵀ`` of rank ``r`` the ``k = m − r`` lost task directions are the
columns of ``U0`` (``m×k``) and the kernel is spanned by those of ``V0`` (``n×d``; square
arms: ``d = k``). A joint velocity ``w`` that produces the task velocity ``ẋ ∈ Im J0`` is
``w = β + V0 z`` with ``β = J0⁺ẋ`` and any ``z ∈ ℝᵈ``. The lost part of the task
acceleration does not depend on ``q̈`` (``U0ᵀJ0 = 0``):

.. math::

    U_0^T \ddot x = F(z) := Q(z) + 2B(z, β) + C(β, β),\qquad
    Q_i(z) = z^T A_i z,\quad A_i = V_0^T S_i V_0,\quad
    B_i(z, β) = z^T V_0^T S_i β,\quad C_i(β, β) = β^T S_i β,

with ``S_i`` the symmetric part of ``∂L_i[k, c] = u_iᵀ ∂J[:, c]/∂q_k`` (the Hessian of
``u_iᵀ f``). With ``k = 1`` this is eq. 7 (``a = A_1``, ``ẋᵀB = 2B_1``, ``ẋᵀCẋ = C_1``).

**A line from** ``q0`` **along** ``d`` (its lost part ``c0 = U0ᵀd``):

- ``c0 ≠ 0`` — it must leave from rest in task space: ``ξ(σ) = x0 + dσ²`` and ``q'(0) = V0 z``
  with ``Q(z) = 2c0`` (Q is homogeneous: ``Q(z) = λc0``, ``λ > 0``, scales to it). A *witness*
  ``z`` is found by Gauss–Newton from many starts. Where there is none, a *certificate* is a
  ``λ ∈ ℝᵏ`` with ``Σλ_iA_i ≻ 0`` and ``λᵀc0 < 0``: every motion from rest has
  ``ℓᵀẍ(0) = λᵀQ(z) ≥ 0`` for the task direction ``ℓ = U0λ``, and the line needs
  ``ℓᵀẍ(0) = 2ℓᵀd < 0``.
- ``c0 = 0`` (``d ∈ Im J0``) — it leaves with ``ξ(σ) = x0 + dσ``, ``β = J0⁺d``, and needs
  ``F(z) = 0``. Certificate: ``Σλ_iA_i ≻ 0`` with ``min_z λᵀF(z) > 0`` (no ``z``; and with
  ``Q`` definite in the direction λ no ``z ≠ 0`` has ``Q(z) = 0``, so no start from rest
  either). A semidefinite ``M = Σλ_iA_i ≠ 0`` also serves when ``F``'s linear part has no
  component on ``ker M`` (then ``min_z`` is ``offset − bᵀM⁺b``): at the iiwa's stretched elbow
  ``ker M`` is the arm-angle self-motion, which keeps the pose and the singularity to every
  order, so moving along it changes nothing. With ``k = 1`` the same holds from rest
  (``λA ⪰ 0``, ``A ≠ 0``); a form that vanishes on the whole kernel (``A ≈ 0``) proves
  nothing and the line stays undecided.
- neither found: **undecided** — never a guess.

``k = 2``: the joint range of two quadratic forms is convex (Dines 1941), so an infeasible
direction always has a certificate; ``k ≥ 3`` may be undecided.

Each distinct witness is a *branch* (``w(0) = β + V0 z``): ``±1, ±2, …`` in order of
``‖w(0)‖``, the sign of a ``±w`` pair (lines from rest: ``Q(−z) = Q(z)``) the canonical one
(largest entry positive) first. Where the Jacobian of ``F`` at the witness has rank below
``k`` the witness lies on a family and the motion keeps some lost directions lost: it runs
along a singular set of lower corank (the UR5 at its upright home going straight down keeps
its wrist and shoulder singular).

Tolerances (relative, unit-free): :data:`WITNESS_RTOL`, :data:`CERTIFICATE_RTOL`,
:data:`LOST_PART_RTOL`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from ..reasons import Reason, Why
from ..util.arrays import as_vector, fmt_vec
from .singularity import COEFF_RTOL, Singularity

__all__ = ["LostDirections", "Reach", "ReachKind", "lost_directions", "WITNESS_RTOL",
           "CERTIFICATE_RTOL",
           "LOST_PART_RTOL", "GROWTH_RTOL", "MAX_BRANCHES"]

WITNESS_RTOL = 1e-11
"""A witness ``z`` solves ``F(z) = y`` when ``‖F(z) − y‖ ≤ WITNESS_RTOL·(‖y‖ + h‖w‖²)``, ``h``
the size of the second derivatives ``‖∂J/∂q‖``."""

CERTIFICATE_RTOL = 1e-7
"""A certificate needs ``λ_min(Σλ_iA_i) ≥ CERTIFICATE_RTOL·h`` (``‖λ‖ = 1``): strictly
definite, far above round-off, and ``λᵀĉ0 ≤ −CERTIFICATE_RTOL``."""

PSD_ATOL = 1e-10
"""From rest a semidefinite certificate suffices (``λᵀQ(z) ≥ 0`` for every ``z``): it is
accepted with ``λ_min(Σλ_iA_i) ≥ −PSD_ATOL·h`` (``‖λ‖ = 1``), the round-off of the
second derivatives by AD being ~1e−16·h."""

LOST_PART_RTOL = 1e-9
"""``‖U0ᵀd‖ ≤ LOST_PART_RTOL·‖d‖`` counts as a direction inside ``Im J0``."""

GROWTH_RTOL = 1e-3
"""A lost singular value grows at first order along ``w`` when its rate is above this share
of the fastest one's (:meth:`LostDirections.growing`)."""

MAX_BRANCHES = 2
"""At most this many witnesses (the smallest ``‖w(0)‖`` first: usually a ``±w`` pair) become
branches to plan; each costs a continuation and, when shortest, a verification."""

WITNESS_STARTS = 32
"""Random starts of the witness search (plus the eigenvectors of every ``A_i``)."""

CERTIFICATE_SAMPLES = 4000
"""Directions ``λ`` on the unit sphere of ``ℝᵏ`` tried by the certificate search (``k ≥ 3``;
``k = 2``: a circle of 1440) before the best is refined."""

DISTINCT_RTOL = 1e-3
"""Two witnesses are the same branch when their ``w(0)`` differ by less than this (relative):
on a family of solutions Gauss–Newton stops anywhere within its tolerance (measured 1e−5
apart on the UR5 home's downward line), and the law follows whichever by continuity."""


class ReachKind(str, Enum):
    """The verdict on a line from a configuration with several lost directions."""

    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    UNDECIDED = "undecided"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Reach:
    """Whether the line from ``q0`` along ``d`` can be followed, and how.

    Attributes:
        kind: :class:`ReachKind`.
        why: the verdict in words (:class:`~feasplan.reasons.Why`).
        from_rest: the line leaves from rest in task space (``c0 ≠ 0``): ``ξ(σ) = x0 + dσ²``;
            else ``ξ(σ) = x0 + dσ``.
        joint_velocities: ``w(0) = q'(0)`` of the path by branch, shape ``(n,)`` [rad per unit σ].
        regular: by branch: the Jacobian of ``F`` at the witness has rank ``k`` (every lost
            singular value grows as the arm leaves).
        certificate: ``λ`` (``‖λ‖ = 1``, shape ``(k,)``) of an infeasible verdict, else ``None``.
        lost_direction: ``ℓ = U0λ``, the certificate as a task direction, shape ``(m,)``.
        margin: ``λ_min(Σλ_iA_i)`` of the certificate.
    """

    kind: ReachKind
    why: Why
    from_rest: bool
    joint_velocities: dict[int, np.ndarray] = field(default_factory=dict)
    regular: dict[int, bool] = field(default_factory=dict)
    certificate: np.ndarray | None = None
    lost_direction: np.ndarray | None = None
    margin: float = float("nan")

    @property
    def feasible(self) -> bool:
        return self.kind is ReachKind.FEASIBLE

    @property
    def message(self) -> str:
        return self.why.message


@dataclass(frozen=True)
class LostDirections:
    """The second order at a configuration of rank ``r`` (see the module).

    Attributes:
        analysis: the :class:`~feasplan.analysis.singularity.Singularity` at ``q0``.
        U0: the lost task directions, shape ``(m, k)``.
        V0: the kernel, shape ``(n, d)``.
        S: the symmetric Hessians ``S_i`` of ``u_iᵀf``, shape ``(k, n, n)``.
        forms: ``A_i = V0ᵀS_iV0``, shape ``(k, d, d)``.
        scale: ``h = ‖∂J/∂q‖``, the size the tolerances are relative to.
    """

    analysis: Singularity
    U0: np.ndarray
    V0: np.ndarray
    S: np.ndarray
    forms: np.ndarray
    scale: float

    @property
    def k(self) -> int:
        """The number of lost task directions."""
        return self.U0.shape[1]

    @property
    def d(self) -> int:
        """The dimension of the kernel."""
        return self.V0.shape[1]

    # -- the map F ------------------------------------------------------------------------
    def lost_acceleration(self, w: np.ndarray) -> np.ndarray:
        """``U0ᵀ ∂²f(w, w)``: the lost part of ``ẍ`` a joint velocity ``w`` (shape ``(n,)``) makes, ``(k,)``."""
        return np.einsum("kij,i,j->k", self.S, w, w)

    def _jacobian(self, w: np.ndarray) -> np.ndarray:
        """``∂F/∂z = 2 V0ᵀ S_i w``, shape ``(k, d)``."""
        return 2.0 * np.einsum("kij,j->ki", self.S, w) @ self.V0

    def _tolerance(self, target: np.ndarray, w: np.ndarray) -> float:
        return WITNESS_RTOL * (float(np.linalg.norm(target)) + self.scale * float(w @ w) + np.finfo(float).tiny)

    def _newton(self, beta: np.ndarray, target: np.ndarray, z: np.ndarray, iterations: int = 60,
                smallest: bool = True) -> np.ndarray | None:
        """Gauss–Newton (minimum-norm steps, halved until the residual falls) on ``F(z) = target``
        from ``z``; then, with ``smallest``, slid to the smallest ``‖z‖`` on a family of
        solutions (the law's limit form keeps the solution nearest its start instead).
        ``None`` if it does not converge."""
        def residual(z: np.ndarray) -> np.ndarray:
            return self.lost_acceleration(beta + self.V0 @ z) - target

        r = residual(z)
        for _ in range(iterations):
            w = beta + self.V0 @ z
            if np.linalg.norm(r) <= self._tolerance(target, w):
                break
            step = np.linalg.lstsq(self._jacobian(w), -r, rcond=1e-12)[0]
            for _ in range(12):
                r_new = residual(z + step)
                if np.linalg.norm(r_new) < np.linalg.norm(r):
                    z, r = z + step, r_new
                    break
                step = 0.5 * step
            else:
                return None
        else:
            return None
        # the minimum-norm point of a family: min ‖z‖ subject to the linearised F = target
        for _ in range(10 if smallest else 0):
            jac = self._jacobian(beta + self.V0 @ z)
            z_new = np.linalg.pinv(jac, rcond=1e-9) @ (jac @ z - residual(z))
            if np.linalg.norm(residual(z_new)) > self._tolerance(target, beta + self.V0 @ z_new):
                break
            done = np.linalg.norm(z_new - z) <= 1e-12 * (1.0 + np.linalg.norm(z))
            z = z_new
            if done:
                break
        w = beta + self.V0 @ z
        return z if np.linalg.norm(residual(z)) <= self._tolerance(target, w) else None

    def kernel_solutions(self, beta: np.ndarray, target: np.ndarray) -> list[np.ndarray]:
        """Every distinct ``w = β + V0 z`` with ``F(z) = target`` found from the starts (the
        eigenvectors of the ``A_i`` and :data:`WITNESS_STARTS` random ones, seeded), smallest
        ``‖w‖`` first; shapes ``(n,)``."""
        size = np.sqrt(max(float(np.linalg.norm(target)), self.scale * float(beta @ beta), 1e-300) / self.scale)
        starts = [np.zeros(self.d)] if np.linalg.norm(beta) > 0 else []
        for form in self.forms:
            _, vecs = np.linalg.eigh(form)
            starts += [sign * size * v for v in vecs.T for sign in (1.0, -1.0)]
        rng = np.random.default_rng(0)
        starts += list(size * rng.normal(size=(WITNESS_STARTS, self.d)))
        solved = [z for z in (self._newton(beta, target, z0) for z0 in starts) if z is not None]
        found: list[np.ndarray] = []
        for w in sorted((beta + self.V0 @ z for z in solved), key=lambda w: float(np.linalg.norm(w))):
            if not any(np.linalg.norm(w - other) <= DISTINCT_RTOL * np.linalg.norm(w) for other in found):
                found.append(w)
        return found

    def limit_velocity(self, xd: np.ndarray, ydd: np.ndarray, guess: np.ndarray | None) -> np.ndarray:
        """The law's limit form at this configuration: ``w = β + V0 z`` with ``F(z) = U0ᵀP''``
        (``β = J0⁺P'``, ``P'`` projected on ``Im J0``), the solution nearest ``guess`` (the last
        joint velocity, or the branch's ``w(0)``): Newton from ``guess`` first, then every start.

        Args:
            xd: ``P'(s)``, shape ``(m,)``.
            ydd: ``P''(s)``, shape ``(m,)``.
            guess: shape ``(n,)``, or ``None`` (then the smallest solution).
        """
        s = self.analysis
        beta = s.pinv @ (xd - self.U0 @ (self.U0.T @ xd))
        target = self.U0.T @ ydd
        if guess is not None:
            z = self._newton(beta, target, self.V0.T @ (np.asarray(guess, float) - beta), smallest=False)
            if z is not None:
                return beta + self.V0 @ z
        found = self.kernel_solutions(beta, target)
        if not found:
            return beta  # no solution: the minimum-norm velocity (the task error will show it)
        if guess is None:
            return found[0]
        return min(found, key=lambda w: float(np.linalg.norm(w - guess)))

    # -- lines from q0 ---------------------------------------------------------------------
    def branches(self, solutions: list[np.ndarray]) -> dict[int, np.ndarray]:
        """Label ``solutions`` (sorted) ``+1, −1, +2, …``: a ``±w`` pair shares its number, the
        canonical sign (largest-magnitude entry positive) ``+``; at most :data:`MAX_BRANCHES`."""
        out: dict[int, np.ndarray] = {}
        count = 0
        for w in solutions:
            if len(out) >= MAX_BRANCHES:
                break
            close = DISTINCT_RTOL * np.linalg.norm(w)
            pair = next((b for b, other in out.items() if np.linalg.norm(w + other) <= close), None)
            if pair is not None and -pair not in out:
                out[-pair] = w
                continue
            count += 1
            canonical = w[int(np.argmax(np.abs(w)))] >= 0
            partner = any(np.linalg.norm(w + o) <= DISTINCT_RTOL * np.linalg.norm(w) for o in solutions)
            out[count if canonical or not partner else -count] = w
        return out

    def growing(self, w: np.ndarray) -> int:
        """How many lost singular values grow at first order as the arm leaves along ``w``:
        the rank of ``∂F/∂z`` at ``w`` (``u_iᵀ(∂J·w)v_j``, the rate of the lost block), its
        singular values counted above :data:`GROWTH_RTOL` of the largest and ``1e−6·h·‖w‖``
        (a witness on a family sits anywhere within the search's tolerance of it, where the
        rates that vanish on the family are ~1e−5 of the others). The other ``k − growing``
        stay lost: the motion runs along a singular set of that corank."""
        sv = np.linalg.svd(self._jacobian(w), compute_uv=False)
        floor = max(GROWTH_RTOL * float(sv[0]) if sv.size else 0.0,
                    1e-6 * self.scale * max(float(np.linalg.norm(w)), np.finfo(float).tiny))
        return int(np.sum(sv > floor))

    def is_regular(self, w: np.ndarray) -> bool:
        """Every lost singular value grows as the arm leaves along ``w`` (:meth:`growing` is ``k``)."""
        return self.growing(w) == self.k

    def reach(self, d: object) -> Reach:
        """The verdict on the line ``x0 + d·φ`` (``d``: the whole displacement, shape ``(m,)``)."""
        d = np.asarray(d, float)
        size = float(np.linalg.norm(d))
        c0 = self.U0.T @ d
        from_rest = float(np.linalg.norm(c0)) > LOST_PART_RTOL * size
        words = {"direction": fmt_vec(d / size), "rank": self.analysis.rank, "k": self.k}
        if from_rest:
            return self._verdict(np.zeros(self.analysis.n), 2.0 * c0, True, words, (
                Reason.LOST_FROM_REST_REACHED, Reason.LOST_UNDECIDED_FROM_REST, Reason.LOST_CERTIFICATE_FROM_REST))
        return self._verdict(self.analysis.pinv @ d, np.zeros(self.k), False, words, (
            Reason.LOST_IN_IMAGE_REACHED, Reason.LOST_UNDECIDED_IN_IMAGE, Reason.LOST_CERTIFICATE_IN_IMAGE))

    def check(self, xd0: object, xdd0: object) -> Reach:
        """Section 3 at rank ``≤ n − 2`` for a trajectory through ``q0`` with ``ẋ(0)``,
        ``ẍ(0)`` (shapes ``(m,)``): ``ẋ(0) ∈ Im J0``, then ``F(z) = U0ᵀẍ(0)`` with
        ``β = J0⁺ẋ(0)`` — its witnesses are the trajectory's branches (``w(0) = β + V0z``
        [rad/s]), or a certificate ``λ`` that no joint velocity meets it (``min_z λᵀF(z) >
        λᵀU0ᵀẍ(0)``; from rest ``Σλ_iA_i ⪰ 0`` with ``λᵀU0ᵀẍ(0) < 0``), or undecided."""
        m = self.U0.shape[0]
        xd, xdd = as_vector(xd0, m, "xd0"), as_vector(xdd0, m, "xdd0")
        words = {"rank": self.analysis.rank, "k": self.k, "xd": fmt_vec(xd), "xdd": fmt_vec(xdd)}
        off = float(np.linalg.norm(self.U0.T @ xd))
        if off > LOST_PART_RTOL * max(float(np.linalg.norm(xd)), 1.0):
            return Reach(ReachKind.INFEASIBLE, Why(Reason.LOST_TRACK_VELOCITY_OUT_OF_IMAGE, {**words, "off": off}),
                         False)
        from_rest = float(np.linalg.norm(xd)) <= LOST_PART_RTOL
        beta = np.zeros(self.analysis.n) if from_rest else self.analysis.pinv @ xd
        certified = Reason.LOST_TRACK_CERTIFICATE_FROM_REST if from_rest else Reason.LOST_TRACK_CERTIFICATE
        return self._verdict(beta, self.U0.T @ xdd, from_rest, words, (
            Reason.LOST_TRACK_REACHED, Reason.LOST_TRACK_UNDECIDED, certified))

    def _verdict(self, beta: np.ndarray, target: np.ndarray, from_rest: bool, words: dict[str, object],
                 reasons: tuple[Reason, Reason, Reason]) -> Reach:
        """Witnesses of ``F(z) = target`` (with ``β``), else a certificate, else undecided; in
        the words of ``reasons`` (reached, undecided, certificate)."""
        reached, undecided, certified = reasons
        if self.k == 0:  # a redundant arm where regular: the minimum-norm joint velocity, the kernel free
            return Reach(ReachKind.FEASIBLE, Why(Reason.REDUNDANT_REGULAR, {"rank": self.analysis.rank,
                                                                              "d": self.d}), from_rest, {1: beta},
                         {1: True})
        solutions = self.kernel_solutions(beta, target)
        if solutions:
            branches = self.branches(solutions)
            regular = {b: self.is_regular(w) for b, w in branches.items()}
            return Reach(ReachKind.FEASIBLE, Why(reached, {**words, "count": len(solutions)}), from_rest, branches,
                         regular)
        size = float(np.linalg.norm(target))
        found = self._certificate(target / size if from_rest and size > 0 else None, beta, target)
        if found is None:
            return Reach(ReachKind.UNDECIDED, Why(undecided, words), from_rest)
        lam, margin, value = found
        ell = self.U0 @ lam
        details = {**words, "lam": fmt_vec(lam), "ell": fmt_vec(ell), "margin": margin, "value": value}
        return Reach(ReachKind.INFEASIBLE, Why(certified, details), from_rest, certificate=lam, lost_direction=ell,
                     margin=margin)

    def _certificate(self, c0: np.ndarray | None, beta: np.ndarray,
                     target: np.ndarray) -> tuple[np.ndarray, float, float] | None:
        """``(λ, λ_min(Σλ_iA_i), value)`` proving that no ``z`` has ``F(z) = target``, or ``None``.

        From rest (``c0``: the unit target, ``β = 0``): ``value = λᵀc0 < 0``. Else: ``value =
        min_z λᵀF(z) − λᵀtarget > 0`` (``F`` with ``β``; a line in ``Im J0`` has ``target = 0``)."""
        k = self.k
        if k == 1:
            lams = np.array([[1.0], [-1.0]])
        elif k == 2:
            angle = np.linspace(0.0, 2 * np.pi, 1440, endpoint=False)
            lams = np.c_[np.cos(angle), np.sin(angle)]
        else:
            lams = np.random.default_rng(1).normal(size=(CERTIFICATE_SAMPLES, k))
            lams /= np.linalg.norm(lams, axis=1)[:, None]
        floor = CERTIFICATE_RTOL * self.scale
        Sb = np.einsum("kij,j->ki", self.S, beta) @ self.V0  # (k, d): V0ᵀS_iβ
        Cb = self.lost_acceleration(beta)  # (k,)

        def score(lam: np.ndarray) -> tuple[float, float, float]:
            """``(score, λ_min, value)``; the score is positive exactly for a certificate."""
            M = np.einsum("k,kij->ij", lam, self.forms)
            low = float(np.linalg.eigvalsh(M)[0])
            if c0 is not None:
                value = float(lam @ c0)
                return min(low - floor, -value - CERTIFICATE_RTOL), low, value
            b = lam @ Sb
            if low <= floor:
                return self._semidefinite_in_image(M, low, float(lam @ Cb - lam @ target), b, beta)
            value = float(lam @ Cb - b @ np.linalg.solve(M, b) - lam @ target)
            return min(low - floor, value - floor * float(beta @ beta)), low, value

        scores = np.array([score(lam)[0] for lam in lams])
        best = lams[int(np.argmax(scores))]
        best_score = float(np.max(scores))
        step = 0.5 if k > 1 else 0.0
        rng = np.random.default_rng(2)
        for _ in range(300 if k > 1 else 0):  # refine: a random walk on the sphere, shrinking
            trial = best + step * rng.normal(size=k)
            trial /= np.linalg.norm(trial)
            value = score(trial)[0]
            if value > best_score:
                best, best_score = trial, value
            else:
                step *= 0.97
        if best_score <= 0 and c0 is not None and k > 1:  # from rest a semidefinite λ is enough
            best, best_score = self._semidefinite(c0, best)
        elif best_score <= 0 and c0 is not None:  # k = 1: λ = −sign(c0), λA semidefinite, A ≠ 0
            lam = np.array([-np.sign(c0[0]) or 1.0])
            vals = np.linalg.eigvalsh(lam[0] * self.forms[0])
            if vals[0] >= -PSD_ATOL * self.scale and vals[-1] >= floor:
                best, best_score = lam, 1.0
        if best_score <= 0:
            return None
        _, low, value = score(best)
        return best, low, value

    def _semidefinite_in_image(self, M: np.ndarray, low: float, offset: float, b: np.ndarray,
                               beta: np.ndarray) -> tuple[float, float, float]:
        """The score of a semidefinite ``M = Σλ_iA_i`` (``λ_min ≥ −PSD_ATOL·h``) for a line in
        motion: ``min_z zᵀMz + 2bᵀz + offset`` is ``offset − bᵀM⁺b`` when ``b`` has no part
        on the null space of ``M`` (else it is unbounded below and ``λ`` proves nothing).
        A true self-motion of the kernel (the iiwa's arm angle at its stretched elbow) makes
        every certificate of such a line semidefinite."""
        floor = CERTIFICATE_RTOL * self.scale
        vals, vecs = np.linalg.eigh(M)
        if low < -PSD_ATOL * self.scale or vals[-1] < floor:
            return low - floor, low, float("nan")
        null = vecs[:, vals <= floor]
        size = float(np.linalg.norm(b)) + self.scale * float(beta @ beta)
        if float(np.linalg.norm(null.T @ b)) > PSD_ATOL * max(size, 1.0):
            return -floor, low, float("nan")
        keep = vals > floor
        value = offset - float(np.sum((vecs[:, keep].T @ b) ** 2 / vals[keep]))
        return value - floor * float(beta @ beta), low, value

    def _semidefinite(self, c0: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, float]:
        """The best ``λ`` with ``λᵀc0 < 0`` for a semidefinite certificate: ``λ_min(Σλ_iA_i)``
        is concave in ``λ``, so it is maximised (Nelder–Mead) on the affine set
        ``λ = −c0 + Pt`` (``P`` the complement of ``c0``) from ``start``; ``(λ/‖λ‖, score)`` with a
        positive score when ``λ_min ≥ −PSD_ATOL·h·‖λ‖`` (the half-plane image of the PUMA's
        rank-4 wrist has only semidefinite certificates: the forms vanish on one kernel
        direction)."""
        from scipy.optimize import minimize  # lazily (start-up)

        P = np.linalg.svd(c0[None, :])[2][1:].T  # (k, k−1), orthonormal, ⟂ c0
        scaled = start / max(-float(start @ c0), 1e-12)

        def lam(t: np.ndarray) -> np.ndarray:
            return -c0 + P @ t

        def low(t: np.ndarray) -> float:
            return float(np.linalg.eigvalsh(np.einsum("k,kij->ij", lam(t), self.forms))[0])

        sol = minimize(lambda t: -low(t), P.T @ scaled, method="Nelder-Mead",
                       options={"xatol": 1e-13, "fatol": 1e-16 * self.scale, "maxiter": 4000})
        best = lam(sol.x)
        size = float(np.linalg.norm(best))
        ok = low(sol.x) >= -PSD_ATOL * self.scale * size and size <= 1.0 / CERTIFICATE_RTOL
        return best / size, (1.0 if ok else -1.0)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: ``corank``, ``kernel_dimension``, ``lost_directions`` (rows: the columns of
        ``U0``), ``kernel`` (rows: the columns of ``V0``), ``quadratic_forms`` (the ``A_i``)."""
        return {"corank": self.k, "kernel_dimension": self.d, "lost_directions": self.U0.T.tolist(),
                "kernel": self.V0.T.tolist(), "quadratic_forms": self.forms.tolist()}


def lost_directions(s: Singularity) -> LostDirections:
    """The second-order analysis of ``s`` (any rank below ``n``)."""
    U0, V0 = s.U[:, s.rank:], s.V[:, s.rank:]
    S = 0.5 * (s.dL + np.transpose(s.dL, (0, 2, 1)))
    forms = np.einsum("ia,kij,jb->kab", V0, S, V0)
    scale = s.a_tolerance / COEFF_RTOL
    return LostDirections(s, U0, V0, S, forms, scale)
