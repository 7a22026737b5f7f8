"""How :func:`~feasplan.planning.plan` computes what it computes (never what it finds).

Each fast path has an oracle it can be switched back to, so that tests compare the two on
the same request instead of flipping module globals.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["PlanOptions", "DEFAULT_OPTIONS"]


@dataclass(frozen=True)
class PlanOptions:
    """Switches between the compiled fast paths and the Python oracles they replace.

    Attributes:
        compiled_lift: lift Bézier task paths with casadi's CVODES
            (:mod:`feasplan.planning.stages.compiled_lift`) before the Python DOP853 lift;
            ``False``: the DOP853 lift alone.
        compiled_verification: step the regular interior of an open-loop verification with
            the compiled DOP853 stepper (:mod:`feasplan.control.compiled`); ``False``: the
            Python law takes every step.
    """

    compiled_lift: bool = True
    compiled_verification: bool = True


DEFAULT_OPTIONS = PlanOptions()
"""Both fast paths on."""
