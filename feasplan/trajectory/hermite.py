r"""The cubic Hermite basis: the interpolant of values and slopes at the ends of an interval.

On ``[t0, t0 + h]`` with ``s = (t − t0)/h``:

.. math:: p(s) = h_{00}(s)\,p_0 + h_{10}(s)\,h\,m_0 + h_{01}(s)\,p_1 + h_{11}(s)\,h\,m_1,

``h00 = 2s³ − 3s² + 1``, ``h10 = s³ − 2s² + s``, ``h01 = −2s³ + 3s²``, ``h11 = s³ − s²``; its
derivative in ``t`` is the same sum of the basis' derivatives, divided by ``h``. Position and
slope are continuous where intervals meet and equal the given ones at the ends.
"""

from __future__ import annotations

import numpy as np

__all__ = ["hermite_basis"]


def hermite_basis(s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """``(values, derivatives)`` of ``(h00, h10, h01, h11)`` at ``s`` (in ``[0, 1]``), each shaped
    ``(4,) + shape(s)``; the derivatives are in ``s`` (divide by ``h`` for ``t``)."""
    s = np.asarray(s, dtype=float)
    values = np.stack([2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2])
    derivatives = np.stack([6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s])
    return values, derivatives
