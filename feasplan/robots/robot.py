"""The Robot type: a task map ``x = f(q)`` held as a casadi expression.

Every derivative is casadi's automatic differentiation of that one expression:

- ``f(q)``: task coordinates, shape ``(m,)``;
- ``J(q) = ∂f/∂q``: shape ``(m, n)``;
- ``∂J/∂q``: shape ``(m, n, n)`` with ``dJ[r, c, k] = ∂J[r, c]/∂q_k``.

feasplan treats non-redundant arms, ``m = n``; the Robot type itself only needs
``m ≥ 1``.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import InvalidInput, did_you_mean
from ..util.arrays import as_vector
from ..util.fastcall import FastCall
from ..util.native import NativeWhenReady
from .limits import JointLimits

__all__ = ["Robot", "symbols"]

CENTRED_CACHE_SIZE = 16
"""Charts centred at distinct configurations a robot keeps (:meth:`Robot.centred_at`)."""



@dataclass(eq=False)
class Robot:
    """A serial robot as a casadi task map.

    Args:
        name: catalog name or a descriptive label.
        q: the casadi ``SX`` joint symbol, shape ``(n, 1)``.
        x: the casadi ``SX`` task map ``f(q)``, shape ``(m, 1)``.
        joint_names: ``n`` names.
        task_names: ``m`` names of the task coordinates (with units in brackets).
        limits: default joint limits.
        params: the parameters the robot was built from (for reports).
        named_configurations: named joint configurations, e.g. ``{"stretched": [0, 0]}``.
        recentre: for robots whose task chart has a centre (orientation charts of 6-DOF
            arms), a function ``q_ref -> Robot`` that rebuilds the robot with the chart
            centred at the pose of ``q_ref``; ``None`` when the chart has no centre.
        spec: the robot spec that rebuilds it with :func:`~feasplan.robots.make_robot`
            (a JSON-ready mapping ``{"model": name, param: value, …}``; set by
            ``make_robot``, ``None`` for robots built by hand).
        tip: for spatial chains, the casadi Function ``q -> (p (3, 1) [m], R (3, 3))`` of the
            tip frame in the base frame (``None`` for planar models).
        chart_centre: for pose tasks, the rotation ``R0`` (3, 3) the orientation chart is
            centred on (``φ = 0`` there; docs/method.md §1).
        chart: the orientation chart's name (``"quaternion"`` or ``"skew"``), for pose tasks.
        skeleton: the casadi Function ``q -> (3, k)`` of the arm's frame origins in the base
            frame [m], base first, tip last (planar models: ``z = 0``): what a drawing of the
            arm connects.
    """

    name: str
    q: ca.SX
    x: ca.SX
    joint_names: tuple[str, ...]
    task_names: tuple[str, ...]
    limits: JointLimits
    params: Mapping[str, object] = field(default_factory=dict)
    named_configurations: Mapping[str, np.ndarray] = field(default_factory=dict)
    recentre: Callable[[np.ndarray], Robot] | None = None
    spec: Mapping[str, object] | None = None
    tip: ca.Function | None = None
    chart_centre: np.ndarray | None = None
    chart: str | None = None
    skeleton: ca.Function | None = None

    def __post_init__(self) -> None:
        n, m = self.q.shape[0], self.x.shape[0]
        self._sizes = (int(n), int(m))  # read in every inner loop: casadi's shape costs µs a call
        if len(self.joint_names) != n or len(self.task_names) != m:
            raise InvalidInput(f"robot {self.name}: {n} joints / {m} task coordinates, but "
                               f"{len(self.joint_names)} joint names / {len(self.task_names)} task names")
        jac = ca.jacobian(self.x, self.q)
        djac = ca.jacobian(ca.vec(jac), self.q)  # (m*n, n), vec is column-major
        self._f = ca.Function("f", [self.q], [self.x])
        self._fj = ca.Function("fJ", [self.q], [self.x, jac])
        self._j = ca.Function("J", [self.q], [jac])
        self._all = ca.Function("kin", [self.q], [self.x, jac, djac])
        self._djac_sym = djac
        self._third: ca.Function | None = None
        self._fast_functions = {"J": self._j, "fJ": self._fj, "kin": self._all}
        if self.n_task == self.n_joints:
            self._fast_functions["Jdet"] = ca.Function("Jdet", [self.q], [jac, ca.det(jac), ca.sumsqr(jac)])
        self._threads = threading.local()  # each thread its own FastCall buffers
        self.named_configurations = {k: np.asarray(v, dtype=float)
                                     for k, v in self.named_configurations.items()}

    def _fast(self, name: str) -> FastCall:
        """The :class:`FastCall` of one of the robot's Functions for the calling thread (a
        FastCall evaluates into its own buffers: shared between threads, two calls would
        overwrite each other's results)."""
        calls = self._threads.__dict__
        fast = calls.get(name)
        if fast is None:
            fast = calls[name] = FastCall(self._fast_functions[name])
        return fast

    # -- sizes -------------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Number of joints ``n``."""
        return self._sizes[0]

    @property
    def n_task(self) -> int:
        """Number of task coordinates ``m``."""
        return self._sizes[1]

    @property
    def task_map_key(self) -> object:
        """What identifies this robot's task map across rebuilds, for caches of compiled
        functions: its spec and parameters (the chart's centre among them); a robot built by
        hand (no spec) only itself."""
        if self.spec is None:
            return ("object", id(self))
        return (repr(sorted(self.spec.items())), repr(sorted(self.params.items())), self.n_joints)

    def casadi_functions(self) -> tuple[ca.Function, ca.Function]:
        """``(f, J)`` as casadi Functions of ``q`` (usable on ``MX`` inside an NLP)."""
        return self._f, self._j

    # -- evaluation --------------------------------------------------------------------
    def every_joint(self, q: np.ndarray) -> tuple[tuple[str, ...], np.ndarray]:
        """The robot's every joint, locked ones included, in chain order: ``(names, values)``
        of ``q`` (shape ``(..., n)``) with each locked joint at its constant, shape
        ``(..., n + locked)``. An unlocked robot: its own names and ``q``."""
        names = self.params.get("all_joints")
        if not names:
            return tuple(self.joint_names), np.asarray(q, float)
        q = np.asarray(q, float)
        locked = dict(self.params.get("lock", {}))
        free = {name: i for i, name in enumerate(self.joint_names)}
        out = np.empty(q.shape[:-1] + (len(names),))
        for j, name in enumerate(names):
            out[..., j] = q[..., free[name]] if name in free else float(locked[name])
        return tuple(names), out

    def joint_unit(self, name: str) -> str:
        """The unit of joint ``name`` (locked ones too): ``"m"`` for a prismatic joint, else
        ``"rad"``."""
        return str(dict(self.params.get("joint_units", {})).get(name, "rad"))

    def check_q(self, q: object, name: str = "q") -> np.ndarray:
        """Return ``q`` as a finite ``(n,)`` float array, or raise InvalidInput."""
        return as_vector(q, self.n_joints, name)

    def fk(self, q: object) -> np.ndarray:
        """Task coordinates ``f(q)``, shape ``(m,)``."""
        return self._f(self.check_q(q)).full().ravel()

    def jacobian(self, q: object) -> np.ndarray:
        """Jacobian ``J(q) = ∂f/∂q``, shape ``(m, n)``."""
        return self._j(self.check_q(q)).full()

    def fk_jacobian(self, q: object) -> tuple[np.ndarray, np.ndarray]:
        """``(f(q), J(q))`` in one casadi call."""
        x, jac = self._fj(self.check_q(q))
        return x.full().ravel(), jac.full()

    def jacobian_unchecked(self, q: np.ndarray) -> np.ndarray:
        """``J(q)`` without the shape check, for inner loops (``q`` must be a float ``(n,)``)."""
        return self._fast("J")(q)[0]

    def jacobian_det_unchecked(self, q: np.ndarray) -> tuple[np.ndarray, float, float]:
        """``(J(q), det J, ‖J‖_F²)`` in one call, for inner loops (square Jacobians only)."""
        jac, det, sq = self._fast("Jdet")(q)
        return jac, float(det[0, 0]), float(sq[0, 0])

    def fk_jacobian_unchecked(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(f(q), J(q))`` without the shape check, for inner loops."""
        x, jac = self._fast("fJ")(q)
        return x.ravel(), jac

    def jacobian_derivative(self, q: object) -> np.ndarray:
        """``∂J/∂q``, shape ``(m, n, n)``: ``dJ[r, c, k] = ∂J[r, c]/∂q_k``."""
        return self.kinematics(q)[2]

    def kinematics(self, q: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(f(q), J(q), ∂J/∂q)`` with shapes ``(m,)``, ``(m, n)``, ``(m, n, n)``."""
        x, jac, djac = self._fast("kin")(self.check_q(q))
        m, n = self.n_task, self.n_joints
        return x.ravel(), jac, djac.reshape((m, n, n), order="F")

    def third_derivative(self, q: object) -> np.ndarray:
        """``∂³f/∂q_i∂q_j∂q_k``, shape ``(m, n, n, n)`` (built by AD on first use).

        ``D3[r, c, k, l] = ∂²J[r, c]/∂q_k∂q_l``: symmetric in ``c, k, l``.
        """
        if self._third is None:
            self._third = ca.Function("d3f", [self.q], [ca.jacobian(ca.vec(self._djac_sym), self.q)])
        m, n = self.n_task, self.n_joints
        flat = self._third(self.check_q(q)).full()  # (m*n*n, n), column-major stacking of (m, n, n)
        return flat.reshape((m, n, n, n), order="F")

    def fk_many(self, qs: object) -> np.ndarray:
        """``f`` at many configurations: ``qs`` shape ``(M, n)`` → ``(M, m)``."""
        qs = np.asarray(qs, dtype=float)
        if qs.ndim != 2 or qs.shape[1] != self.n_joints:
            raise InvalidInput(f"configurations must have shape (M, {self.n_joints}), got {qs.shape}")
        if qs.shape[0] == 0:
            return np.zeros((0, self.n_task))
        return np.asarray(self._mapped("f", qs.shape[0])(qs.T)).T

    def _mapped(self, which: str, count: int) -> ca.Function:
        """``f`` or ``J`` mapped over ``count`` configurations (kept per count; as native code once
        its library is compiled in the background, :class:`~feasplan.util.native.NativeWhenReady`)."""
        holders = self.__dict__.setdefault("_native", {})
        holder = holders.get(which)
        if holder is None:
            holder = holders[which] = NativeWhenReady(self._f if which == "f" else self._j)
        function = holder.current()
        maps = self.__dict__.setdefault("_maps", {})
        key = (which, function is not holder.function, count)
        if key not in maps:
            if len(maps) >= 64:
                maps.pop(next(iter(maps)))
            maps[key] = function.map(count)
        return maps[key]

    def jacobian_many(self, qs: object) -> np.ndarray:
        """``J`` at many configurations: ``qs`` shape ``(M, n)`` → ``(M, m, n)``."""
        qs = np.asarray(qs, dtype=float)
        if qs.ndim != 2 or qs.shape[1] != self.n_joints:
            raise InvalidInput(f"configurations must have shape (M, {self.n_joints}), got {qs.shape}")
        m, n, M = self.n_task, self.n_joints, qs.shape[0]
        if M == 0:
            return np.zeros((0, m, n))
        flat = np.asarray(self._mapped("J", M)(qs.T))  # (m, n*M): blocks of columns
        return flat.reshape(m, M, n).transpose(1, 0, 2)

    def configuration(self, value: object, name: str = "q") -> np.ndarray:
        """A joint vector ``(n,)`` [rad] from ``n`` numbers or the name of a named configuration.

        Raises:
            InvalidInput: naming ``name``, the value and what is allowed (the named
                configurations, with the closest one to a misspelt name).
        """
        names = ", ".join(sorted(self.named_configurations)) or "none"
        allowed = (f"{self.n_joints} finite numbers ({', '.join(self.joint_names)}) [rad] or a "
                   f"named configuration of {self.name} ({names})")
        if isinstance(value, str):
            if value in self.named_configurations:
                return self.named_configurations[value].copy()
            raise InvalidInput(f"{name}: {self.name} has no named configuration {value!r}"
                               f"{did_you_mean(value, self.named_configurations)}; allowed: {allowed}",
                               field=name)
        return as_vector(value, self.n_joints, name, allowed=allowed)

    def centred_at(self, q_ref: object) -> Robot:
        """This robot with its task chart centred at the pose of ``q_ref`` (joint values or a
        named configuration), or itself when its chart has no centre."""
        if self.recentre is None:
            return self
        q = self.configuration(q_ref, "q_ref")
        key = q.tobytes()
        cache = self.__dict__.setdefault("_centred", {})
        if key not in cache:  # a batch centres the same robot at the same q for each problem
            if len(cache) >= CENTRED_CACHE_SIZE:
                cache.pop(next(iter(cache)))
            robot = self.recentre(q)
            robot.spec = self.spec
            cache[key] = robot
        return cache[key]

    def geometric_jacobian(self, q: object) -> np.ndarray:
        """The geometric Jacobian ``[J_v; J_ω]`` (6, n) of the tip in the base frame: linear
        velocity [m/s] and angular velocity [rad/s] per joint speed, ``J_ω`` from
        ``[ω_i]× = (∂R/∂q_i) Rᵀ`` (by casadi AD). Planar models (no tip frame): the task
        Jacobian. This is the Jacobian MoveIt Servo takes the condition number of.
        """
        if self.tip is None:
            return self.jacobian(q)
        if getattr(self, "_geo", None) is None:
            p, R = self.tip(self.q)
            dR = ca.jacobian(ca.vec(R), self.q)  # (9, n), vec column-major
            cols = []
            for i in range(self.n_joints):
                W = ca.mtimes(ca.reshape(dR[:, i], 3, 3), R.T)
                cols.append(0.5 * ca.vertcat(W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]))
            self._geo = ca.Function("J_geo", [self.q], [ca.vertcat(ca.jacobian(p, self.q), ca.horzcat(*cols))])
        return np.asarray(self._geo(self.check_q(q)), float)

    def condition_number(self, q: object) -> float:
        """``κ = σ₁/σ_min`` of :meth:`geometric_jacobian` at ``q`` (``inf`` at a singularity)."""
        s = np.linalg.svd(self.geometric_jacobian(q), compute_uv=False)
        return float("inf") if s[-1] <= 0 else float(s[0] / s[-1])

    def skeleton_points(self, q: object) -> np.ndarray:
        """The frame origins at ``q``, shape ``(k, 3)`` [m] (base first); the tip alone
        (planar: ``(x, y, 0)``) when the model has no skeleton."""
        if self.skeleton is not None:
            return np.asarray(self.skeleton(self.check_q(q)), float).T
        if self.tip is not None:
            return self.tip_pose(q)[0][None, :]
        x = self.fk(q)
        return np.array([[x[0], x[1] if x.size > 1 else 0.0, 0.0]])

    def tip_pose(self, q: object) -> tuple[np.ndarray, np.ndarray]:
        """The tip frame at ``q``: position ``p`` (3,) [m] and rotation ``R`` (3, 3), in the
        base frame.

        Raises:
            InvalidInput: the robot has no spatial tip frame (a planar model).
        """
        if self.tip is None:
            raise InvalidInput(f"robot {self.name} has no spatial tip frame (a planar model)")
        p, R = self.tip(self.check_q(q))
        return np.asarray(p, float).ravel(), np.asarray(R, float)

    def __repr__(self) -> str:
        def short(v: object) -> str:
            if isinstance(v, (list, tuple, np.ndarray)):
                return "[" + " ".join(f"{float(x):.4g}" for x in np.ravel(v)) + "]"
            return f"{v:.6g}" if isinstance(v, float) else str(v)

        params = ",".join(f"{k}={short(v)}" for k, v in self.params.items() if k != "all_joints")
        return f"Robot({self.name}{':' + params if params else ''}, n={self.n_joints})"


def symbols(n: int) -> ca.SX:
    """A casadi joint symbol of shape ``(n, 1)``."""
    return ca.SX.sym("q", n)


def stack(exprs: Sequence[ca.SX]) -> ca.SX:
    """Vertically stack scalar casadi expressions."""
    return ca.vertcat(*exprs)
