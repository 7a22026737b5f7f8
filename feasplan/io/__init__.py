"""Problem files in and result files out: the schema, its messages, problems onto requests,
the safe YAML loader."""

from .loader import LoadedProblem, load_problems

__all__ = ["LoadedProblem", "load_problems"]
