"""Batch planning: many problems, in parallel, each result written whole.

:func:`run_batch` loads the problem files (:func:`feasplan.problem.load_problems`), solves
every valid problem (in worker processes with ``workers > 1``), writes ``DIR/<name>.json``
per problem as soon as it is done (and ``DIR/<name>.png`` with plots), then
``DIR/summary.csv``. Invalid problems get a JSON file with status ``invalid`` too; one bad
problem never stops the batch. An unexpected error inside a problem becomes status
``failed`` with the error in its message.

Exit codes (:func:`exit_code`): 0 when every problem shows its expected outcome (``ok``
unless the problem says ``expect:``), 2 when any input is invalid, else 1.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import time
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

from .errors import InvalidInput
from .problem import LoadedProblem, load_problems
from .report import plot_outcome, summary_csv, write_atomic, write_json
from .solve import Outcome, invalid_outcome, solve_problem

__all__ = ["BatchResult", "run_batch", "exit_code", "prepare_output"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class BatchResult:
    """All outcomes in input order, and where they were written."""

    outcomes: list[Outcome]
    out_dir: str
    files: dict[str, str]
    elapsed: float

    @property
    def exit_code(self) -> int:
        return exit_code(self.outcomes)


def exit_code(outcomes: Sequence[Outcome]) -> int:
    """0: all as expected; 2: any invalid input; 1: otherwise."""
    if any(o.status == "invalid" for o in outcomes):
        return 2
    return 0 if all(o.as_expected for o in outcomes) else 1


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


def _solve_and_write(item: LoadedProblem, stem: str, out_dir: str, plots: bool) -> Outcome:
    """Worker body: solve one problem, write its JSON (and PNG); never raises."""
    if item.problem is None:
        outcome = invalid_outcome(item.name, item.source, item.error or "invalid")
    else:
        try:
            outcome = solve_problem(item.problem)
        except Exception as err:  # a bug must not stop the batch
            log.exception("problem %s failed", item.name)
            outcome = Outcome(item.name, item.source, item.problem.task, "failed",
                              f"internal error: {type(err).__name__}: {err}", item.problem.expect,
                              problem=item.problem.to_dict(), traceback=traceback.format_exc())
    write_json(os.path.join(out_dir, stem + ".json"), outcome)
    if plots:
        try:
            plot_outcome(outcome, os.path.join(out_dir, stem + ".png"))
        except Exception:  # a plot must not lose the result
            log.exception("plot of %s failed", item.name)
    outcome.simulation = None  # keep what travels back between processes small
    return outcome


_LOADED: dict[str, dict[str, LoadedProblem]] = {}
"""Per worker process: the problems of each file it has loaded, by source."""


def _solve_source(source: str, stem: str, out_dir: str, plots: bool) -> Outcome:
    """Worker entry: re-load the problem from its file (robots hold casadi objects, which do
    not pickle) — each file once per worker — and solve it."""
    path = source.rsplit("#", 1)[0] if "#" in os.path.basename(source) else source
    if path not in _LOADED:
        _LOADED[path] = {item.source: item for item in load_problems([path])}
    item = _LOADED[path].get(source)
    if item is None:
        raise RuntimeError(f"problem {source} not found again in {path}")
    return _solve_and_write(item, stem, out_dir, plots)


def _mp_context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def run_batch(paths: Sequence[str], out_dir: str = "results", workers: int = 1, plots: bool = False,
              progress: Callable[[int, int, Outcome], None] | None = None) -> BatchResult:
    """Plan every problem found in ``paths`` and write the results into ``out_dir``.

    Args:
        paths: problem files and folders.
        out_dir: output folder (created).
        workers: worker processes (1: in this process).
        plots: also write ``<name>.png`` per problem.
        progress: called as ``progress(done, total, outcome)`` after each problem.

    Raises:
        InvalidProblem: a path does not exist or holds no problem.
        InvalidInput: ``out_dir`` is not writable, ``workers < 1``.
    """
    started = time.perf_counter()
    if not isinstance(workers, int) or workers < 1:
        raise InvalidInput(f"--workers must be a positive integer, got {workers!r}")
    items = load_problems(list(paths))
    out_dir = prepare_output(out_dir)
    used: set[str] = set()
    stems = [_file_stem(it.name, used) for it in items]
    results: list[Outcome | None] = [None] * len(items)
    done = 0
    total = len(items)
    valid = [i for i, it in enumerate(items) if it.problem is not None]
    for i, it in enumerate(items):  # invalid inputs first: cheap, and reported early
        if it.problem is None:
            results[i] = _solve_and_write(it, stems[i], out_dir, False)
            done += 1
            if progress:
                progress(done, total, results[i])
    if workers == 1 or len(valid) <= 1:
        for i in valid:
            results[i] = _solve_and_write(items[i], stems[i], out_dir, plots)
            done += 1
            if progress:
                progress(done, total, results[i])
    else:
        with ProcessPoolExecutor(max_workers=min(workers, len(valid)), mp_context=_mp_context()) as pool:
            futures = {pool.submit(_solve_source, items[i].source, stems[i], out_dir, plots): i
                       for i in valid}
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    results[i] = fut.result()
                except Exception as err:  # a worker died
                    results[i] = Outcome(items[i].name, items[i].source, items[i].problem.task, "failed",
                                         f"worker error: {type(err).__name__}: {err}",
                                         items[i].problem.expect)
                    write_json(os.path.join(out_dir, stems[i] + ".json"), results[i])
                done += 1
                if progress:
                    progress(done, total, results[i])
    outcomes = [r for r in results if r is not None]
    write_atomic(os.path.join(out_dir, "summary.csv"), summary_csv(outcomes))
    files = {o.name + ("" if k == 0 else f"#{k}"): os.path.join(out_dir, stems[k] + ".json")
             for k, o in enumerate(outcomes)}
    return BatchResult(outcomes, out_dir, files, time.perf_counter() - started)
