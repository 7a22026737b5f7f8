r"""Stage 3: the time law ``σ(t)`` of a joint path under joint limits.

**toppra** (velocity and acceleration limits). The joint path ``q(σ)`` is smooth in ``σ``
(stage 2), so toppra's reachability analysis applies at the singular end too; the grid
is graded towards it (:func:`feasplan.planning.lift.path_grid`). The solver wrapper is
``seidel`` and the output is read as piecewise constant acceleration in ``σ`` —
``ParametrizeConstAccel``, whose duration is cross-checked (the default spline
re-fit was seen to exceed acceleration limits by 4–13 %).

**ruckig** (with jerk limits, :func:`retime_jerk_limited`). ruckig plans a jerk-limited
rest-to-rest motion of a scalar path parameter under bounds ``(V, A, Jk)`` on its speed,
acceleration and jerk; the bounds are searched (a common scale ``κ, κ², κ³``, then three
coordinate searches, :func:`retime_ruckig`) so that dense sampling shows every joint within
its velocity, acceleration and jerk limits. Two parameters are tried and the faster kept: ``σ`` itself,
and the *speed parameter* ``λ`` in which ``‖q'/v‖_p`` is constant
(:class:`SpeedParameterizedPath`), so that one bound on ``λ̇`` meets the velocity limits
all along the path. Scalar bounds cannot follow toppra's varying speed profile: measured
on 2R exits the jerk-limited motion is 0.5–3.5 % (jerk 1e5 rad/s³) and 7–80 % (jerk
100 rad/s³) longer than toppra's without jerk limits.

Every timing is checked by dense sampling (:func:`limit_ratios`): ``q̇ = q'σ̇``,
``q̈ = q''σ̇² + q'σ̈``, ``q⃛ = q'''σ̇³ + 3q''σ̇σ̈ + q'σ⃛``.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from ..checks import LIMIT_SLACK
from ..status import Status
from ..trajectory import Path, TabulatedTime, TimeLaw

__all__ = ["Timing", "RuckigTime", "retime_toppra", "retime_ruckig", "retime_jerk_limited",
           "SpeedParameterizedPath", "MappedTime", "limit_ratios"]

DENSE_SAMPLES = 3000
"""Samples in time for the dense limit checks (plus both sides of every jerk switch)."""

JERK_PHASE_FRACTION = 1 / 200
"""The ruckig search caps σ⃛ so that a jerk phase lasts at least this fraction of the
cruise time ``1/σ̇_max``."""


@dataclass(frozen=True)
class Timing:
    """The result of stage 3.

    Attributes:
        status: ``OK`` or ``FAILED``.
        reason: why, or a summary.
        backend: ``"toppra"`` or ``"ruckig"``.
        time_law: ``σ(t)``, or ``None``.
        duration: [s].
        ratios: max over time and joints of ``|q̇|/v``, ``|q̈|/a`` and ``|q⃛|/j`` (dense check).
        elapsed: seconds.
    """

    status: Status
    reason: str
    backend: str
    time_law: TimeLaw | None
    duration: float
    ratios: dict[str, float]
    elapsed: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status is Status.OK


def limit_ratios(path: Path, law: TimeLaw, vmax: np.ndarray, amax: np.ndarray | None = None,
                 jmax: np.ndarray | None = None, n: int = DENSE_SAMPLES) -> dict[str, float]:
    """Max ratios of joint velocity, acceleration and jerk to their limits, densely sampled.

    The samples are ``n`` even times plus both sides of every time where the law's ``s⃛``
    switches (:meth:`jerk_switches`), where the joint jerk peaks; ``s⃛`` is the law's own
    (:meth:`jerk_many`) when it has one, else a numerical derivative of ``s̈``.
    """
    ts = np.linspace(0.0, law.duration, n)
    switches = getattr(law, "jerk_switches", lambda: None)()
    if switches is not None and switches.size:
        eps = 1e-9 * max(law.duration, 1e-12)
        ts = np.unique(np.clip(np.concatenate([ts, switches - eps, switches + eps]), 0.0, law.duration))
    law_vals = law.evaluate_many(ts)
    s, sd, sdd = law_vals[:, 0], law_vals[:, 1:2], law_vals[:, 2:3]
    _, q1, q2 = path.evaluate_many(s)
    out = {"velocity": float(np.max(np.abs(q1 * sd) / vmax))}
    if amax is not None:
        out["acceleration"] = float(np.max(np.abs(q2 * sd**2 + q1 * sdd) / amax))
    if jmax is not None:
        q3 = path.third_derivative_many(s)
        exact = getattr(law, "jerk_many", None)
        sddd = (exact(ts) if exact is not None else np.gradient(sdd[:, 0], ts))[:, None]
        jerk = q3 * sd**3 + 3 * q2 * sd * sdd + q1 * sddd
        out["jerk"] = float(np.max(np.abs(jerk) / jmax))
    return out


class _ToppraPath:
    """Adapter: a feasplan Path seen as toppra's ``AbstractGeometricPath``."""

    def __init__(self, path: Path) -> None:
        self._path = path

    def __call__(self, s, order=0):
        scalar = np.isscalar(s)
        vals = self._path.evaluate_many(np.atleast_1d(s))[order]
        return vals[0] if scalar else vals

    @property
    def dof(self) -> int:
        return self._path.dim

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self._path.s_start, self._path.s_end])

    @property
    def duration(self) -> float:
        return self._path.s_end - self._path.s_start

    @property
    def waypoints(self):
        return None


def retime_toppra(path: Path, vmax: np.ndarray, amax: np.ndarray, grid: np.ndarray,
                  sd_start: float = 0.0, sd_end: float = 0.0) -> Timing:
    """Time-optimal ``σ(t)`` under ``|q̇| ≤ vmax``, ``|q̈| ≤ amax`` with toppra.

    Args:
        path: ``q(σ)`` on ``[0, 1]``.
        vmax, amax: limits, shape ``(n,)`` [rad/s], [rad/s²].
        grid: increasing grid on ``[0, 1]``.
        sd_start, sd_end: path speeds ``σ̇`` at the ends [1/s] (0: from / to rest).
    """
    import toppra
    import toppra.algorithm
    import toppra.constraint
    from toppra.interpolator import AbstractGeometricPath
    from toppra.parametrizer import ParametrizeConstAccel

    logging.getLogger("toppra").setLevel(logging.ERROR)
    t0 = time.perf_counter()

    class _Path(_ToppraPath, AbstractGeometricPath):
        pass

    tpath = _Path(path)
    scale = 1.0
    for _attempt in range(4):
        cons = [toppra.constraint.JointVelocityConstraint(np.c_[-vmax, vmax] * scale),
                toppra.constraint.JointAccelerationConstraint(np.c_[-amax, amax] * scale)]
        algo = toppra.algorithm.TOPPRA(cons, tpath, gridpoints=np.asarray(grid, float),
                                       solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
        sdd, sd, _ = algo.compute_parameterization(sd_start, sd_end)
        if sd is None:
            code = algo.problem_data.return_code
            return Timing(Status.FAILED, f"toppra found no parameterisation ({code})", "toppra", None,
                          float("nan"), {}, time.perf_counter() - t0)
        sd = np.maximum(np.asarray(sd, float), 0.0)
        dt = 2 * np.diff(grid) / np.maximum(sd[1:] + sd[:-1], 1e-300)
        ts = np.concatenate([[0.0], np.cumsum(dt)])
        law = TabulatedTime(ts, np.asarray(grid, float), sd)
        check = ParametrizeConstAccel(tpath, grid, sd).duration
        if abs(check - law.duration) > 1e-9 * max(law.duration, 1.0):
            return Timing(Status.FAILED, f"time law mismatch with toppra ({law.duration} vs {check})",
                          "toppra", None, float("nan"), {}, time.perf_counter() - t0)
        ratios = limit_ratios(path, law, vmax, amax)
        worst = max(ratios.values())
        if worst <= 1 + LIMIT_SLACK:
            return Timing(Status.OK, f"toppra on {len(grid)} grid points", "toppra", law, law.duration,
                          ratios, time.perf_counter() - t0)
        scale *= 0.999 / worst
    return Timing(Status.FAILED, f"toppra's timing exceeds the limits between grid points (×{worst:.4f})",
                  "toppra", None, float("nan"), ratios, time.perf_counter() - t0)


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


def retime_ruckig(path: Path, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray,
                  iterations: int = 24, search_samples: int = 800) -> Timing:
    """Jerk-limited ``σ(t)`` (rest to rest) that keeps every joint within its limits.

    The bounds ``(V, A, J)`` on ``σ̇, σ̈, σ⃛`` are searched, each trial checked against the
    joint limits on ``search_samples`` points (with the margin ``1 − LIMIT_SLACK``):

    1. a common scale ``κ`` of the estimates ``(V₀, A₀, J₀)`` (``κ, κ², κ³``), bisected to
       the largest feasible one;
    2. three coordinate searches from there, because the feasible set of ``(V, A, J)`` is
       no box and the bounds the joints allow are rarely in the ratio ``κ, κ², κ³``:
       (a) raise ``A``, ``J``, then ``V`` (log bisection each), two rounds;
       (b) ``V = V₀`` first, then the largest ``A`` with ``J`` effectively free, then the
       largest ``J``, two rounds;
       (c) the fastest timing without a jerk limit, then the largest ``J`` that fits, for
       six acceleration levels below it;

    and the fastest trial is kept. It is then re-checked on :data:`DENSE_SAMPLES` (and
    every jerk switch); a bound found exceeded there is lowered until the check holds.
    """
    t0 = time.perf_counter()
    s = np.linspace(path.s_start, path.s_end, 2000)
    _, q1, q2 = path.evaluate_many(s)
    q3 = path.third_derivative_many(s)
    m1 = np.max(np.abs(q1), axis=0) + 1e-12
    V0 = float(np.min(vmax / m1))
    A0 = float(np.min(amax / (m1 + np.max(np.abs(q2), axis=0) * V0**2 / np.min(amax / m1))))
    J0 = float(np.min(jmax / (m1 + np.max(np.abs(q3), axis=0) + np.max(np.abs(q2), axis=0))))
    margin = 1.0 - LIMIT_SLACK  # search with a margin so the denser final check passes

    def trial(bounds, use_jerk: bool = True):
        # jerk phases shorter than JERK_PHASE_FRACTION of the motion gain nothing and would
        # slip between the samples of the check: cap σ⃛ accordingly
        cap = bounds[1] * bounds[0] / (JERK_PHASE_FRACTION * path.s_end)
        bounds = (bounds[0], bounds[1], min(bounds[2], cap))
        law = _ruckig_law(*bounds, path.s_end)
        if law is None:
            return None
        r = limit_ratios(path, law, vmax, amax, jmax if use_jerk else None, n=search_samples)
        return (law, r) if max(r.values()) <= margin else None

    best, base = None, None
    lo, hi = 0.0, 1.0
    first = trial((V0, A0, J0))
    if first is not None:
        best, base, lo, hi = first, (V0, A0, J0), 1.0, 16.0
    for _ in range(iterations):
        k = 0.5 * (lo + hi)
        bounds = (k * V0, k * k * A0, k**3 * J0)
        got = trial(bounds)
        if got is not None:
            best, base, lo = got, bounds, k
        else:
            hi = k
    if best is None:
        return Timing(Status.FAILED, "no jerk-limited timing within the joint limits was found", "ruckig",
                      None, float("nan"), {}, time.perf_counter() - t0)
    def raise_bound(bounds: list[float], i: int, lo_m: float, hi_m: float, steps: int = 12):
        """Largest multiplier of bound ``i`` in ``[lo_m, hi_m]`` (log bisection) that stays
        feasible, with the trial; ``None`` if none is."""
        found = None
        for _ in range(steps):
            m = np.sqrt(lo_m * hi_m)
            cand = list(bounds)
            cand[i] *= m
            got = trial(tuple(cand))
            if got is not None:
                found, lo_m = (got, cand), m
            else:
                hi_m = m
        return found

    # The feasible set of (V, A, J) is no box: two coordinate searches, keep the faster.
    # (a) from the common scale, raise acceleration, jerk, then velocity; two rounds.
    # (b) velocity V₀ first (a cruise then meets the velocity limits), the largest
    #     acceleration with jerk effectively free, then the largest jerk; two rounds.
    bounds = list(base)
    searches = (
        (list(base), [((1, (1.0, 64.0)), (2, (1.0, 64.0)), (0, (1.0, 64.0)))] * 2),
        ([V0, base[1], base[2] * 1e6], [((1, (1 / 64, 4096.0)), (2, (1e-9, 1.0)), (0, (0.25, 4.0))),
                                        ((1, (0.25, 4.0)), (2, (1 / 64, 64.0)), (0, (0.5, 2.0)))]),
    )
    for start, rounds in searches:
        start = list(start)
        for steps in rounds:
            for i, (lo_m, hi_m) in steps:
                got = raise_bound(start, i, lo_m, hi_m)
                if got is not None:
                    (law_r, r), start = got
                    if law_r.duration < best[0].duration:
                        best, bounds = (law_r, r), list(start)
    # (c) the fastest timing without a jerk limit, then the largest σ⃛ that fits, for a few
    #     acceleration levels below it (a lower acceleration can admit a much higher jerk).
    a_free, lo_m, hi_m = None, 1 / 64, 4096.0
    for _ in range(14):
        m = np.sqrt(lo_m * hi_m)
        got = trial((V0, base[1] * m, np.inf), use_jerk=False)
        if got is not None:
            a_free, lo_m = base[1] * m, m
        else:
            hi_m = m
    if a_free is not None:
        for frac in (1.0, 0.7, 0.5, 0.35, 0.25, 0.15):
            got = raise_bound([V0, a_free * frac, base[2] * 1e6], 2, 1e-9, 1.0)
            if got is not None and got[0][0].duration < best[0].duration:
                best, bounds = got[0], list(got[1])
    law, _ = best
    ratios = limit_ratios(path, law, vmax, amax, jmax)
    order = {"velocity": 0, "acceleration": 1, "jerk": 2}
    for _ in range(10):  # the search saw fewer samples: lower what the dense check finds exceeded
        over = {k: v for k, v in ratios.items() if v > 1 + LIMIT_SLACK}
        if not over:
            break
        for key, ratio in over.items():
            if key == "jerk":  # every bound feeds the joint jerk, not only the one on σ⃛
                k = (0.999 / ratio) ** (1 / 3)
                bounds = [bounds[0] * k, bounds[1] * k * k, bounds[2] * k**3]
            else:
                bounds[order[key]] *= 0.999 / ratio
        law = _ruckig_law(*bounds, path.s_end)
        if law is None:
            break
        ratios = limit_ratios(path, law, vmax, amax, jmax)
    if law is None or max(ratios.values()) > 1 + LIMIT_SLACK:
        return Timing(Status.FAILED, f"the jerk-limited timing exceeds the limits (×{max(ratios.values()):.4f})",
                      "ruckig", None, float("nan"), ratios, time.perf_counter() - t0)
    return Timing(Status.OK, f"ruckig on σ with σ̇ ≤ {bounds[0]:.4g}, σ̈ ≤ {bounds[1]:.4g}, σ⃛ ≤ {bounds[2]:.4g}",
                  "ruckig", law, law.duration, ratios, time.perf_counter() - t0)


SPEED_NORM_P = 8
"""``g(σ) = ‖q'(σ)/v‖_p`` with this ``p``: a smooth stand-in for ``max_i |q_i'|/v_i``."""


class SpeedParameterizedPath(Path):
    """The joint path re-parameterised so that a scalar speed bound fits the joint limits.

    With ``g(σ) = ‖q'(σ)/v‖_p`` and ``L = ∫₀¹ g dσ``, the new parameter ``λ ∈ [0, 1]`` has
    ``dσ/dλ = L/g(σ)``; then ``‖dq/dλ / v‖_p = L`` everywhere, so ``λ̇ ≤ 1/L`` meets the
    velocity limits all along the path (up to the p-norm's slack) instead of only where
    ``q'`` is largest. ``σ(λ)`` is integrated (DOP853), so ``σ``, ``σ_λ`` and ``σ_λλ`` agree.

    Args:
        path: ``q(σ)`` on ``[0, 1]`` with ``q' ≠ 0``.
        vmax: joint speed limits ``(n,)`` [rad/s].
    """

    def __init__(self, path: Path, vmax: np.ndarray) -> None:
        from scipy.integrate import solve_ivp
        from scipy.interpolate import make_interp_spline

        self._path, self._v = path, np.asarray(vmax, float)
        s = np.linspace(path.s_start, path.s_end, 2001)
        g = self._g(s)[0]
        if np.any(g <= 0):
            raise ValueError("the joint path stops (q' = 0): it cannot be re-parameterised by speed")
        self.length = float(np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(s)))
        sol = solve_ivp(lambda lam, sig: [self.length / self._g(np.clip(sig, 0, 1))[0][0]],
                        (0.0, 1.0), [path.s_start], method="DOP853", rtol=1e-11, atol=1e-13,
                        dense_output=True)
        # a quintic spline through the accurate σ(λ): σ, σ_λ, σ_λλ consistent and fast
        lam = np.linspace(0.0, 1.0, 801)
        sig = np.clip(sol.sol(lam)[0], path.s_start, path.s_end)
        self._spl = make_interp_spline(lam, sig, k=5)
        self._d1, self._d2, self._d3 = (self._spl.derivative(k) for k in (1, 2, 3))
        self.s_start, self.s_end = 0.0, 1.0

    def _g(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``g(σ)`` and ``g'(σ)`` at many ``σ``."""
        _, q1, q2 = self._path.evaluate_many(np.atleast_1d(s))
        r = q1 / self._v
        p = SPEED_NORM_P
        g = np.sum(np.abs(r) ** p, axis=1) ** (1 / p)
        dg = g ** (1 - p) * np.sum(np.abs(r) ** (p - 1) * np.sign(r) * q2 / self._v, axis=1)
        return g, dg

    @property
    def dim(self) -> int:
        return self._path.dim

    def sigma(self, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``σ(λ)``, ``σ_λ``, ``σ_λλ`` at many ``λ``."""
        lam = np.clip(np.atleast_1d(np.asarray(lam, float)), 0.0, 1.0)
        return (np.clip(self._spl(lam), self._path.s_start, self._path.s_end), self._d1(lam),
                self._d2(lam))

    def sigma_third(self, lam: np.ndarray) -> np.ndarray:
        """``σ_λλλ`` at many ``λ``."""
        return self._d3(np.clip(np.atleast_1d(np.asarray(lam, float)), 0.0, 1.0))

    def evaluate_many(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        sig, s1, s2 = self.sigma(s)
        q, q1, q2 = self._path.evaluate_many(sig)
        return q, q1 * s1[:, None], q2 * (s1**2)[:, None] + q1 * s2[:, None]

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return tuple(a[0] for a in self.evaluate_many(np.array([s])))  # type: ignore[return-value]


class MappedTime(TimeLaw):
    """``σ(t) = σ(λ(t))`` from a time law on ``λ`` and a :class:`SpeedParameterizedPath`."""

    def __init__(self, law: TimeLaw, mapping: SpeedParameterizedPath) -> None:
        self.law, self.mapping = law, mapping
        self.duration = law.duration

    def evaluate(self, t: float) -> tuple[float, float, float]:
        return tuple(float(v) for v in self.evaluate_many(np.array([t]))[0])  # type: ignore[return-value]

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        lam = self.law.evaluate_many(ts)
        sig, s1, s2 = self.mapping.sigma(lam[:, 0])
        return np.c_[sig, s1 * lam[:, 1], s2 * lam[:, 1] ** 2 + s1 * lam[:, 2]]

    def jerk_switches(self) -> np.ndarray | None:
        return self.law.jerk_switches()

    def jerk_many(self, ts: np.ndarray) -> np.ndarray:
        """``σ⃛ = σ_λλλ λ̇³ + 3σ_λλ λ̇λ̈ + σ_λ λ⃛``."""
        lam = self.law.evaluate_many(ts)
        lam3 = self.law.jerk_many(ts)
        _, s1, s2 = self.mapping.sigma(lam[:, 0])
        s3 = self.mapping.sigma_third(lam[:, 0])
        return s3 * lam[:, 1] ** 3 + 3 * s2 * lam[:, 1] * lam[:, 2] + s1 * lam3


def retime_jerk_limited(path: Path, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray) -> Timing:
    """The jerk-limited timing: ruckig on the speed parameter ``λ``
    (:class:`SpeedParameterizedPath`), falling back to ruckig on ``σ`` itself; the faster
    of the two that passes the dense check."""
    t0 = time.perf_counter()
    candidates = []
    try:
        mapped = SpeedParameterizedPath(path, vmax)
        on_lam = retime_ruckig(mapped, vmax, amax, jmax)
        if on_lam.ok:
            law = MappedTime(on_lam.time_law, mapped)
            ratios = limit_ratios(path, law, vmax, amax, jmax)
            if max(ratios.values()) <= 1 + LIMIT_SLACK:
                candidates.append(Timing(Status.OK, on_lam.reason.replace("ruckig on σ", "ruckig on the "
                                         "speed parameter λ").replace("σ̇", "λ̇").replace("σ̈", "λ̈")
                                         .replace("σ⃛", "λ⃛"), "ruckig", law, law.duration, ratios))
    except ValueError:
        pass
    on_sigma = retime_ruckig(path, vmax, amax, jmax)
    if on_sigma.ok:
        candidates.append(on_sigma)
    if not candidates:
        return Timing(Status.FAILED, on_sigma.reason, "ruckig", None, float("nan"), on_sigma.ratios,
                      time.perf_counter() - t0)
    best = min(candidates, key=lambda c: c.duration)
    return Timing(best.status, best.reason, best.backend, best.time_law, best.duration, best.ratios,
                  time.perf_counter() - t0)
