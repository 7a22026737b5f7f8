"""A batch on a real Dask cluster: a scheduler and two worker processes started the usual
way (``dask scheduler``, ``dask worker``), one of them killed mid-batch."""

from __future__ import annotations

import signal
import time

import pytest

pytest.importorskip("distributed")

from test_faults import feasplan, finish, results_on_disk, summary_rows, wait_for, write_problems  # noqa: E402

from feasplan.batch.engines.dask import MAX_CHUNK, MIN_CHUNK, chunk_size  # noqa: E402
from feasplan.bench.engines import LOOPBACK, start_dask_cluster  # noqa: E402
from feasplan.bench.scaling import batch_problems  # noqa: E402


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """``dask scheduler`` and two ``dask worker`` processes (one thread each), bound to the
    loopback interface (the bench's start_dask_cluster); the address."""
    folder = tmp_path_factory.mktemp("dask")
    address, procs = start_dask_cluster(2, str(folder), names=["w0", "w1"])
    yield {"address": address, "workers": procs[1:], "folder": folder, "scheduler": procs[0]}
    for p in procs:
        p.kill()
        p.wait()


def test_the_cluster_listens_on_loopback_only(cluster):
    """The scheduler's address is 127.0.0.1, and so is every worker's (as the scheduler sees
    them): nothing listens on the machine's network interfaces."""
    from distributed import Client

    assert cluster["address"].startswith(f"tcp://{LOOPBACK}:")
    with Client(cluster["address"], timeout=30) as client:
        workers = client.scheduler_info()["workers"]
    assert len(workers) == 2 and all(w.startswith(f"tcp://{LOOPBACK}:") for w in workers)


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


@pytest.mark.parametrize("address", ["tls://127.0.0.1:9", "foo://127.0.0.1:9"])
def test_a_scheduler_address_it_cannot_use_is_one_line(tmp_path, address):
    """tls:// without Dask's TLS settings (was a TypeError traceback, then a TimeoutError one at
    exit) and an unknown scheme: one line naming --scheduler, exit 2, quickly."""
    src = write_problems(tmp_path / "p", batch_problems(1, seed=3))
    t0 = time.monotonic()
    code, _, err = finish(feasplan("plan", str(src), "--out", str(tmp_path / "out"), "--scheduler", address),
                          timeout=120)
    assert code == 2 and "--scheduler" in err and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1 and time.monotonic() - t0 < 30


def test_a_scheduler_lost_mid_batch_is_one_line_and_transient(tmp_path):
    """The scheduler killed once results come in: one line on stderr (the client's tracebacks
    and reconnection errors silenced), exit 1, every problem on disk and in summary.csv, the
    lost ones failed and transient (--resume plans them again)."""
    address, procs = start_dask_cluster(2, str(tmp_path), names=["x0", "x1"])
    try:
        src = write_problems(tmp_path / "p", batch_problems(80, seed=6))
        out = tmp_path / "out"
        proc = feasplan("plan", str(src), "--out", str(out), "--quiet", "--scheduler", address)
        assert wait_for(lambda: len(list(out.glob("*.json"))) >= 1, timeout=120)
        procs[0].kill()  # the scheduler
        code, _, err = finish(proc, timeout=180)
    finally:
        for p in procs:
            p.kill()
            p.wait()
    assert code == 1 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err[-2000:]
    assert "the Dask scheduler at" in err and "--resume" in err
    docs = results_on_disk(out)
    assert len(docs) == 80 and len(summary_rows(out)) == 80
    lost = [d for d in docs.values() if d["status"] == "failed"]
    assert lost and all(d.get("transient") for d in lost)
