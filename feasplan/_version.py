"""The version of feasplan (also in pyproject.toml; a result records the version that made it)."""

__version__ = "0.1.0"
