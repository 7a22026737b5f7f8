"""Hostile and absurd input through the real command (issue: faults and hostile input): each
one gets one line naming the field and what is allowed, or its bound, and nothing it points
at is followed, read or echoed."""

from __future__ import annotations

import csv
import io
import json
import os

import pytest
from test_faults import feasplan, finish

from feasplan.cli import main

EXIT = {"name": "exit", "robot": "planar2r", "task": "exit", "q_singular": [0.0, 0.0], "goal": [1.2, 0.6],
        "branch": 1, "limits": {"joint_velocity": [1.5, 1.5], "joint_acceleration": [10, 10]}}


def _write(path, problems) -> None:
    import yaml

    path.write_text(yaml.safe_dump({"problems": problems}, sort_keys=False))


def _plan(capsys, *args: str) -> tuple[int, str]:
    code = main(["plan", *args, "--quiet"])
    return code, capsys.readouterr().err


@pytest.mark.parametrize(("option", "value", "words"), [
    ("--workers", "65", "allowed: 0 (in this process) … 64"),
    ("--timeout", "1e308", "from 0 (none) to 604800"),
    ("--rate", "1e6", "allowed: 1 … 10000 Hz"),
    ("--rate", "1e-9", "allowed: 1 … 10000 Hz"),
])
def test_absurd_options_are_one_line(tmp_path, capsys, option, value, words):
    src = tmp_path / "p.yaml"
    _write(src, [EXIT])
    code, err = _plan(capsys, str(src), "--out", str(tmp_path / "out"), option, value)
    assert code == 2 and words in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"verify": {"tolerance": 1e300}}, "verify.tolerance", "allowed: 0 < tolerance ≤ 0.01"),
    ({"limits": {"joint_velocity": [1.5, 1.5], "joint_acceleration": [1e-9, 10]}}, "limits.joint_acceleration",
     "allowed: 0.001 … 100000"),
    ({"limits": {"joint_velocity": [1.5, 1.5], "joint_acceleration": [10, 10], "joint_jerk": [1e-300, 1]}},
     "limits.joint_jerk", "allowed: 0.01 … 1e+08"),
    ({"robot": {"model": "dh", "d": [0, 0, 0], "a": [1e308, 1, 1], "alpha": [0, 0, 0], "task": "position"},
      "q_singular": [0, 0, 0], "goal": [1, 0, 0]}, "robot", "allowed: |a| ≤ 100"),
])
def test_absurd_numbers_are_invalid_with_their_bound(tmp_path, capsys, change, field, words):
    """Each is `invalid` on its own (one line naming the field and the bound), the batch goes on."""
    src, out = tmp_path / "p.yaml", tmp_path / "out"
    _write(src, [{**EXIT, **change, "name": "bad"}, EXIT])
    code, _ = _plan(capsys, str(src), "--out", str(out))
    bad = json.loads((out / "bad.json").read_text())
    assert bad["status"] == "invalid" and field in bad["message"] and words in bad["message"], bad["message"]
    assert json.loads((out / "exit.json").read_text())["status"] == "ok"
    assert code == 2


def test_a_huge_escape_direction_is_a_direction(tmp_path, capsys):
    """[−1e300, 1e300] is the direction (−1, 1)/√2, not "zero" (its norm overflowed)."""
    from feasplan import make_robot
    from feasplan.request.goals import EscapeGoal

    goal = EscapeGoal(17.0, [-1e300, 1e300]).checked(make_robot("planar2r"))
    assert goal.direction == pytest.approx([-2 ** -0.5, 2 ** -0.5], abs=1e-15)


def test_a_device_as_a_problem_file_is_not_read(tmp_path, capsys):
    """/dev/zero would be read until memory runs out: it is `invalid`, at once."""
    code, _ = _plan(capsys, "/dev/zero", "--out", str(tmp_path / "out"))
    (doc,) = [json.loads(p.read_text()) for p in (tmp_path / "out").glob("*.json")]
    assert code == 2 and doc["status"] == "invalid" and "not a problem file" in doc["message"]


def test_a_planted_lock_link_is_not_followed(tmp_path, capsys):
    """A symlink named .feasplan.lock in --out: refused in one line; its target keeps its bytes."""
    src, out = tmp_path / "p.yaml", tmp_path / "out"
    _write(src, [EXIT])
    out.mkdir()
    precious = tmp_path / "precious.txt"
    precious.write_text("do not truncate me")
    os.symlink(precious, out / ".feasplan.lock")
    code, err = _plan(capsys, str(src), "--out", str(out))
    assert code == 2 and "symbolic link" in err and "Traceback" not in err
    assert precious.read_text() == "do not truncate me"


def test_a_link_out_of_the_folder_is_not_read_or_echoed(tmp_path):
    """A folder batch with a symlink to a secret outside: not read, the secret appears in no
    JSON, no summary.csv, no stderr."""
    folder, out = tmp_path / "problems", tmp_path / "out"
    folder.mkdir()
    _write(folder / "ok.yaml", [EXIT])
    secret = tmp_path / "id_secret"
    secret.write_text("-----BEGIN OPENSSH PRIVATE KEY----- b3BlbnNzaC1rZXktdjEAAAAA")
    os.symlink(secret, folder / "key.yaml")
    code, stdout, err = finish(feasplan("plan", str(folder), "--out", str(out), "--quiet"))
    assert code == 2, err
    everything = err + stdout + "".join(p.read_text() for p in out.iterdir() if p.is_file() and p.suffix in
                                        (".json", ".csv"))
    assert "OPENSSH" not in everything and "b3BlbnNz" not in everything
    (doc,) = [json.loads(p.read_text()) for p in out.glob("key*.json")]
    assert doc["status"] == "invalid" and "symbolic link out of its folder" in doc["message"]


def test_a_formula_name_is_text_in_the_summary(tmp_path, capsys):
    """A problem named =1+2 goes into summary.csv as '=1+2 (text to a spreadsheet)."""
    src, out = tmp_path / "p.yaml", tmp_path / "out"
    _write(src, [{**EXIT, "name": "=1+2"}])
    _plan(capsys, str(src), "--out", str(out))
    (row,) = list(csv.DictReader(io.StringIO((out / "summary.csv").read_text())))
    assert row["name"] == "'=1+2"


def test_a_track_keeps_its_stated_position_limits(tmp_path, capsys):
    """The Section 6 track moves q2 to 4·asin(1/2) = 2.09 rad: with limits ±0.5 it fails its
    joint_position check, naming the joint."""
    src, out = tmp_path / "p.yaml", tmp_path / "out"
    _write(src, [{"name": "track", "robot": "planar2r", "task": "track", "q_singular": [0.0, 0.0],
                  "trajectory": {"x": ["2 - t^2", "0"], "duration": 1.0}, "branch": 1,
                  "limits": {"joint_position": {"lower": [-3.2, -0.5], "upper": [3.2, 0.5]}}}])
    _plan(capsys, str(src), "--out", str(out))
    doc = json.loads((out / "track.json").read_text())
    assert doc["status"] == "failed"
    check = doc["verification"]["checks"]["joint_position"]
    assert not check["passed"] and check["value"] == pytest.approx(4 * 0.5235987755982988 - 0.5, abs=1e-6)
    assert "joint q2 goes" in doc["message"]
