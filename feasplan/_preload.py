"""The forkserver's preload (:mod:`feasplan.batch`): importing it warms the process."""

from .warmup import warm_imports

warm_imports()
