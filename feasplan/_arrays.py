"""Shape and value checks at the API boundary (casadi broadcasts scalars silently)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .errors import InvalidInput


def as_vector(value: object, size: int, name: str, *, positive: bool = False) -> np.ndarray:
    """Return ``value`` as a finite float vector of shape ``(size,)`` or raise InvalidInput.

    Args:
        value: anything numpy can turn into a 1-D array.
        size: the required length.
        name: the field name used in the error message.
        positive: also require every entry > 0.
    """
    if isinstance(value, (str, bytes)):
        raise InvalidInput(f"{name} must be a list of {size} numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name} must be a list of {size} numbers, got {value!r}") from None
    if arr.ndim != 1 or arr.shape[0] != size:
        raise InvalidInput(
            f"{name} must have {size} entries, got shape {arr.shape}: {_short(value)}"
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidInput(f"{name} must be finite, got {_short(value)}")
    if positive and not np.all(arr > 0):
        raise InvalidInput(f"{name} must be positive, got {_short(value)}")
    return arr.copy()


def _short(value: object) -> str:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def fmt_vec(v: Sequence[float] | np.ndarray, digits: int = 4) -> str:
    """Format a vector as ``[a, b, c]`` with ``digits`` significant digits."""
    return "[" + ", ".join(f"{float(x) + 0.0:.{digits}g}" for x in np.ravel(v)) + "]"
