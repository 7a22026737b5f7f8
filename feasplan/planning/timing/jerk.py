r"""Stage 3 with jerk limits: the time-optimal jerk-limited parameterisation of a joint path.

The path ``q(σ)`` is fixed; its time law ``σ(t)`` is found by direct transcription
(docs/method.md §6). On nodes ``σ_0 = 0 < … < σ_N = 1`` (graded towards both ends, where the
motion starts and stops), the unknowns are ``σ̇_i ≥ 0``, ``σ̈_i`` at the nodes and, on each
interval, a constant ``σ⃛ = u_i`` and the duration ``h_i > 0``. The motion is integrated
exactly interval by interval,

.. math::

    σ_{i+1} − σ_i = σ̇_i h_i + σ̈_i h_i^2/2 + u_i h_i^3/6,\quad
    σ̇_{i+1} = σ̇_i + σ̈_i h_i + u_i h_i^2/2,\quad σ̈_{i+1} = σ̈_i + u_i h_i,

and every joint is bounded at every node (the jerk on both sides of it):

.. math::

    |q'σ̇| ≤ v,\quad |q''σ̇^2 + q'σ̈| ≤ a,\quad |q'''σ̇^3 + 3q''σ̇σ̈ + q'u| ≤ j,

with ``σ̇ = σ̈ = 0`` at both ends. ``min Σ h_i`` is a small smooth NLP: casadi builds it once
per (nodes, joints) with the path's derivatives as parameters, ipopt solves it from
toppra's (jerk-free) profile in tens of milliseconds. The nodes' ``σ`` are exact, so the
time law (:class:`NodeTime`, a quintic Hermite per interval through the nodes' ``σ, σ̇,
σ̈``) ends at ``σ = 1`` exactly, at rest with ``σ̈ = 0``. The result is then checked
densely (``limit_ratios``); where the discretisation lets a limit be exceeded between
nodes, the limits are tightened by the excess and the NLP solved again.

A straight joint line (every ``q_i`` linear in ``σ``, e.g. a self-motion of a spherical
wrist) is a one-dimensional problem: ruckig solves it exactly (rest to rest under the
binding joint's bounds), in microseconds.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ...checks import LIMIT_SLACK
from ...reasons import Reason, Why
from ...status import Status
from ...trajectory.paths import Path
from ...trajectory.time_laws import TimeLaw
from .toppra import Timing, limit_ratios, retime_toppra

__all__ = ["NodeTime", "RuckigTime", "retime_jerk", "transcribe", "rest_to_rest_law", "JERK_NODES", "JERK_NLP_TOL",
           "LINE_RTOL"]

JERK_NODES = 60
"""Nodes of the transcription (graded towards both ends). On the radial 2R exit the
duration is within 0.06 % of the closed-form optimum (0.02 % with 120 nodes)."""

JERK_NLP_TOL = 1e-9
"""ipopt's tolerance for the transcription."""

LINE_RTOL = 1e-9
"""A joint path is a straight line when ``max |q''| ≤ LINE_RTOL·max |q'|`` on its samples."""

NODE_COUNTS = (JERK_NODES, JERK_NODES + 20, 2 * JERK_NODES)
"""Node counts tried in turn when a transcription fails."""

GUESS_FRACTIONS = (0.8, 0.5, 0.3)
"""Initial guesses: these fractions of toppra's (jerk-free) path speed, tried in turn."""

TIGHTENINGS = 4
"""At most this many re-solves with limits tightened by the excess the dense check finds."""

_CACHE: dict[tuple[int, int], tuple[ca.Function, np.ndarray, np.ndarray]] = {}


class NodeTime(TimeLaw):
    """``σ(t)`` through nodes ``(t_i, σ_i, σ̇_i, σ̈_i)``: a quintic Hermite on each interval.

    ``σ, σ̇, σ̈`` are continuous (C²); ``σ⃛`` may jump at the nodes (:meth:`jerk_switches`,
    also the integrators' breakpoints).

    Args:
        t: node times, increasing from 0, shape ``(N + 1,)`` [s].
        s, sd, sdd: ``σ``, ``σ̇`` [1/s], ``σ̈`` [1/s²] at the nodes, shape ``(N + 1,)``.
    """

    def __init__(self, t: np.ndarray, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray) -> None:
        self.t = np.asarray(t, float)
        self.s, self.sd, self.sdd = (np.asarray(v, float) for v in (s, sd, sdd))
        self.duration = float(self.t[-1])
        h = np.diff(self.t)
        p0, v0, a0 = self.s[:-1], self.sd[:-1], self.sdd[:-1]
        p1, v1, a1 = self.s[1:], self.sd[1:], self.sdd[1:]
        # p(τ) = Σ c_k τ^k with p, p', p'' given at τ = 0 and τ = h
        c3 = (20 * (p1 - p0) - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h**2) / (2 * h**3)
        c4 = (30 * (p0 - p1) + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h**2) / (2 * h**4)
        c5 = (12 * (p1 - p0) - 6 * (v1 + v0) * h - (a0 - a1) * h**2) / (2 * h**5)
        self._c = np.stack([p0, v0, a0 / 2, c3, c4, c5], axis=1)  # (N, 6)

    def _interval(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.clip(np.ravel(np.asarray(ts, float)), 0.0, self.duration)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self._c.shape[0] - 1)
        return i, t - self.t[i]

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        i, tau = self._interval(ts)
        c = self._c[i]
        s = c[:, 0] + tau * (c[:, 1] + tau * (c[:, 2] + tau * (c[:, 3] + tau * (c[:, 4] + tau * c[:, 5]))))
        sd = c[:, 1] + tau * (2 * c[:, 2] + tau * (3 * c[:, 3] + tau * (4 * c[:, 4] + tau * 5 * c[:, 5])))
        sdd = 2 * c[:, 2] + tau * (6 * c[:, 3] + tau * (12 * c[:, 4] + tau * 20 * c[:, 5]))
        out = np.c_[s, sd, sdd]
        end = np.ravel(np.asarray(ts, float)) >= self.duration  # the last node exactly, not by rounding
        out[end] = (self.s[-1], self.sd[-1], self.sdd[-1])
        return out

    def evaluate(self, t: float) -> tuple[float, float, float]:
        row = self.evaluate_many(np.array([t]))[0]
        return float(row[0]), float(row[1]), float(row[2])

    def jerk_many(self, ts: np.ndarray) -> np.ndarray:
        """``σ⃛`` at many times [1/s³]."""
        i, tau = self._interval(ts)
        c = self._c[i]
        return 6 * c[:, 3] + tau * (24 * c[:, 4] + tau * 60 * c[:, 5])

    def jerk_switches(self) -> np.ndarray:
        """The node times, where ``σ⃛`` may jump."""
        return self.t.copy()

    def breakpoints(self) -> np.ndarray:
        return self.t.copy()


class RuckigTime(TimeLaw):
    """``σ(t)`` from a one-dimensional ruckig trajectory (jerk-limited, rest to rest)."""

    def __init__(self, traj) -> None:
        self._traj = traj
        self.duration = float(traj.duration)
        prof = traj.profiles[0][0]
        # rest-to-rest profiles have no brake phase: seven constant-jerk phases
        self._phases = None if prof.brake.duration > 0 else (
            np.concatenate([[0.0], np.cumsum(prof.t)]), np.array(prof.p), np.array(prof.v),
            np.array(prof.a), np.array(prof.j))

    def jerk_switches(self) -> np.ndarray | None:
        """The phase boundaries, where ``σ⃛`` switches."""
        return None if self._phases is None else self._phases[0]

    def breakpoints(self) -> np.ndarray | None:
        """The phase boundaries (``σ⃛`` jumps there), for the fixed-step integration, which
        also grades the steps towards a singular arrival (``σ̈ = 0`` at rest); ``None`` for
        a braking profile."""
        return None if self._phases is None else np.unique(self._phases[0])

    def jerk_many(self, ts: np.ndarray) -> np.ndarray:
        """``σ⃛`` at many times: the phase's constant jerk (numerical if braking)."""
        t = np.clip(np.ravel(np.asarray(ts, float)), 0.0, self.duration)
        if self._phases is None:
            return np.gradient(self.evaluate_many(t)[:, 2], t)
        t0, j = self._phases[0], self._phases[4]
        return j[np.clip(np.searchsorted(t0, t, side="right") - 1, 0, j.size - 1)]

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        if self._phases is None:
            return super().evaluate_many(ts)
        t0, p, v, a, j = self._phases
        t = np.clip(np.ravel(np.asarray(ts, float)), 0.0, self.duration)
        i = np.clip(np.searchsorted(t0, t, side="right") - 1, 0, j.size - 1)
        tau = t - t0[i]
        return np.c_[p[i] + v[i] * tau + a[i] * tau**2 / 2 + j[i] * tau**3 / 6,
                     v[i] + a[i] * tau + j[i] * tau**2 / 2, a[i] + j[i] * tau]

    def evaluate(self, t: float) -> tuple[float, float, float]:
        t = min(max(float(t), 0.0), self.duration)  # ruckig extrapolates garbage outside
        p, v, a = self._traj.at_time(t)
        return float(p[0]), float(v[0]), float(a[0])


def rest_to_rest_law(V: float, A: float, Jk: float, s_end: float) -> RuckigTime | None:
    """The time-optimal ``σ(t)`` from ``σ = 0`` to ``s_end`` at rest under ``|σ̇| ≤ V``,
    ``|σ̈| ≤ A``, ``|σ⃛| ≤ Jk`` (ruckig), or ``None`` if ruckig finds none."""
    return _ruckig_law(V, A, Jk, s_end)


def _ruckig_law(V: float, A: float, Jk: float, s_end: float):
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [s_end], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A], [Jk]
    traj = Trajectory(1)
    result = Ruckig(1).calculate(inp, traj)
    if result != Result.Working:
        return None
    return RuckigTime(traj)


def _nodes(count: int) -> np.ndarray:
    """``σ`` of the nodes: cosine-graded, exactly 0 and 1 at the ends."""
    x = np.linspace(0.0, 1.0, count + 1)
    s = 0.5 - 0.5 * np.cos(np.pi * x)
    s[0], s[-1] = 0.0, 1.0
    return s


def _transcription(N: int, n: int) -> tuple[ca.Function, np.ndarray, np.ndarray]:
    """The NLP for ``N`` intervals and ``n`` joints (built once, then cached): the solver,
    and the bounds of its constraints."""
    key = (N, n)
    if key in _CACHE:
        return _CACHE[key]
    sd, sdd, u, h = ca.SX.sym("sd", N + 1), ca.SX.sym("sdd", N + 1), ca.SX.sym("u", N), ca.SX.sym("h", N)
    d1, d2, d3 = (ca.SX.sym(name, n, N + 1) for name in ("d1", "d2", "d3"))
    ds = ca.SX.sym("ds", N)
    inv_v, inv_a, inv_j = (ca.SX.sym(name, n) for name in ("iv", "ia", "ij"))
    g = [sd[:-1] * h + sdd[:-1] * h**2 / 2 + u * h**3 / 6 - ds,
         sd[1:] - (sd[:-1] + sdd[:-1] * h + u * h**2 / 2),
         sdd[1:] - (sdd[:-1] + u * h)]
    V, A = ca.repmat(sd.T, n, 1), ca.repmat(sdd.T, n, 1)
    g.append(ca.vec(ca.diag(inv_v) @ (d1 * V)))
    g.append(ca.vec(ca.diag(inv_a) @ (d2 * V**2 + d1 * A)))
    U = ca.repmat(u.T, n, 1)
    for side in (0, 1):  # the jerk of interval i at node i and at node i + 1
        cols = slice(side, N + side)
        Vs, As = ca.repmat(sd[cols].T, n, 1), ca.repmat(sdd[cols].T, n, 1)
        g.append(ca.vec(ca.diag(inv_j) @ (d3[:, cols] * Vs**3 + 3 * d2[:, cols] * Vs * As + d1[:, cols] * U)))
    nlp = {"x": ca.vertcat(sd, sdd, u, h), "f": ca.sum1(h), "g": ca.vertcat(*g),
           "p": ca.vertcat(ca.vec(d1), ca.vec(d2), ca.vec(d3), ds, inv_v, inv_a, inv_j)}
    opts = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "ipopt.tol": JERK_NLP_TOL,
            "ipopt.max_iter": 400}
    solver = ca.nlpsol(f"jerk_{N}_{n}", "ipopt", nlp, opts)
    limits = 2 * n * (N + 1) + 2 * n * N
    lbg = np.r_[np.zeros(3 * N), -np.ones(limits)]
    ubg = np.r_[np.zeros(3 * N), np.ones(limits)]
    _CACHE[key] = (solver, lbg, ubg)
    return _CACHE[key]


def _solve(path: Path, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray, N: int, guess: TimeLaw,
           fraction: float) -> NodeTime | None:
    """One transcription from ``fraction`` of the ``guess`` law's speed; ``None`` if ipopt fails."""
    n = path.dim
    solver, lbg, ubg = _transcription(N, n)
    s = _nodes(N)
    _, d1, d2 = path.evaluate_many(s)
    d3 = path.third_derivative_many(s)
    ds = np.diff(s)
    ts = np.linspace(0.0, guess.duration, 4 * N + 1)
    prof = guess.evaluate_many(ts)
    sd0 = fraction * np.interp(s, prof[:, 0], prof[:, 1])
    sd0[0] = sd0[-1] = 0.0
    h0 = 2 * ds / np.maximum(sd0[1:] + sd0[:-1], 1e-9)
    sdd0 = np.zeros(N + 1)
    sdd0[1:-1] = (sd0[2:] - sd0[:-2]) / (h0[1:] + h0[:-1])
    u0 = np.diff(sdd0) / h0
    lbx = np.r_[np.zeros(N + 1), np.full(N + 1, -np.inf), np.full(N, -np.inf), np.full(N, 1e-9)]
    ubx = np.full(3 * N + 2 + N, np.inf)
    for k in (0, N, N + 1, 2 * N + 1):  # σ̇ = σ̈ = 0 at both ends
        lbx[k] = ubx[k] = 0.0
    p = np.r_[d1.T.ravel(order="F"), d2.T.ravel(order="F"), d3.T.ravel(order="F"), ds, 1 / vmax, 1 / amax,
              1 / jmax]
    sol = solver(x0=np.r_[sd0, sdd0, u0, h0], p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    if not solver.stats()["success"]:
        return None
    x = np.asarray(sol["x"]).ravel()
    sd, sdd, h = x[:N + 1], x[N + 1:2 * N + 2], x[3 * N + 2:]
    sd[[0, -1]] = 0.0
    sdd[[0, -1]] = 0.0
    return NodeTime(np.concatenate([[0.0], np.cumsum(h)]), s, np.maximum(sd, 0.0), sdd)


def _straight_line(path: Path) -> np.ndarray | None:
    """``q(1) − q(0)`` when the joint path is a straight line in ``σ``, else ``None``."""
    s = np.linspace(0.0, 1.0, 101)
    q, q1, q2 = path.evaluate_many(s)
    delta = q[-1] - q[0]
    if np.max(np.abs(q2)) > LINE_RTOL * max(float(np.max(np.abs(q1))), 1e-300):
        return None
    if np.max(np.abs(q1 - delta)) > 1e-6 * max(float(np.max(np.abs(delta))), 1e-300):
        return None  # linear in q but not uniform in σ
    return delta


def _ruckig_line(delta: np.ndarray, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray) -> RuckigTime | None:
    """Rest to rest along ``σ ∈ [0, 1]`` of ``q = q0 + σΔ``: the binding joint's bounds."""
    moving = np.abs(delta) > 0
    V = float(np.min(vmax[moving] / np.abs(delta[moving])))
    A = float(np.min(amax[moving] / np.abs(delta[moving])))
    J = float(np.min(jmax[moving] / np.abs(delta[moving])))
    return _ruckig_law(V, A, J, 1.0)


def transcribe(path: Path, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray, guess: TimeLaw,
               nodes: int = JERK_NODES) -> tuple[NodeTime | None, dict[str, float]]:
    """The transcription on ``nodes`` intervals, from ``guess`` (toppra's jerk-free law):
    initial guesses at :data:`GUESS_FRACTIONS` of its speed in turn (ipopt may stop on a
    spurious local infeasibility from one of them), each re-solved with the limits
    tightened by what the dense check finds exceeded between nodes (:data:`TIGHTENINGS`).

    Returns:
        ``(law, ratios)``: the law within every limit (``None`` if none was found) and the
        dense check of the last law solved.
    """
    ratios: dict[str, float] = {}
    for fraction in GUESS_FRACTIONS:
        scale = np.ones(3)
        for _ in range(TIGHTENINGS):
            law = _solve(path, vmax * scale[0], amax * scale[1], jmax * scale[2], nodes, guess, fraction)
            if law is None:
                break
            ratios = limit_ratios(path, law, vmax, amax, jmax)
            if max(ratios.values()) <= 1 + LIMIT_SLACK:
                return law, ratios
            for k, key in enumerate(("velocity", "acceleration", "jerk")):  # tighten what was exceeded
                if ratios[key] > 1 + LIMIT_SLACK:
                    scale[k] *= (1 + LIMIT_SLACK / 2) / ratios[key]
    return None, ratios


def retime_jerk(path: Path, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray, grid: np.ndarray) -> Timing:
    """The time-optimal jerk-limited ``σ(t)`` of ``path``, rest to rest (see the module docstring).

    A straight joint line goes to ruckig; any other path to :func:`transcribe` on
    :data:`JERK_NODES` nodes, then on more (:data:`NODE_COUNTS`) if that fails.

    Args:
        path: ``q(σ)`` on ``[0, 1]``.
        vmax, amax, jmax: limits, shape ``(n,)`` [rad/s], [rad/s²], [rad/s³].
        grid: toppra's grid for the jerk-free initial guess.
    """
    t0 = time.perf_counter()
    delta = _straight_line(path)
    if delta is not None and np.any(delta):
        law = _ruckig_line(delta, vmax, amax, jmax)
        if law is not None:
            ratios = limit_ratios(path, law, vmax, amax, jmax)
            if max(ratios.values()) <= 1 + LIMIT_SLACK:
                return Timing(Status.OK, Why(Reason.TIMED_RUCKIG), "ruckig", law, law.duration,
                              ratios, time.perf_counter() - t0)
    guess = retime_toppra(path, vmax, amax, grid)
    if not guess.ok:
        return Timing(Status.FAILED, Why(Reason.JERK_NO_START, {"cause": guess.why}), "ipopt", None,
                      float("nan"), {}, time.perf_counter() - t0)
    ratios: dict[str, float] = {}
    for nodes in NODE_COUNTS:
        law, ratios = transcribe(path, vmax, amax, jmax, guess.time_law, nodes)
        if law is not None:
            return Timing(Status.OK, Why(Reason.TIMED_JERK, {"nodes": nodes + 1}), "ipopt", law,
                          law.duration, ratios, time.perf_counter() - t0)
    why = (Why(Reason.JERK_EXCEEDS_LIMITS, {"ratio": max(ratios.values())}) if ratios
           else Why(Reason.JERK_FAILED))
    return Timing(Status.FAILED, why, "ipopt", None, float("nan"), ratios,
                  time.perf_counter() - t0)
