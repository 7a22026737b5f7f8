r"""The self-motion through a singular configuration (docs/method.md §7).

At the singularities robot users meet most — the spherical wrist (PUMA, ``q5 = 0``), the
UR wrist, the folded arm with equal links, a wrist point on the base axis — ``a = 0`` and
``q_s`` lies on a *self-motion*: a curve ``q(ℓ)`` of configurations with the same pose
``f(q(ℓ)) = f(q_s)``, singular all along, tangent to ``v_n(q(ℓ))``. Along it ``u_n`` turns,
so a direction that is lost at ``q_s`` (Proposition 3.2) becomes an ordinary exit
direction at some ``q(ℓ*)``, where it lies in ``Im J``.

:func:`trace_self_motion` follows the curve both ways from ``q_s`` by predictor–corrector
continuation in joint-space arc length ``ℓ`` [rad]: a step of :data:`STEP` along
``v_n`` (its sign kept continuous), then Newton's projection back onto the pose,
``q ← q − J⁺_{n−1}(f(q) − f(q_s))`` with the pseudo-inverse truncated at rank ``n − 1``.
The transverse directions of the curve map onto ``Im J`` one to one, so the projection
converges; the pose error and ``σ_n/σ₁`` are checked at every sample. A trace stops at
:data:`MAX_ARC`, at the joint position limits, where it closes on itself, or where the
curve stops being an exact singular self-motion (then there is none).

:meth:`SelfMotion.points_where` finds the configurations along it where a task direction
``d`` lies in ``Im J`` — the roots of ``u_n(q(ℓ))ᵀd`` — and :meth:`SelfMotion.joint_path`
gives the joint path from ``q_s`` to one of them, the first phase of a plan through the
self-motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..reasons import Reason, Why
from ..robots.limits import JointLimits
from ..robots.robot import Robot
from ..trajectory.paths import SplinePath
from ..util.arrays import as_vector, fmt_vec
from .cases import Case
from .singularity import Singularity, analyze_in_chart
from .svd import RANK_RTOL, canonical_svd

__all__ = ["SelfMotion", "SelfMotionTrace", "SelfMotionPoint", "trace_self_motion", "STEP", "MAX_ARC",
           "POSE_RTOL", "ROOT_ATOL", "project_on_pose"]

STEP = 0.02
"""Arc-length step of the trace [rad] (joint space)."""

MAX_ARC = 2 * np.pi
"""How far the trace goes each way [rad of joint-space arc length]."""

POSE_RTOL = 1e-12
"""A projected sample is on the pose when ``‖f(q) − f(q_s)‖ ≤ POSE_RTOL·max(1, ‖f(q_s)‖)``."""


ROOT_ATOL = 1e-9
"""``|u_nᵀd|`` (``d`` of unit length) below this is round-off: it does not make a root."""

MIN_STEPS = 5
"""A self-motion exists when at least this many samples each way are on the pose and singular."""

MIN_PATH_SAMPLES = 12
"""A self-motion joint path through fewer traced samples (shorter than about 0.2 rad) is
resampled to this many, each projected onto the pose: a quintic spline through 2–4 samples
strays from the pose between them (measured: 2e−6 on a 0.05 rad UR5 wrist self-motion)."""

_NEWTON_ITERATIONS = 30

SAMPLES_AFTER_ROOT = 20
"""With ``until=d``, a way's trace goes this many samples past the first root of ``u_nᵀd``
and stops there (:meth:`SelfMotion.points_where` refines the root between samples; its
spline through the samples then sees no end within reach of the root)."""


@dataclass(frozen=True)
class SelfMotionTrace:
    """The self-motion traced one way from ``q_s``.

    Attributes:
        direction: ``+1`` (leaving along the canonical ``v_n`` of ``q_s``) or ``−1``.
        arc: joint-space arc length of the samples, from 0, shape ``(N,)`` [rad].
        q: the samples, on the pose, shape ``(N, n)`` [rad].
        u_n: the degenerate direction at each sample, its sign continuous from ``q_s``,
            shape ``(N, m)``.
        stop: why the trace ended (``"reached the traced length"``, ``"closed on itself"``,
            ``"joint position limits"``, or where the curve stopped being a self-motion).
    """

    direction: int
    arc: np.ndarray
    q: np.ndarray
    u_n: np.ndarray
    stop: str

    @property
    def length(self) -> float:
        """The traced arc length [rad]."""
        return float(self.arc[-1])


@dataclass(frozen=True)
class SelfMotionPoint:
    """A configuration on the self-motion where a requested direction lies in ``Im J``.

    Attributes:
        direction: which way from ``q_s`` (``+1`` along the canonical ``v_n``).
        arc: joint-space arc length from ``q_s`` [rad].
        q: the configuration, shape ``(n,)`` [rad].
        u_n: its degenerate direction (sign continuous from ``q_s``), shape ``(m,)``.
    """

    direction: int
    arc: float
    q: np.ndarray
    u_n: np.ndarray


def project_on_pose(robot: Robot, q: np.ndarray, x0: np.ndarray, tol: float) -> tuple[np.ndarray, bool]:
    """Newton's projection of ``q`` onto ``f(q) = x0`` with the rank-``n−1`` pseudo-inverse
    (the self-motion's tracer, and the online servo's, keep the pose with it): the
    configuration and whether ``‖f(q) − x0‖ ≤ tol``."""
    return _project(robot, q, x0, tol)


def _project(robot: Robot, q: np.ndarray, x0: np.ndarray, tol: float) -> tuple[np.ndarray, bool]:
    """Newton's projection onto ``f(q) = x0`` with the rank-``n−1`` pseudo-inverse."""
    for _ in range(_NEWTON_ITERATIONS):
        x, jac = robot.fk_jacobian_unchecked(q)
        r = x - x0
        if np.linalg.norm(r) <= tol:
            return q, True
        U, s, V = canonical_svd(jac)
        q = q - (V[:, :-1] / s[:-1]) @ (U[:, :-1].T @ r)
    x, _ = robot.fk_jacobian_unchecked(q)
    return q, bool(np.linalg.norm(x - x0) <= tol)


def _trace(robot: Robot, s: Singularity, direction: int, step: float, max_arc: float,
           limits: JointLimits, until: np.ndarray | None = None) -> SelfMotionTrace:
    q0, x0 = s.q, s.x
    after_root = None  # samples taken since the first root of u_nᵀd (with ``until``)
    tol = POSE_RTOL * max(1.0, float(np.linalg.norm(x0)))
    lo, hi = limits.position_lower, limits.position_upper
    tangent = direction * s.v_n
    u_prev = s.u_n
    qs, us, arcs = [q0.copy()], [u_prev.copy()], [0.0]
    q, arc, stop = q0.copy(), 0.0, "reached the traced length"
    while arc < max_arc - 1e-12:
        h = min(step, max_arc - arc)
        cand, on_pose = _project(robot, q + h * tangent, x0, tol)
        if not on_pose:
            stop = f"the pose cannot be kept at arc {arc + h:.3g} rad (no self-motion there)"
            break
        U, sv, V = canonical_svd(robot.jacobian_unchecked(cand))
        if sv[-1] > RANK_RTOL * sv[0]:  # every sample of a self-motion is singular
            stop = f"the configuration becomes regular at arc {arc + h:.3g} rad (σ_n/σ₁ = {sv[-1] / sv[0]:.2g})"
            break
        if np.any(cand < lo) or np.any(cand > hi):
            stop = "joint position limits"
            break
        tangent = V[:, -1] * (1.0 if V[:, -1] @ tangent >= 0 else -1.0)
        u_prev = U[:, -1] * (1.0 if U[:, -1] @ u_prev >= 0 else -1.0)
        arc += float(np.linalg.norm(cand - q))
        q = cand
        qs.append(q.copy())
        us.append(u_prev.copy())
        arcs.append(arc)
        if arc > 3 * step and np.linalg.norm(q - q0) < 0.5 * step:
            stop = "closed on itself"
            break
        if until is not None:
            if after_root is None:
                g0, g1 = float(us[-2] @ until), float(us[-1] @ until)
                if np.sign(g0) != np.sign(g1) and max(abs(g0), abs(g1)) > ROOT_ATOL:
                    after_root = 0
            else:
                after_root += 1
                if after_root >= SAMPLES_AFTER_ROOT:
                    stop = "passed the requested direction"
                    break
    return SelfMotionTrace(direction, np.array(arcs), np.array(qs), np.array(us), stop)


@dataclass(frozen=True)
class SelfMotion:
    """The self-motion through a singular configuration, traced both ways.

    Attributes:
        analysis: the Section 3 analysis at ``q_s`` (its robot, pose and directions).
        exists: whether ``q_s`` lies on an exact self-motion (at least :data:`MIN_STEPS`
            samples each way on the pose and singular).
        why: what was found (:class:`~feasplan.reasons.Why`; :attr:`message` says it).
        traces: the two traces, ``{+1: …, −1: …}``.
    """

    analysis: Singularity
    exists: bool
    why: Why
    traces: dict[int, SelfMotionTrace]

    @property
    def message(self) -> str:
        """What was found, in one sentence."""
        return self.why.message

    @property
    def joints(self) -> tuple[str, ...]:
        """The joints the self-motion moves (by more than 1e−6 rad over the traces)."""
        if not self.exists:
            return ()
        q = np.concatenate([t.q for t in self.traces.values()])
        moved = np.ptp(q, axis=0) > 1e-6
        return tuple(name for name, m in zip(self.analysis.robot.joint_names, moved) if m)

    def points_where(self, direction: np.ndarray) -> list[SelfMotionPoint]:
        """The first configuration each way where ``direction`` (task space, shape ``(m,)``)
        lies in ``Im J``: the first root of ``u_n(q(ℓ))ᵀ d``, refined by Brent's method on
        the projected curve. Sorted by arc length; empty if there is none within the traces.
        """
        from scipy.interpolate import CubicSpline
        from scipy.optimize import brentq

        s, robot = self.analysis, self.analysis.robot
        d = np.asarray(direction, float)
        d = d / max(float(np.linalg.norm(d)), np.finfo(float).tiny)
        tol = POSE_RTOL * max(1.0, float(np.linalg.norm(s.x)))
        out = []
        for trace in self.traces.values():
            if not self.exists or trace.arc.size < 2:
                continue
            g = trace.u_n @ d
            # a root where u_nᵀd changes sign through values above round-off (a direction in
            # Im J all along the self-motion has no such root: the self-motion does not help)
            big = np.maximum(np.abs(g[1:]), np.abs(g[:-1])) > ROOT_ATOL
            crossings = np.nonzero((np.sign(g[1:]) != np.sign(g[:-1])) & big)[0]
            if not crossings.size:
                continue
            i = int(crossings[0])
            curve = CubicSpline(trace.arc, trace.q) if trace.arc.size > 2 else None

            def point(ell: float, i: int = i, trace: SelfMotionTrace = trace,
                      curve: CubicSpline | None = curve) -> tuple[np.ndarray, np.ndarray]:
                if curve is not None:
                    guess = curve(ell)
                else:  # two samples: the chord
                    w = (ell - trace.arc[i]) / (trace.arc[i + 1] - trace.arc[i])
                    guess = trace.q[i] + w * (trace.q[i + 1] - trace.q[i])
                q, _ = _project(robot, np.asarray(guess, float), s.x, tol)
                U = canonical_svd(robot.jacobian_unchecked(q))[0]
                u = U[:, -1] * (1.0 if U[:, -1] @ trace.u_n[i] >= 0 else -1.0)
                return q, u

            ell = brentq(lambda e: float(point(e)[1] @ d), trace.arc[i], trace.arc[i + 1], xtol=1e-15, rtol=1e-15)
            q, u = point(ell)
            out.append(SelfMotionPoint(trace.direction, float(ell), q, u))
        return sorted(out, key=lambda p: p.arc)

    def joint_path(self, point: SelfMotionPoint) -> SplinePath:
        """``q(σ)``, ``σ ∈ [0, 1]``, from ``q_s`` along the self-motion to ``point``
        (the traced samples before it, then the point itself; σ proportional to arc length)."""
        trace = self.traces[point.direction]
        keep = trace.arc < point.arc - 1e-9
        arc = np.concatenate([trace.arc[keep], [point.arc]])
        q = np.vstack([trace.q[keep], point.q[None, :]])
        if arc.size < MIN_PATH_SAMPLES:
            arc, q = self._densified(arc, q)
        return SplinePath(arc / point.arc, q, k=5)

    def _densified(self, arc: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:data:`MIN_PATH_SAMPLES` samples, evenly spaced in ``arc``, between the first and
        the last of ``arc`` (shape ``(K,)``) and ``q`` (``(K, n)``): a cubic (a chord for two)
        through the given ones, each point projected back onto the pose."""
        from scipy.interpolate import CubicSpline

        s = self.analysis
        tol = POSE_RTOL * max(1.0, float(np.linalg.norm(s.x)))
        fine = np.linspace(arc[0], arc[-1], MIN_PATH_SAMPLES)
        if arc.size > 2:
            guesses = CubicSpline(arc, q)(fine)
        else:
            w = (fine - arc[0]) / (arc[-1] - arc[0])
            guesses = q[0] + w[:, None] * (q[-1] - q[0])
        inner = [_project(s.robot, np.asarray(g, float), s.x, tol)[0] for g in guesses[1:-1]]
        return fine, np.vstack([q[:1], *inner, q[-1:]])

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: whether it exists, the joints it moves, the traced lengths, and where
        the direction lost at ``q_s`` (``u_n``) lies in ``Im J`` (``lost_direction_feasible_at``)."""
        points = self.points_where(self.analysis.u_n) if self.exists else []
        return {"exists": self.exists, "reason": self.why.reason.value, "message": self.message,
                "joints": list(self.joints),
                "traced": {str(k): {"length": t.length, "stop": t.stop} for k, t in self.traces.items()},
                "lost_direction_feasible_at": [{"direction": p.direction, "arc": p.arc, "q": p.q.tolist(),
                                                "u_n": p.u_n.tolist()} for p in points]}

    def summary(self) -> list[tuple[str, str]]:
        """Rows for ``feasplan analyze``: whether it exists, the joints, where ``u_n`` is recovered."""
        rows = [("self-motion", self.message)]
        if self.exists:
            rows.append(("self-motion joints", ", ".join(self.joints)))
            for p in self.points_where(self.analysis.u_n):
                way = "+v_n" if p.direction > 0 else "−v_n"
                rows.append((f"u_n in Im J ({way})", f"after {p.arc:.4g} rad, at q = {fmt_vec(p.q, 6)}"))
        return rows


def trace_self_motion(robot: Robot, q_singular: object, *, step: float = STEP,
                      max_arc: float = MAX_ARC, limits: JointLimits | None = None,
                      until: object | None = None) -> SelfMotion:
    """Trace the self-motion through ``q_singular`` both ways (see the module docstring).

    Args:
        robot: the robot (6-DOF: its chart centred at ``q_singular``).
        q_singular: a singular configuration of rank ``n − 1``, shape ``(n,)`` or a name.
        step: arc-length step [rad].
        max_arc: traced length each way [rad].
        limits: the joint position limits the trace stops at (``None``: the robot's).
        until: a task direction ``d`` (shape ``(m,)``): each way stops
            :data:`SAMPLES_AFTER_ROOT` samples past the first root of ``u_nᵀd`` (what a plan
            towards ``d`` needs; :meth:`SelfMotion.points_where` of ``d`` is unchanged).

    Returns:
        The :class:`SelfMotion`; ``exists`` is False (with the reason) at a configuration
        that is regular, of rank below ``n − 1``, has ``a ≠ 0``, or whose pose cannot be
        kept along ``±v_n``.
    """
    q = robot.configuration(q_singular, "q_singular")
    s = analyze_in_chart(robot, q)
    if s.rank != s.n - 1:
        return SelfMotion(s, False, Why(Reason.NO_SELF_MOTION_AT_RANK, {"rank": s.rank, "case": s.case.value}), {})
    if s.case is Case.A_NONZERO:
        return SelfMotion(s, False, Why(Reason.NO_SELF_MOTION_A_NONZERO), {})
    unit = None
    if until is not None:
        unit = as_vector(until, s.x.shape[0], "until")
        unit = unit / max(float(np.linalg.norm(unit)), np.finfo(float).tiny)
    traces = {d: _trace(robot, s, d, step, max_arc, limits or robot.limits, unit) for d in (1, -1)}
    short = [t for t in traces.values() if t.arc.size <= MIN_STEPS]
    if short:
        return SelfMotion(s, False, Why(Reason.NO_SELF_MOTION, {"stop": short[0].stop}), traces)
    ways = "; ".join(f"{'+' if d > 0 else '−'}v_n way {t.length:.3g} rad ({t.stop})" for d, t in traces.items())
    return SelfMotion(s, True, Why(Reason.ON_SELF_MOTION, {"ways": ways}), traces)
