"""Frozen value objects whose constructors parse their inputs."""

from __future__ import annotations

__all__ = ["set_fields"]


def set_fields(obj: object, **values: object) -> None:
    """Store the checked ``values`` of a frozen dataclass ``obj`` from its own ``__init__``.

    The classes that use it declare ``init=False`` and the types they store; their
    ``__init__`` takes what a caller may give (a name, a list, a mapping), checks it, and
    stores the normalised value here, the one place such an object is written.
    """
    for name, value in values.items():
        object.__setattr__(obj, name, value)
