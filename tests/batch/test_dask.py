"""A batch on a real Dask cluster: a scheduler and two worker processes started the usual
way (``dask scheduler``, ``dask worker``), one of them killed mid-batch."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from test_faults import feasplan, finish, results_on_disk, summary_rows, wait_for, write_problems  # noqa: E402

from feasplan.batch.engines.dask import MAX_CHUNK, MIN_CHUNK, chunk_size  # noqa: E402
from feasplan.bench.scaling import batch_problems  # noqa: E402

DASK = str(Path(sys.executable).with_name("dask"))


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """``dask scheduler`` and two ``dask worker`` processes (one thread each); the address."""
    folder = tmp_path_factory.mktemp("dask")
    info = folder / "scheduler.json"
    env = dict(os.environ)
    scheduler = subprocess.Popen([DASK, "scheduler", "--scheduler-file", str(info), "--port", "0",
                                  "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    assert wait_for(lambda: info.exists() and info.stat().st_size > 0, timeout=60)
    address = json.loads(info.read_text())["address"]
    workers = [subprocess.Popen([DASK, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                 "--name", f"w{k}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
               for k in range(2)]
    from distributed import Client

    with Client(address, timeout=30) as client:
        client.wait_for_workers(2, timeout=60)
    yield {"address": address, "workers": workers, "folder": folder}
    for p in [*workers, scheduler]:
        p.kill()
        p.wait()


def test_chunks_are_10_to_50():
    assert chunk_size(5, 2) == 5
    assert chunk_size(100, 2) == 13
    assert chunk_size(30, 2) == MIN_CHUNK
    assert chunk_size(10_000, 8) == MAX_CHUNK


def test_same_results_as_the_local_pool_and_a_lost_worker_loses_nothing(cluster, tmp_path):
    problems = batch_problems(40, seed=11)
    src = write_problems(tmp_path / "p", problems)
    local, remote = tmp_path / "local", tmp_path / "dask"
    assert finish(feasplan("plan", str(src), "--out", str(local), "--quiet", "--workers", "2"))[0] == 0
    proc = feasplan("plan", str(src), "--out", str(remote), "--quiet", "--scheduler", cluster["address"])
    assert wait_for(lambda: len(list(remote.glob("*.json"))) >= 1, timeout=120)
    cluster["workers"][0].send_signal(signal.SIGKILL)  # a worker lost mid-batch
    code, _, err = finish(proc, timeout=300)
    assert code == 0, err
    a, b = results_on_disk(local), results_on_disk(remote)
    assert set(a) == set(b) == {p["name"] for p in problems}
    for name in a:
        assert a[name]["status"] == b[name]["status"] == "ok"
        assert b[name]["duration"] == pytest.approx(a[name]["duration"], rel=1e-9)
        assert b[name]["verification"]["max_task_error"] == pytest.approx(
            a[name]["verification"]["max_task_error"], rel=1e-6, abs=1e-15)
    assert {r["name"] for r in summary_rows(remote)} == set(b)


def test_timeout_on_the_cluster(cluster, tmp_path):
    from test_faults import SLOW_TRACK

    src = write_problems(tmp_path / "p", [SLOW_TRACK, *batch_problems(2, seed=12)])
    out = tmp_path / "out"
    t0 = time.monotonic()
    code, _, err = finish(feasplan("plan", str(src), "--out", str(out), "--quiet", "--timeout", "3",
                                   "--scheduler", cluster["address"]), timeout=180)
    assert code == 1, err
    assert time.monotonic() - t0 < 120
    rows = {r["name"]: r for r in summary_rows(out)}
    assert rows["slow-track"]["message"] == "timed out after 3 s (--timeout)"
    assert [rows[p]["status"] for p in rows if p != "slow-track"] == ["ok", "ok"]


def test_unreachable_scheduler_is_one_line(tmp_path):
    src = write_problems(tmp_path / "p", batch_problems(1, seed=13))
    code, _, err = finish(feasplan("plan", str(src), "--out", str(tmp_path / "out"),
                                   "--scheduler", "tcp://127.0.0.1:9"), timeout=120)
    assert code == 2 and "--scheduler" in err and "Traceback" not in err
