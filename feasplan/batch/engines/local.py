"""Jobs in this process (:class:`InProcess`) or in worker processes here (:class:`LocalPool`).

:class:`LocalPool` keeps ``workers`` processes (:mod:`feasplan.batch.engines.worker`, started with
``subprocess`` — allowed inside a Dask worker, unlike ``multiprocessing`` children), hands
each its jobs over a pipe (:data:`PREFETCH` ahead) and waits on all of them at once
(``multiprocessing.connection.wait``):

- **Timeout.** A job running longer than ``timeout`` seconds has its worker killed
  (SIGKILL: a worker inside ipopt or CVODES cannot be asked) and is reported ``failed``,
  "timed out after N s"; a fresh worker takes its place. The clock starts when the job is
  handed over, after the worker's warm-up.
- **A dead worker** costs only its own job: the job is retried once on a fresh worker,
  then reported ``failed`` with how the worker ended.
- **Stopping.** Closing the pool (or leaving :meth:`LocalPool.run` by an exception, such as
  the batch's interrupt) kills every worker at once and waits for them.
"""

from __future__ import annotations

import collections
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from multiprocessing.connection import Connection, wait

from ...errors import PlanningError
from ...io.loader import LoadedProblem
from ...reasons import Reason
from ..jobs import Job, JobResult, Outputs, failed_result, run_job

__all__ = ["LocalPool", "InProcess", "DEFAULT_TIMEOUT", "RETRIES", "timeout_message"]

DEFAULT_TIMEOUT = 120.0
"""Seconds a problem may take by default (``--timeout``): a shipped problem takes under
1 s, a jerk-limited UR5 plan under 1 s; past two minutes something is wrong."""

RETRIES = 1
"""A job whose worker died is started again this many times before it is ``failed``."""

PREFETCH = 2
"""Jobs handed to a worker ahead: the next one waits in its pipe while it plans, so it never
idles while this process writes a result (its timeout starts when it starts)."""

START_FAILURES = 3
"""Workers that die before their warm-up ends, in a row, before the pool gives up."""


def timeout_message(timeout: float) -> str:
    """The message of a problem stopped by the timeout."""
    return f"timed out after {timeout:g} s (--timeout)"


def _ended(returncode: int | None) -> str:
    if returncode is None:
        return "its pipe closed"
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exit code {returncode}"


PIPE_BYTES = 1 << 20
"""Capacity asked for the pipe a worker sends results through (Linux ``F_SETPIPE_SZ``)."""


def _widen(fd: int) -> None:
    try:
        import fcntl

        fcntl.fcntl(fd, getattr(fcntl, "F_SETPIPE_SZ", 1031), PIPE_BYTES)
    except (OSError, ImportError):  # not Linux, or above /proc/sys/fs/pipe-max-size: the default
        pass


class _Worker:
    """One worker process and its two pipe ends."""

    def __init__(self) -> None:
        to_child_r, to_child_w = os.pipe()
        from_child_r, from_child_w = os.pipe()
        _widen(from_child_w)  # a result (~100 kB) fits: the worker never waits for this process to read
        env = dict(os.environ)
        package_root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
        try:
            self.process = subprocess.Popen(
                [sys.executable, "-m", "feasplan.batch.engines.worker", str(to_child_r), str(from_child_w)],
                pass_fds=(to_child_r, from_child_w), stdin=subprocess.DEVNULL, env=env)
        finally:
            os.close(to_child_r)
            os.close(from_child_w)
        self.outbox = Connection(to_child_w, readable=False)
        self.inbox = Connection(from_child_r, writable=False)
        self.ready = False
        self.queue: collections.deque[tuple[Job, int]] = collections.deque()  # (job, attempt); the head runs
        self.deadline = float("inf")
        self.timeout: float | None = None

    @property
    def job(self) -> Job | None:
        """The job running now."""
        return self.queue[0][0] if self.queue else None

    @property
    def attempt(self) -> int:
        return self.queue[0][1] if self.queue else 0

    def give(self, job: Job, outputs: Outputs, attempt: int, timeout: float | None) -> None:
        """Queue ``job`` (it starts when the ones before it are done)."""
        self.timeout = timeout
        self.queue.append((job, attempt))
        if len(self.queue) == 1:
            self._started()
        self.outbox.send((job, outputs))

    def done(self) -> None:
        """The running job's result arrived: the next one starts now."""
        self.queue.popleft()
        if self.queue:
            self._started()
        else:
            self.deadline = float("inf")

    def _started(self) -> None:
        self.deadline = time.monotonic() + self.timeout if self.timeout else float("inf")

    def kill(self) -> int | None:
        """Kill the process (if alive), close the pipes; its return code."""
        if self.process.poll() is None:
            self.process.kill()
        try:
            code = self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL is not ignorable
            code = None
        for conn in (self.outbox, self.inbox):
            try:
                conn.close()
            except OSError:
                pass
        return code

    def stop(self) -> None:
        """Ask an idle worker to exit, then make sure it did."""
        try:
            self.outbox.send(None)
            self.process.wait(timeout=2)
        except (OSError, subprocess.TimeoutExpired):
            pass
        self.kill()


class LocalPool:
    """``workers`` worker processes with a per-job ``timeout`` [s] (``None``: none).

    Reusable: :meth:`run` may be called again (the workers stay warm) until :meth:`close`.
    """

    def __init__(self, workers: int, timeout: float | None = DEFAULT_TIMEOUT) -> None:
        if workers < 1:
            raise ValueError("a LocalPool needs at least one worker")
        self.size = workers
        self.timeout = timeout
        self._workers: list[_Worker] = []

    def __enter__(self) -> LocalPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop every worker now (a running job is abandoned)."""
        workers, self._workers = self._workers, []
        for w in workers:
            if not w.queue and w.ready:
                w.stop()
            else:
                w.kill()

    def prestart(self, count: int) -> None:
        """Start up to ``count`` workers now (their warm-up runs while the caller works)."""
        while len(self._workers) < min(count, self.size):
            self._workers.append(_Worker())

    def resize(self, workers: int) -> None:
        """Use up to ``workers`` workers from now on (extra idle ones are stopped)."""
        if workers < 1:
            raise ValueError("a LocalPool needs at least one worker")
        self.size = workers
        while len(self._workers) > workers:
            self._workers.pop().stop()

    def kill_now(self) -> None:
        """Kill every worker without waiting (safe from a signal handler)."""
        for w in self._workers:
            try:
                w.process.kill()
            except OSError:
                pass

    def run(self, jobs: Sequence[Job], outputs: Outputs) -> Iterator[JobResult]:
        """Plan ``jobs``; yields each result as it arrives. Leaving early (an exception, a
        closed generator) kills the workers."""
        pending = collections.deque((job, 1) for job in jobs)
        start_failures = 0
        try:
            while pending or any(w.job is not None for w in self._workers):
                while len(self._workers) < min(self.size, len(pending) + self._busy()):
                    self._workers.append(_Worker())
                for w in self._workers:
                    while w.ready and len(w.queue) < PREFETCH and pending:
                        job, attempt = pending.popleft()
                        w.give(job, outputs, attempt, self.timeout)
                now = time.monotonic()
                deadline = min((w.deadline for w in self._workers if w.job is not None), default=float("inf"))
                wait_for = None if deadline == float("inf") else max(0.0, deadline - now)
                ready = wait([w.inbox for w in self._workers], timeout=wait_for)
                for w in list(self._workers):
                    if w.inbox not in ready:
                        continue
                    try:
                        message = w.inbox.recv()
                    except (EOFError, OSError):
                        result, start_failed = self._died(w, pending)
                        start_failures = start_failures + 1 if start_failed else 0
                        if start_failures >= START_FAILURES:
                            raise PlanningError(f"worker processes die while starting ({_ended(w.process.returncode)},"
                                                f" {START_FAILURES} in a row); see the messages above") from None
                        if result is not None:
                            yield result
                        continue
                    if message == "ready":
                        w.ready = True
                        continue
                    w.done()
                    yield message
                now = time.monotonic()
                for w in list(self._workers):
                    if w.job is not None and now >= w.deadline:
                        job, attempt = w.queue.popleft()
                        self._workers.remove(w)
                        w.kill()
                        pending.extendleft(reversed(w.queue))  # queued behind it: not started
                        yield failed_result(job, timeout_message(self.timeout), Reason.TIMED_OUT, attempt)
        except BaseException:
            self.close()
            raise

    def _busy(self) -> int:
        return sum(w.job is not None for w in self._workers)

    def _died(self, w: _Worker, pending: collections.deque) -> tuple[JobResult | None, bool]:
        """A worker's pipe closed: retire it; retry or fail its job. Returns the failure to
        report (or ``None``) and whether it died before it was ready."""
        self._workers.remove(w)
        code = w.kill()
        if w.job is None:
            return None, not w.ready
        job, attempt = w.queue.popleft()
        pending.extendleft(reversed(w.queue))  # queued behind it: not started
        if attempt <= RETRIES:
            pending.appendleft((job, attempt + 1))
            return None, False
        return failed_result(job, f"the worker process planning it died ({_ended(code)}), "
                                  f"{attempt} times; not retried again", Reason.WORKER_LOST, attempt), False


class InProcess:
    """Jobs in this process, one after the other (the Python API's ``workers=0``).

    The timeout is a ``SIGALRM`` (main thread only): it interrupts Python code, but a call
    stuck inside C code returns first. Worker processes (:class:`LocalPool`) enforce it fully.
    """

    def __init__(self, timeout: float | None = DEFAULT_TIMEOUT,
                 loaded: dict[int, LoadedProblem] | None = None) -> None:
        self.timeout = timeout
        self.loaded = loaded or {}

    def close(self) -> None:
        """Nothing to stop."""

    def kill_now(self) -> None:
        """Nothing to kill."""

    def run(self, jobs: Sequence[Job], outputs: Outputs) -> Iterator[JobResult]:
        """Plan ``jobs`` in order; yields each result."""
        import threading

        alarm = bool(self.timeout) and threading.current_thread() is threading.main_thread()
        for job in jobs:
            if not alarm:
                yield run_job(job, outputs, self.loaded.pop(job.index, None))
                continue
            previous = signal.signal(signal.SIGALRM, _raise_timeout)
            signal.setitimer(signal.ITIMER_REAL, self.timeout)
            try:
                result = run_job(job, outputs, self.loaded.pop(job.index, None))
            except _TimedOut:
                result = failed_result(job, timeout_message(self.timeout), Reason.TIMED_OUT)
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, previous)
            yield result


class _TimedOut(BaseException):
    """Raised by the alarm (a BaseException: planning code catches Exception)."""


def _raise_timeout(signum: int, frame: object) -> None:
    raise _TimedOut()
