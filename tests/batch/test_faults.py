"""Faults in a batch, through the real command: what is on disk afterwards.

Timeouts, a worker killed with SIGKILL, Ctrl-C (once and twice), SIGTERM, --resume, two
batches into one folder, names too long for a file system, YAML aliases that recurse or
explode, and a disk that stops taking files. Each runs ``python -m feasplan plan`` in a
real process and then reads the output folder.
"""

from __future__ import annotations

import csv
import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from feasplan.batch.outdir import MAX_STEM_BYTES, OutputDir
from feasplan.bench.scaling import batch_problems

SLOW_TRACK = {"name": "slow-track", "robot": "planar2r", "task": "track", "q_singular": [0, 0],
              "trajectory": {"x": ["2 - t^2/1e12", "0"], "duration": 1e6},
              "verify": {"controller": "closed_loop"}}
"""A valid problem that runs for hours: a closed-loop track of 1e6 s."""


def write_problems(folder: Path, problems: list[dict]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for p in problems:
        (folder / f"{p['name']}.yaml").write_text(yaml.safe_dump(p, sort_keys=False, allow_unicode=True),
                                                  encoding="utf-8")
    return folder


def feasplan(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "feasplan", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def finish(proc: subprocess.Popen, timeout: float = 120) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def summary_rows(out: Path) -> list[dict]:
    with open(out / "summary.csv", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def results_on_disk(out: Path) -> dict[str, dict]:
    """Problem name → its result JSON, for every result file in ``out``."""
    docs = {}
    for f in out.glob("*.json"):
        if f.name.endswith(".joint_trajectory.json"):
            continue
        doc = json.loads(f.read_text(encoding="utf-8"))
        docs[doc["name"]] = doc
    return docs


def workers_of(pid: int) -> list[int]:
    """Live worker processes started by process ``pid``."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as fh:
                cmd = fh.read().split(b"\0")
            with open(f"/proc/{entry}/stat") as fh:
                ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        if b"feasplan.batch.engines.worker" in cmd and ppid == pid:
            found.append(int(entry))
    return found


def all_workers(tag: str | None = None) -> list[int]:
    """Live worker processes (with ``tag``: only those whose environment holds
    ``FEASPLAN_TEST_TAG=tag``, i.e. started by a batch of this test)."""
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as fh:
                    if b"feasplan.batch.engines.worker" not in fh.read():
                        continue
                if tag is not None:
                    with open(f"/proc/{entry}/environ", "rb") as fh:
                        if f"FEASPLAN_TEST_TAG={tag}".encode() not in fh.read().split(b"\0"):
                            continue
                out.append(int(entry))
            except OSError:
                pass
    return out


def wait_for(condition, timeout: float = 60.0, step: float = 0.05) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(step)
    return False


def no_partial_files(out: Path) -> bool:
    return not [p for p in out.iterdir() if p.name.startswith(".tmp-")]


def test_timeout_stops_the_problem_and_its_worker(tmp_path):
    """A problem past --timeout is failed with the reason; its worker process is killed;
    the other problems are planned."""
    src = write_problems(tmp_path / "p", [SLOW_TRACK, *batch_problems(3, seed=1)])
    tag = tmp_path.name
    started = time.monotonic()
    code, _, err = finish(feasplan("plan", str(src), "--out", str(tmp_path / "out"), "--timeout", "2",
                                   "--workers", "2", "--quiet", env={**os.environ, "FEASPLAN_TEST_TAG": tag}))
    assert code == 1, err  # the slow problem failed, not as expected
    assert time.monotonic() - started < 30
    rows = {r["name"]: r for r in summary_rows(tmp_path / "out")}
    assert rows["slow-track"]["status"] == "failed"
    assert rows["slow-track"]["message"] == "timed out after 2 s (--timeout)"
    assert [r["status"] for n, r in rows.items() if n != "slow-track"] == ["ok"] * 3
    docs = results_on_disk(tmp_path / "out")
    assert set(docs) == set(rows) and docs["slow-track"]["transient"] is True
    assert wait_for(lambda: not all_workers(tag), timeout=5)  # nothing left running


def test_killed_worker_costs_nothing_but_a_retry(tmp_path):
    """kill -9 of a busy worker: its problem is retried on a fresh worker; all are planned."""
    problems = batch_problems(30, seed=2)
    src = write_problems(tmp_path / "p", problems)
    out = tmp_path / "out"
    proc = feasplan("plan", str(src), "--out", str(out), "--workers", "2", "--quiet")
    assert wait_for(lambda: len(list(out.glob("*.json"))) >= 3)
    victims = workers_of(proc.pid)
    assert victims
    os.kill(victims[0], signal.SIGKILL)
    code, _, err = finish(proc)
    assert code == 0, err
    rows = summary_rows(out)
    assert len(rows) == 30 and all(r["status"] == "ok" for r in rows)
    assert set(results_on_disk(out)) == {p["name"] for p in problems}


def test_ctrl_c_writes_the_summary_of_what_is_on_disk_then_resume(tmp_path):
    """SIGINT: exit 130 soon, summary.csv lists exactly the JSONs on disk, no partial file,
    no live worker. --resume then plans only the rest and keeps the earlier files."""
    problems = batch_problems(60, seed=3)
    src = write_problems(tmp_path / "p", problems)
    out = tmp_path / "out"
    proc = feasplan("plan", str(src), "--out", str(out), "--workers", "2", "--quiet")
    assert wait_for(lambda: len(list(out.glob("*.json"))) >= 5)
    proc.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    code, _, err = finish(proc, timeout=30)
    assert code == 130, err
    assert time.monotonic() - t0 < 10
    assert "interrupted by SIGINT" in err and "--resume" in err
    assert "Traceback" not in err
    on_disk = results_on_disk(out)
    assert 0 < len(on_disk) < 60
    assert {r["name"] for r in summary_rows(out)} == set(on_disk)
    assert no_partial_files(out)
    assert not workers_of(proc.pid)
    stamps = {f.name: f.stat().st_mtime_ns for f in out.glob("*.json")}
    code, _, err = finish(feasplan("plan", str(src), "--out", str(out), "--workers", "2", "--resume", "--quiet"))
    assert code == 0, err
    rows = summary_rows(out)
    assert len(rows) == 60 and all(r["status"] == "ok" for r in rows)
    assert all((out / name).stat().st_mtime_ns == t for name, t in stamps.items())  # kept, not redone


def test_second_ctrl_c_exits_at_once_and_sigterm_acts_like_ctrl_c(tmp_path):
    src = write_problems(tmp_path / "p", [SLOW_TRACK, *batch_problems(4, seed=4)])
    out = tmp_path / "out"
    proc = feasplan("plan", str(src), "--out", str(out), "--workers", "2", "--quiet")
    assert wait_for(lambda: len(list(out.glob("*.json"))) >= 2)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    code, _, _ = finish(proc, timeout=15)
    assert code == 130
    assert wait_for(lambda: not workers_of(proc.pid), timeout=5)
    out = tmp_path / "out2"
    proc = feasplan("plan", str(src), "--out", str(out), "--workers", "2", "--quiet")
    assert wait_for(lambda: len(workers_of(proc.pid)) >= 1)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    code, _, err = finish(proc, timeout=30)
    assert code == 130 and "interrupted by SIGTERM" in err
    assert {r["name"] for r in summary_rows(out)} == set(results_on_disk(out))
    assert "slow-track" not in results_on_disk(out)  # stopped, not reported as done


def test_resume_plans_again_what_changed(tmp_path):
    """A problem edited since, or a result that timed out, is planned again; the rest kept."""
    problems = batch_problems(3, seed=5)
    src = write_problems(tmp_path / "p", problems)
    out = tmp_path / "out"
    assert finish(feasplan("plan", str(src), "--out", str(out), "--quiet"))[0] == 0
    stamps = {f.name: f.stat().st_mtime_ns for f in out.glob("*.json")}
    changed = dict(problems[0])
    changed["limits"] = {**changed["limits"], "joint_velocity": [1.0, 1.0]}
    write_problems(src, [changed])
    assert finish(feasplan("plan", str(src), "--out", str(out), "--resume", "--quiet"))[0] == 0
    redone = {n for n, t in stamps.items() if (out / n).stat().st_mtime_ns != t}
    assert redone == {problems[0]["name"] + ".json"}


def test_one_batch_per_output_folder(tmp_path):
    src = write_problems(tmp_path / "p", batch_problems(1, seed=6))
    out = tmp_path / "out"
    with OutputDir(str(out)):  # another batch holds the folder
        code, _, err = finish(feasplan("plan", str(src), "--out", str(out), "--quiet"))
    assert code == 2
    assert f"--out {str(out)!r} is in use by another feasplan batch (pid {os.getpid()})" in err
    assert not (out / "summary.csv").exists()
    assert finish(feasplan("plan", str(src), "--out", str(out), "--quiet"))[0] == 0  # released


def test_long_names_and_hostile_yaml_never_crash(tmp_path):
    """A name of 90 CJK characters (270 bytes) gets a bounded file name; a recursive alias
    under robot and an alias bomb under task are invalid with one line each; the other
    problems are planned."""
    long_name = "特" * 90
    ok = dict(batch_problems(1, seed=7)[0], name=long_name)
    src = tmp_path / "p"
    src.mkdir()
    (src / "long.yaml").write_text(yaml.safe_dump(ok, allow_unicode=True), encoding="utf-8")
    (src / "recursive.yaml").write_text("name: recursive\nrobot: &r [planar2r, *r]\ntask: exit\n", encoding="utf-8")
    levels = "".join(f"l{i + 1}: &l{i + 1} [{', '.join([f'*l{i}'] * 9)}]\n" for i in range(8))
    (src / "bomb.yaml").write_text("name: bomb\nl0: &l0 [x, x, x, x, x, x, x, x, x]\n" + levels
                                   + "robot: planar2r\ntask: *l8\n", encoding="utf-8")
    out = tmp_path / "out"
    started = time.monotonic()
    code, _, err = finish(feasplan("plan", str(src), "--out", str(out), "--quiet"))
    assert code == 2 and "Traceback" not in err
    assert time.monotonic() - started < 30
    rows = {r["name"]: r for r in summary_rows(out)}
    assert rows[long_name]["status"] == "ok"
    assert "recursive YAML alias" in rows["recursive"]["message"]
    assert "expands to more than" in rows["bomb"]["message"] and len(rows["bomb"]["message"]) < 300
    assert all(len(f.name.encode()) <= MAX_STEM_BYTES + len(".json") for f in out.iterdir())
    code, _, err = finish(feasplan("analyze", str(src / "recursive.yaml")))
    assert code == 2 and "recursive YAML alias" in err and "Traceback" not in err


def _small_files(limit: int):
    def apply() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def test_output_that_stops_taking_files_is_one_message(tmp_path):
    """Files capped at 20 kB (RLIMIT_FSIZE, as a full disk would refuse them): one message,
    exit 1, and what was written before (the invalid problem's JSON) stays whole."""
    src = write_problems(tmp_path / "p", batch_problems(2, seed=8))
    (src / "aaa-invalid.yaml").write_text("name: aaa-invalid\nrobot: planar2r\ntask: exit\n", encoding="utf-8")
    out = tmp_path / "out"
    code, _, err = finish(feasplan("plan", str(src), "--out", str(out), "--quiet",
                                   preexec_fn=_small_files(20_000)))
    assert code == 1, err
    assert "cannot write" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    kept = json.loads((out / "aaa-invalid.json").read_text(encoding="utf-8"))
    assert kept["status"] == "invalid"
    assert no_partial_files(out)


@pytest.mark.parametrize("value, word", [("-1", "from 0 (none) to"), ("nan", "from 0 (none) to"),
                                         ("abc", "invalid float")])
def test_bad_timeout_is_one_line(tmp_path, value, word):
    src = write_problems(tmp_path / "p", batch_problems(1, seed=9))
    code, _, err = finish(feasplan("plan", str(src), "--out", str(tmp_path / "out"), "--timeout", value))
    assert code == 2 and "--timeout" in err and word in err and "Traceback" not in err


def test_kill_9_of_the_batch_leaves_a_true_summary_and_no_workers(tmp_path):
    """SIGKILL of the batch's own process: the summary written meanwhile lists only files on
    disk, and the workers notice their parent is gone and end."""
    src = write_problems(tmp_path / "p", batch_problems(80, seed=10))
    out = tmp_path / "out"
    proc = feasplan("plan", str(src), "--out", str(out), "--workers", "2", "--quiet")
    assert wait_for(lambda: (out / "summary.csv").exists(), timeout=60)
    workers = workers_of(proc.pid)
    proc.kill()
    proc.communicate()
    assert {r["name"] for r in summary_rows(out)} <= set(results_on_disk(out))
    assert wait_for(lambda: not set(workers) & set(all_workers()), timeout=10)


def test_single_problem_runs_in_process_with_its_timeout_and_ctrl_c(tmp_path):
    """One problem in one file is planned in the command's own process (cold start); the
    timeout still stops it, and Ctrl-C still writes the summary and exits 130."""
    (tmp_path / "slow.yaml").write_text(yaml.safe_dump(SLOW_TRACK), encoding="utf-8")
    out = tmp_path / "out"
    t0 = time.monotonic()
    code, _, err = finish(feasplan("plan", str(tmp_path / "slow.yaml"), "--out", str(out), "--timeout", "2",
                                   "--quiet"))
    assert code == 1, err
    assert time.monotonic() - t0 < 20
    assert [r["message"] for r in summary_rows(out)] == ["timed out after 2 s (--timeout)"]
    out = tmp_path / "out2"
    proc = feasplan("plan", str(tmp_path / "slow.yaml"), "--out", str(out), "--quiet")
    assert wait_for(lambda: out.exists(), timeout=10) and not workers_of(proc.pid)
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    code, _, err = finish(proc, timeout=20)
    assert code == 130 and "interrupted by SIGINT" in err
    assert summary_rows(out) == [] and not results_on_disk(out)


def test_a_stop_signal_at_any_moment_of_start_up_and_loading_stops_the_batch(tmp_path):
    """SIGINT/SIGTERM during the imports, the early workers' start and the loading of 400
    problems: every time exit 130 within seconds and one line, never a traceback, never lost
    (a raise inside a casadi call or a finalizer used to be swallowed or come back as
    AttributeError 'ravel')."""
    from feasplan.bench.scaling import write_batch_problems

    src = write_batch_problems(batch_problems(400, seed=5), str(tmp_path / "p"))
    def like_a_terminal() -> None:  # pytest-xdist's workers ignore SIGINT, and children inherit that
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    one = write_batch_problems(batch_problems(1, seed=7), str(tmp_path / "one"))
    finish(feasplan("plan", one, "--out", str(tmp_path / "warm"), "--quiet"))  # every module byte-compiled once:
    # in a fresh clone the first start compiles for seconds, and the moments below would fall in it
    moments = [(0.3, signal.SIGINT), (0.6, signal.SIGTERM), (1.0, signal.SIGINT), (1.4, signal.SIGTERM),
               (0.45, signal.SIGTERM), (0.8, signal.SIGINT)]  # (the first ~0.1 s is the interpreter's start-up)
    for k, (delay, sig) in enumerate(moments):
        proc = feasplan("plan", src, "--out", str(tmp_path / f"out{k}"), "--quiet", preexec_fn=like_a_terminal)
        time.sleep(delay)
        proc.send_signal(sig)
        code, _, err = finish(proc, timeout=30)
        # 130, or ended by the signal itself (-2, which a shell also reports as 130)
        assert code in (130, -2), (delay, code, err[-800:])
        assert "interrupted" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, \
            (delay, err[-800:])
