"""Compact JSON bytes for result documents and exports: orjson when installed (a result
document of a 2R plan in 0.18 ms instead of the standard library's 3.6 ms; a UR5's 0.56
instead of 12.4), else :mod:`json` with the same meaning.

Both write strict JSON on one line, keys as strings, NaN and ±inf as ``null`` (orjson's
rule; the documents carry none — :func:`feasplan.util.values.plain` turns them into
``None`` first). The two differ only in how a number is spelled (``1e-05`` against
``1e-5``); parsed back they are the same document.
"""

from __future__ import annotations

import json
import math

__all__ = ["json_bytes"]

try:
    import orjson as _orjson
except ImportError:  # pragma: no cover - orjson is a dependency; the fallback keeps feasplan working
    _orjson = None


def _finite(value: object) -> object:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def json_bytes(document: object) -> bytes:
    """``document`` (dicts, lists, str, numbers, bools, None; numpy arrays and scalars too with
    orjson) as compact UTF-8 JSON."""
    if _orjson is not None:
        return _orjson.dumps(document, option=_orjson.OPT_NON_STR_KEYS | _orjson.OPT_SERIALIZE_NUMPY)
    return json.dumps(_finite(document), separators=(",", ":"), allow_nan=False, ensure_ascii=False).encode()
