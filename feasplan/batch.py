"""Batch planning: many problems, in parallel, each result written whole.

:func:`run_batch` loads the problem files (:func:`feasplan.loader.load_problems`), plans
every valid problem with :func:`feasplan.plan` (in worker processes with ``workers > 1``),
writes ``DIR/<name>.json`` per problem as soon as it is done (and ``DIR/<name>.png`` with
plots), then ``DIR/summary.csv``. Invalid problems get a JSON file with status ``invalid``
too; one bad problem never stops the batch. An unexpected error inside a problem becomes
status ``failed`` with the error in its message (and the traceback in its JSON).

Exit codes (:func:`exit_code`): 0 when every problem shows its expected outcome (``ok``
unless the problem says ``expect:``), 2 when any input is invalid, else 1.
"""

from __future__ import annotations

import json
import logging
import multiprocessing
import os
import time
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

from .errors import FeasplanError, InvalidInput, did_you_mean
from .export import EXPORT_FORMATS, sample_times
from .loader import LoadedProblem, ProblemOrigin, load_problems, rebuild
from .planning import plan
from .report import Summary, invalid_document, result_document, summary_csv, write_atomic, write_json
from .status import Status

__all__ = ["BatchResult", "Outputs", "run_batch", "exit_code", "prepare_output", "plan_loaded", "default_workers",
           "MIN_PROBLEMS_PER_WORKER", "MAX_DEFAULT_WORKERS"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class BatchResult:
    """Every problem's summary row in input order, and where the files were written."""

    summaries: list[Summary]
    out_dir: str
    files: dict[str, str]
    elapsed: float

    @property
    def exit_code(self) -> int:
        return exit_code(self.summaries)


def exit_code(summaries: Sequence[Summary]) -> int:
    """0: all as expected; 2: any invalid input; 1: otherwise."""
    if any(s.status is Status.INVALID for s in summaries):
        return 2
    return 0 if all(s.as_expected for s in summaries) else 1


def prepare_output(out_dir: str) -> str:
    """Create ``out_dir`` and check it is writable; raise InvalidInput with the reason."""
    try:
        os.makedirs(out_dir, exist_ok=True)
        probe = os.path.join(out_dir, ".feasplan-write-test")
        with open(probe, "w") as fh:
            fh.write("")
        os.unlink(probe)
    except OSError as err:
        raise InvalidInput(f"--out {out_dir!r} is not a writable folder: {err.strerror or err}") from None
    return os.path.abspath(out_dir)


def _file_stem(name: str, used: set[str]) -> str:
    stem = "".join(c if (c.isalnum() or c in "-_.+") else "_" for c in name) or "problem"
    base, k = stem, 2
    while stem.lower() in used or stem.lower() == "summary":
        stem, k = f"{base}~{k}", k + 1
    used.add(stem.lower())
    return stem


@dataclass(frozen=True)
class Outputs:
    """What a batch writes beside each problem's JSON.

    Attributes:
        plots: ``<name>.png``.
        rate: resample the exported trajectory uniformly at this rate [Hz] (``None``: the
            plan's own nodes).
        exports: any of :data:`~feasplan.export.EXPORT_FORMATS`: ``<name>.csv``,
            ``<name>.joint_trajectory.json``.
    """

    plots: bool = False
    rate: float | None = None
    exports: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        unknown = [e for e in self.exports if e not in EXPORT_FORMATS]
        if unknown:
            raise InvalidInput(f"--export: unknown format {unknown[0]!r}{did_you_mean(unknown[0], EXPORT_FORMATS)}; "
                               f"allowed: {', '.join(EXPORT_FORMATS)} (comma-separated)")
        if self.rate is not None:
            sample_times(1.0, self.rate)  # checks the rate


def _write_exports(result, stem: str, out_dir: str, outputs: Outputs) -> None:
    if not outputs.exports:
        return
    try:
        samples = result.sample(outputs.rate)
    except InvalidInput:  # nothing to export: infeasible or failed early
        return
    if "csv" in outputs.exports:
        write_atomic(os.path.join(out_dir, stem + ".csv"), samples.to_csv())
    if "joint_trajectory" in outputs.exports:
        write_atomic(os.path.join(out_dir, stem + ".joint_trajectory.json"),
                     json.dumps(samples.to_joint_trajectory()).encode())


def plan_loaded(item: LoadedProblem, stem: str, out_dir: str, outputs: Outputs) -> Summary:
    """Plan one loaded problem, write its JSON (and plots, exports); never raises for a problem."""
    json_path = os.path.join(out_dir, stem + ".json")
    if item.request is None:
        summary = Summary.failure(item.name, item.source, Status.INVALID, item.error or "invalid", item.expect)
        write_json(json_path, invalid_document(summary))
        return summary
    try:
        result = plan(item.request)
    except FeasplanError as err:  # bad input found late is "invalid"; anything else a stage failure
        status = Status.INVALID if isinstance(err, InvalidInput) else Status.FAILED
        summary = Summary.failure(item.name, item.source, status, str(err).splitlines()[0], item.expect,
                                  item.request.task.value)
        write_json(json_path, invalid_document(summary))
        return summary
    except Exception as err:  # a bug must not stop the batch
        log.exception("problem %s failed", item.name)
        summary = Summary.failure(item.name, item.source, Status.FAILED,
                                  f"internal error: {type(err).__name__}: {err}", item.expect,
                                  item.request.task.value)
        write_json(json_path, invalid_document(summary, traceback.format_exc()))
        return summary
    write_json(json_path, result_document(result, item.source, item.expect, outputs.rate))
    _write_exports(result, stem, out_dir, outputs)
    if outputs.plots:
        try:
            from .plots import plot_result

            plot_result(result, os.path.join(out_dir, stem + ".png"))
        except Exception:  # a plot must not lose the result
            log.exception("plot of %s failed", item.name)
    return Summary.of(result, item.source, item.expect)


def _plan_origin(origin: ProblemOrigin, stem: str, out_dir: str, outputs: Outputs) -> Summary:
    """Worker entry: rebuild the request from its parsed mapping (requests hold casadi
    objects, which do not pickle; the file is not read again) and plan it."""
    return plan_loaded(rebuild(origin), stem, out_dir, outputs)


MIN_PROBLEMS_PER_WORKER = 16
"""The default worker count gives each worker at least this many problems: below that,
starting workers (~0.1 s, on top of a warm forkserver's ~0.7 s of imports) costs more than
the second core saves (``feasplan bench``, "default workers")."""

MAX_DEFAULT_WORKERS = 4
"""The default worker count is at most this (and the number of CPUs)."""


def default_workers(problems: int, cpus: int | None = None) -> int:
    """Workers for ``problems`` valid problems when none are asked for: one per
    :data:`MIN_PROBLEMS_PER_WORKER` problems, at most the CPUs and :data:`MAX_DEFAULT_WORKERS`."""
    cpus = (os.cpu_count() or 1) if cpus is None else cpus
    return max(1, min(cpus, MAX_DEFAULT_WORKERS, problems // MIN_PROBLEMS_PER_WORKER))


def _mp_context():
    """forkserver (preloading :mod:`feasplan._preload`: workers are forked warm) where the
    platform has it, else spawn."""
    methods = multiprocessing.get_all_start_methods()
    if "forkserver" not in methods:
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["feasplan._preload"])
    return ctx


def _start_forkserver(ctx) -> None:
    """Start the forkserver now, so its imports overlap this process's loading."""
    if ctx.get_start_method() == "forkserver":
        from multiprocessing import forkserver

        forkserver.ensure_running()


def run_batch(paths: Sequence[str], out_dir: str = "results", workers: int | None = 1, plots: bool = False,
              progress: Callable[[int, int, Summary], None] | None = None, rate: float | None = None,
              exports: Sequence[str] = ()) -> BatchResult:
    """Plan every problem found in ``paths`` and write the results into ``out_dir``.

    Args:
        paths: problem files and folders.
        out_dir: output folder (created).
        workers: worker processes (1: in this process; ``None``: :func:`default_workers`).
        plots: also write ``<name>.png`` per problem.
        progress: called as ``progress(done, total, summary)`` after each problem.
        rate: resample the exported trajectories uniformly at this rate [Hz].
        exports: also write these formats (:data:`~feasplan.export.EXPORT_FORMATS`).

    Raises:
        InvalidProblem: a path does not exist or holds no problem.
        InvalidInput: ``out_dir`` is not writable, ``workers < 1``.
    """
    started = time.perf_counter()
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InvalidInput(f"--workers must be a positive integer, got {workers!r}")
    outputs = Outputs(plots, rate, tuple(exports))
    ctx = _mp_context()
    if workers is not None and workers > 1:
        _start_forkserver(ctx)
    items = load_problems(list(paths))
    out_dir = prepare_output(out_dir)
    used: set[str] = set()
    stems = [_file_stem(it.name, used) for it in items]
    results: list[Summary | None] = [None] * len(items)
    done, total = 0, len(items)

    def finished(i: int, summary: Summary) -> None:
        nonlocal done
        results[i] = summary
        done += 1
        if progress:
            progress(done, total, summary)

    valid = [i for i, it in enumerate(items) if it.ok]
    for i, it in enumerate(items):  # invalid inputs first: cheap, and reported early
        if not it.ok:
            finished(i, plan_loaded(it, stems[i], out_dir, Outputs()))
    if workers is None:
        workers = default_workers(len(valid))
    if workers == 1 or len(valid) <= 1:
        for i in valid:
            finished(i, plan_loaded(items[i], stems[i], out_dir, outputs))
    else:
        with ProcessPoolExecutor(max_workers=min(workers, len(valid)), mp_context=ctx) as pool:
            futures = {pool.submit(_plan_origin, items[i].origin, stems[i], out_dir, outputs): i for i in valid}
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    summary = fut.result()
                except Exception as err:  # a worker died
                    it = items[i]
                    summary = Summary.failure(it.name, it.source, Status.FAILED,
                                              f"worker error: {type(err).__name__}: {err}", it.expect,
                                              it.request.task.value)
                    write_json(os.path.join(out_dir, stems[i] + ".json"), invalid_document(summary))
                finished(i, summary)
    summaries = [r for r in results if r is not None]
    write_atomic(os.path.join(out_dir, "summary.csv"), summary_csv(summaries))
    files = {s.name + ("" if k == 0 else f"#{k}"): os.path.join(out_dir, stems[k] + ".json")
             for k, s in enumerate(summaries)}
    return BatchResult(summaries, out_dir, files, time.perf_counter() - started)
