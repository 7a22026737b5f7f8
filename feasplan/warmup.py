"""What a planning process imports before its first plan, in one place.

A plan needs toppra (without its ``matplotlib.pyplot``: :func:`feasplan._toppra.import_toppra`),
osqp with scipy.sparse, and scipy.interpolate; ``import feasplan`` alone imports none of
them (~0.6 s together), so that start-up stays short for commands that do not plan.
:func:`warm_imports` imports them; worker processes do it before they are forked
(``feasplan._preload`` is the forkserver's preload), so each worker starts warm.
"""

from __future__ import annotations

import importlib

__all__ = ["warm_imports", "PLANNING_MODULES"]

PLANNING_MODULES = ("feasplan.batch", "feasplan.planning", "osqp", "scipy.sparse", "scipy.interpolate")
"""Imported by :func:`warm_imports` (with toppra)."""


def warm_imports() -> None:
    """Import everything a plan needs (idempotent; ~0.6 s the first time in a process)."""
    from ._toppra import import_toppra

    for name in PLANNING_MODULES:
        importlib.import_module(name)
    import_toppra()
