"""What a planning process imports before its first plan, in one place.

A plan needs toppra (without its ``matplotlib.pyplot``: :func:`feasplan.planning.timing.toppra.import_toppra`),
osqp with scipy.sparse, and scipy.interpolate; ``import feasplan`` alone imports none of
them (~0.6 s together), so that start-up stays short for commands that do not plan.
:func:`warm_imports` imports them; each worker process (:mod:`feasplan.batch.engines.worker`)
does it before it says it is ready, so its first problem starts warm.
"""

from __future__ import annotations

import importlib

__all__ = ["warm_imports", "PLANNING_MODULES"]

PLANNING_MODULES = ("feasplan.batch.run", "feasplan.planning", "osqp", "scipy.sparse", "scipy.interpolate")
"""Imported by :func:`warm_imports` (with toppra)."""


def warm_imports() -> None:
    """Import everything a plan needs (idempotent; ~0.6 s the first time in a process)."""
    from ..planning.timing.toppra import import_toppra

    for name in PLANNING_MODULES:
        importlib.import_module(name)
    import_toppra()
