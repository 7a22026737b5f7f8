"""Many problems: jobs, engines (this process, worker processes, a Dask cluster), the output
folder."""

from .run import BatchResult, run_batch

__all__ = ["BatchResult", "run_batch"]
