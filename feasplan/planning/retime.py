r"""Stage 3: the time law ``σ(t)`` of a joint path under joint limits.

**toppra** (velocity and acceleration limits). The joint path ``q(σ)`` is smooth in ``σ``
(stage 2), so toppra's reachability analysis applies at the singular end too; the grid
is graded towards it (:func:`feasplan.planning.lift.path_grid`). The solver wrapper is
``seidel`` and the output is read as piecewise constant acceleration in ``σ`` —
``ParametrizeConstAccel``, whose duration is cross-checked (the default spline
re-fit was seen to exceed acceleration limits by 4–13 %).

**ruckig** (with jerk limits). ruckig plans a jerk-limited rest-to-rest motion of the
scalar ``σ`` from 0 to 1 under bounds ``(V, A, Jk)`` on ``(σ̇, σ̈, σ⃛)``. Joint-space limits
are then met by construction only conservatively, so the bounds are scaled by a factor
``κ`` (``V = κV₀``, ``A = κ²A₀``, ``Jk = κ³J₀``) found by bisection until dense sampling
shows every joint within its velocity, acceleration and jerk limits. This is slower than
the toppra timing (a single scalar bound for the whole path); the ratio is reported.

Every timing is checked by dense sampling (:func:`limit_ratios`): ``q̇ = q'σ̇``,
``q̈ = q''σ̇² + q'σ̈``, ``q⃛ = q'''σ̇³ + 3q''σ̇σ̈ + q'σ⃛``.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from ..trajectory import Path, TabulatedTime, TimeLaw

__all__ = ["Timing", "RuckigTime", "retime_toppra", "retime_ruckig", "limit_ratios", "LIMIT_SLACK"]

LIMIT_SLACK = 1e-3
"""Relative slack allowed on the joint limits in the dense checks (discretisation)."""

DENSE_SAMPLES = 3000

JERK_PHASE_FRACTION = 1 / 200
"""The ruckig search caps σ⃛ so that a jerk phase lasts at least this fraction of the
cruise time ``1/σ̇_max``."""
"""Samples in time for the dense limit checks."""


@dataclass(frozen=True)
class Timing:
    """The result of stage 3.

    Attributes:
        status: ``"ok"`` or ``"failed"``.
        reason: why, or a summary.
        backend: ``"toppra"`` or ``"ruckig"``.
        time_law: ``σ(t)``, or ``None``.
        duration: [s].
        ratios: max over time and joints of ``|q̇|/v``, ``|q̈|/a`` and ``|q⃛|/j`` (dense check).
        elapsed: seconds.
    """

    status: str
    reason: str
    backend: str
    time_law: TimeLaw | None
    duration: float
    ratios: dict[str, float]
    elapsed: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def limit_ratios(path: Path, law: TimeLaw, vmax: np.ndarray, amax: np.ndarray | None = None,
                 jmax: np.ndarray | None = None, n: int = DENSE_SAMPLES) -> dict[str, float]:
    """Max ratios of joint velocity, acceleration and jerk to their limits, densely sampled."""
    ts = np.linspace(0.0, law.duration, n)
    law_vals = np.array([law.evaluate(t) for t in ts])
    s, sd, sdd = law_vals[:, 0], law_vals[:, 1:2], law_vals[:, 2:3]
    _, q1, q2 = path.evaluate_many(s)
    out = {"velocity": float(np.max(np.abs(q1 * sd) / vmax))}
    if amax is not None:
        out["acceleration"] = float(np.max(np.abs(q2 * sd**2 + q1 * sdd) / amax))
    if jmax is not None:
        q3 = path.third_derivative_many(s)
        sddd = np.gradient(sdd[:, 0], ts)[:, None]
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
            return Timing("failed", f"toppra found no parameterisation ({code})", "toppra", None,
                          float("nan"), {}, time.perf_counter() - t0)
        sd = np.maximum(np.asarray(sd, float), 0.0)
        dt = 2 * np.diff(grid) / np.maximum(sd[1:] + sd[:-1], 1e-300)
        ts = np.concatenate([[0.0], np.cumsum(dt)])
        law = TabulatedTime(ts, np.asarray(grid, float), sd)
        check = ParametrizeConstAccel(tpath, grid, sd).duration
        if abs(check - law.duration) > 1e-9 * max(law.duration, 1.0):
            return Timing("failed", f"time law mismatch with toppra ({law.duration} vs {check})",
                          "toppra", None, float("nan"), {}, time.perf_counter() - t0)
        ratios = limit_ratios(path, law, vmax, amax)
        worst = max(ratios.values())
        if worst <= 1 + LIMIT_SLACK:
            return Timing("ok", f"toppra on {len(grid)} grid points", "toppra", law, law.duration,
                          ratios, time.perf_counter() - t0)
        scale *= 0.999 / worst
    return Timing("failed", f"toppra's timing exceeds the limits between grid points (×{worst:.4f})",
                  "toppra", None, float("nan"), ratios, time.perf_counter() - t0)


class RuckigTime(TimeLaw):
    """``σ(t)`` from a one-dimensional ruckig trajectory (jerk-limited, rest to rest)."""

    def __init__(self, traj) -> None:
        self._traj = traj
        self.duration = float(traj.duration)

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

    First a common scale ``κ`` of ``(V₀, A₀, J₀)`` (``κ, κ², κ³``) is bisected to a feasible
    start; then each bound is raised on its own (coordinate-wise bisection, two rounds) as
    long as the dense check of the joint limits holds — the scalar bounds the joints
    allow are rarely in the ratio ``κ, κ², κ³``. The search samples ``search_samples``
    points; the result is re-checked on :data:`DENSE_SAMPLES`.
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

    def trial(bounds):
        # jerk phases shorter than JERK_PHASE_FRACTION of the motion gain nothing and would
        # slip between the samples of the check: cap σ⃛ accordingly
        cap = bounds[1] * bounds[0] / (JERK_PHASE_FRACTION * path.s_end)
        bounds = (bounds[0], bounds[1], min(bounds[2], cap))
        law = _ruckig_law(*bounds, path.s_end)
        if law is None:
            return None
        r = limit_ratios(path, law, vmax, amax, jmax, n=search_samples)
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
        return Timing("failed", "no jerk-limited timing within the joint limits was found", "ruckig",
                      None, float("nan"), {}, time.perf_counter() - t0)
    bounds = list(base)
    for _round in range(2):
        for i in (1, 2, 0):  # acceleration, jerk, then velocity
            lo_m, hi_m = 1.0, 64.0
            for _ in range(12):
                m = np.sqrt(lo_m * hi_m)
                cand = list(bounds)
                cand[i] *= m
                got = trial(tuple(cand))
                if got is not None:
                    best, lo_m = got, m
                else:
                    hi_m = m
            bounds[i] *= lo_m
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
        return Timing("failed", f"the jerk-limited timing exceeds the limits (×{max(ratios.values()):.4f})",
                      "ruckig", None, float("nan"), ratios, time.perf_counter() - t0)
    return Timing("ok", f"ruckig on σ with σ̇ ≤ {bounds[0]:.4g}, σ̈ ≤ {bounds[1]:.4g}, σ⃛ ≤ {bounds[2]:.4g}",
                  "ruckig", law, law.duration, ratios, time.perf_counter() - t0)
