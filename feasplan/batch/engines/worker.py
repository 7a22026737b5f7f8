"""The worker process of :class:`~feasplan.batch.engines.local.LocalPool`: ``python -m
feasplan.batch.engines.worker READ_FD WRITE_FD``.

It warms up (:func:`feasplan.batch.warmup.warm_imports`), says ``"ready"``, then answers each
``(job, outputs)`` it receives with :func:`feasplan.batch.jobs.run_job`'s result, until it gets
``None`` or its pipe closes. It ignores SIGINT (the batch's process handles Ctrl-C and
stops its workers) and ends itself if the batch's process goes away.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

PARENT_POLL = 0.5
"""How often [s] a worker checks that the process that started it is still there."""


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(PARENT_POLL)
        if os.getppid() != parent:
            os._exit(3)


def main(read_fd: int, write_fd: int) -> None:
    """Serve jobs over the two pipe ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()
    from multiprocessing.connection import Connection

    inbox, outbox = Connection(read_fd, writable=False), Connection(write_fd, readable=False)
    from ..jobs import run_job
    from ..warmup import warm_imports

    try:
        warm_imports()
        outbox.send("ready")
        while True:
            try:
                message = inbox.recv()
            except EOFError:
                return
            if message is None:
                return
            job, outputs = message
            outbox.send(run_job(job, outputs))
    except (BrokenPipeError, ConnectionResetError):  # the batch is gone (Ctrl-C, kill): leave quietly
        os._exit(0)


if __name__ == "__main__":
    main(int(sys.argv[1]), int(sys.argv[2]))
