"""Analyses kept per robot: the laws' limit form, the servo and the simulator ask for the
same singular configuration again and again (a 2R line exit: 6 calls, 3 configurations)."""

from __future__ import annotations

from collections import OrderedDict

from ..robots.robot import Robot
from .singularity import Singularity, analyze_in_chart

__all__ = ["analyze_in_chart_cached", "ANALYSES_PER_ROBOT"]

ANALYSES_PER_ROBOT = 8
"""Analyses :func:`analyze_in_chart_cached` keeps per robot (the last ones used)."""


def analyze_in_chart_cached(robot: Robot, q: object, assume_rank: int | None = None) -> Singularity:
    """:func:`~feasplan.analysis.singularity.analyze_in_chart`, kept on the robot for the last
    :data:`ANALYSES_PER_ROBOT` ``(q, assume_rank)`` (freed with the robot; safe from several
    threads). Callers must not modify the result's arrays."""
    q = robot.configuration(q)
    key = (q.tobytes(), assume_rank)
    kept = robot.__dict__.setdefault("_analyses", OrderedDict())  # on the robot: freed with it
    found = kept.get(key)
    if found is None:
        found = analyze_in_chart(robot, q, assume_rank)
        kept[key] = found
        if len(kept) > ANALYSES_PER_ROBOT:
            try:
                kept.popitem(last=False)
            except KeyError:  # another thread emptied it in between
                pass
    else:
        try:
            kept.move_to_end(key)
        except KeyError:  # another thread dropped it in between: it is still a valid analysis
            pass
    return found
