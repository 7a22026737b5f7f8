r"""Batch engines compared: the local pool and a Dask cluster, and the batch's memory.

- :func:`engine_throughput`: ``feasplan plan DIR`` in a fresh process on generated 2R
  problems (:func:`~feasplan.bench.scaling.batch_problems`) with the local pool and on a
  Dask cluster started here the usual way (``dask scheduler``, ``dask worker`` processes with
  one thread each), 1 and 2 workers each. Reported: wall time, problems/s, and the
  per-problem overhead ``(wall·workers − Σ plan time)/count`` — everything that is not
  planning (start-up, loading, transport, writing) spread over the problems.
- :func:`batch_memory`: the peak resident memory of the batch's own process
  (``ru_maxrss``) against the number of problems: flat when results are not held.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from .scaling import batch_problems, write_batch_problems

__all__ = ["engine_throughput", "batch_memory", "start_dask_cluster", "LOOPBACK"]


LOOPBACK = "127.0.0.1"
"""Where the bench's (and the tests') Dask scheduler and workers listen: this machine only."""


def start_dask_cluster(workers: int, folder: str, names: Sequence[str] | None = None
                       ) -> tuple[str, list[subprocess.Popen]]:
    """``dask scheduler`` and ``workers`` × ``dask worker --nthreads 1``, all bound to
    :data:`LOOPBACK`; the address (``tcp://127.0.0.1:PORT``) and the processes, scheduler
    first (kill them when done). ``names``: the workers' ``--name``s."""
    dask = str(Path(sys.executable).with_name("dask"))
    info = os.path.join(tempfile.mkdtemp(dir=folder, prefix="dask-"), "scheduler.json")  # fresh each time
    procs = [subprocess.Popen([dask, "scheduler", "--scheduler-file", info, "--host", LOOPBACK, "--port", "0",
                               "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        end = time.monotonic() + 60
        while not (os.path.exists(info) and os.path.getsize(info) > 0):
            if time.monotonic() > end:
                raise RuntimeError("dask scheduler did not start")
            time.sleep(0.05)
        with open(info, encoding="utf-8") as fh:
            address = json.load(fh)["address"]
        procs += [subprocess.Popen([dask, "worker", address, "--host", LOOPBACK, "--nthreads", "1", "--no-nanny",
                                    "--no-dashboard", *(["--name", names[k]] if names else [])],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for k in range(workers)]
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(workers, timeout=60)
    except BaseException:
        for p in procs:
            p.kill()
            p.wait()
        raise
    return address, procs


def _run(src: str, out: str, extra: Sequence[str]) -> tuple[float, dict[str, int], float]:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "feasplan", "plan", src, "--out", out, "--quiet", *extra],
                   check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    counts: dict[str, int] = {}
    planning = 0.0
    path = os.path.join(out, "summary.csv")
    if os.path.exists(path):
        with open(path, encoding="utf-8") as fh:
            for row in csv.DictReader(fh):
                counts[row["status"]] = counts.get(row["status"], 0) + 1
                planning += float(row["time_taken_s"] or 0.0)
    return wall, counts, planning


def engine_throughput(count: int, workers: Sequence[int] = (1, 2), seed: int = 0,
                      progress: Callable[[str], None] = lambda msg: None) -> dict[str, object]:
    """The local pool and Dask on ``count`` problems with each worker count (see the module)."""
    folder = tempfile.mkdtemp(prefix="feasplan-bench-")
    rows = []
    try:
        src = write_batch_problems(batch_problems(count, seed), folder)
        engines: list[str] = ["local"]
        try:
            import distributed  # noqa: F401
            engines.append("dask")
        except ImportError:
            progress("  engines: dask.distributed not installed; local pool only")
        for engine in engines:
            for w in workers:
                progress(f"  engines: {engine}, {w} worker{'s' if w > 1 else ''}, {count} problems")
                out = os.path.join(folder, f"out-{engine}-{w}")
                procs: list[subprocess.Popen] = []
                try:
                    if engine == "dask":
                        address, procs = start_dask_cluster(w, folder)
                        extra = ["--scheduler", address]
                    else:
                        extra = ["--workers", str(w)]
                    wall, counts, planning = _run(src, out, extra)
                finally:
                    for p in procs:
                        p.kill()
                        p.wait()
                done = sum(counts.values())
                rows.append({"engine": engine, "workers": w, "problems": done, "wall_s": wall,
                             "problems_per_s": done / wall if wall > 0 else float("nan"),
                             "overhead_ms": 1e3 * (wall * w - planning) / max(done, 1), "statuses": counts})
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return {"count": count, "seed": seed, "runs": rows}


_MEMORY_PROBE = """
import resource, sys, time
from feasplan.batch import run_batch
t0 = time.perf_counter()
r = run_batch([sys.argv[1]], out_dir=sys.argv[2], workers=int(sys.argv[3]))
print(len(r.summaries), time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def batch_memory(counts: Sequence[int], workers: int = 2, seed: int = 0,
                 progress: Callable[[str], None] = lambda msg: None) -> list[dict[str, object]]:
    """Peak RSS [MiB] of the batch's process (fresh each time) against the problem count."""
    rows = []
    for count in counts:
        progress(f"  memory: {count} problems, {workers} workers")
        folder = tempfile.mkdtemp(prefix="feasplan-bench-")
        try:
            src = write_batch_problems(batch_problems(count, seed), folder)
            done = subprocess.run([sys.executable, "-c", _MEMORY_PROBE, src, os.path.join(folder, "out"), str(workers)],
                                  check=False, capture_output=True, text=True)
            fields = done.stdout.split()
            if done.returncode != 0 or len(fields) != 3:
                rows.append({"problems": count, "error": (done.stderr.strip().splitlines() or ["?"])[-1]})
                continue
            n, wall, rss_kib = int(fields[0]), float(fields[1]), int(fields[2])
            rows.append({"problems": n, "wall_s": wall, "peak_rss_mib": rss_kib / 1024})
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    return rows
