"""Jobs on a ``dask.distributed`` cluster (``feasplan plan DIR --scheduler tcp://HOST:8786``).

The cluster is started the usual way (``dask scheduler``; ``dask worker tcp://HOST:8786``
on each machine) with feasplan installed on every worker. Jobs go out in chunks
(:func:`chunk_size`: ~1 ms of Dask overhead a task, so not one problem a task); each Dask
worker plans its chunks through one persistent :class:`~feasplan.batch.engines.local.LocalPool`
process of its own (warm: robots and casadi functions are built once per worker and
reused), so a problem's timeout kills only that process and a crash inside a problem is
retried once, exactly as locally. Results stream back with ``as_completed`` and the
client writes them (the workers need no access to the output folder). A Dask worker lost
mid-batch loses no problem: the scheduler runs its chunks elsewhere.

``dask[distributed]`` is an optional extra (``pip install feasplan[dask]``).
"""

from __future__ import annotations

import logging
import math
import socket
import sys
import threading
from collections.abc import Iterator, Sequence

from ...errors import InvalidInput
from ...reasons import Reason
from ..jobs import Job, JobResult, Outputs, failed_result

__all__ = ["DaskEngine", "chunk_size", "MIN_CHUNK", "MAX_CHUNK"]

MIN_CHUNK = 10
"""Fewest problems a Dask task carries (when there are that many)."""

MAX_CHUNK = 50
"""Most problems a Dask task carries: a lost worker costs at most this much rework."""

CONNECT_TIMEOUT = 10.0
"""Seconds to reach the scheduler before giving up with a clear message."""


def chunk_size(jobs: int, workers: int) -> int:
    """Problems per task: about four tasks per worker, within [MIN_CHUNK, MAX_CHUNK]."""
    if jobs <= 0:
        return 1
    return max(1, min(jobs, MAX_CHUNK, max(MIN_CHUNK, math.ceil(jobs / (4 * max(workers, 1))))))


_POOL = None
_POOL_LOCK = threading.Lock()


def plan_chunk(jobs: Sequence[Job], outputs: Outputs, timeout: float | None) -> list[JobResult]:
    """Dask task: plan ``jobs`` in this Dask worker's own persistent worker process."""
    from .local import LocalPool

    global _POOL
    with _POOL_LOCK:  # one planning process per Dask worker, whatever its thread count
        if _POOL is None or _POOL.timeout != timeout:
            if _POOL is not None:
                _POOL.close()
            _POOL = LocalPool(1, timeout)
        return list(_POOL.run(jobs, outputs))


def _reachable(address: str) -> None:
    """Fail at once where nothing listens at a ``tcp://HOST:PORT`` address (a refused
    connection; ``OSError``) instead of after the client's :data:`CONNECT_TIMEOUT` of retries."""
    from urllib.parse import urlsplit

    parts = urlsplit(address)
    if parts.scheme == "tls":
        import dask

        if not dask.config.get("distributed.comm.tls.client.cert", None):
            raise ValueError("a tls:// scheduler needs Dask's TLS settings (distributed.comm.tls.ca-file and "
                             "client cert/key in the Dask configuration); none are set")
    if parts.scheme not in ("tcp", "tls", "inproc", "ucx", "ws", "wss", ""):
        raise ValueError(f"unknown scheme {parts.scheme!r}")
    if parts.scheme != "tcp" or parts.hostname is None or parts.port is None:
        return
    with socket.create_connection((parts.hostname, parts.port), timeout=CONNECT_TIMEOUT):
        pass


class DaskEngine:
    """Chunks of jobs on the cluster at ``address``.

    Raises:
        InvalidInput: dask.distributed is not installed, or the scheduler cannot be reached.
    """

    def __init__(self, address: str, timeout: float | None, chunk: int | None = None) -> None:
        try:
            import distributed
        except ImportError:
            raise InvalidInput("--scheduler needs dask.distributed: pip install 'feasplan[dask]'",
                               field="scheduler") from None
        self.timeout = timeout
        self.chunk = chunk
        self.address = address
        self._client_log_level = logging.getLogger("distributed.client").level
        try:
            _reachable(address)
            self.client = distributed.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as err:
            raise InvalidInput(f"--scheduler {address!r}: cannot reach a Dask scheduler there ({err}); "
                               "allowed: the address a running `dask scheduler` prints, e.g. "
                               "tcp://HOST:8786", field="scheduler") from None
        self._futures: list = []

    def workers(self) -> int:
        """Dask workers connected now."""
        return len(self.client.scheduler_info().get("workers", {}))

    def run(self, jobs: Sequence[Job], outputs: Outputs) -> Iterator[JobResult]:
        """Plan ``jobs`` on the cluster; yields results chunk by chunk as chunks finish."""
        from distributed import as_completed

        size = self.chunk or chunk_size(len(jobs), self.workers())
        chunks = [list(jobs[i:i + size]) for i in range(0, len(jobs), size)]
        owner = {}
        for chunk in chunks:
            future = self.client.submit(plan_chunk, chunk, outputs, self.timeout, pure=False)
            owner[future.key] = chunk
            self._futures.append(future)
        logging.getLogger("distributed.client").setLevel(logging.CRITICAL)  # until close(): a lost scheduler
        lost = False  # is our one line, not the client's tracebacks and reconnection errors
        try:
            for future in as_completed(self._futures, loop=self.client.loop):
                try:
                    results = future.result()
                except Exception as err:  # the task failed (after the scheduler's retries), or the scheduler
                    text = f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}"
                    if self.client.status != "running" and not lost:  # the scheduler is gone, not one task
                        lost = True
                        print(f"feasplan plan: the Dask scheduler at {self.address} was lost; the problems it "
                              "held are failed (transient: --resume plans them again)", file=sys.stderr)
                    results = [failed_result(job, f"Dask task failed: {text}", Reason.WORKER_LOST)
                               for job in owner[future.key]]
                yield from results
        finally:
            self.cancel()

    def cancel(self) -> None:
        """Cancel what has not finished."""
        futures, self._futures = self._futures, []
        if futures:
            try:
                self.client.cancel(futures, force=True)
            except Exception:  # the client may be going away already
                pass

    def kill_now(self) -> None:
        """Nothing local to kill (the cluster's workers are not ours)."""

    def close(self) -> None:
        """Cancel and disconnect."""
        self.cancel()
        try:
            self.client.close()
        except Exception:
            pass
        logging.getLogger("distributed.client").setLevel(self._client_log_level)
