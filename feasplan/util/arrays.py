"""Shape and value checks at the API boundary (casadi broadcasts scalars silently), and
short, safe renderings of values for messages."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import InvalidInput

__all__ = ["as_vector", "as_scalar", "is_number", "short_repr", "fmt_vec", "entries"]


def is_number(value: object) -> bool:
    """A real number that is not a bool (YAML's ``true`` is not 1)."""
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))


def _to_float(value: object) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except OverflowError:  # an int too large for a float
        return math.inf


def _fail(field: str, reason: str, value: object, allowed: str | None) -> InvalidInput:
    msg = f"{field}: {reason}, got {short_repr(value)}"
    if allowed:
        msg += f"; allowed: {allowed}"
    return InvalidInput(msg, field=field)


def entries(count: int) -> str:
    """``"1 entry"``, ``"3 entries"``."""
    return f"{count} entr{'y' if count == 1 else 'ies'}"


def as_vector(value: object, size: int, field: str, *, allowed: str | None = None,
              positive: bool = False, nonnegative: bool = False) -> np.ndarray:
    """``value`` as a finite float vector of shape ``(size,)``, or InvalidInput.

    Args:
        value: a list, tuple or 1-D array of numbers (bools are not numbers).
        size: the required length.
        field: the field path named in the message (``"limits.joint_velocity"``).
        allowed: what is allowed, for the message (default: ``"{size} finite numbers"``).
        positive: require every entry > 0.
        nonnegative: require every entry ≥ 0.

    Returns:
        A new read-only array.

    Raises:
        InvalidInput: ``"{field}: {what is wrong}, got {value}; allowed: {allowed}"``, with
            ``err.field = field``.
    """
    if (isinstance(value, np.ndarray) and value.dtype == np.float64 and value.shape == (size,)
            and np.isfinite(value).all() and (not positive or (value > 0).all())
            and (not nonnegative or (value >= 0).all())):  # the inner loops' case: no per-entry checks
        out = value.copy()
        out.setflags(write=False)
        return out
    allowed = allowed or (f"{size} {'positive ' if positive else ''}finite numbers")
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise _fail(field, f"must be a list of {size} numbers", value, allowed)
        items: Sequence[object] = value.tolist()
    elif isinstance(value, (list, tuple)):
        items = value
    else:
        raise _fail(field, f"must be a list of {size} numbers", value, allowed)
    if len(items) != size:
        raise _fail(field, f"has {entries(len(items))}, needs {size}", value, allowed)
    out = np.empty(size)
    for i, v in enumerate(items):
        if not is_number(v):
            raise _fail(field, f"entry {i + 1} is not a number", value, allowed)
        out[i] = _to_float(v)
        if not math.isfinite(out[i]):
            raise _fail(field, f"entry {i + 1} is not finite", value, allowed)
        if positive and not out[i] > 0:
            raise _fail(field, f"entry {i + 1} is not positive", value, allowed)
        if nonnegative and not out[i] >= 0:
            raise _fail(field, f"entry {i + 1} is negative", value, allowed)
    out.setflags(write=False)
    return out


def as_scalar(value: object, field: str, *, allowed: str, positive: bool = False,
              nonnegative: bool = False) -> float:
    """``value`` as a finite float, or InvalidInput naming ``field`` (as :func:`as_vector`)."""
    if not is_number(value):
        raise _fail(field, "must be a number", value, allowed)
    x = _to_float(value)
    if not math.isfinite(x):
        raise _fail(field, "must be finite", value, allowed)
    if positive and not x > 0:
        raise _fail(field, "must be positive", value, allowed)
    if nonnegative and not x >= 0:
        raise _fail(field, "must not be negative", value, allowed)
    return x


def short_repr(value: object, width: int = 80) -> str:
    """``repr(value)`` cut to ``width`` characters, built lazily: aliased YAML data can be
    astronomically large, and a huge int has more digits than Python will print."""
    parts: list[str] = []
    left = [width + 1]

    def emit(text: str) -> None:
        parts.append(text[: max(left[0], 0)])
        left[0] -= len(text)

    def walk(v: object, depth: int) -> None:
        if left[0] <= 0:
            return
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if isinstance(v, (list, tuple)) and depth < 20:
            emit("[")
            for i, item in enumerate(v):
                if left[0] <= 0:
                    return
                if i:
                    emit(", ")
                walk(item, depth + 1)
            emit("]")
        elif isinstance(v, Mapping) and depth < 20:
            emit("{")
            for i, (k, item) in enumerate(v.items()):
                if left[0] <= 0:
                    return
                emit((", " if i else "") + _atom(k) + ": ")
                walk(item, depth + 1)
            emit("}")
        else:
            emit(_atom(v))

    walk(value, 0)
    text = "".join(parts)
    return text if left[0] >= 0 and len(text) <= width else text[: width - 3] + "..."


def _atom(value: object) -> str:
    if isinstance(value, (list, tuple, Mapping)):
        return "[…]" if not isinstance(value, Mapping) else "{…}"
    if isinstance(value, (np.floating, np.integer)):
        value = value.item()
    try:
        text = repr(value)
    except ValueError:  # an int with more digits than Python prints
        return "<a very large integer>"
    return text if len(text) <= 200 else text[:197] + "..."


def fmt_vec(v: Sequence[float] | np.ndarray, digits: int = 4) -> str:
    """Format a vector as ``[a, b, c]`` with ``digits`` significant digits; entries below
    ``1e-12`` of the largest are round-off and print as 0."""
    arr = np.ravel(np.asarray(v, dtype=float))
    with np.errstate(invalid="ignore"):
        scale = float(np.max(np.abs(arr), initial=0.0))
        arr = np.where(np.abs(arr) <= 1e-12 * scale, 0.0, arr)
    return "[" + ", ".join(f"{float(x) + 0.0:.{digits}g}" for x in arr) + "]"
