"""One problem of a batch as a unit of work, and what planning it produces.

A :class:`Job` is small and picklable — the parsed mapping (:class:`~feasplan.io.loader.ProblemOrigin`),
the file stem, the digest — so any engine (this process, local worker processes, a Dask
cluster) can carry it; the request, which holds casadi objects, is built where the job
runs. :func:`run_job` plans it and returns a :class:`JobResult`: the summary row and the
bytes of every file to write. Files are written by the batch's own process
(:class:`~feasplan.batch.outdir.OutputDir`), never by workers, so ``summary.csv`` and the files
always agree and a killed worker leaves nothing behind.

The digest (:func:`problem_digest`) is a SHA-256 of the problem *as written* — its parsed
mapping in canonical JSON, the URDF's bytes for a URDF robot, the expected outcome — and
of the feasplan version and the output options: the batch's own process computes it
without building the request (the workers build). ``--resume`` skips a problem whose JSON
carries the same digest.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import traceback
from dataclasses import dataclass, field

from .._version import __version__
from ..errors import FeasplanError, InvalidInput, did_you_mean
from ..io.loader import LoadedProblem, ProblemOrigin, rebuild
from ..reasons import Reason
from ..report.summary import Summary, invalid_document, plain, result_document
from ..status import Status
from ..trajectory.samples import EXPORT_FORMATS, sample_times
from ..util.json_bytes import json_bytes

__all__ = ["Job", "JobResult", "Outputs", "run_job", "problem_digest", "failed_result", "document_bytes"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Outputs:
    """What a batch writes beside each problem's JSON.

    Attributes:
        plots: ``<name>.png``.
        rate: resample the exported trajectory uniformly at this rate [Hz] (``None``: the
            plan's own nodes).
        exports: any of :data:`~feasplan.trajectory.samples.EXPORT_FORMATS`: ``<name>.csv``,
            ``<name>.joint_trajectory.json``.
        report: ``<name>.html`` (:func:`~feasplan.report.html.problem_page`); the batch adds
            ``report.html`` and ``plotly.min.js``.
        export_unverified: also export plans whose verification failed (status ``failed``),
            as ``<name>.unverified.csv`` and so on; by default only ``ok`` plans (verified)
            are exported.
    """

    plots: bool = False
    rate: float | None = None
    exports: tuple[str, ...] = ()
    report: bool = False
    export_unverified: bool = False

    def __post_init__(self) -> None:
        unknown = [e for e in self.exports if e not in EXPORT_FORMATS]
        if unknown:
            raise InvalidInput(f"--export: unknown format {unknown[0]!r}{did_you_mean(unknown[0], EXPORT_FORMATS)}; "
                               f"allowed: {', '.join(EXPORT_FORMATS)} (comma-separated)", field="export")
        if self.rate is not None:
            sample_times(1.0, self.rate)  # checks the rate


@dataclass(frozen=True)
class Job:
    """One valid problem of a batch.

    Attributes:
        index: its position in the batch (input order).
        origin: what it is built from.
        name, source, expect, task: the problem's (``task`` as ``"exit"`` …).
        stem: its file stem in the output folder.
        digest: :func:`problem_digest` of it.
    """

    index: int
    origin: ProblemOrigin
    name: str
    source: str
    expect: str
    task: str
    stem: str
    digest: str


@dataclass(frozen=True)
class JobResult:
    """What planning a job produced.

    Attributes:
        index: the job's.
        summary: its summary row.
        files: ``(file name, bytes)`` to write, the JSON first.
        attempts: how many times it was started (a worker that died is retried once).
    """

    index: int
    summary: Summary
    files: tuple[tuple[str, bytes], ...] = field(default=())
    attempts: int = 1


def problem_digest(origin: ProblemOrigin, expect: str, outputs: Outputs) -> str:
    """SHA-256 (hex) of the problem as written (its parsed mapping, canonical JSON, and its
    default name), the bytes of a URDF it names, the feasplan version and the outputs."""
    canonical = {"problem": plain(origin.document), "name": origin.name, "expect": expect, "version": __version__,
                 "outputs": [outputs.plots, outputs.rate, list(outputs.exports), outputs.report,
                             outputs.export_unverified]}
    digest = hashlib.sha256(json.dumps(canonical, sort_keys=True, separators=(",", ":"), default=str).encode())
    robot = origin.document.get("robot") if isinstance(origin.document, dict) else None
    urdf = robot.get("urdf") if isinstance(robot, dict) else None
    if isinstance(urdf, str):
        path = urdf if os.path.isabs(urdf) else os.path.join(origin.base_dir, urdf)
        if os.path.isfile(path):
            with open(path, "rb") as fh:
                digest.update(fh.read())
    return digest.hexdigest()


def document_bytes(document: dict[str, object]) -> bytes:
    """Strict JSON on one line (:func:`~feasplan.util.json_bytes.json_bytes`: orjson, 0.18 ms
    a 2R result against 3.6 ms); ``python -m json.tool FILE`` shows it indented."""
    return json_bytes(document)


def _with_batch_fields(document: dict[str, object], summary: Summary, digest: str) -> dict[str, object]:
    return {**document, "summary": summary.to_dict(), "digest": digest, "feasplan_version": __version__}


def failed_result(job: Job, message: str, reason: Reason, attempts: int = 1, trace: str | None = None,
                  transient: bool = True) -> JobResult:
    """The result of a job that produced none itself: timed out or its worker died (a
    *transient* failure: ``--resume`` plans it again), or a bug (``transient=False``);
    ``reason`` says which."""
    summary = Summary.failure(job.name, job.source, Status.FAILED, message, job.expect, job.task, reason)
    doc = {**_with_batch_fields(invalid_document(summary, trace), summary, job.digest), "transient": transient}
    return JobResult(job.index, summary, ((job.stem + ".json", document_bytes(doc)),), attempts)


def run_job(job: Job, outputs: Outputs, loaded: LoadedProblem | None = None) -> JobResult:
    """Plan ``job`` (its request built from the origin unless ``loaded`` is given) and
    return the files to write. Never raises for a problem: bad input found late is
    ``invalid``, a stage's error or a bug is ``failed`` (with the traceback in the JSON)."""
    item = loaded if loaded is not None else rebuild(job.origin)
    if item.request is None:  # invalid, found here where the request is built (the batch only parsed it)
        summary = Summary.failure(job.name, job.source, Status.INVALID, item.error or "invalid", job.expect)
        doc = _with_batch_fields(invalid_document(summary), summary, job.digest)
        files = [(job.stem + ".json", document_bytes(doc)), *_page(summary, None, job.stem, outputs)]
        return JobResult(job.index, summary, tuple(files))
    from ..planning import plan

    try:
        result = plan(item.request)
    except FeasplanError as err:
        status = Status.INVALID if isinstance(err, InvalidInput) else Status.FAILED
        summary = Summary.failure(job.name, job.source, status, str(err).splitlines()[0], job.expect, job.task)
        doc = _with_batch_fields(invalid_document(summary), summary, job.digest)
        files = [(job.stem + ".json", document_bytes(doc)), *_page(summary, None, job.stem, outputs)]
        return JobResult(job.index, summary, tuple(files))
    except Exception as err:  # a bug must not stop the batch
        log.exception("problem %s failed", job.name)
        return failed_result(job, f"internal error: {type(err).__name__}: {err}", Reason.INTERNAL_ERROR,
                             trace=traceback.format_exc(), transient=False)
    summary = Summary.of(result, job.source, job.expect)
    doc = _with_batch_fields(result_document(result, job.source, job.expect, outputs.rate), summary, job.digest)
    files = [(job.stem + ".json", document_bytes(doc))]
    files += _exports(result, job.stem, outputs)
    files += _page(summary, result, job.stem, outputs)
    return JobResult(job.index, summary, tuple(files))


def _exports(result, stem: str, outputs: Outputs) -> list[tuple[str, bytes]]:
    files: list[tuple[str, bytes]] = []
    if outputs.exports:
        verified = result.status is Status.OK
        free = samples = None
        if verified or (outputs.export_unverified and result.status is Status.FAILED):
            try:
                free = result.sample(outputs.rate)
                samples = free.every_joint(result.request.robot)
            except InvalidInput:  # nothing to export: failed before a trajectory
                free = samples = None
        base = stem if verified else stem + ".unverified"  # a name that says so
        franka = free.to_franka_csv(result.request.robot) if free is not None and "franka" in outputs.exports else None
        if franka is not None:
            files.append((base + ".franka.csv", franka))
        if samples is not None and "csv" in outputs.exports:
            files.append((base + ".csv", samples.to_csv().encode()))
        if samples is not None and "joint_trajectory" in outputs.exports:
            files.append((base + ".joint_trajectory.json", json_bytes(samples.to_joint_trajectory())))
    if outputs.plots:
        try:
            from ..report.png import plot_png

            png = plot_png(result)
        except Exception:  # a plot must not lose the result
            log.exception("plot of %s failed", result.request.name)
            png = None
        if png is not None:
            files.append((stem + ".png", png))
    return files


def _page(summary: Summary, result, stem: str, outputs: Outputs) -> list[tuple[str, bytes]]:
    """``<stem>.html`` when the report is asked for: the arm and the plots of ``result``
    (a :class:`~feasplan.planning.result.PlanResult`, or ``None``: the header only). A page
    that cannot be drawn must not lose the result: logged, and the header-only page instead."""
    if not outputs.report:
        return []
    from ..report.html import problem_page

    data = None
    if result is not None:
        try:
            from ..report.figures import figure_data

            data = figure_data(result)
        except Exception:
            log.exception("figures of %s failed", summary.name)
    try:
        return [(stem + ".html", problem_page(summary, data, stem + ".json"))]
    except Exception:
        log.exception("HTML page of %s failed", summary.name)
        try:
            return [(stem + ".html", problem_page(summary, None, stem + ".json"))]
        except Exception:
            return []
