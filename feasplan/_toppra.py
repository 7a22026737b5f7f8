"""toppra, imported without paying for ``matplotlib.pyplot``.

``toppra/algorithm/algorithm.py`` does ``import matplotlib.pyplot as plt`` at import time
(for its plotting helpers only): ~0.3 s of every process's first plan, more than the plan.
:func:`import_toppra` imports toppra with placeholder modules standing in for
``matplotlib`` and ``matplotlib.pyplot``; toppra keeps a reference to the placeholder,
which imports the real module on first attribute access (toppra's plots still work). The
placeholders are taken out of ``sys.modules`` afterwards, so any later
``import matplotlib`` (feasplan's own plots) gets the real package.
"""

from __future__ import annotations

import importlib
import logging
import sys
import types

__all__ = ["import_toppra"]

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
