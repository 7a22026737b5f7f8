"""Batch planning: many problems, on an engine, every file whole, ``summary.csv`` true to them.

:func:`run_batch` loads the problem files one at a time (:func:`feasplan.io.loader.iter_problems`),
turns each valid problem into a small :class:`~feasplan.batch.jobs.Job`, and runs the jobs on an
engine (:mod:`feasplan.batch.engines`): worker processes here by default, this process with
``workers=0`` (the Python API), or a Dask cluster with ``scheduler=``. This process writes
every file (:class:`~feasplan.batch.outdir.OutputDir`, locked for the batch): a problem's other
files first, its JSON last, so a JSON on disk means the problem is complete. Invalid
problems get a JSON with status ``invalid`` too; one bad or slow problem never stops the
batch.

- **Timeout** (``timeout`` [s], default :data:`~feasplan.batch.engines.local.DEFAULT_TIMEOUT`): a
  problem past it is ``failed``, "timed out after N s"; its worker is killed and replaced.
- **A dead worker** costs at most its own problem: retried once, then ``failed``.
- **Interrupts** (SIGINT, SIGTERM): nothing new starts, the running problems are stopped,
  ``summary.csv`` is written for exactly the problems whose JSON is on disk, and
  :class:`~feasplan.errors.BatchInterrupted` is raised (the command exits 130). A second
  signal ends the process at once.
- **Resume** (``resume=True``): a problem whose JSON in the folder carries the same digest
  (:func:`~feasplan.batch.jobs.problem_digest`: the problem as written, the feasplan version,
  the outputs) is not planned again and keeps its row; a problem that timed out or lost
  its worker is.
- **Loading**: this process parses the files and makes the jobs (names, stems, digests);
  each problem's request — its validation, its robot — is built where the job runs, under
  the job's timeout, so a problem that is slow or hostile to build costs only itself.
- **Memory**: only the summary rows and the small jobs are held, never the results.

Exit codes (:func:`exit_code`): 0 when every problem shows its expected outcome (``ok``
unless the problem says ``expect:``), 2 when any input is invalid, else 1.
"""

from __future__ import annotations

import logging
import math
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

from .._version import __version__
from ..errors import BatchInterrupted, InvalidInput, OutputError
from ..io.loader import LoadedProblem, PendingProblem, iter_pending, problem_files
from ..report.summary import Summary, invalid_document, summary_csv
from ..status import Status
from .engines.base import Engine
from .engines.local import DEFAULT_TIMEOUT, InProcess, LocalPool
from .jobs import Job, JobResult, Outputs, document_bytes, problem_digest
from .outdir import SUMMARY_NAME, OutputDir, file_stem

__all__ = ["BatchResult", "Outputs", "run_batch", "exit_code", "default_workers", "MIN_PROBLEMS_PER_WORKER",
           "MAX_DEFAULT_WORKERS", "DEFAULT_TIMEOUT"]

log = logging.getLogger(__name__)

MIN_PROBLEMS_PER_WORKER = 16
"""The default worker count gives each worker at least this many problems: below that,
starting another worker (~0.7 s of imports) costs more than its core saves
(``feasplan bench``, "default workers")."""

MAX_DEFAULT_WORKERS = 4

MAX_WORKERS = 64
"""The most worker processes ``--workers`` may ask for (each holds its own imports, ~150 MB)."""

MAX_TIMEOUT = 7 * 24 * 3600.0
"""The longest ``--timeout`` [s]: a week (beyond, a deadline overflows the clocks' arithmetic)."""
"""The default worker count is at most this (and the number of CPUs)."""

SUMMARY_EVERY = 2.0
"""While a batch runs, ``summary.csv`` is rewritten at most this often [s] with the problems
done so far, so even a batch killed with SIGKILL leaves a summary that lists only files
on disk; the final one lists every problem."""

_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@dataclass(frozen=True)
class BatchResult:
    """Every problem's summary row in input order, and where the files were written.

    Attributes:
        summaries: one row per problem.
        out_dir: the output folder.
        files: problem name → its JSON path.
        elapsed: wall time [s].
        resumed: how many problems were kept from an earlier run (``resume=True``).
    """

    summaries: list[Summary]
    out_dir: str
    files: dict[str, str]
    elapsed: float
    resumed: int = 0

    @property
    def exit_code(self) -> int:
        return exit_code(self.summaries)


def exit_code(summaries: Sequence[Summary]) -> int:
    """0: all as expected; 2: any invalid input; 1: otherwise."""
    if any(s.status is Status.INVALID for s in summaries):
        return 2
    return 0 if all(s.as_expected for s in summaries) else 1


def default_workers(problems: int, cpus: int | None = None) -> int:
    """Workers for ``problems`` valid problems when none are asked for: one per
    :data:`MIN_PROBLEMS_PER_WORKER` problems, at least one, at most the CPUs and
    :data:`MAX_DEFAULT_WORKERS`."""
    cpus = (os.cpu_count() or 1) if cpus is None else cpus
    return max(1, min(cpus, MAX_DEFAULT_WORKERS, problems // MIN_PROBLEMS_PER_WORKER))


def _check_options(workers: object, timeout: object) -> float | None:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise InvalidInput(f"--workers must be a positive integer, got {workers!r}", field="workers")
    if workers is not None and workers > MAX_WORKERS:
        raise InvalidInput(f"--workers {workers} is more than feasplan starts ({MAX_WORKERS}: each worker is a "
                           f"process of ~150 MB); allowed: 0 (in this process) … {MAX_WORKERS}", field="workers")
    if timeout is None or timeout == 0:
        return None
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not math.isfinite(timeout) \
            or timeout < 0 or timeout > MAX_TIMEOUT:
        raise InvalidInput(f"--timeout must be a number of seconds from 0 (none) to {MAX_TIMEOUT:g} (a week), "
                           f"got {timeout!r}", field="timeout")
    return float(timeout)


def _workers_for(workers: int, jobs: int) -> int:
    """``--workers`` capped at the problem count: no process without a problem to plan."""
    return max(1, min(workers, jobs))


class _Signals:
    """SIGINT/SIGTERM during a batch: the first raises :class:`BatchInterrupted` where the
    batch is; the second kills the engine's workers and ends the process (exit 130)."""

    def __init__(self) -> None:
        self.engine: Engine | None = None
        self.received: str | None = None
        self._previous: dict[int, object] = {}

    def __enter__(self) -> _Signals:
        if threading.current_thread() is threading.main_thread():
            for sig in _STOP_SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous = {}

    def _handle(self, signum: int, frame: object) -> None:
        name = signal.Signals(signum).name
        if self.received is not None:
            if self.engine is not None:
                self.engine.kill_now()
            os._exit(130)
        self.received = name
        raise _Stop(name)

    def check(self) -> None:
        """Raise :class:`_Stop` if a stop signal came: the handler's own raise is lost when it
        runs inside a finalizer (a casadi object's ``__del__`` during garbage collection
        swallows it — SIGTERM was "lost" in 1 of 8 loadings), so the batch also checks here,
        once a problem."""
        if self.received is not None:
            raise _Stop(self.received)


class _Stop(KeyboardInterrupt):
    """The first stop signal, raised where the batch is (a KeyboardInterrupt: no ``except
    Exception`` in a planning stage swallows it); :func:`run_batch` turns it into
    :class:`BatchInterrupted`."""


class _Quiet:
    """Hold SIGINT/SIGTERM back while a problem's files and row are being recorded, so the
    summary never misses a JSON that is on disk (they arrive right after)."""

    def __enter__(self) -> None:
        self.blocked = threading.current_thread() is threading.main_thread()
        if self.blocked:
            signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)

    def __exit__(self, *exc: object) -> None:
        if self.blocked:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)


def run_batch(paths: Sequence[str], out_dir: str = "results", workers: int | None = None, plots: bool = False,
              progress: Callable[[int, int, Summary], None] | None = None, rate: float | None = None,
              exports: Sequence[str] = (), timeout: float | None = DEFAULT_TIMEOUT, resume: bool = False,
              scheduler: str | None = None, report: bool = False, export_unverified: bool = False) -> BatchResult:
    """Plan every problem found in ``paths`` and write the results into ``out_dir``.

    Args:
        paths: problem files and folders.
        out_dir: output folder (created; locked while the batch runs).
        workers: worker processes (``None``: :func:`default_workers`, and a single problem
            in a single file in this process; ``0``: in this process).
        plots: also write ``<name>.png`` per problem.
        progress: called as ``progress(done, total, summary)`` after each problem.
        rate: resample the exported trajectories uniformly at this rate [Hz].
        exports: also write these formats (:data:`~feasplan.trajectory.samples.EXPORT_FORMATS`)
            for every verified (``ok``) plan.
        timeout: seconds a problem may take (``None`` or 0: no limit).
        resume: keep the problems already planned into ``out_dir`` from the same problem.
        scheduler: a ``dask.distributed`` scheduler address: run the batch there.
        report: also write ``<name>.html`` per problem, ``report.html`` (the index, rewritten
            with ``summary.csv``) and ``plotly.min.js`` (once, first) — :mod:`feasplan.report.html`.
        export_unverified: export ``failed`` plans too, as ``<name>.unverified.csv`` etc.

    Every problem's files are replaced as one set: files an earlier result had and this one
    does not write (an export beside a now infeasible result) are removed, and so are the
    results in ``out_dir`` of problems this batch does not hold (``summary.csv`` lists exactly
    the results on disk).

    Raises:
        InvalidProblem: a path does not exist or holds no problem.
        InvalidInput: ``out_dir`` is not writable, bad ``workers`` or ``timeout``, an
            unreachable ``scheduler``.
        OutputLocked: another batch is writing into ``out_dir``.
        OutputError: the folder stopped taking files (full disk); what was written stays.
        BatchInterrupted: SIGINT or SIGTERM; ``summary.csv`` lists what is on disk.
    """
    started = time.perf_counter()
    timeout = _check_options(workers, timeout)
    outputs = Outputs(plots, rate, tuple(exports), report, export_unverified)
    files = problem_files(list(paths))  # checks the paths now
    rows: dict[int, Summary] = {}
    stems: dict[int, str] = {}
    with OutputDir(out_dir) as out, _Signals() as signals:
        try:
            out.remove(SUMMARY_NAME)  # the summary of an earlier batch is not this batch's
            if report:
                from ..report.html import INDEX_NAME, PLOTLY_JS, plotly_js

                out.remove(INDEX_NAME)
                out.write(PLOTLY_JS, plotly_js())  # once, first: pages can be opened while the batch runs
            early = None
            if scheduler is None and (workers or (workers is None and len(files) > 1)):
                # at least one problem a file: never more processes than that before loading
                guess = min(workers, max(len(files), 2)) if workers else default_workers(len(files))
                early = LocalPool(guess, timeout)
                early.prestart(guess)  # the workers' imports overlap the loading
            signals.engine = early
            jobs, resumed = _prepare(iter_pending(files), out, outputs, rows, stems, resume, check=signals.check)
            ours = set(stems.values())
            for stem in out.result_stems():  # results of problems this batch does not hold
                if stem not in ours:
                    out.remove_set(stem)
            if workers is None and early is None and len(jobs) > 1:
                early = LocalPool(default_workers(len(jobs)), timeout)
            total = len(rows) + len(jobs)
            done = 0

            def record(summary: Summary) -> None:
                nonlocal done
                done += 1
                if progress:
                    progress(done, total, summary)

            for index in sorted(rows):
                record(rows[index])
            engine = _engine(early, jobs, workers, timeout, scheduler)
            signals.engine = engine
            last_summary = time.monotonic()
            try:
                for result in engine.run(jobs, outputs):
                    signals.check()
                    with _Quiet():
                        _write_result(out, result, report)
                        rows[result.index] = result.summary
                        if time.monotonic() - last_summary > SUMMARY_EVERY:  # true even if killed -9
                            _write_summary(out, rows, stems, report)
                            last_summary = time.monotonic()
                    record(result.summary)
            finally:
                engine.close()
        except OutputError:  # first: an exception re-raised by the next clause skips this one
            with _Quiet():
                try:
                    _write_summary(out, rows, stems, report)
                except OutputError:
                    pass
            raise
        except (_Stop, Exception) as stop:
            # a stop signal's raise inside casadi comes back as another error (its Function
            # returns None: "'NoneType' object has no attribute 'ravel'"): still the stop
            if not isinstance(stop, _Stop) and signals.received is None:
                raise
            with _Quiet():
                summaries = [rows[i] for i in sorted(rows)]
                _write_summary(out, rows, stems, report)
            name = str(stop) if isinstance(stop, _Stop) else str(signals.received)
            raise BatchInterrupted(f"interrupted by {name}", summaries, name) from None
        summaries = [rows[i] for i in sorted(rows)]
        _write_summary(out, rows, stems, report)
    files: dict[str, str] = {}
    for i, s in sorted(rows.items()):
        files[s.name if s.name not in files else f"{s.name}#{i}"] = out.file(stems[i] + ".json")
    return BatchResult(summaries, out.path, files, time.perf_counter() - started, resumed)


def _prepare(problems: Iterator[LoadedProblem | PendingProblem], out: OutputDir, outputs: Outputs,
             rows: dict[int, Summary], stems: dict[int, str], resume: bool,
             check: Callable[[], None] = lambda: None) -> tuple[list[Job], int]:
    """Jobs of the problems that parsed (their requests are built where they run, under the
    timeout), invalid ones written at once, resumed ones kept: fills ``rows`` and ``stems``."""
    used: set[str] = set()
    jobs: list[Job] = []
    resumed = 0
    for index, item in enumerate(problems):
        check()  # a stop signal whose raise a finalizer swallowed
        stem = stems[index] = file_stem(item.name, used)
        if isinstance(item, LoadedProblem):  # a file-level, shape or duplicate-name error
            summary = Summary.failure(item.name, item.source, Status.INVALID, item.error or "invalid", item.expect)
            doc = {**invalid_document(summary), "summary": summary.to_dict(), "digest": None,
                   "feasplan_version": __version__}
            with _Quiet():
                files = [(stem + ".json", document_bytes(doc))]
                if outputs.report:
                    from ..report.html import problem_page

                    files.append((stem + ".html", problem_page(summary, None, stem + ".json")))
                out.replace_set(stem, files)
                rows[index] = summary
            continue
        job = Job(index, item.origin, item.name, item.source, item.expect, item.task, stem,
                  problem_digest(item.origin, item.expect, outputs))
        kept = _resumable(out, job) if resume else None
        if kept is not None:
            rows[index] = kept
            resumed += 1
            continue
        jobs.append(job)
    return jobs, resumed


def _resumable(out: OutputDir, job: Job) -> Summary | None:
    """The row of ``job``'s earlier result, if that was made from the same problem by this
    feasplan version and is not a transient failure (timeout, lost worker)."""
    doc = out.read_json(job.stem + ".json")
    if not doc or doc.get("digest") != job.digest or doc.get("feasplan_version") != __version__:
        return None
    if doc.get("transient"):
        return None
    return Summary.from_dict(doc.get("summary"))


def _engine(early: LocalPool | None, jobs: list[Job], workers: int | None, timeout: float | None,
            scheduler: str | None) -> Engine:
    if scheduler is not None:
        from .engines.dask import DaskEngine

        return DaskEngine(scheduler, timeout)
    if workers == 0 or early is None:  # asked for, or the default for one problem in one file
        return InProcess(timeout)
    early.resize(_workers_for(workers, len(jobs)) if workers is not None else default_workers(len(jobs)))
    return early


def _write_result(out: OutputDir, result: JobResult, report: bool = False) -> None:
    """A problem's files as one set (:meth:`OutputDir.replace_set`: files of an earlier
    result that this one does not write are removed, the JSON last); with ``report``, a
    header-only page for a result that brought none (timed out, lost worker)."""
    json_name = result.files[0][0]  # files[0] is the JSON
    stem = json_name.removesuffix(".json")
    files = list(result.files)
    if report and not any(name.endswith(".html") for name, _ in files):
        from ..report.html import problem_page

        files.append((stem + ".html", problem_page(result.summary, None, json_name)))
    out.replace_set(stem, files)


def _write_summary(out: OutputDir, rows: dict[int, Summary], stems: dict[int, str], report: bool) -> None:
    """``summary.csv`` of the problems in ``rows`` (index → row, in input order) and, with
    ``report``, ``report.html`` linking each problem whose page is on disk."""
    order = sorted(rows)
    out.write(SUMMARY_NAME, summary_csv([rows[i] for i in order]))
    if report:
        from ..report.html import INDEX_NAME, index_page

        pages = {}
        for i in order:
            page = stems[i] + ".html"
            if rows[i].name not in pages and os.path.exists(out.file(page)):
                pages[rows[i].name] = page
        out.write(INDEX_NAME, index_page([rows[i] for i in order], pages))
