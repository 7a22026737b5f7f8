r"""Stage 3: the time law ``σ(t)`` of a joint path under joint limits.

**toppra** (velocity and acceleration limits). The joint path ``q(σ)`` is smooth in ``σ``
(stage 2), so toppra's reachability analysis applies at the singular end too; the grid
is graded towards it (:func:`feasplan.planning.stages.lift.path_grid`). The solver wrapper is
``seidel`` and the output is read as piecewise constant acceleration in ``σ`` —
``ParametrizeConstAccel``, whose duration is cross-checked (the default spline
re-fit was seen to exceed acceleration limits by 4–13 %).

With jerk limits the time law comes from :mod:`.jerk` (a direct transcription with
toppra's profile as its initial guess; ruckig on straight joint lines).

Every timing is checked by dense sampling (:func:`limit_ratios`): ``q̇ = q'σ̇``,
``q̈ = q''σ̇² + q'σ̈``, ``q⃛ = q'''σ̇³ + 3q''σ̇σ̈ + q'σ⃛``.

toppra is imported without paying for ``matplotlib.pyplot`` (:func:`import_toppra`):
``toppra/algorithm/algorithm.py`` does ``import matplotlib.pyplot as plt`` at import time
(for its plotting helpers only), ~0.3 s of every process's first plan, more than the plan.
Placeholder modules stand in for ``matplotlib`` and ``matplotlib.pyplot`` while toppra
imports; toppra keeps a reference to the placeholder, which imports the real module on
first attribute access (toppra's plots still work). The placeholders are taken out of
``sys.modules`` afterwards, so any later ``import matplotlib`` gets the real package.
"""

from __future__ import annotations

import importlib
import logging
import sys
import time
import types
from dataclasses import dataclass

import numpy as np

from ...checks import LIMIT_SLACK
from ...reasons import Outcome, Reason, Why
from ...status import Status
from ...trajectory.paths import Path
from ...trajectory.time_laws import TabulatedTime, TimeLaw

__all__ = ["Timing", "retime_toppra", "import_toppra", "limit_ratios", "DENSE_SAMPLES"]

_STANDINS = ("matplotlib", "matplotlib.pyplot")


class _Deferred(types.ModuleType):
    """A module that imports the real one of its name on first attribute access."""

    def __getattr__(self, attr: str) -> object:
        if sys.modules.get(self.__name__) is self:
            del sys.modules[self.__name__]
        return getattr(importlib.import_module(self.__name__), attr)


def import_toppra() -> types.ModuleType:
    """``toppra`` with ``toppra.algorithm``, ``toppra.constraint``, ``toppra.interpolator``
    and ``toppra.parametrizer`` loaded; its logger set to ``ERROR`` (feasplan handles
    toppra's failures itself)."""
    if "toppra.parametrizer" not in sys.modules:
        placed = [name for name in _STANDINS if name not in sys.modules]
        for name in placed:
            sys.modules[name] = _Deferred(name)
        if "matplotlib" in placed:
            sys.modules["matplotlib"].pyplot = sys.modules["matplotlib.pyplot"]  # what `import a.b as c` reads
        try:
            importlib.import_module("toppra")
            for sub in ("algorithm", "constraint", "interpolator", "parametrizer"):
                importlib.import_module(f"toppra.{sub}")
        finally:
            for name in placed:
                if isinstance(sys.modules.get(name), _Deferred):
                    del sys.modules[name]
        logging.getLogger("toppra").setLevel(logging.ERROR)
    return sys.modules["toppra"]


DENSE_SAMPLES = 3000
"""Samples in time for the dense limit checks (plus both sides of every jerk switch)."""

@dataclass(frozen=True)
class Timing(Outcome):
    """The result of stage 3.

    Attributes:
        status: ``OK`` or ``FAILED``.
        why: why, or a summary (:class:`~feasplan.reasons.Why`).
        backend: ``"toppra"``, ``"ipopt"`` (the jerk-limited transcription) or ``"ruckig"``
            (a straight joint line with jerk limits).
        time_law: ``σ(t)``, or ``None``.
        duration: [s].
        ratios: max over time and joints of ``|q̇|/v``, ``|q̈|/a`` and ``|q⃛|/j`` (dense check).
        elapsed: seconds.
    """

    status: Status
    why: Why
    backend: str
    time_law: TimeLaw | None
    duration: float
    ratios: dict[str, float]
    elapsed: float = 0.0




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


TOPPRA_MIN_PATH_SPEED = 0.05
"""A joint path slower than this in its parameter (``max_σ ‖q'(σ)‖∞`` [rad]) is handed to
toppra in the rescaled parameter ``u = c·σ`` with ``c`` that speed, so that ``q_u`` is of
order 1. toppra's seidel solver reports a short path (a few mrad: an approach from a start
near a self-motion) as "not controllable" in σ; the time law is the same in either
parameter (``σ̇ = u̇/c``)."""


class _ToppraPath:
    """Adapter: a feasplan Path seen as toppra's ``AbstractGeometricPath``, in the parameter
    ``u = scale·σ`` (``q_u = q_σ/scale``, ``q_uu = q_σσ/scale²``)."""

    def __init__(self, path: Path, scale: float = 1.0) -> None:
        self._path = path
        self._scale = float(scale)

    def __call__(self, s, order=0):
        scalar = np.isscalar(s)
        vals = self._path.evaluate_many(np.atleast_1d(s) / self._scale)[order]
        if self._scale != 1.0 and order:
            vals = vals / self._scale ** order
        return vals[0] if scalar else vals

    @property
    def dof(self) -> int:
        return self._path.dim

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self._path.s_start, self._path.s_end]) * self._scale

    @property
    def duration(self) -> float:
        return (self._path.s_end - self._path.s_start) * self._scale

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
    toppra = import_toppra()
    from toppra.interpolator import AbstractGeometricPath
    from toppra.parametrizer import ParametrizeConstAccel

    t0 = time.perf_counter()

    class _Path(_ToppraPath, AbstractGeometricPath):
        pass

    grid = np.asarray(grid, float)
    speed = float(np.max(np.abs(path.evaluate_many(grid)[1])))
    c = speed if 0.0 < speed < TOPPRA_MIN_PATH_SPEED else 1.0
    tpath, ugrid = _Path(path, c), grid * c
    scale = 1.0
    for _attempt in range(4):
        cons = [toppra.constraint.JointVelocityConstraint(np.c_[-vmax, vmax] * scale),
                toppra.constraint.JointAccelerationConstraint(np.c_[-amax, amax] * scale)]
        algo = toppra.algorithm.TOPPRA(cons, tpath, gridpoints=ugrid,
                                       solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
        sdd, sd_u, _ = algo.compute_parameterization(sd_start * c, sd_end * c)
        if sd_u is None:
            code = algo.problem_data.return_code
            return Timing(Status.FAILED, Why(Reason.TOPPRA_FAILED, {"code": code}), "toppra", None,
                          float("nan"), {}, time.perf_counter() - t0)
        sd_u = np.maximum(np.asarray(sd_u, float), 0.0)
        sd = sd_u / c
        dt = 2 * np.diff(grid) / np.maximum(sd[1:] + sd[:-1], 1e-300)
        ts = np.concatenate([[0.0], np.cumsum(dt)])
        law = TabulatedTime(ts, grid, sd)
        check = ParametrizeConstAccel(tpath, ugrid, sd_u).duration
        if abs(check - law.duration) > 1e-9 * max(law.duration, 1.0):
            return Timing(Status.FAILED, Why(Reason.TOPPRA_MISMATCH, {"ours": law.duration, "theirs": check}),
                          "toppra", None, float("nan"), {}, time.perf_counter() - t0)
        ratios = limit_ratios(path, law, vmax, amax)
        worst = max(ratios.values())
        if worst <= 1 + LIMIT_SLACK:
            return Timing(Status.OK, Why(Reason.TIMED_TOPPRA, {"points": len(grid)}), "toppra", law, law.duration,
                          ratios, time.perf_counter() - t0)
        scale *= 0.999 / worst
    return Timing(Status.FAILED, Why(Reason.TOPPRA_EXCEEDS_LIMITS, {"ratio": worst}),
                  "toppra", None, float("nan"), ratios, time.perf_counter() - t0)
