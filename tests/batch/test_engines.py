"""The engines behind one protocol (feasplan.batch.engines.base.Engine)."""

import inspect

import pytest

from feasplan.batch.engines.base import Engine
from feasplan.batch.engines.dask import DaskEngine
from feasplan.batch.engines.local import InProcess, LocalPool


@pytest.mark.parametrize("engine", [InProcess, LocalPool, DaskEngine])
def test_every_engine_offers_what_the_batch_calls(engine):
    """run(jobs, outputs), kill_now() and close(), with the protocol's parameters."""
    for name in ("run", "kill_now", "close"):
        ours, theirs = inspect.signature(getattr(engine, name)), inspect.signature(getattr(Engine, name))
        assert list(ours.parameters) == list(theirs.parameters), (engine.__name__, name)


def test_in_process_runs_a_job_through_the_protocol(tmp_path):
    """The in-process engine, used only through the protocol's calls, plans a shipped problem."""
    from paths import PROBLEMS

    from feasplan.batch.jobs import Job, Outputs, problem_digest
    from feasplan.io.loader import load_problems

    item = next(p for p in load_problems([str(PROBLEMS / "exit-2r-line.yaml")]) if p.ok)
    job = Job(0, item.origin, item.name, item.source, item.expect, item.request.task.value, "one",
              problem_digest(item.origin, item.expect, Outputs()))
    engine: Engine = InProcess(None, {0: item})
    try:
        (result,) = list(engine.run([job], Outputs()))
    finally:
        engine.close()
    assert result.summary.status.value == "ok" and result.files[0][0] == "one.json"
