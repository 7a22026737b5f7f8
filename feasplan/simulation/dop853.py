"""The Dormand–Prince 8(5,3) tableau (Hairer, Nørsett & Wanner), as scipy ships it.

The fixed-step verification (:mod:`feasplan.simulation.simulator`) needs only the coefficients
``A`` (stages × stages), ``B`` (stages,), ``C`` (stages,) and ``N_STAGES = 12``, which live in
``scipy/integrate/_ivp/dop853_coefficients.py`` — a numpy-only file. Importing it the usual
way imports all of ``scipy.integrate`` first (~0.3 s of start-up, scipy.optimize and
scipy.sparse with it), so the file is loaded on its own; if scipy's layout ever changes,
the usual import is the fallback.
"""

from __future__ import annotations

import importlib.util
import os
import types

__all__ = ["dop853_tableau"]

_TABLEAU: types.ModuleType | None = None


def dop853_tableau() -> types.ModuleType:
    """The module holding ``A``, ``B``, ``C``, ``N_STAGES`` (loaded once)."""
    global _TABLEAU
    if _TABLEAU is None:
        import scipy

        path = os.path.join(os.path.dirname(scipy.__file__), "integrate", "_ivp", "dop853_coefficients.py")
        spec = importlib.util.spec_from_file_location("feasplan.simulation._dop853_coefficients", path)
        if spec is not None and spec.loader is not None and os.path.exists(path):
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
        else:  # pragma: no cover - a scipy without that file
            from scipy.integrate._ivp import dop853_coefficients as module
        _TABLEAU = module
    return _TABLEAU
