"""What ``feasplan analyze`` adds to a configuration's summary
(:meth:`~feasplan.analysis.singularity.Singularity.summary`): the lost directions and their
forms at a singular configuration (with ``--direction``, the verdict on the line along it),
and the nearest singular configuration at a near-singular one. Each report is the JSON keys
and the text rows it adds; :func:`analyze_report` is both."""

from __future__ import annotations

import numpy as np

from ..util.arrays import fmt_vec
from .corank import lost_directions
from .singularity import Singularity
from .start_state import NEAR_SINGULAR_DISTANCE, nearest_singular
from .svd import NEAR_SINGULAR_RTOL

__all__ = ["analyze_report", "lost_directions_report", "near_singular_report"]

Rows = list[tuple[str, str]]


def analyze_report(s: Singularity, direction: object | None = None) -> tuple[dict[str, object], Rows]:
    """Both reports of ``s``: the JSON keys and the text rows."""
    lost_doc, lost_rows = lost_directions_report(s, direction)
    near_doc, near_rows = near_singular_report(s)
    return {**lost_doc, **near_doc}, [*lost_rows, *near_rows]


def lost_directions_report(s: Singularity, direction: object | None = None) -> tuple[dict[str, object], Rows]:
    """What ``feasplan analyze`` adds at a singular configuration: the JSON keys of
    :meth:`LostDirections.to_dict` (and, with ``direction``, ``direction_verdict``: the
    :meth:`~LostDirections.reach` of the line along it, at rank ``≤ n − 2``) and the rows of
    the text summary."""
    if not s.is_singular:
        return {}, []
    lost = lost_directions(s)
    doc = lost.to_dict()
    rows = [("lost directions / kernel", f"k = {lost.k}, d = {lost.d}")]
    if lost.k > 1:
        for i, form in enumerate(lost.forms):
            rows.append((f"A{i + 1} = V0ᵀS{i + 1}V0", np.array2string(form, precision=4, suppress_small=True)
                         .replace("\n", "")))
    if direction is not None and lost.k > 1:
        d = np.asarray(direction, float)
        reach = lost.reach(d)
        doc["direction_verdict"] = {
            "direction": d.tolist(), "verdict": reach.kind.value, "reason": reach.why.reason.value,
            "message": reach.message, "from_rest": reach.from_rest,
            "branches": {str(b): w.tolist() for b, w in reach.joint_velocities.items()},
            "restores_every_lost_direction": {str(b): v for b, v in reach.regular.items()},
            "certificate": None if reach.certificate is None else reach.certificate.tolist(),
            "lost_direction": None if reach.lost_direction is None else reach.lost_direction.tolist(),
            "margin": None if reach.certificate is None else reach.margin}
        rows.append(("line along " + fmt_vec(d), f"{reach.kind}: {reach.message}"))
        for b, w in reach.joint_velocities.items():
            rows.append((f"  branch {b:+d}", f"w(0) = {fmt_vec(w)}"))
    return doc, rows


def near_singular_report(s: Singularity) -> tuple[dict[str, object], Rows]:
    """What ``feasplan analyze`` adds at a regular but near-singular configuration
    (``σ_min/σ₁ < NEAR_SINGULAR_RTOL``): the JSON key ``near_singular`` (``condition_number``,
    ``nearest_singular`` q* and its ``distance`` [rad], or ``None`` when none lies within
    :data:`NEAR_SINGULAR_DISTANCE`) and the text rows; nothing elsewhere."""
    sv = s.singular_values
    if s.is_singular or not sv[-1] < NEAR_SINGULAR_RTOL * sv[0]:
        return {}, []
    q_star = nearest_singular(s.robot, s.q)
    kappa = float(sv[0] / sv[-1])
    doc: dict[str, object] = {"condition_number": kappa, "nearest_singular": None, "distance": None}
    if q_star is None:
        row = f"no singular configuration within {NEAR_SINGULAR_DISTANCE:g} rad"
    else:
        distance = float(np.linalg.norm(q_star - s.q))
        doc.update(nearest_singular=q_star.tolist(), distance=distance)
        row = (f"q* = {np.round(q_star, 6).tolist()}, {distance:.3g} rad away (a plan from q is a measured "
               "start: it goes through q*, or leaves directly when that is shorter)")
    return {"near_singular": doc}, [("nearest singular", row)]
